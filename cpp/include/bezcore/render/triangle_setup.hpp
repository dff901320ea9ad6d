// Triangle setup: clip-space triangles clipped against the near plane and a guard band, mapped
// to fixed-point screen positions, and given their edge functions. The math is
// kernels/raster_setup.h (over kernels/raster.h), shared with the OpenCL G-buffer kernels.
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/render/mat4.hpp"
#include "bezcore/render/pixel_buffer.hpp"
#include "raster.h"
#include "raster_setup.h"

namespace bezcore::render {

// Clip-space |x|, |y| <= kGuardBand * w: with images up to kMaxImageSide pixels a side, fixed-point
// coordinates stay below 2^27 and edge functions below 2^58 (no overflow).
constexpr double kGuardBand = BZ_GUARD_BAND;
constexpr int kMaxImageSide = 16384;

// One screen triangle, ready to rasterize (fields: kernels/raster_setup.h). Depth is
// z_clip / w_clip, larger is nearer (the projections in camera.py/lights.py are reversed-z),
// kept where z_clip <= w_clip (near plane).
using ScreenTriangle = bz_screen_triangle;
static_assert(sizeof(ScreenTriangle) == 128, "the record kernels/raster_setup.h describes");
// The rasterized array: 128 bytes a triangle (128 MB at a million), so from the buffer
// pool (pixel_buffer.hpp) like the frame's buffers.
using ScreenTriangles = PixelVec<ScreenTriangle>;

struct SetupOptions {
    int width = 0, height = 0;
    bool cull_back = false;
    int threads = 0;
};

// Clips and sets up every triangle (vertices (V,3) world, triangles (T,3)) under `mvp`. Output
// order follows the input order (deterministic whatever the thread count). Degenerate (zero
// area in fixed point) and off-screen triangles are dropped.
ScreenTriangles setup_triangles(const float* vertices, std::size_t nvertices, const std::int32_t* triangles,
                                            std::size_t ntriangles, const Mat4& mvp, const SetupOptions& opt);

// The same for triangles already in screen pixels ((T,3,2), depth 0, w = 1): the fill-rule tests.
ScreenTriangles setup_screen_triangles(const double* xy, std::size_t ntriangles, int width, int height);

}  // namespace bezcore::render
