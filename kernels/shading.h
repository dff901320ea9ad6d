/* shading.h -- the lighting and composite passes' math, shared by the C++ core
 * (cpp/src/render/lighting.cpp, composite.cpp) and the OpenCL kernels (kernels/shading.cl):
 * Blinn-Phong terms per light and the exact sRGB 8-bit codes.
 *
 * Also the shadow-map lookup (biased PCF, bz_shadow_visibility).
 *
 * Common subset of C++17 and OpenCL C (OpenCL: needs fp64). pow() is correctly rounded in
 * neither language's standard: on PoCL the two backends' colours are the same bits (tested,
 * tests/test_backends_render.py); another device's pow may differ from glibc's by rounding.
 */
#ifndef BZ_SHADING_H
#define BZ_SHADING_H

#ifdef __OPENCL_VERSION__
#define BZ_SFN static inline
#define BZ_LROUND(x) ((long)round(x)) /* half away from zero, as lround */
#define BZ_GLOBAL __global
#else
#include <math.h>
#define BZ_SFN inline
#define BZ_LROUND(x) lround(x)
#define BZ_GLOBAL
#endif

#include "raster_setup.h" /* bz_mat4_apply */

/* Unit direction from the view-space point P to the eye (0 where P is the eye). */
BZ_SFN void bz_view_dir(const float* P, double* Vd) {
    Vd[0] = -P[0];
    Vd[1] = -P[1];
    Vd[2] = -P[2];
    const double vl = sqrt(Vd[0] * Vd[0] + Vd[1] * Vd[1] + Vd[2] * Vd[2]);
    for (int j = 0; j < 3; ++j) Vd[j] = vl > 0 ? Vd[j] / vl : 0;
}

/* Unit direction towards a light: type 0 directional (vec: its direction, unit), 1 point
 * (vec: its position). */
BZ_SFN void bz_light_dir(int type, const double* vec, const float* P, double* Ld) {
    if (type == 0) {
        for (int j = 0; j < 3; ++j) Ld[j] = vec[j];
    } else {
        for (int j = 0; j < 3; ++j) Ld[j] = vec[j] - P[j];
        const double d = sqrt(Ld[0] * Ld[0] + Ld[1] * Ld[1] + Ld[2] * Ld[2]);
        for (int j = 0; j < 3; ++j) Ld[j] = d > 0 ? Ld[j] / d : 0;
    }
}

BZ_SFN double bz_dot_nl(const float* N, const double* Ld) { return N[0] * Ld[0] + N[1] * Ld[1] + N[2] * Ld[2]; }

/* N.H / |H| for the half vector H = Ld + Vd (0 where H is 0): the specular term's cosine. */
BZ_SFN double bz_half_nh(const float* N, const double* Ld, const double* Vd) {
    double H[3];
    for (int j = 0; j < 3; ++j) H[j] = Ld[j] + Vd[j];
    const double hl = sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
    return hl > 0 ? (N[0] * H[0] + N[1] * H[1] + N[2] * H[2]) / hl : 0;
}

/* Adds one light's diffuse + specular term to c, given nh = bz_half_nh(...). */
BZ_SFN void bz_add_light_nh(const float* A, double nl, double nh, double ks, double shininess, const double* color,
                            float vis, double* c) {
    const double spec = (ks > 0 && nh > 0) ? ks * pow(nh, shininess) : 0.0;
    for (int j = 0; j < 3; ++j) c[j] += vis * color[j] * (A[j] * nl + spec);
}

/* Adds one light's diffuse + specular term (visibility vis, nl = N.L > 0) to c. */
BZ_SFN void bz_add_light(const float* N, const float* A, const double* Ld, const double* Vd, double nl, double ks,
                         double shininess, const double* color, float vis, double* c) {
    bz_add_light_nh(A, nl, bz_half_nh(N, Ld, Vd), ks, shininess, color, vis, c);
}

/* A shadow map's lookup parameters (render_job.hpp's ShadowSpec). */
typedef struct {
    double view_to_clip[16];
    int size;
    int perspective; /* 1: a point light's frustum (clip z = near / distance), 0: orthographic */
    double near, tan_half, texel_world, z_per_world;
} bz_shadow_spec;

/* Where view-space point p looks up the map: the texel (ci, cj) and the biased receiver depth
 * z (the first half of bz_shadow_visibility); 0 where p is behind a point light (lit). */
BZ_SFN int bz_shadow_coords(const bz_shadow_spec* spec, int pcf, double bias_constant, double bias_slope,
                            const float* p, double cos_nl, int* ci, int* cj, double* zr) {
    double q[4];
    bz_mat4_apply(spec->view_to_clip, p[0], p[1], p[2], q);
    const int S = spec->size;
    const double iw = spec->perspective ? 1.0 / q[3] : 1.0;
    const double u = (q[0] * iw * 0.5 + 0.5) * S, v = (0.5 - q[1] * iw * 0.5) * S;
    /* behind the light: outside its frustum; NaN (a degenerate frustum): no lookup either */
    const int inside = (!spec->perspective || q[3] > 0) && u == u && v == v;
    /* Far-off texels are clamped to just past the map before the int conversion, so that
     * neither it nor ci +- r can overflow; every tap stays outside the map as before. */
    const double far_off = S + pcf + 1.0;
    *ci = inside ? (int)floor(u < -far_off ? -far_off : (u > far_off ? far_off : u)) : 0;
    *cj = inside ? (int)floor(v < -far_off ? -far_off : (v > far_off ? far_off : v)) : 0;
    const int r = pcf / 2;
    /* Slope-scaled bias: across r + 1 texels a surface at angle theta to the light changes
     * depth by up to (r + 1) texels x tan(theta); the constant term covers rounding. */
    const double ac = fabs(cos_nl);
    const double c = ac < 0.05 ? 0.05 : (1.0 < ac ? 1.0 : ac);
    const double tan_theta = sqrt(1.0 - c * c) / c;
    const double texels = bias_constant + bias_slope * (r + 1) * tan_theta;
    double z; /* the receiver's depth moved towards the light by the bias, in clip z */
    if (spec->perspective) {
        /* q[3] is the distance along the light's axis; stored depth is near / distance */
        const double bias = texels * 2.0 * spec->tan_half * q[3] / S;
        const double a = q[3] - bias, lo = 1e-30 * q[3];
        z = spec->near / (a < lo ? lo : a);
    } else {
        z = q[2] + spec->z_per_world * spec->texel_world * texels;
    }
    *zr = z;
    return inside;
}

/* The pcf x pcf texels around (ci, cj) that see depth z lit, as a fraction (1: fully lit). */
BZ_SFN float bz_shadow_pcf(BZ_GLOBAL const float* map, int S, int pcf, int ci, int cj, double z) {
    const int r = pcf / 2;
    int lit = 0, total = 0;
    if (ci - r >= 0 && cj - r >= 0 && ci + r < S && cj + r < S) { /* all taps inside: no checks */
        for (int dj = -r; dj <= r; ++dj) {
            BZ_GLOBAL const float* row = map + (long)(cj + dj) * S + ci;
            for (int di = -r; di <= r; ++di) lit += row[di] <= z ? 1 : 0;
        }
        return (float)lit / (float)((2 * r + 1) * (2 * r + 1));
    }
    for (int dj = -r; dj <= r; ++dj)
        for (int di = -r; di <= r; ++di) {
            const int i = ci + di, j = cj + dj;
            ++total;
            if (i < 0 || j < 0 || i >= S || j >= S) {
                ++lit; /* outside the map: nothing there casts */
                continue;
            }
            if (map[(long)j * S + i] <= z) ++lit;
        }
    return (float)lit / (float)total;
}

/* Fraction of the pcf x pcf texels around view-space point p that see it lit (1: fully lit);
 * cos_nl (normal . light) sets the slope-scaled bias. map: size x size depths, -inf empty. */
BZ_SFN float bz_shadow_visibility(const bz_shadow_spec* spec, BZ_GLOBAL const float* map, int pcf,
                                  double bias_constant, double bias_slope, const float* p, double cos_nl) {
    int ci, cj;
    double z;
    if (!bz_shadow_coords(spec, pcf, bias_constant, bias_slope, p, cos_nl, &ci, &cj, &z)) return 1.0f;
    return bz_shadow_pcf(map, spec->size, pcf, ci, cj, z);
}

/* Linear -> sRGB (0..1), 0 for NaN and negatives, clamped at 1. */
BZ_SFN double bz_srgb_encode(double c) {
    if (!(c > 0.0)) return 0.0;
    c = c < 1.0 ? c : 1.0;
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}

/* sRGB [0, 1] -> linear [0, 1], the inverse of bz_srgb_encode (IEC 61966-2-1): how much light
 * an 8-bit code k stands for is bz_srgb_decode(k / 255.0). */
BZ_SFN double bz_srgb_decode(double s) {
    if (!(s > 0.0)) return 0.0;
    s = s < 1.0 ? s : 1.0;
    return s <= 0.04045 ? s / 12.92 : pow((s + 0.055) / 1.055, 2.4);
}

/* The smallest linear value whose code round(255 * srgb) is at least k (1..255), by bisection:
 * a value's code is the number of these steps at or below it. */
BZ_SFN double bz_srgb_step(int k) {
    double lo = 0, hi = 1;
    for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (BZ_LROUND(bz_srgb_encode(mid) * 255.0) >= k)
            hi = mid;
        else
            lo = mid;
    }
    return hi;
}

/* 8-bit code of a background channel given in sRGB 0..1. */
BZ_SFN int bz_background_code(double c) {
    const double x = c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c);
    return (int)BZ_LROUND(x * 255.0);
}

#endif
