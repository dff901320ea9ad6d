#include "bezcore/render/gbuffer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace bezcore::render {

void resolve_gbuffer(const RenderJob& job, const VisibilityBuffer& vis, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(vis.width) * vis.height;
    const float inf = std::numeric_limits<float>::infinity();
    out.depth.assign(n, inf);
    out.position.assign(3 * n, 0.0f);
    out.normal.assign(3 * n, 0.0f);
    out.albedo.assign(3 * n, 0.0f);
    out.patch_id.assign(n, -1);
    out.uv.assign(2 * n, std::numeric_limits<float>::quiet_NaN());
    out.material.assign(n, -1);
    // View-space vertices and normals, once per vertex rather than three times per pixel.
    const std::int64_t nv = static_cast<std::int64_t>(job.nvertices);
    std::vector<double> vpos(3 * nv), vnrm(3 * nv);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t i = 0; i < nv; ++i) {
        double q[4];
        job.view.apply(job.vertices[3 * i], job.vertices[3 * i + 1], job.vertices[3 * i + 2], q);
        for (int j = 0; j < 3; ++j) vpos[3 * i + j] = q[j];
        job.view.apply_dir(job.normals[3 * i], job.normals[3 * i + 1], job.normals[3 * i + 2], &vnrm[3 * i]);
    }
    std::size_t covered = 0;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) reduction(+ : covered)
    for (std::int64_t p = 0; p < n; ++p) {
        const std::int32_t t = vis.tri[p];
        if (t < 0) continue;
        ++covered;
        const std::int32_t* ix = job.triangles + 3 * static_cast<std::size_t>(t);
        const double b1 = vis.bary[2 * p], b2 = vis.bary[2 * p + 1];
        const double b[3] = {1.0 - b1 - b2, b1, b2};
        double P[3] = {0, 0, 0}, N[3] = {0, 0, 0}, V[3][3];
        for (int k = 0; k < 3; ++k) {
            const double* v = &vpos[3 * static_cast<std::size_t>(ix[k])];
            const double* nk = &vnrm[3 * static_cast<std::size_t>(ix[k])];
            for (int j = 0; j < 3; ++j) {
                V[k][j] = v[j];
                P[j] += b[k] * v[j];
                N[j] += b[k] * nk[j];
            }
        }
        double len = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
        if (!(len > 1e-12) || !std::isfinite(len)) {
            // No usable vertex normal: the face normal (counter-clockwise order).
            const double e1[3] = {V[1][0] - V[0][0], V[1][1] - V[0][1], V[1][2] - V[0][2]};
            const double e2[3] = {V[2][0] - V[0][0], V[2][1] - V[0][1], V[2][2] - V[0][2]};
            N[0] = e1[1] * e2[2] - e1[2] * e2[1];
            N[1] = e1[2] * e2[0] - e1[0] * e2[2];
            N[2] = e1[0] * e2[1] - e1[1] * e2[0];
            len = std::sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
            if (!(len > 0)) N[2] = len = 1;  // a zero-area triangle seen edge-on: face the camera
        }
        // Two-sided lighting: a triangle seen from behind shows its back, so its normal turns.
        const double sgn = vis.back[p] ? -1.0 : 1.0;
        for (int j = 0; j < 3; ++j) {
            out.position[3 * p + j] = static_cast<float>(P[j]);
            out.normal[3 * p + j] = static_cast<float>(sgn * N[j] / len);
        }
        out.depth[p] = static_cast<float>(-P[2]);
        const std::int32_t m = job.tri_material[t];
        out.material[p] = m;
        out.patch_id[p] = job.tri_patch[t];
        for (int j = 0; j < 3; ++j) out.albedo[3 * p + j] = job.materials[kMaterialFloats * m + j];
        if (job.uv) {
            // The same perspective-correct weights, clamped to the triangle's (u, v) box: the
            // weights are convex up to rounding, so this only removes rounding excursions
            // (a patch's (u, v) stays in [0, 1]).
            for (int j = 0; j < 2; ++j) {
                double a = 0, lo = 0, hi = 0;
                for (int k = 0; k < 3; ++k) {
                    const double c = job.uv[2 * static_cast<std::size_t>(ix[k]) + j];
                    a += b[k] * c;
                    lo = k ? std::min(lo, c) : c;
                    hi = k ? std::max(hi, c) : c;
                }
                out.uv[2 * p + j] = static_cast<float>(std::min(std::max(a, lo), hi));
            }
        } else {
            out.uv[2 * p] = out.uv[2 * p + 1] = 0.0f;
        }
    }
    out.covered_pixels = covered;
}

}  // namespace bezcore::render
