#include "bezcore/render/lighting.hpp"

#include <cmath>
#include <vector>

#include "bezcore/render/shadow_map.hpp"
#include "shading.h"  // Blinn-Phong terms, shared with kernels/shading.cl

namespace bezcore::render {

// Pixels in blocks of kBlock: the covered ones are gathered into per-block arrays (one array
// per coordinate), then each step of the per-pixel math (kernels/shading.h, the same functions
// and order as the OpenCL lighting pass) runs over the whole block in its own loop, so the
// branch-free steps (view and half vectors, the shadow lookup's coordinates and bias: their
// square roots and divisions) vectorize across pixels; the PCF taps and pow stay per pixel.
void light_pixels(const RenderJob& job, int threads, RenderResult& out) {
    constexpr int kBlock = 64;
    const std::int64_t n = static_cast<std::int64_t>(out.width) * out.height;
    out.lit.resize(3 * n);  // unfilled: every pixel is written below
    out.shadow.resize(n);
    std::vector<bz_shadow_spec> specs;  // the lookup parameters per shadow map, once per frame
    for (const ShadowSpec& s : job.shadows) specs.push_back(shadow_lookup_spec(s));
    int first_shadowed = -1;
    for (std::size_t l = 0; l < job.lights.size() && first_shadowed < 0; ++l)
        if (job.lights[l].shadow >= 0) first_shadowed = static_cast<int>(l);
    const std::int64_t nblocks = (n + kBlock - 1) / kBlock;
    const float* position = out.position.data();
    const float* normal = out.normal.data();
    const float* albedo = out.albedo.data();
    const std::int32_t* material = out.material.data();
    float* lit = out.lit.data();
    float* shadow = out.shadow.data();
#pragma omp parallel for schedule(dynamic, 128) num_threads(threads) if (threads > 1)
    for (std::int64_t blk = 0; blk < nblocks; ++blk) {
        const std::int64_t p0 = blk * kBlock, p1 = p0 + kBlock < n ? p0 + kBlock : n;
        std::int64_t idx[kBlock];
        int m = 0;
        for (std::int64_t p = p0; p < p1; ++p) {
            shadow[p] = 1.0f;
            if (material[p] < 0) {
                for (int j = 0; j < 3; ++j) lit[3 * p + j] = 0.0f;
            } else {
                idx[m++] = p;
            }
        }
        if (m == 0) continue;
        float P[3][kBlock], N[3][kBlock];
        double Vd[3][kBlock], C[3][kBlock], Ld[3][kBlock], NL[kBlock], NH[kBlock];
        float VIS[kBlock];
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < 3; ++j) {
                P[j][i] = position[3 * idx[i] + j];
                N[j][i] = normal[3 * idx[i] + j];
                C[j][i] = albedo[3 * idx[i] + j] * job.ambient[j];
            }
        for (int i = 0; i < m; ++i) {
            const float Pi[3] = {P[0][i], P[1][i], P[2][i]};
            double v[3];
            bz_view_dir(Pi, v);
            for (int j = 0; j < 3; ++j) Vd[j][i] = v[j];
        }
        for (std::size_t l = 0; l < job.lights.size(); ++l) {
            const Light& L = job.lights[l];
            for (int i = 0; i < m; ++i) {
                const float Pi[3] = {P[0][i], P[1][i], P[2][i]}, Ni[3] = {N[0][i], N[1][i], N[2][i]};
                double ld[3];
                bz_light_dir(L.type, L.vec, Pi, ld);
                NL[i] = bz_dot_nl(Ni, ld);
                for (int j = 0; j < 3; ++j) Ld[j][i] = ld[j];
            }
            if (L.shadow >= 0) {
                const bz_shadow_spec& spec = specs[L.shadow];
                const float* map = out.shadow_maps[L.shadow].data();
                int CI[kBlock], CJ[kBlock], IN[kBlock];
                double Z[kBlock];
                for (int i = 0; i < m; ++i) {
                    const float Pi[3] = {P[0][i], P[1][i], P[2][i]};
                    IN[i] = bz_shadow_coords(&spec, job.pcf, job.bias_constant, job.bias_slope, Pi, NL[i], &CI[i],
                                             &CJ[i], &Z[i]);
                }
                // bz_shadow_visibility where N.L > 0 (lit: 1 behind a point light), else 0
                for (int i = 0; i < m; ++i)
                    VIS[i] = NL[i] > 0 ? (IN[i] ? bz_shadow_pcf(map, spec.size, job.pcf, CI[i], CJ[i], Z[i]) : 1.0f)
                                       : 0.0f;
            } else {
                for (int i = 0; i < m; ++i) VIS[i] = 1.0f;
            }
            if (static_cast<int>(l) == first_shadowed)
                for (int i = 0; i < m; ++i) shadow[idx[i]] = VIS[i];
            for (int i = 0; i < m; ++i) {
                const float Ni[3] = {N[0][i], N[1][i], N[2][i]};
                const double ld[3] = {Ld[0][i], Ld[1][i], Ld[2][i]}, vd[3] = {Vd[0][i], Vd[1][i], Vd[2][i]};
                NH[i] = bz_half_nh(Ni, ld, vd);
            }
            for (int i = 0; i < m; ++i) {
                if (NL[i] <= 0 || VIS[i] <= 0) continue;
                const float* mat = job.materials + kMaterialFloats * material[idx[i]];
                double c[3] = {C[0][i], C[1][i], C[2][i]};
                bz_add_light_nh(&albedo[3 * idx[i]], NL[i], NH[i], mat[3], mat[4], L.color, VIS[i], c);
                for (int j = 0; j < 3; ++j) C[j][i] = c[j];
            }
        }
        for (int i = 0; i < m; ++i)
            for (int j = 0; j < 3; ++j) lit[3 * idx[i] + j] = static_cast<float>(C[j][i]);
    }
}

}  // namespace bezcore::render
