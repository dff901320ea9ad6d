#include "bezcore/render/lighting.hpp"

#include <cmath>

#include "bezcore/render/shadow_map.hpp"

namespace bezcore::render {

void light_pixels(const RenderJob& job, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(out.width) * out.height;
    out.lit.assign(3 * n, 0.0f);
    out.shadow.assign(n, 1.0f);
    int first_shadowed = -1;
    for (std::size_t l = 0; l < job.lights.size() && first_shadowed < 0; ++l)
        if (job.lights[l].shadow >= 0) first_shadowed = static_cast<int>(l);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t p = 0; p < n; ++p) {
        const std::int32_t m = out.material[p];
        if (m < 0) continue;
        const float* P = &out.position[3 * p];
        const float* N = &out.normal[3 * p];
        const float* A = &out.albedo[3 * p];
        const float* mat = job.materials + kMaterialFloats * m;
        const double ks = mat[3], shininess = mat[4];
        double Vd[3] = {-P[0], -P[1], -P[2]};
        const double vl = std::sqrt(Vd[0] * Vd[0] + Vd[1] * Vd[1] + Vd[2] * Vd[2]);
        for (double& x : Vd) x = vl > 0 ? x / vl : 0;
        double c[3];
        for (int j = 0; j < 3; ++j) c[j] = A[j] * job.ambient[j];
        for (std::size_t l = 0; l < job.lights.size(); ++l) {
            const Light& L = job.lights[l];
            double Ld[3];
            if (L.type == 0) {
                for (int j = 0; j < 3; ++j) Ld[j] = L.vec[j];
            } else {
                for (int j = 0; j < 3; ++j) Ld[j] = L.vec[j] - P[j];
                const double d = std::sqrt(Ld[0] * Ld[0] + Ld[1] * Ld[1] + Ld[2] * Ld[2]);
                for (double& x : Ld) x = d > 0 ? x / d : 0;
            }
            const double nl = N[0] * Ld[0] + N[1] * Ld[1] + N[2] * Ld[2];
            float vis = 1.0f;
            if (L.shadow >= 0)
                vis = nl > 0 ? shadow_visibility(job, job.shadows[L.shadow], out.shadow_maps[L.shadow], P, nl) : 0.0f;
            if (static_cast<int>(l) == first_shadowed) out.shadow[p] = vis;
            if (nl <= 0 || vis <= 0) continue;
            double H[3] = {Ld[0] + Vd[0], Ld[1] + Vd[1], Ld[2] + Vd[2]};
            const double hl = std::sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
            const double nh = hl > 0 ? (N[0] * H[0] + N[1] * H[1] + N[2] * H[2]) / hl : 0;
            const double spec = (ks > 0 && nh > 0) ? ks * std::pow(nh, shininess) : 0.0;
            for (int j = 0; j < 3; ++j) c[j] += vis * L.color[j] * (A[j] * nl + spec);
        }
        for (int j = 0; j < 3; ++j) out.lit[3 * p + j] = static_cast<float>(c[j]);
    }
}

}  // namespace bezcore::render
