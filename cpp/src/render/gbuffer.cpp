#include "bezcore/render/gbuffer.hpp"

#include "raster_setup.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace bezcore::render {

void resolve_gbuffer(const RenderJob& job, const VisibilityBuffer& vis, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(vis.width) * vis.height;
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    // Allocated unfilled; the loop below writes every pixel (the background's values too).
    out.depth.resize(n);
    out.position.resize(3 * n);
    out.normal.resize(3 * n);
    out.albedo.resize(3 * n);
    out.patch_id.resize(n);
    out.uv.resize(2 * n);
    out.material.resize(n);
    // View-space vertices and normals, once per vertex rather than three times per pixel.
    const std::int64_t nv = static_cast<std::int64_t>(job.nvertices);
    PixelVec<double> vpos(3 * nv), vnrm(3 * nv);  // unfilled, pooled: the loop writes every element
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t i = 0; i < nv; ++i) {
        double q[4];
        job.view.apply(job.vertices[3 * i], job.vertices[3 * i + 1], job.vertices[3 * i + 2], q);
        for (int j = 0; j < 3; ++j) vpos[3 * i + j] = q[j];
        job.view.apply_dir(job.normals[3 * i], job.normals[3 * i + 1], job.normals[3 * i + 2], &vnrm[3 * i]);
    }
    std::size_t covered = 0;
    // Background pixels by runs: each run of them between covered pixels takes its values in one
    // plain fill per array (vectorised stores; a dense mesh far away leaves most of the frame
    // background, in long runs), so no pixel is written twice.
    auto background = [&](std::int64_t a, std::int64_t b) {
        if (b <= a) return;
        const std::int64_t count = b - a;
        std::fill_n(&out.depth[a], count, inf);
        std::fill_n(&out.position[3 * a], 3 * count, 0.0f);
        std::fill_n(&out.normal[3 * a], 3 * count, 0.0f);
        std::fill_n(&out.albedo[3 * a], 3 * count, 0.0f);
        std::fill_n(&out.patch_id[a], count, -1);
        std::fill_n(&out.uv[2 * a], 2 * count, nan);
        std::fill_n(&out.material[a], count, -1);
    };
    constexpr std::int64_t kBlock = 8192;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1) reduction(+ : covered)
    for (std::int64_t lo = 0; lo < n; lo += kBlock) {
        const std::int64_t hi = std::min(n, lo + kBlock);
        std::int64_t run = lo;  // the current run of background pixels starts here
        for (std::int64_t p = lo; p < hi; ++p) {
            const std::int32_t t = vis.tri[p];
            if (t < 0) continue;
            background(run, p);
            run = p + 1;
            ++covered;
            const std::int32_t* ix = job.triangles + 3 * static_cast<std::size_t>(t);
            const float b1 = vis.bary[2 * p], b2 = vis.bary[2 * p + 1];
            double V[9], Nv[9];
            for (int k = 0; k < 3; ++k)
                for (int j = 0; j < 3; ++j) {
                    V[3 * k + j] = vpos[3 * static_cast<std::size_t>(ix[k]) + j];
                    Nv[3 * k + j] = vnrm[3 * static_cast<std::size_t>(ix[k]) + j];
                }
            // position, normal (face normal where the vertex normals cancel; turned for back faces:
            // two-sided lighting) and depth: kernels/raster_setup.h, as the OpenCL G-buffer
            bz_gbuffer_point(V, Nv, b1, b2, vis.back[p], &out.position[3 * p], &out.normal[3 * p], &out.depth[p]);
            const std::int32_t m = job.tri_material[t];
            out.material[p] = m;
            out.patch_id[p] = job.tri_patch[t];
            for (int j = 0; j < 3; ++j) out.albedo[3 * p + j] = job.materials[kMaterialFloats * m + j];
            if (job.uv) {
                // The same perspective-correct weights, clamped to the triangle's (u, v) box: the
                // weights are convex up to rounding, so this only removes rounding excursions
                // (a patch's (u, v) stays in [0, 1]).
                for (int j = 0; j < 2; ++j) {
                    float c[3];
                    for (int k = 0; k < 3; ++k) c[k] = job.uv[2 * static_cast<std::size_t>(ix[k]) + j];
                    out.uv[2 * p + j] = bz_gbuffer_param(c, b1, b2);
                }
            } else {
                out.uv[2 * p] = out.uv[2 * p + 1] = 0.0f;
            }
        }
        background(run, hi);
    }
    out.covered_pixels = covered;
}

}  // namespace bezcore::render
