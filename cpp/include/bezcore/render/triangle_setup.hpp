// Triangle setup: clip-space triangles clipped against the near plane and a guard band, mapped
// to fixed-point screen positions, and given their edge functions (kernels/raster.h).
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/render/mat4.hpp"
#include "raster.h"

namespace bezcore::render {

// Clip-space |x|, |y| <= kGuardBand * w: with images up to kMaxImageSide pixels a side, fixed-point
// coordinates stay below 2^27 and edge functions below 2^58 (no overflow).
constexpr double kGuardBand = 32.0;
constexpr int kMaxImageSide = 16384;

// One screen triangle, ready to rasterize. Depth is z_clip / w_clip, larger is nearer (the
// projections in camera.py/lights.py are reversed-z), kept where z_clip <= w_clip (near plane).
struct ScreenTriangle {
    bz_edge edge[3];    // edge[k] is opposite vertex k: E_k / area2 is vertex k's screen weight
    bz_i64 area2;       // > 0 after orientation
    int x0, y0, x1, y1; // pixel bounds, inclusive, inside the image
    float z[3];         // depth per vertex
    float inv_w[3];     // 1 / w_clip per vertex
    float bary_w[3][3]; // per vertex: its barycentric weights in the source triangle, over w
    std::int32_t tri;   // source triangle
    bool back;          // back-facing (clockwise in the y-up view)
};

struct SetupOptions {
    int width = 0, height = 0;
    bool cull_back = false;
    int threads = 0;
};

// Clips and sets up every triangle (vertices (V,3) world, triangles (T,3)) under `mvp`. Output
// order follows the input order (deterministic whatever the thread count). Degenerate (zero
// area in fixed point) and off-screen triangles are dropped.
std::vector<ScreenTriangle> setup_triangles(const float* vertices, std::size_t nvertices, const std::int32_t* triangles,
                                            std::size_t ntriangles, const Mat4& mvp, const SetupOptions& opt);

// The same for triangles already in screen pixels ((T,3,2), depth 0, w = 1): the fill-rule tests.
std::vector<ScreenTriangle> setup_screen_triangles(const double* xy, std::size_t ntriangles, int width, int height);

}  // namespace bezcore::render
