#include "bezcore/render/visibility.hpp"

#include <limits>

#include "bezcore/render/tile_raster.hpp"

namespace bezcore::render {
namespace {

struct DepthOnly {
    float* depth;
    int width;
    void operator()(const ScreenTriangle& t, int x, int y, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
        const double inv = 1.0 / static_cast<double>(t.area2);
        const float z = static_cast<float>((e0 * inv) * t.z[0] + (e1 * inv) * t.z[1] + (e2 * inv) * t.z[2]);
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
        const double inv = 1.0 / static_cast<double>(t.area2);
        const double l[3] = {e0 * inv, e1 * inv, e2 * inv};
        const float z = static_cast<float>(l[0] * t.z[0] + l[1] * t.z[1] + l[2] * t.z[2]);
        const std::size_t p = static_cast<std::size_t>(y) * width + x;
        if (!(z > depth[p])) return;
        depth[p] = z;
        tri[p] = t.tri;
        back[p] = t.back ? 1 : 0;
        // Perspective-correct: weights over w interpolate linearly on screen; divide by 1/w.
        double s = 0, q1 = 0, q2 = 0;
        for (int k = 0; k < 3; ++k) {
            s += l[k] * t.inv_w[k];
            q1 += l[k] * t.bary_w[k][1];
            q2 += l[k] * t.bary_w[k][2];
        }
        bary[2 * p] = static_cast<float>(q1 / s);
        bary[2 * p + 1] = static_cast<float>(q2 / s);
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
