/* shading.h -- the lighting and composite passes' math, shared by the C++ core
 * (cpp/src/render/lighting.cpp, composite.cpp) and the OpenCL kernels (kernels/shading.cl):
 * Blinn-Phong terms per light and the exact sRGB 8-bit codes.
 *
 * Common subset of C++17 and OpenCL C (OpenCL: needs fp64). Shadow visibility is the caller's
 * (the C++ shadow-map lookup); the OpenCL lighting pass runs without shadowed lights so far.
 * pow() is correctly rounded in neither language's standard, so the two backends' colours agree
 * to rounding, not bit for bit.
 */
#ifndef BZ_SHADING_H
#define BZ_SHADING_H

#ifdef __OPENCL_VERSION__
#define BZ_SFN static inline
#define BZ_LROUND(x) ((long)round(x)) /* half away from zero, as lround */
#else
#include <math.h>
#define BZ_SFN inline
#define BZ_LROUND(x) lround(x)
#endif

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

/* Adds one light's diffuse + specular term (visibility vis, nl = N.L > 0) to c. */
BZ_SFN void bz_add_light(const float* N, const float* A, const double* Ld, const double* Vd, double nl, double ks,
                         double shininess, const double* color, float vis, double* c) {
    double H[3];
    for (int j = 0; j < 3; ++j) H[j] = Ld[j] + Vd[j];
    const double hl = sqrt(H[0] * H[0] + H[1] * H[1] + H[2] * H[2]);
    const double nh = hl > 0 ? (N[0] * H[0] + N[1] * H[1] + N[2] * H[2]) / hl : 0;
    const double spec = (ks > 0 && nh > 0) ? ks * pow(nh, shininess) : 0.0;
    for (int j = 0; j < 3; ++j) c[j] += vis * color[j] * (A[j] * nl + spec);
}

/* Linear -> sRGB (0..1), 0 for NaN and negatives, clamped at 1. */
BZ_SFN double bz_srgb_encode(double c) {
    if (!(c > 0.0)) return 0.0;
    c = c < 1.0 ? c : 1.0;
    return c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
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
