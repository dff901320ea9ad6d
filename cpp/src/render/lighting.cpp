#include "bezcore/render/lighting.hpp"

#include <cmath>
#include <vector>

#include "bezcore/render/shadow_map.hpp"
#include "shading.h"  // Blinn-Phong terms, shared with kernels/shading.cl

namespace bezcore::render {

void light_pixels(const RenderJob& job, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(out.width) * out.height;
    out.lit.resize(3 * n);  // unfilled: every pixel is written below
    out.shadow.resize(n);
    std::vector<bz_shadow_spec> specs;  // the lookup parameters per shadow map, once per frame
    for (const ShadowSpec& s : job.shadows) specs.push_back(shadow_lookup_spec(s));
    int first_shadowed = -1;
    for (std::size_t l = 0; l < job.lights.size() && first_shadowed < 0; ++l)
        if (job.lights[l].shadow >= 0) first_shadowed = static_cast<int>(l);
#pragma omp parallel for schedule(dynamic, 8192) num_threads(threads) if (threads > 1)
    for (std::int64_t p = 0; p < n; ++p) {
        const std::int32_t m = out.material[p];
        out.shadow[p] = 1.0f;
        if (m < 0) {
            for (int j = 0; j < 3; ++j) out.lit[3 * p + j] = 0.0f;
            continue;
        }
        const float* P = &out.position[3 * p];
        const float* N = &out.normal[3 * p];
        const float* A = &out.albedo[3 * p];
        const float* mat = job.materials + kMaterialFloats * m;
        const double ks = mat[3], shininess = mat[4];
        double Vd[3], c[3];
        bz_view_dir(P, Vd);
        for (int j = 0; j < 3; ++j) c[j] = A[j] * job.ambient[j];
        for (std::size_t l = 0; l < job.lights.size(); ++l) {
            const Light& L = job.lights[l];
            double Ld[3];
            bz_light_dir(L.type, L.vec, P, Ld);
            const double nl = bz_dot_nl(N, Ld);
            float vis = 1.0f;
            if (L.shadow >= 0)
                vis = nl > 0 ? shadow_visibility(job, specs[L.shadow], out.shadow_maps[L.shadow].data(), P, nl) : 0.0f;
            if (static_cast<int>(l) == first_shadowed) out.shadow[p] = vis;
            if (nl <= 0 || vis <= 0) continue;
            bz_add_light(N, A, Ld, Vd, nl, ks, shininess, L.color, vis, c);
        }
        for (int j = 0; j < 3; ++j) out.lit[3 * p + j] = static_cast<float>(c[j]);
    }
}

}  // namespace bezcore::render
