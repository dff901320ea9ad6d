// The mesh fast path of triangle setup (kernels/raster_setup.h: bz_vertex_screen and
// bz_setup_unclipped, vertices mapped once) gives bz_setup_triangle's screen triangle field for
// field, bit for bit, on triangles inside the clip volume: random ones, tiny ones, ones on the
// volume's planes and on the image border, both windings, with and without back-face culling.
#include <cstdint>
#include <cstring>
#include <random>

#include "bezcore/render/triangle_setup.hpp"
#include "check.hpp"

template <class T>
static bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

static bool same_triangle(const bz_screen_triangle& a, const bz_screen_triangle& b) {
    bool same = a.area2 == b.area2 && a.x0 == b.x0 && a.y0 == b.y0 && a.x1 == b.x1 && a.y1 == b.y1 &&
                a.tri == b.tri && a.back == b.back;
    for (int k = 0; k < 3; ++k) {
        same = same && a.edge[k].a == b.edge[k].a && a.edge[k].b == b.edge[k].b && a.edge[k].c == b.edge[k].c;
        same = same && same_bits(a.z[k], b.z[k]) && same_bits(a.inv_w[k], b.inv_w[k]);
        for (int j = 0; j < 2; ++j) same = same && same_bits(a.bary_w[k][j], b.bary_w[k][j]);
    }
    return same;
}

int main() {
    std::mt19937_64 rng(20261213);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), pos(0.05, 4.0);
    const int W = 320, H = 200;
    int fast = 0, kept = 0;
    for (int trial = 0; trial < 20000; ++trial) {
        double p[3][4];
        const double size = trial % 4 == 0 ? 1e-3 : (trial % 4 == 1 ? 0.05 : 1.0);  // tiny to large
        const double cx = unit(rng), cy = unit(rng), w0 = pos(rng);
        for (int k = 0; k < 3; ++k) {
            const double w = trial % 5 == 0 ? w0 : pos(rng);
            p[k][0] = (cx + size * unit(rng)) * w * (trial % 7 == 0 ? 32.0 : 1.2);  // guard band too
            p[k][1] = (cy + size * unit(rng)) * w;
            p[k][2] = w * (trial % 11 == 0 ? 1.0 : unit(rng));  // on the near plane now and then
            p[k][3] = w;
        }
        for (int cull = 0; cull <= 1; ++cull) {
            bz_screen_vertex s[3];
            bool inside = true;
            for (int k = 0; k < 3; ++k) inside = bz_vertex_screen(p[k], W, H, &s[k]) && inside;
            bz_screen_triangle ref[BZ_SETUP_TRIS], got;
            const int n = bz_setup_triangle(p[0], p[1], p[2], trial, W, H, cull, ref);
            if (!inside) continue;
            ++fast;
            const int m = bz_setup_unclipped(&s[0], &s[1], &s[2], trial, W, H, cull, &got);
            CHECK(n == m);
            if (n == 1 && m == 1) {
                ++kept;
                CHECK(same_triangle(ref[0], got));
            }
        }
    }
    CHECK(fast > 20000);  // most trials take the fast path ...
    CHECK(kept > 5000);   // ... and give a triangle to compare
    return bztest::finish("test_triangle_setup");
}
