#include "bezcore/render/visibility.hpp"

#include <limits>

#include "bezcore/render/tile_raster.hpp"

namespace bezcore::render {
namespace {

// 1 / area2 of the triangle being drawn, computed when the triangle changes (kernels/raster_setup.h:
// the _inv forms give the same bits as the per-pixel division).
struct InvArea {
    const ScreenTriangle* last = nullptr;
    double inv = 0;
    double of(const ScreenTriangle& t) {
        if (&t != last) {
            last = &t;
            inv = bz_inv_area(&t);
        }
        return inv;
    }
};

struct DepthOnly {
    float* depth;
    int width;
    InvArea ia;
    void operator()(const ScreenTriangle& t, int x, int y, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
        const float z = bz_pixel_depth_inv(&t, ia.of(t), e0, e1, e2);
        float& d = depth[static_cast<std::size_t>(y) * width + x];
        if (z > d) d = z;
    }
};

struct Full {
    float* depth;
    std::int32_t* tri;
    float* bary;
    std::uint8_t* back;
    int width;
    InvArea ia;
    void operator()(const ScreenTriangle& t, int x, int y, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
        const double inv = ia.of(t);
        const float z = bz_pixel_depth_inv(&t, inv, e0, e1, e2);
        const std::size_t p = static_cast<std::size_t>(y) * width + x;
        if (!(z > depth[p])) return;
        depth[p] = z;
        tri[p] = t.tri;
        back[p] = t.back ? 1 : 0;
        // Perspective-correct weights (kernels/raster_setup.h, as the OpenCL G-buffer)
        bz_pixel_bary_inv(&t, inv, e0, e1, e2, &bary[2 * p], &bary[2 * p + 1]);
    }
};

}  // namespace

void rasterize_visibility(const ScreenTriangles& tris, int width, int height, bool depth_only,
                          int threads, VisibilityBuffer& out) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    out.width = width;
    out.height = height;
    // Allocated unfilled: each tile's owner clears its pixels before drawing them.
    out.depth.resize(n);
    const float empty = -std::numeric_limits<float>::infinity();
    const TileBins bins = bin_triangles(tris, width, height, threads);
    float* depth = out.depth.data();
    if (depth_only) {
        out.tri.clear();
        out.bary.clear();
        out.back.clear();
        raster_tiles(tris, bins, width, height, threads, DepthOnly{depth, width, {}},
                     [=](int x0, int y0, int x1, int y1) {
                         for (int y = y0; y <= y1; ++y)
                             for (int x = x0; x <= x1; ++x) depth[static_cast<std::size_t>(y) * width + x] = empty;
                     });
        return;
    }
    out.tri.resize(n);
    out.bary.resize(2 * n);
    out.back.resize(n);
    std::int32_t* tri = out.tri.data();
    float* bary = out.bary.data();
    std::uint8_t* back = out.back.data();
    raster_tiles(tris, bins, width, height, threads, Full{depth, tri, bary, back, width, {}},
                 [depth, tri, width, empty](int x0, int y0, int x1, int y1) {
                     for (int y = y0; y <= y1; ++y)
                         for (int x = x0; x <= x1; ++x) {
                             const std::size_t p = static_cast<std::size_t>(y) * width + x;
                             depth[p] = empty;  // bary and back: written with tri, read only there
                             tri[p] = -1;
                         }
                 });
}

}  // namespace bezcore::render
