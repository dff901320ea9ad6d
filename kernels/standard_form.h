/* standard_form.h -- the per-sample half of the standard-form reparametrisation of rational
 * patches (cpp/src/standard_form.hpp), one source for the C++ core and the OpenCL kernels.
 *
 * Same rules as bezier_math.h (include that first): the common subset of C++17 and OpenCL C,
 * BZ_REAL and BZ_NS defined by the includer, separately rounded operations. Only +, -, * and /
 * appear here, which IEEE 754 rounds correctly everywhere, so the C++ core and any OpenCL device
 * with fp64 get the same bits (bezcore uses these in double only). The per-patch half -- the
 * new control points, from logarithms and exponentials, which no two math libraries round
 * alike -- stays in cpp/src/standard_form.cpp; the OpenCL backend gets its results from the
 * core (bezcore._core._standard_form) and hands them to the kernels.
 *
 * Tensor patches (Moebius reparametrisation, factor c per direction):
 *   bz_sf_map(s, r, c, m)        m = {t, 1 - t, dt/ds, d2t/ds2} at t = s / (s + c r)
 *   bz_sf_chain(e, need, mu, mv) the Euclidean blocks (S, S_t, S_tau, S_tt, S_ttau, S_tautau)
 *                                of the reparametrised patch -> those in the caller's (u, v)
 * Triangles (projective reparametrisation, factors a = 1/alpha, b = 1/beta):
 *   bz_tri_sf_map(u, v, w, a, b, m)   m[13] = {u', v', w', J[2][2] (row-major), H[2][3]}
 *   bz_tri_sf_chain(e, need, m)       blocks (S, S_v, S_w, S_vv, S_vw, S_ww) -> the caller's
 */
#ifndef BZ_REAL
#error "define BZ_REAL (float or double) before including standard_form.h"
#endif
#ifndef BZ_FN
#error "include bezier_math.h before standard_form.h"
#endif

#define BZ_SF_MAP 4      /* values of bz_sf_map */
#define BZ_TRI_SF_MAP 13 /* values of bz_tri_sf_map */

/* t / (1 - t) = c s / r solved for the new parameter: t = s / D, 1 - t = c r / D with
 * D = s + c r; the endpoints map to themselves exactly. */
BZ_FN void BZ_NS(sf_map)(BZ_REAL s, BZ_REAL r, BZ_REAL c, BZ_REAL* m) {
    const BZ_REAL D = s + c * r;
    m[0] = s / D;
    m[1] = c * r / D;
    m[2] = c / (D * D);
    m[3] = -(BZ_REAL)2 * c * ((BZ_REAL)1 - c) / (D * D * D);
}

/* Chain rule for the tensor reparametrisation (need: 0, 1 or 2 derivative orders). */
BZ_FN void BZ_NS(sf_chain)(BZ_REAL* e, int need, const BZ_REAL* mu, const BZ_REAL* mv) {
    if (need < 1) return;
    BZ_REAL St[3], Sv[3];
    for (int c = 0; c < 3; ++c) {
        St[c] = e[3 + c];
        Sv[c] = e[6 + c];
        e[3 + c] = St[c] * mu[2];
        e[6 + c] = Sv[c] * mv[2];
    }
    if (need < 2) return;
    for (int c = 0; c < 3; ++c) {
        e[9 + c] = e[9 + c] * mu[2] * mu[2] + St[c] * mu[3];
        e[12 + c] = e[12 + c] * mu[2] * mv[2];
        e[15 + c] = e[15 + c] * mv[2] * mv[2] + Sv[c] * mv[3];
    }
}

/* The mapped barycentrics (u, v, w) -> (u, a v, b w) / D, D = u + a v + b w, and the first
 * (J[i][x]) and second (H[i][xx, xy, yy]) derivatives of (v', w') with respect to (v, w),
 * u = 1 - v - w: with N = (a v, b w) and D = 1 + (a-1) v + (b-1) w,
 * f_x = (N_x D - N D_x) / D^2, f_xy = -(N_x D_y + N_y D_x) / D^2 + 2 N D_x D_y / D^3.
 * m[0..2] = (u', v', w'), m[3 + 2 i + x] = J[i][x], m[7 + 3 i + q] = H[i][q]. */
BZ_FN void BZ_NS(tri_sf_map)(BZ_REAL u, BZ_REAL v, BZ_REAL w, BZ_REAL a, BZ_REAL b, BZ_REAL* m) {
    const BZ_REAL D = u + a * v + b * w;
    m[0] = u / D;
    m[1] = a * v / D;
    m[2] = b * w / D;
    const BZ_REAL Dg[2] = {a - (BZ_REAL)1, b - (BZ_REAL)1};
    const BZ_REAL Nv[2] = {a * v, b * w};
    const BZ_REAL Ng[2][2] = {{a, (BZ_REAL)0}, {(BZ_REAL)0, b}};
    const int xs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
    for (int i = 0; i < 2; ++i) {
        for (int x = 0; x < 2; ++x) m[3 + 2 * i + x] = (Ng[i][x] * D - Nv[i] * Dg[x]) / (D * D);
        for (int q = 0; q < 3; ++q) {
            const int x = xs[q][0], y = xs[q][1];
            m[7 + 3 * i + q] = -(Ng[i][x] * Dg[y] + Ng[i][y] * Dg[x]) / (D * D) +
                               (BZ_REAL)2 * Nv[i] * Dg[x] * Dg[y] / (D * D * D);
        }
    }
}

/* Chain rule for the triangle reparametrisation, m as from bz_tri_sf_map. */
BZ_FN void BZ_NS(tri_sf_chain)(BZ_REAL* e, int need, const BZ_REAL* m) {
    if (need < 1) return;
    const BZ_REAL* J = m + 3; /* J[i][x] = J[2 i + x] */
    const BZ_REAL* H = m + 7; /* H[i][q] = H[3 i + q] */
    BZ_REAL Q1[3], Q2[3], Q11[3], Q12[3], Q22[3];
    for (int c = 0; c < 3; ++c) {
        Q1[c] = e[3 + c];
        Q2[c] = e[6 + c];
        Q11[c] = e[9 + c];
        Q12[c] = e[12 + c];
        Q22[c] = e[15 + c];
        e[3 + c] = Q1[c] * J[0] + Q2[c] * J[2];
        e[6 + c] = Q1[c] * J[1] + Q2[c] * J[3];
    }
    if (need < 2) return;
    const int xs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
    for (int q = 0; q < 3; ++q) {
        const int x = xs[q][0], y = xs[q][1];
        for (int c = 0; c < 3; ++c)
            e[9 + 3 * q + c] = Q11[c] * J[x] * J[y] + Q12[c] * (J[x] * J[2 + y] + J[2 + x] * J[y]) +
                               Q22[c] * J[2 + x] * J[2 + y] + Q1[c] * H[q] + Q2[c] * H[3 + q];
    }
}
