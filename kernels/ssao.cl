/* ssao.cl -- the SSAO and blur passes on OpenCL, the twins of cpp/src/render/ssao.cpp, with the
 * math of ssao.h (shared with the C++ core).
 *
 *   ssao_offsets  the 16 x K sample table (16 rotations of the 4x4 pattern)
 *   ssao_sample   every pixel (full resolution) or the (even, even) ones (half): visibility;
 *                 1 elsewhere
 *   ssao_fill     half resolution: the other covered pixels, from their computed neighbours on
 *                 the same surface, or their own samples where there are none
 *   blur          one pass of the separable depth-aware box blur (0: along x, 1: along y)
 */
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

#include "ssao.h"

__kernel void ssao_offsets(__global double* kern, const int K, const double R) {
    const int i = get_global_id(0);
    if (i >= 16 * K) return;
    double o[3];
    bz_ssao_offset(i / K, i % K, K, R, o);
    for (int j = 0; j < 3; ++j) kern[3 * i + j] = o[j];
}

#define SSAO_ARGS                                                                                   \
    __global const float *position, __global const float *normal, __global const int *material,     \
        __global const double *kern, __global const double *proj_g, const int W, const int H,       \
        const int K, const double R, const double bias

__kernel void ssao_sample(SSAO_ARGS, const int step, __global float* ao) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= W || y >= H) return;
    const long p = (long)y * W + x;
    if ((x % step) || (y % step) || material[p] < 0) {
        ao[p] = 1.0f;
        return;
    }
    double proj[16];
    for (int i = 0; i < 16; ++i) proj[i] = proj_g[i];
    ao[p] = bz_ssao_at(position, normal, material, kern, proj, W, H, K, R, bias, x, y, x / step, y / step);
}

__kernel void ssao_fill(SSAO_ARGS, __global const float* depth, const double dmax, __global float* ao) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= W || y >= H) return;
    if ((x & 1) == 0 && (y & 1) == 0) return;
    const long p = (long)y * W + x;
    if (material[p] < 0) return;
    int found = 0;
    const float a = bz_ssao_fill(ao, depth, material, W, H, dmax, x, y, &found);
    if (found) {
        ao[p] = a;
        return;
    }
    double proj[16];
    for (int i = 0; i < 16; ++i) proj[i] = proj_g[i];
    ao[p] = bz_ssao_at(position, normal, material, kern, proj, W, H, K, R, bias, x, y, x / 2, y / 2);
}

__kernel void blur(__global const float* src, __global const float* depth, const int W, const int H, const int r,
                   const float dmax, const int pass, __global float* dst) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= W || y >= H) return;
    dst[(long)y * W + x] = bz_blur_at(src, depth, W, H, r, dmax, x, y, pass);
}
