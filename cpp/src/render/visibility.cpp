#include "bezcore/render/visibility.hpp"

#include <limits>

#include "bezcore/render/tile_raster.hpp"

namespace bezcore::render {
namespace {

struct DepthOnly {
    float* depth;
    int width;
    void operator()(const ScreenTriangle& t, int x, int y, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
        const float z = bz_pixel_depth(&t, e0, e1, e2);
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
    void operator()(const ScreenTriangle& t, int x, int y, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
        const float z = bz_pixel_depth(&t, e0, e1, e2);
        const std::size_t p = static_cast<std::size_t>(y) * width + x;
        if (!(z > depth[p])) return;
        depth[p] = z;
        tri[p] = t.tri;
        back[p] = t.back ? 1 : 0;
        // Perspective-correct weights (kernels/raster_setup.h, as the OpenCL G-buffer)
        bz_pixel_bary(&t, e0, e1, e2, &bary[2 * p], &bary[2 * p + 1]);
    }
};

}  // namespace

void rasterize_visibility(const std::vector<ScreenTriangle>& tris, int width, int height, bool depth_only,
                          int threads, VisibilityBuffer& out) {
    const std::size_t n = static_cast<std::size_t>(width) * height;
    out.width = width;
    out.height = height;
    out.depth.assign(n, -std::numeric_limits<float>::infinity());
    const TileBins bins = bin_triangles(tris, width, height);
    if (depth_only) {
        out.tri.clear();
        out.bary.clear();
        out.back.clear();
        raster_tiles(tris, bins, width, height, threads, DepthOnly{out.depth.data(), width});
        return;
    }
    out.tri.assign(n, -1);
    out.bary.assign(2 * n, 0.0f);
    out.back.assign(n, 0);
    raster_tiles(tris, bins, width, height, threads,
                 Full{out.depth.data(), out.tri.data(), out.bary.data(), out.back.data(), width});
}

}  // namespace bezcore::render
