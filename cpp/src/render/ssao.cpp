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

namespace bezcore::render {
namespace {

constexpr double kMinZ = 0.1;  // keeps samples off the tangent plane (no self-occlusion)
constexpr double kMinRise = 0.1;  // sin of the smallest elevation an occluder must have
constexpr double kPi = 3.14159265358979323846;

}  // namespace

void compute_ssao(const RenderJob& job, int threads, RenderResult& out) {
    const int W = out.width, H = out.height;
    const std::int64_t n = static_cast<std::int64_t>(W) * H;
    out.ao.assign(n, 1.0f);
    const int K = std::max(1, job.ssao_samples);
    const double R = job.ssao_radius;
    const double bias = job.ssao_bias > 0 ? job.ssao_bias : 0.025 * R;
    // Kernel per pattern cell (16 rotations) x sample: tangent-frame offsets, computed once.
    std::vector<double> kern(16 * K * 3);
    for (int cell = 0; cell < 16; ++cell)
        for (int k = 0; k < K; ++k) {
            const double z = kMinZ + (1.0 - kMinZ) * (k + 0.5) / K;
            const double phi = 2.0 * kPi * (std::fmod(k * 0.6180339887498949, 1.0) + cell * 0.0625 + 0.03125);
            const double f = std::fmod(k * 0.7548776662466927, 1.0) + 0.5 / K;
            const double len = R * (0.2 + 0.8 * f * f), rr = std::sqrt(1.0 - z * z);
            double* o = &kern[(cell * K + k) * 3];
            o[0] = len * rr * std::cos(phi);
            o[1] = len * rr * std::sin(phi);
            o[2] = len * z;
        }
    // Visibility at pixel (x, y); the rotation comes from cell (cx, cy) of the 4x4 pattern.
    auto ao_at = [&](int x, int y, int cx, int cy) -> float {
        const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
        {
            const float* P = &out.position[3 * p];
            const float* N = &out.normal[3 * p];
            // Tangent frame around N.
            double T[3];
            if (std::fabs(N[0]) < 0.9) {
                T[0] = 0; T[1] = -N[2]; T[2] = N[1];  // (1,0,0) x N
            } else {
                T[0] = N[2]; T[1] = 0; T[2] = -N[0];  // (0,1,0) x N
            }
            const double tl = std::sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
            for (double& v : T) v /= tl;
            const double B[3] = {N[1] * T[2] - N[2] * T[1], N[2] * T[0] - N[0] * T[2], N[0] * T[1] - N[1] * T[0]};
            const double* cell = &kern[(((cy & 3) * 4 + (cx & 3)) * K) * 3];
            double occluded = 0;
            for (int k = 0; k < K; ++k) {
                const double a = cell[3 * k], b = cell[3 * k + 1], z = cell[3 * k + 2];
                double S[3];
                for (int j = 0; j < 3; ++j) S[j] = P[j] + (a * T[j] + b * B[j] + z * N[j]);
                double q[4];
                job.proj.apply(S[0], S[1], S[2], q);
                if (!(q[3] > 0)) continue;
                const double sx = (q[0] / q[3] * 0.5 + 0.5) * W, sy = (0.5 - q[1] / q[3] * 0.5) * H;
                if (!(sx >= 0 && sy >= 0 && sx < W && sy < H)) continue;
                const std::int64_t sp = static_cast<std::int64_t>(sy) * W + static_cast<std::int64_t>(sx);
                if (out.material[sp] < 0) continue;
                const float* O = &out.position[3 * sp];
                const double stored = O[2];
                // The stored surface must be in front of the sample and above P's tangent plane
                // (by kMinRise of the distance): depth steps between pixels of a plane seen at
                // a grazing angle then never count as occlusion.
                const double d[3] = {O[0] - P[0], O[1] - P[1], O[2] - P[2]};
                const double rise = d[0] * N[0] + d[1] * N[1] + d[2] * N[2];
                const double dist = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (stored >= S[2] + bias && rise > kMinRise * dist) {
                    const double dz = std::fabs(P[2] - stored);
                    const double t = dz > 0 ? std::min(1.0, R / dz) : 1.0;
                    occluded += t * t * (3.0 - 2.0 * t);  // smoothstep range check
                }
            }
            return static_cast<float>(1.0 - occluded / K);
        }
    };
    const int step = job.ssao_half ? 2 : 1;
    // Pass 1: every pixel (full resolution) or every other pixel in x and y (half).
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (int y = 0; y < H; y += step)
        for (int x = 0; x < W; x += step) {
            const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
            if (out.material[p] >= 0) out.ao[p] = ao_at(x, y, x / step, y / step);
        }
    if (step == 1) return;
    // Pass 2 (half): the others average the surrounding computed pixels of the same surface
    // (depth within half the radius); where there are none (silhouettes), their own samples.
    const double dmax = 0.5 * R;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            if ((x & 1) == 0 && (y & 1) == 0) continue;
            const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
            if (out.material[p] < 0) continue;
            const int x0 = x & ~1, y0 = y & ~1;
            double sum = 0;
            int cnt = 0;
            for (int yy = y0; yy <= y0 + 2 && yy < H; yy += 2)
                for (int xx = x0; xx <= x0 + 2 && xx < W; xx += 2) {
                    if ((xx != x && (x & 1) == 0) || (yy != y && (y & 1) == 0)) continue;  // same row/column
                    const std::int64_t q = static_cast<std::int64_t>(yy) * W + xx;
                    if (out.material[q] < 0 || std::fabs(out.depth[q] - out.depth[p]) > dmax) continue;
                    sum += out.ao[q];
                    ++cnt;
                }
            out.ao[p] = cnt ? static_cast<float>(sum / cnt) : ao_at(x, y, x / 2, y / 2);
        }
}

// Separable box blur over (2r+1) taps that skips pixels whose depth differs by more than half
// the radius (no AO bleeding across silhouettes; the background's depth is +inf, so it is
// skipped by the same test).
void blur_ssao(const RenderJob& job, int threads, RenderResult& out) {
    const int r = job.blur_radius;
    if (r <= 0) return;
    const int W = out.width, H = out.height;
    const float dmax = static_cast<float>(0.5 * job.ssao_radius);
    const float* depth = out.depth.data();
    std::vector<float> tmp(out.ao.size());
    for (int pass = 0; pass < 2; ++pass) {
        const float* src = pass == 0 ? out.ao.data() : tmp.data();
        float* dst = pass == 0 ? tmp.data() : out.ao.data();
        // pass 0 reads ao and writes tmp; pass 1 reads tmp and writes ao
        const std::int64_t stride = pass == 0 ? 1 : W;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
        for (int y = 0; y < H; ++y)
            for (int x = 0; x < W; ++x) {
                const std::int64_t p = static_cast<std::int64_t>(y) * W + x;
                const float d0 = depth[p];
                if (!(d0 < std::numeric_limits<float>::infinity())) {
                    dst[p] = src[p];
                    continue;
                }
                const int c = pass == 0 ? x : y, n = pass == 0 ? W : H;
                const int lo = c - r < 0 ? -c : -r, hi = c + r >= n ? n - 1 - c : r;
                float sum = 0, cnt = 0;
                for (int o = lo; o <= hi; ++o) {
                    const std::int64_t q = p + o * stride;
                    const bool ok = std::fabs(depth[q] - d0) <= dmax;
                    sum += ok ? src[q] : 0.0f;
                    cnt += ok ? 1.0f : 0.0f;
                }
                dst[p] = sum / cnt;
            }
    }
}

}  // namespace bezcore::render
