#include "bezcore/render/shadow_map.hpp"

#include <algorithm>
#include <cmath>

#include "bezcore/render/triangle_setup.hpp"
#include "bezcore/render/visibility.hpp"

namespace bezcore::render {

std::vector<float> build_shadow_map(const RenderJob& job, const ShadowSpec& spec, int threads) {
    SetupOptions opt;
    opt.width = opt.height = spec.size;
    opt.cull_back = false;  // both faces cast: open surfaces and two-sided scenes
    opt.threads = threads;
    const auto tris = setup_triangles(job.vertices, job.nvertices, job.triangles, job.ntriangles, spec.world_to_clip, opt);
    VisibilityBuffer vis;
    rasterize_visibility(tris, spec.size, spec.size, true, threads, vis);
    return std::move(vis.depth);
}

float shadow_visibility(const RenderJob& job, const ShadowSpec& spec, const std::vector<float>& map, const float* p,
                        double cos_nl) {
    double q[4];
    spec.view_to_clip.apply(p[0], p[1], p[2], q);
    const int S = spec.size;
    if (spec.perspective && !(q[3] > 0)) return 1.0f;  // behind the light: outside its frustum
    const double iw = spec.perspective ? 1.0 / q[3] : 1.0;
    const double u = (q[0] * iw * 0.5 + 0.5) * S, v = (0.5 - q[1] * iw * 0.5) * S;
    const int ci = static_cast<int>(std::floor(u)), cj = static_cast<int>(std::floor(v));
    const int r = job.pcf / 2;
    // Slope-scaled bias: across r + 1 texels a surface at angle theta to the light changes
    // depth by up to (r + 1) texels x tan(theta); the constant term covers rounding.
    const double c = std::clamp(std::fabs(cos_nl), 0.05, 1.0);
    const double tan_theta = std::sqrt(1.0 - c * c) / c;
    const double texels = job.bias_constant + job.bias_slope * (r + 1) * tan_theta;
    double z;  // the receiver's depth moved towards the light by the bias, in clip z
    if (spec.perspective) {
        // q[3] is the distance along the light's axis; stored depth is near / distance
        const double bias = texels * 2.0 * spec.tan_half * q[3] / S;
        z = spec.near / std::max(q[3] - bias, 1e-30 * q[3]);
    } else {
        z = q[2] + spec.z_per_world * spec.texel_world * texels;
    }
    int lit = 0, total = 0;
    for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
            const int i = ci + di, j = cj + dj;
            ++total;
            if (i < 0 || j < 0 || i >= S || j >= S) {
                ++lit;  // outside the map: nothing there casts
                continue;
            }
            if (map[static_cast<std::size_t>(j) * S + i] <= z) ++lit;
        }
    return static_cast<float>(lit) / static_cast<float>(total);
}

}  // namespace bezcore::render
