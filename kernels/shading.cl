/* shading.cl -- the lighting and composite passes on OpenCL, the twins of
 * cpp/src/render/lighting.cpp and composite.cpp, with the math of shading.h (shared with the
 * C++ core).
 *
 *   lighting     per pixel: ambient + Blinn-Phong of every light with its shadow-map lookup
 *                (biased PCF), linear radiance `lit` and the first shadowed light's visibility
 *   srgb_steps   the 255 linear thresholds of the sRGB codes (once per device)
 *   composite    per pixel: code of lit (x AO where given) or the background's
 */
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable

#include "shading.h"

#define MATERIAL_FLOATS 5 /* albedo r, g, b, specular, shininess */
#define LIGHT_DOUBLES 8   /* type, vec[3], color[3], shadow map index (-1: none) */
#define SPEC_DOUBLES 22   /* view_to_clip[16], size, perspective, near, tan_half, texel_world, z_per_world */

/* Shadow map d's lookup parameters from the packed rows (SPEC_DOUBLES each). */
bz_shadow_spec load_spec(__global const double* specs, int d) {
    bz_shadow_spec s;
    __global const double* r = specs + SPEC_DOUBLES * d;
    for (int i = 0; i < 16; ++i) s.view_to_clip[i] = r[i];
    s.size = (int)r[16];
    s.perspective = (int)r[17];
    s.near = r[18];
    s.tan_half = r[19];
    s.texel_world = r[20];
    s.z_per_world = r[21];
    return s;
}

__kernel void lighting(__global const float* position, __global const float* normal, __global const float* albedo,
                       __global const int* material, __global const float* materials,
                       __global const double* lights, const int nlights, const double amb_r, const double amb_g,
                       const double amb_b, __global const double* specs, __global const float* maps,
                       __global const long* map_offsets, const int pcf, const double bias_constant,
                       const double bias_slope, const int first_shadowed, const int npixels, __global float* lit,
                       __global float* shadow) {
    const int p = get_global_id(0);
    if (p >= npixels) return;
    shadow[p] = 1.0f;
    const int m = material[p];
    if (m < 0) {
        for (int j = 0; j < 3; ++j) lit[3 * p + j] = 0.0f;
        return;
    }
    float P[3], N[3], A[3];
    for (int j = 0; j < 3; ++j) {
        P[j] = position[3 * p + j];
        N[j] = normal[3 * p + j];
        A[j] = albedo[3 * p + j];
    }
    const double ks = materials[MATERIAL_FLOATS * m + 3], shininess = materials[MATERIAL_FLOATS * m + 4];
    double Vd[3], c[3];
    bz_view_dir(P, Vd);
    c[0] = A[0] * amb_r;
    c[1] = A[1] * amb_g;
    c[2] = A[2] * amb_b;
    for (int l = 0; l < nlights; ++l) {
        __global const double* row = lights + LIGHT_DOUBLES * l;
        double vec[3], color[3], Ld[3];
        for (int j = 0; j < 3; ++j) {
            vec[j] = row[1 + j];
            color[j] = row[4 + j];
        }
        const int sh = (int)row[7];
        bz_light_dir((int)row[0], vec, P, Ld);
        const double nl = bz_dot_nl(N, Ld);
        float vis = 1.0f;
        if (sh >= 0) {
            const bz_shadow_spec spec = load_spec(specs, sh);
            vis = nl > 0 ? bz_shadow_visibility(&spec, maps + map_offsets[sh], pcf, bias_constant, bias_slope, P, nl)
                         : 0.0f;
        }
        if (l == first_shadowed) shadow[p] = vis;
        if (nl <= 0 || vis <= 0) continue;
        bz_add_light(N, A, Ld, Vd, nl, ks, shininess, color, vis, c);
    }
    for (int j = 0; j < 3; ++j) lit[3 * p + j] = (float)c[j];
}

__kernel void srgb_steps(__global double* steps) {
    const int k = get_global_id(0);
    if (k < 255) steps[k] = bz_srgb_step(k + 1);
}

/* The code of linear c: how many steps are at or below it (the CPU's table lookup counts the same). */
uchar srgb_code(__global const double* steps, double c) {
    if (!(c > 0)) return 0;
    if (c >= 1) return 255;
    int lo = 0, hi = 255; /* steps[0..lo) <= c < steps[hi..255) */
    while (lo < hi) {
        const int mid = (lo + hi) / 2;
        if (steps[mid] <= c) lo = mid + 1;
        else hi = mid;
    }
    return (uchar)lo;
}

__kernel void composite(__global const float* lit, __global const int* material, __global const float* ao,
                        const int has_ao, __global const double* steps, const double bg_r, const double bg_g,
                        const double bg_b, const int npixels, __global uchar* rgb) {
    const int p = get_global_id(0);
    if (p >= npixels) return;
    const double bg[3] = {bg_r, bg_g, bg_b};
    for (int j = 0; j < 3; ++j) {
        if (material[p] < 0)
            rgb[3 * p + j] = (uchar)bz_background_code(bg[j]);
        else
            rgb[3 * p + j] = srgb_code(steps, (double)lit[3 * p + j] * (has_ao ? ao[p] : 1.0f));
    }
}
