// The depth/visibility pass: nearest triangle per pixel, with its perspective-correct
// barycentric weights. The G-buffer and the shadow maps are both made from it.
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/render/pixel_buffer.hpp"
#include "bezcore/render/triangle_setup.hpp"

namespace bezcore::render {

struct VisibilityBuffer {
    int width = 0, height = 0;
    PixelVec<float> depth;          // z_clip / w_clip, larger is nearer; -inf where empty
    PixelVec<std::int32_t> tri;     // source triangle, -1 where empty (not kept for depth only)
    PixelVec<float> bary;           // weights of source vertices 1 and 2 (vertex 0: 1 - both);
                                    // set only where tri >= 0
    PixelVec<std::uint8_t> back;    // 1 where the triangle is seen from behind; only where tri >= 0
};

// Rasterizes `tris` (the depth test keeps the nearer; on a tie the earlier triangle). With
// depth_only the tri/bary/back buffers are left empty (shadow maps).
void rasterize_visibility(const ScreenTriangles& tris, int width, int height, bool depth_only,
                          int threads, VisibilityBuffer& out);

}  // namespace bezcore::render
