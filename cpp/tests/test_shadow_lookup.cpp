// The shadow-map lookup (kernels/shading.h) on points whose map coordinates are NaN or far past
// any int: it used to convert them with (int)floor(u), undefined there, and the PCF taps read far
// outside the map (a render of a scene about 1e-42 across crashed). Now such a point is either
// not looked up or clamped just past the map, so every tap stays in bounds and reads as lit,
// while points inside the map keep their texel and result.
#include <cmath>
#include <limits>
#include <vector>

#include "check.hpp"
#include "shading.h"

static bz_shadow_spec ortho(double scale) {
    bz_shadow_spec s{};
    for (int i = 0; i < 16; ++i) s.view_to_clip[i] = 0;
    s.view_to_clip[0] = s.view_to_clip[5] = s.view_to_clip[10] = scale;  // clip = scale * p
    s.view_to_clip[15] = 1;
    s.size = 64;
    s.perspective = 0;
    s.texel_world = 1.0 / 32;
    s.z_per_world = 1;
    return s;
}

int main() {
    const int S = 64;
    std::vector<float> map(S * S, 0.5f);  // an occluder at depth 0.5 over the whole map
    const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
    for (int pcf : {1, 3, 5, 7}) {
        const double far = S + pcf + 1.0;
        for (double scale : {1e300, -1e300, 1e30, inf, nan}) {
            bz_shadow_spec spec = ortho(scale);
            for (float x : {1.0f, -1.0f, 0.25f}) {
                const float p[3] = {x, -x, -0.5f};  // behind the occluder: shadowed were a tap inside the map
                int ci = 0, cj = 0;
                double z = 0;
                const int inside = bz_shadow_coords(&spec, pcf, 0.5, 1.0, p, 0.7, &ci, &cj, &z);
                CHECK(ci >= -far && ci <= far && cj >= -far && cj <= far);
                if (inside) {
                    CHECK(ci <= -S || ci >= S);  // clamped past the map: every tap outside, lit
                    CHECK(bz_shadow_pcf(map.data(), S, pcf, ci, cj, z) == 1.0f);
                }
                CHECK(bz_shadow_visibility(&spec, map.data(), pcf, 0.5, 1.0, p, 0.7) == 1.0f);
            }
        }
        // Inside the map: the texel is floor of the map coordinate, as before the clamp.
        bz_shadow_spec spec = ortho(1.0);
        for (float x : {-0.9f, -0.3f, 0.0f, 0.4f, 0.95f}) {
            const float p[3] = {x, 0.5f * x, -0.5f};
            int ci = 0, cj = 0;
            double z = 0;
            CHECK(bz_shadow_coords(&spec, pcf, 0.5, 1.0, p, 0.7, &ci, &cj, &z) == 1);
            CHECK(ci == (int)std::floor((x * 0.5 + 0.5) * S));
            CHECK(cj == (int)std::floor((0.5 - 0.5 * x * 0.5) * S));
            CHECK(bz_shadow_pcf(map.data(), S, pcf, ci, cj, z) < 1.0f);  // behind the occluder at 0.5
        }
    }
    return bztest::finish("test_shadow_lookup");
}
