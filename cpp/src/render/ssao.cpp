// Normal-oriented hemisphere SSAO. Sample k of K has its height above the tangent plane
// stratified (uniform in z = cos(polar angle) over [kMinZ, 1]: equal solid angle per sample),
// its azimuth on the golden-angle sequence plus a per-pixel rotation from a 4x4 pattern (which
// the blur then averages), and its length growing towards the radius. A sample is occluded when
// the surface stored at its pixel lies in front of it by more than the bias, within the radius
// (range check) and above the tangent plane at the pixel. Visibility = 1 - occluded fraction:
// 1 on an unoccluded plane, 1/2 on the line of a 90-degree crease (the wall hides half the
// hemisphere). With ssao_half, only every other pixel in x and y is sampled; the rest average
// their computed neighbours on the same surface.
#include "bezcore/render/ssao.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "ssao.h"

#ifdef __SSE2__
#include <emmintrin.h>
#endif

namespace bezcore::render {

// The per-pixel math is kernels/ssao.h, shared with the OpenCL SSAO and blur kernels.
void compute_ssao(const RenderJob& job, int threads, RenderResult& out) {
    const int W = out.width, H = out.height;
    const std::int64_t n = static_cast<std::int64_t>(W) * H;
    out.ao.resize(n);  // unfilled: the passes below write every pixel
    const int K = std::max(1, job.ssao_samples);
    const double R = job.ssao_radius;
    const double bias = job.ssao_bias > 0 ? job.ssao_bias : 0.025 * R;
    // Kernel per pattern cell (16 rotations) x sample: tangent-frame offsets, computed once.
    std::vector<double> kern(16 * K * 3);
    for (int cell = 0; cell < 16; ++cell)
        for (int k = 0; k < K; ++k) bz_ssao_offset(cell, k, K, R, &kern[(cell * K + k) * 3]);
    // Visibility at pixel (x, y); the rotation comes from cell (cx, cy) of the 4x4 pattern.
    auto ao_at = [&](int x, int y, int cx, int cy) -> float {
        return bz_ssao_at_depth(out.position.data(), out.normal.data(), out.material.data(), out.depth.data(),
                                kern.data(), job.proj.m, W, H, K, R, bias, x, y, cx, cy);
    };
    const int step = job.ssao_half ? 2 : 1;
    // Pass 1: every pixel (full resolution) or every other pixel in x and y (half).
#pragma omp parallel for schedule(dynamic, 2) num_threads(threads) if (threads > 1)
    for (int y = 0; y < H; y += step)
        for (int x = 0; x < W; x += step) {
            const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
            out.ao[p] = out.material[p] >= 0 ? ao_at(x, y, x / step, y / step) : 1.0f;
        }
    if (step == 1) return;
    // Pass 2 (half): the others average the surrounding computed pixels of the same surface
    // (depth within half the radius); where there are none (silhouettes), their own samples.
    const double dmax = 0.5 * R;
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads) if (threads > 1)
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if ((x & 1) == 0 && (y & 1) == 0) continue;
            const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
            if (out.material[p] < 0) {
                out.ao[p] = 1.0f;
                continue;
            }
            int found = 0;
            const float a = bz_ssao_fill(out.ao.data(), out.depth.data(), out.material.data(), W, H, dmax, x, y, &found);
            out.ao[p] = found ? a : ao_at(x, y, x / 2, y / 2);
        }
}

namespace {

// One row of bz_blur_at (kernels/ssao.h) for every x: where all 2r+1 taps are inside the
// image, the taps are summed tap by tap across the row (each pixel's sum and count still add
// its taps in the order o = -r..r, so the bits are bz_blur_at's, and the inner loop over x
// vectorizes); pixels whose taps would leave the image, and the background, are bz_blur_at.
void blur_row(const float* src, const float* depth, int W, int H, int r, float dmax, int y, int pass, float* sum,
              float* cnt, float* dst) {
    const std::int64_t row = static_cast<std::int64_t>(y) * W;
    const float* d = depth + row;
    const bool full_y = pass == 0 || (y - r >= 0 && y + r < H);
    // x range whose taps are all inside: [xlo, xhi)
    const int xlo = !full_y ? 0 : (pass == 0 ? r : 0), xhi = !full_y ? 0 : (pass == 0 ? W - r : W);
    if (xlo < xhi) {
        const std::int64_t stride = pass == 0 ? 1 : W;
        for (int x = xlo; x < xhi; ++x) sum[x] = cnt[x] = 0.0f;
        float* __restrict s = sum;
        float* __restrict c = cnt;
        const float* __restrict d0 = d;
        for (int o = -r; o <= r; ++o) {
            const float* __restrict sq = src + row + o * stride;
            const float* __restrict dq = depth + row + o * stride;
            int x = xlo;
#ifdef __SSE2__
            // Four pixels at a time: the same float compare, select and adds as below.
            const __m128 vmax = _mm_set1_ps(dmax), sign = _mm_set1_ps(-0.0f), one = _mm_set1_ps(1.0f);
            for (; x + 4 <= xhi; x += 4) {
                const __m128 diff = _mm_sub_ps(_mm_loadu_ps(dq + x), _mm_loadu_ps(d0 + x));
                const __m128 ok = _mm_cmple_ps(_mm_andnot_ps(sign, diff), vmax);  // false for NaN
                _mm_storeu_ps(s + x, _mm_add_ps(_mm_loadu_ps(s + x), _mm_and_ps(ok, _mm_loadu_ps(sq + x))));
                _mm_storeu_ps(c + x, _mm_add_ps(_mm_loadu_ps(c + x), _mm_and_ps(ok, one)));
            }
#endif
            for (; x < xhi; ++x) {
                const float v = sq[x];
                const bool ok = std::fabs(dq[x] - d0[x]) <= dmax;  // bz_absf's test (NaN, -0 alike)
                s[x] += ok ? v : 0.0f;
                c[x] += ok ? 1.0f : 0.0f;
            }
        }
        for (int x = xlo; x < xhi; ++x) dst[x] = d[x] < INFINITY ? sum[x] / cnt[x] : src[row + x];
    }
    for (int x = 0; x < W; ++x)
        if (x < xlo || x >= xhi) dst[x] = bz_blur_at(src, depth, W, H, r, dmax, x, y, pass);
}

}  // namespace

// Separable box blur over (2r+1) taps that skips pixels whose depth differs by more than half
// the radius (no AO bleeding across silhouettes; the background's depth is +inf, so it is
// skipped by the same test).
void blur_ssao(const RenderJob& job, int threads, RenderResult& out) {
    const int r = job.blur_radius;
    if (r <= 0) return;
    const int W = out.width, H = out.height;
    const float dmax = static_cast<float>(0.5 * job.ssao_radius);
    const float* depth = out.depth.data();
    PixelVec<float> tmp(out.ao.size());  // unfilled: pass 0 writes every pixel
    for (int pass = 0; pass < 2; ++pass) {
        const float* src = pass == 0 ? out.ao.data() : tmp.data();
        float* dst = pass == 0 ? tmp.data() : out.ao.data();
        // pass 0 reads ao and writes tmp; pass 1 reads tmp and writes ao
#pragma omp parallel num_threads(threads) if (threads > 1)
        {
            std::vector<float> sum(W), cnt(W);
#pragma omp for schedule(dynamic, 8)
            for (int y = 0; y < H; ++y)
                blur_row(src, depth, W, H, r, dmax, y, pass, sum.data(), cnt.data(), dst + static_cast<std::int64_t>(y) * W);
        }
    }
}

}  // namespace bezcore::render
