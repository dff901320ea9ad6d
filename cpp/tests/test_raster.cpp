// The rasterizer's fill rule (kernels/raster.h through the tiled rasterizer): meshes of
// triangles sharing edges cover every pixel exactly once, whatever the winding, including
// edges through pixel centres and along rows, and meshes of sub-pixel triangles (most dropped at
// setup as covering no pixel centre); degenerate triangles cover nothing; threads do not change
// the result.
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>
#include <vector>

#include "bezcore/render/render_frame.hpp"
#include "check.hpp"

using namespace bezcore;

// An n x n grid of quads over [lo, hi]^2 (vertices jittered, optionally snapped to 1/snap
// pixel), two triangles each with a random diagonal and winding.
static std::vector<double> grid(std::mt19937& rng, int n, double lo, double hi, double jitter, int snap) {
    std::uniform_real_distribution<double> u(-jitter, jitter);
    std::vector<double> px((n + 1) * (n + 1)), py((n + 1) * (n + 1));
    for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
            double x = lo + (hi - lo) * i / n, y = lo + (hi - lo) * j / n;
            if (i > 0 && i < n && j > 0 && j < n) {
                x += u(rng);
                y += u(rng);
            }
            if (snap) {
                x = std::round(x * snap) / snap;
                y = std::round(y * snap) / snap;
            }
            px[i * (n + 1) + j] = x;
            py[i * (n + 1) + j] = y;
        }
    std::vector<double> tris;
    auto add = [&](int a, int b, int c) {
        if (rng() & 1) std::swap(b, c);
        for (int k : {a, b, c}) {
            tris.push_back(px[k]);
            tris.push_back(py[k]);
        }
    };
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            int a = i * (n + 1) + j, b = a + n + 1, c = b + 1, d = a + 1;
            if (rng() & 1) {
                add(a, b, c);
                add(a, c, d);
            } else {
                add(a, b, d);
                add(b, c, d);
            }
        }
    return tris;
}

int main() {
    std::mt19937 rng(20261213);
    const int W = 150, H = 130;
    // coarse grids, and grids of triangles smaller than a pixel (most cover no pixel centre and
    // are dropped at setup: the others must still cover every pixel exactly once)
    for (auto [n, jitter, snap] : {std::tuple{16, 3.0, 0}, {16, 3.0, 2}, {16, 3.0, 1}, {400, 0.1, 0}, {400, 0.1, 4}}) {
        std::vector<double> t = grid(rng, n, -10.0, 160.0, jitter, snap);
        std::vector<std::int32_t> c1 = render::raster_coverage(t.data(), t.size() / 6, W, H, 1);
        std::vector<std::int32_t> c2 = render::raster_coverage(t.data(), t.size() / 6, W, H, 2);
        CHECK(c1 == c2);
        for (std::int32_t v : c1) CHECK(v == 1);
    }
    // zero area: nothing; an axis-aligned square split in two: 16 x 16 pixels once each
    const double line[] = {1, 1, 5, 5, 9, 9};
    for (std::int32_t v : render::raster_coverage(line, 1, 16, 16, 1)) CHECK(v == 0);
    const double square[] = {8, 8, 24, 8, 24, 24, 8, 8, 24, 24, 8, 24};
    std::vector<std::int32_t> c = render::raster_coverage(square, 2, 32, 32, 1);
    int total = 0;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
            const int expect = (x >= 8 && x < 24 && y >= 8 && y < 24) ? 1 : 0;
            CHECK(c[y * 32 + x] == expect);
            total += c[y * 32 + x];
        }
    CHECK(total == 256);
    return bztest::finish("test_raster");
}
