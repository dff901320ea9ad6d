/* ssao.h -- the SSAO and blur passes' math, shared by the C++ core (cpp/src/render/ssao.cpp,
 * which explains the method) and the OpenCL kernels (kernels/ssao.cl).
 *
 * Common subset of C++17 and OpenCL C (OpenCL: needs fp64). Buffers are BZ_GLOBAL pointers
 * (global memory in OpenCL, plain pointers in C++). The sample table uses cos, sin and fmod,
 * which OpenCL does not round correctly, so the two backends' AO agrees to rounding: a sample
 * that lands within rounding of a pixel border may be taken from the neighbouring pixel.
 */
#ifndef BZ_SSAO_H
#define BZ_SSAO_H

#include "shading.h" /* BZ_SFN, BZ_GLOBAL, bz_mat4_apply */

#define BZ_SSAO_MIN_Z 0.1    /* keeps samples off the tangent plane (no self-occlusion) */
#define BZ_SSAO_MIN_RISE 0.1 /* sin of the smallest elevation an occluder must have */
#define BZ_SSAO_PI 3.14159265358979323846
#define BZ_SSAO_BLOCK 8     /* samples projected together in bz_ssao_at_depth */

BZ_SFN double bz_absd(double v) { return v < 0 ? -v : v; }
BZ_SFN float bz_absf(float v) { return v < 0 ? -v : v; }

/* Tangent-frame offset of sample k of K in rotation cell `cell` (0..15), radius R: o[3]. */
BZ_SFN void bz_ssao_offset(int cell, int k, int K, double R, double* o) {
    const double z = BZ_SSAO_MIN_Z + (1.0 - BZ_SSAO_MIN_Z) * (k + 0.5) / K;
    const double phi = 2.0 * BZ_SSAO_PI * (fmod(k * 0.6180339887498949, 1.0) + cell * 0.0625 + 0.03125);
    const double f = fmod(k * 0.7548776662466927, 1.0) + 0.5 / K;
    const double len = R * (0.2 + 0.8 * f * f), rr = sqrt(1.0 - z * z);
    o[0] = len * rr * cos(phi);
    o[1] = len * rr * sin(phi);
    o[2] = len * z;
}

/* Visibility at pixel (x, y) with the rotation of pattern cell (cx, cy); kern: 16 x K offsets
 * (bz_ssao_offset), proj: view -> clip; depth: the G-buffer's depth (-z of position, +inf on the
 * background) or 0. */
BZ_SFN float bz_ssao_at_depth(BZ_GLOBAL const float* position, BZ_GLOBAL const float* normal,
                              BZ_GLOBAL const int* material, BZ_GLOBAL const float* depth, BZ_GLOBAL const double* kern,
                              const double* proj, int W, int H, int K, double R, double bias, int x, int y, int cx,
                              int cy) {
    const long p = (long)y * W + x;
    float P[3], N[3];
    for (int j = 0; j < 3; ++j) {
        P[j] = position[3 * p + j];
        N[j] = normal[3 * p + j];
    }
    /* Tangent frame around N. */
    double T[3];
    if (bz_absf(N[0]) < 0.9) {
        T[0] = 0; T[1] = -N[2]; T[2] = N[1]; /* (1,0,0) x N */
    } else {
        T[0] = N[2]; T[1] = 0; T[2] = -N[0]; /* (0,1,0) x N */
    }
    const double tl = sqrt(T[0] * T[0] + T[1] * T[1] + T[2] * T[2]);
    for (int j = 0; j < 3; ++j) T[j] /= tl;
    double B[3];
    B[0] = N[1] * T[2] - N[2] * T[1];
    B[1] = N[2] * T[0] - N[0] * T[2];
    B[2] = N[0] * T[1] - N[1] * T[0];
    BZ_GLOBAL const double* cell = kern + (((cy & 3) * 4 + (cx & 3)) * K) * 3;
    double occluded = 0;
    /* Samples in blocks of BZ_SSAO_BLOCK: first every sample's position and projection (no
     * branches: the loop vectorizes; values of samples behind the eye are computed and then
     * skipped), then the lookups. */
    for (int k0 = 0; k0 < K; k0 += BZ_SSAO_BLOCK) {
        const int nk = K - k0 < BZ_SSAO_BLOCK ? K - k0 : BZ_SSAO_BLOCK;
        double Sz[BZ_SSAO_BLOCK], Qw[BZ_SSAO_BLOCK], Sx[BZ_SSAO_BLOCK], Sy[BZ_SSAO_BLOCK];
        for (int i = 0; i < nk; ++i) {
            const int k = k0 + i;
            const double a = cell[3 * k], b = cell[3 * k + 1], z = cell[3 * k + 2];
            double S[3], q[4];
            for (int j = 0; j < 3; ++j) S[j] = P[j] + (a * T[j] + b * B[j] + z * N[j]);
            bz_mat4_apply(proj, S[0], S[1], S[2], q);
            Sz[i] = S[2];
            Qw[i] = q[3];
            Sx[i] = (q[0] / q[3] * 0.5 + 0.5) * W;
            Sy[i] = (0.5 - q[1] / q[3] * 0.5) * H;
        }
        for (int i = 0; i < nk; ++i) {
            if (!(Qw[i] > 0)) continue;
            const double sx = Sx[i], sy = Sy[i];
            if (!(sx >= 0 && sy >= 0 && sx < W && sy < H)) continue;
            const long sp = (long)sy * W + (long)sx;
            /* The stored surface must be in front of the sample and above P's tangent plane (by
             * BZ_SSAO_MIN_RISE of the distance): depth steps between pixels of a plane seen at a
             * grazing angle then never count as occlusion. With a depth buffer, the stored z is read
             * from it first (-depth is the position's z exactly: both are P[2] rounded to float, and
             * the background's -inf fails the test), so most samples touch 4 bytes, not 16. */
            double stored;
            if (depth) {
                stored = -depth[sp];
                if (!(stored >= Sz[i] + bias) || material[sp] < 0) continue;
            } else {
                if (material[sp] < 0) continue;
                stored = position[3 * sp + 2];
                if (!(stored >= Sz[i] + bias)) continue;
            }
            const float O[3] = {position[3 * sp], position[3 * sp + 1], position[3 * sp + 2]};
            const double d[3] = {O[0] - P[0], O[1] - P[1], O[2] - P[2]}; /* float differences, as ever */
            const double rise = d[0] * N[0] + d[1] * N[1] + d[2] * N[2];
            const double dist = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (rise > BZ_SSAO_MIN_RISE * dist) {
                const double dz = bz_absd(P[2] - stored);
                const double rz = dz > 0 ? R / dz : 1.0;
                const double t = dz > 0 ? (rz < 1.0 ? rz : 1.0) : 1.0;
                occluded += t * t * (3.0 - 2.0 * t); /* smoothstep range check */
            }
        }
    }
    return (float)(1.0 - occluded / K);
}

/* The same without a depth buffer (the OpenCL kernels): the same bits. */
BZ_SFN float bz_ssao_at(BZ_GLOBAL const float* position, BZ_GLOBAL const float* normal, BZ_GLOBAL const int* material,
                        BZ_GLOBAL const double* kern, const double* proj, int W, int H, int K, double R,
                        double bias, int x, int y, int cx, int cy) {
    return bz_ssao_at_depth(position, normal, material, 0, kern, proj, W, H, K, R, bias, x, y, cx, cy);
}

/* Half resolution, an odd pixel (x or y odd): the mean of the computed (even, even) pixels
 * around it in its row/column on the same surface (depth within dmax); *found = 0 where none. */
BZ_SFN float bz_ssao_fill(BZ_GLOBAL const float* ao, BZ_GLOBAL const float* depth, BZ_GLOBAL const int* material,
                          int W, int H, double dmax, int x, int y, int* found) {
    const long p = (long)y * W + x;
    const int x0 = x & ~1, y0 = y & ~1;
    double sum = 0;
    int cnt = 0;
    for (int yy = y0; yy <= y0 + 2 && yy < H; yy += 2)
        for (int xx = x0; xx <= x0 + 2 && xx < W; xx += 2) {
            if ((xx != x && (x & 1) == 0) || (yy != y && (y & 1) == 0)) continue; /* same row/column */
            const long q = (long)yy * W + xx;
            if (material[q] < 0 || bz_absf(depth[q] - depth[p]) > dmax) continue;
            sum += ao[q];
            ++cnt;
        }
    *found = cnt;
    return cnt ? (float)(sum / cnt) : 1.0f;
}

/* One tap pass of the separable depth-aware box blur at (x, y): pass 0 along x, 1 along y. */
BZ_SFN float bz_blur_at(BZ_GLOBAL const float* src, BZ_GLOBAL const float* depth, int W, int H, int r, float dmax,
                        int x, int y, int pass) {
    const long p = (long)y * W + x;
    const float d0 = depth[p];
    if (!(d0 < INFINITY)) return src[p];
    const long stride = pass == 0 ? 1 : W;
    const int c = pass == 0 ? x : y, n = pass == 0 ? W : H;
    const int lo = c - r < 0 ? -c : -r, hi = c + r >= n ? n - 1 - c : r;
    float sum = 0, cnt = 0;
    for (int o = lo; o <= hi; ++o) {
        const long q = p + o * stride;
        const int ok = bz_absf(depth[q] - d0) <= dmax;
        sum += ok ? src[q] : 0.0f;
        cnt += ok ? 1.0f : 0.0f;
    }
    return sum / cnt;
}

#endif
