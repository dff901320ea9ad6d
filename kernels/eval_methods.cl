/* eval_methods.cl -- the evaluation methods other than float64 Bernstein, in float32 working
 * precision (and float64 Bernstein on rational patches the CPU reparametrises to standard form),
 * for tensor-product and triangular patches: the OpenCL twin of cpp/src/eval_methods.cpp (its
 * rows_at / cols_at / tensor_patch / triangle_patch and the forward differencing patches), with
 * the same parameters, set-up and operation order, so that both backends give the same bits.
 * All math comes from eval_methods.h, bezier_math.h and standard_form.h; this file only
 * arranges it per work-item.
 *
 * FP_CONTRACT OFF, and the host never passes -cl-fast-relaxed-math or -cl-mad-enable: the
 * compensated method's error-free transforms are exact only with separately rounded operations.
 *
 * Specialised at build time (-D):
 *   METHOD            1 bernstein, 2 decasteljau, 3 horner, 4 vs, 5 compensated, 6 forward
 *   PREP_FP64         1: the per-patch set-up (frame, power basis, forward differencing's start
 *                     tables, the standard form's maps) in double, as the CPU core does it; 0: in
 *                     float (devices without fp64; forward differencing then is not built)
 *   WORK64            0: float32 working precision; 1: float64 (METHOD 1 only, the CPU's
 *                     per-point path of float64 Bernstein; needs PREP_FP64)
 *   TRI               0: tensor patches of degree (DEGU, DEGV); 1: triangles of degree DEGU
 *                     (DEGV = DEGU), BezierView order
 *   STDFORM           1: some patches are reparametrised to standard form (needs PREP_FP64):
 *                     sform[3p] = (active, c1, c2) per patch, the caller's parameters in double
 *                     in dpar, mapped per sample and the derivatives chain-ruled (standard_form.h)
 *   OUT_T             float or double, the type of the outputs
 *   DEGU, DEGV, DIM   degree (m, n); 3, or 4 for homogeneous (x*w, y*w, z*w, w) control points
 *   DERIVS, NORMALS   derivative outputs (0, 1, 2) and whether normals are written
 *
 * Parameters come from the host in the working precision, rounded as the CPU core rounds them.
 * Tensor: triples (s, r, o) per grid index or per point: s and r = 1 - s, and o = 0.5 - s
 * (rounded from double), the normal rule's offset. Triangles: on grids triples (s, r, o) per
 * index j, s = j/(N-1), r = (N-1-j)/(N-1), o = 1/3 - s, so sample (a, b) is (u, v, w) =
 * (r[a+b], s[b], s[a]); at points upar = (u, v, w) and vpar = (1/3 - v, 1/3 - w, 0). dpar: the
 * same in double (grids: (s, r) per index; points: (u, v) or (u, v, w)), read where STDFORM.
 * Outputs: slots as in evaluate.cl (points, normals, du, dv, duu, duv, dvv; only those asked
 * for), slot q at q * stride, indexed [patch][sample][xyz].
 *
 * Kernels:
 *   prepare   per patch: working-precision control points, the degeneracy frame, Horner's power
 *             bases
 *   grid      tensor: grid line v = v_j per work-item (stage 1 once, stage 2 per sample)  width N
 *             triangle: grid row a (w = s[a]) per work-item                              width N
 *   points    one point per work-item                                                  width K
 *   fwd_cols  forward differencing (METHOD 6, grids, points only): control column b in u  width n+1
 *   fwd_rows  ... then grid row i in v from those values                                   width N
 *   fwd_tri   forward differencing on a triangle: grid row a, from its blossomed curve     width N
 */
#pragma OPENCL FP_CONTRACT OFF

#define M_BERNSTEIN 1
#define M_DECASTELJAU 2
#define M_HORNER 3
#define M_VS 4
#define M_COMPENSATED 5
#define M_FORWARD 6

#ifndef WORK64
#define WORK64 0
#endif
#ifndef TRI
#define TRI 0
#endif
#ifndef STDFORM
#define STDFORM 0
#endif
#if (WORK64 || STDFORM) && !PREP_FP64
#error "WORK64 and STDFORM need PREP_FP64"
#endif

#if PREP_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
/* the set-up in double: bezcore::f64 on the CPU */
#define BZ_REAL double
#define BZ_NS(name) bzd_##name
#include "bezier_math.h"
#include "eval_methods.h"
#include "standard_form.h"
#undef BZ_NS
#undef BZ_REAL
typedef double preal;
#define PREP(name) bzd_##name
#endif

/* the working precision: bezcore::f32 (or, WORK64, bezcore::f64) on the CPU */
#if WORK64
#define BZ_REAL double
#else
#define BZ_REAL float
#endif
#define BZ_NS(name) bz_##name
#include "bezier_math.h"
#include "eval_methods.h"
typedef BZ_REAL real;
#if !PREP_FP64
typedef float preal;
#define PREP(name) bz_##name
#endif

#if TRI
#define NPTS ((DEGU + 1) * (DEGU + 2) / 2)
#else
#define NPTS ((DEGU + 1) * (DEGV + 1))
#endif
#define NEED (DERIVS > NORMALS ? DERIVS : NORMALS) /* derivative order computed */
#define BZ_SF_MAP_N 4      /* bz_sf_map's values (standard_form.h) */
#define BZ_TRI_SF_MAP_N 13 /* bz_tri_sf_map's values */
#define FRAME 5                                    /* reals per patch frame: tiny, wtiny, fallback */
#define MAXI(a, b) ((a) > (b) ? (a) : (b))
#define BIG ((MAXI(DEGU, DEGV) + 1) * DIM)
#define RB ((DEGU + 1) * DIM)          /* one stage-1 block */
#define RSIZE (5 * RB)                 /* R0, R1, R2 (values, v-derivatives), RH, RL (compensated) */
#define S2SIZE (2 * BIG + 3 * DIM + 8) /* W, D, t of rows_at / cols_at */
#if METHOD == M_HORNER && TRI
#define ASIZE (3 * NPTS * DIM) /* power bases about each corner, in its cyclic frame */
#elif METHOD == M_HORNER
#define ASIZE (4 * NPTS * DIM) /* power bases about (u, v) = (0|1, 0|1): set fu*2 + fv */
#else
#define ASIZE 1
#endif
#if TRI
#define BSIZE ((DEGU + 1) * (DEGU + 1)) /* Volk-Schumaker: binomial rows C(q, 0..q), q <= d */
#else
#define BSIZE (DEGU + DEGV + 2) /* Volk-Schumaker: C(m, .), then C(n, .) */
#endif

/* ---------------------------------------------------------------------------------------------
 * Per-patch set-up, as the CPU core's prepare_patch: C (rounded to float), the frame of the
 * normal rule from the control points as given, and for Horner the four power bases with exact
 * binomials (each direction expanded about its nearer end). */
__kernel void prepare(__global const preal* ctrl, const int npatch, __global real* C32, __global real* frames,
                      __global real* A32) {
    const int p = get_global_id(0);
    if (p >= npatch) return;
    preal C[NPTS * DIM], f[FRAME];
    for (int i = 0; i < NPTS * DIM; ++i) C[i] = ctrl[(long)p * NPTS * DIM + i];
    for (int i = 0; i < NPTS * DIM; ++i) C32[(long)p * NPTS * DIM + i] = (real)C[i];
#if TRI
    PREP(patch_frame)(NPTS, DIM, C, 0, DEGU, NPTS - 1, NPTS - 1, f);
#else
    PREP(patch_frame)(NPTS, DIM, C, 0, DEGU * (DEGV + 1), DEGV, NPTS - 1, f);
#endif
    for (int k = 0; k < FRAME; ++k) frames[(long)p * FRAME + k] = (real)f[k];
#if METHOD == M_HORNER && TRI
    /* triangle_power_coefficients (eval_methods.cpp): about each corner in its cyclic frame */
    preal bt[(DEGU + 1) * (DEGU + 1)], A[3 * NPTS * DIM];
    for (int i = 0; i < (DEGU + 1) * (DEGU + 1); ++i) bt[i] = (preal)0;
    for (int q = 0; q <= DEGU; ++q) PREP(binomial_row)(q, bt + q * (DEGU + 1));
    for (int corner = 0; corner < 3; ++corner) PREP(tri_to_power)(DEGU, DIM, C, corner, bt, A + corner * NPTS * DIM);
    for (int i = 0; i < 3 * NPTS * DIM; ++i) A32[(long)p * 3 * NPTS * DIM + i] = (real)A[i];
#elif METHOD == M_HORNER
    /* power_coefficients (eval_methods.cpp): every row in v, then every column in u */
    preal bm[(DEGU + 1) * (DEGU + 1)], bn[(DEGV + 1) * (DEGV + 1)], F[NPTS * DIM], R[NPTS * DIM], A[NPTS * DIM];
    for (int i = 0; i < (DEGU + 1) * (DEGU + 1); ++i) bm[i] = (preal)0;
    for (int i = 0; i < (DEGV + 1) * (DEGV + 1); ++i) bn[i] = (preal)0;
    for (int q = 0; q <= DEGU; ++q) PREP(binomial_row)(q, bm + q * (DEGU + 1));
    for (int q = 0; q <= DEGV; ++q) PREP(binomial_row)(q, bn + q * (DEGV + 1));
    for (int fu = 0; fu < 2; ++fu)
        for (int fv = 0; fv < 2; ++fv) {
            for (int a = 0; a <= DEGU; ++a)
                for (int b = 0; b <= DEGV; ++b)
                    for (int c = 0; c < DIM; ++c)
                        F[(a * (DEGV + 1) + b) * DIM + c] =
                            C[((fu ? DEGU - a : a) * (DEGV + 1) + (fv ? DEGV - b : b)) * DIM + c];
            for (int a = 0; a <= DEGU; ++a)
                PREP(to_power)(DEGV, DIM, F + a * (DEGV + 1) * DIM, DIM, bn, R + a * (DEGV + 1) * DIM, DIM);
            for (int b = 0; b <= DEGV; ++b)
                PREP(to_power)(DEGU, DIM, R + b * DIM, (DEGV + 1) * DIM, bm, A + b * DIM, (DEGV + 1) * DIM);
            for (int i = 0; i < NPTS * DIM; ++i)
                A32[((long)p * 4 + fu * 2 + fv) * NPTS * DIM + i] = (real)A[i];
        }
#endif
}

void put3(__global OUT_T* out, long stride, int slot, long idx, const real* v) {
    __global OUT_T* o = out + slot * stride + idx * 3;
    o[0] = (OUT_T)v[0];
    o[1] = (OUT_T)v[1];
    o[2] = (OUT_T)v[2];
}

#define FAIL(p) atomic_min(bad, p_base + (p))

#define TASK(width)                                                                                 \
    const long g_ = get_global_id(0), w_ = (width);                                                 \
    if (g_ >= w_ * npatch) return;                                                                  \
    const int p = (int)(g_ / w_), k = (int)(g_ - (long)p * w_)

#if METHOD != M_FORWARD
/* Shared by both patch kinds: the standard form's per-patch state (STDFORM), the kernel
 * arguments and the per-patch loads. */

#define KERNEL_ARGS                                                                                 \
    __global const real *ctrl, __global const real *frames, __global const real *power,             \
        __global const real *binom, __global const real *upar, __global const real *vpar,           \
        __global const preal *dpar, __global const preal *sform, const int count, const long stride, \
        __global OUT_T *out, __global int *bad, const int p_base, const int npatch

/* Copies patch p (working-precision control points, frame, power bases) and the binomials into
 * private memory; act: whether the patch is reparametrised to standard form. */
#define LOAD_PATCH(p)                                                                               \
    real C[NPTS * DIM], A[ASIZE], bins[BSIZE], fr[FRAME];                                           \
    for (int i_ = 0; i_ < NPTS * DIM; ++i_) C[i_] = ctrl[(long)(p) * NPTS * DIM + i_];              \
    for (int i_ = 0; i_ < FRAME; ++i_) fr[i_] = frames[(long)(p) * FRAME + i_];                     \
    if (METHOD == M_HORNER)                                                                         \
        for (int i_ = 0; i_ < ASIZE; ++i_) A[i_] = power[(long)(p) * ASIZE + i_];                   \
    if (METHOD == M_VS)                                                                             \
        for (int i_ = 0; i_ < BSIZE; ++i_) bins[i_] = binom[i_];                                    \
    const int act = STDFORM ? sform[3 * (long)(p)] != (preal)0 : 0

/* The point and derivative slots of sample idx from the Euclidean blocks e (the normal's slot,
 * when asked for, is written by the caller). */
void put_point_derivs(__global OUT_T* out, long stride, long idx, const real* e) {
    put3(out, stride, 0, idx, e);
#if DERIVS >= 1
    put3(out, stride, 1 + NORMALS, idx, e + 3);
    put3(out, stride, 2 + NORMALS, idx, e + 6);
#endif
#if DERIVS >= 2
    put3(out, stride, 3 + NORMALS, idx, e + 9);
    put3(out, stride, 4 + NORMALS, idx, e + 12);
    put3(out, stride, 5 + NORMALS, idx, e + 15);
#endif
}

/* The Euclidean blocks e of a reparametrised patch -> the caller's, in double, rounded back to
 * the working precision (tensor_patch / triangle_patch: chain_rule, tri_chain_rule). */
void chain(real* e, const preal* mu, const preal* mv) {
#if STDFORM && NEED > 0
    preal ed[18];
    for (int q = 0; q < 18; ++q) ed[q] = (preal)e[q];
#if TRI
    PREP(tri_sf_chain)(ed, NEED, mu);
#else
    PREP(sf_chain)(ed, NEED, mu, mv);
#endif
    for (int q = 0; q < 18; ++q) e[q] = (real)ed[q];
#endif
}

#if !TRI
/* ---------------------------------------------------------------------------------------------
 * Tensor patches. Stage 1 (the rows in v at one v) and stage 2 (the row results in u):
 * eval_methods.cpp's rows_at / cols_at for METHOD. */

void rows_at(const real* C, const real* A, const real* binv, real sv, real rv, int nderiv, real* S2, real* R) {
    real* W = S2;
    real* D = W + BIG;
    real* t = D + BIG;
#if METHOD == M_BERNSTEIN
    real* Bv = W; /* the v basis and its derivatives, 3 (n+1) values */
    bz_bernstein(DEGV, sv, rv, nderiv, Bv, Bv + (DEGV + 1), Bv + 2 * (DEGV + 1));
    bz_bern_tensor_rows(DEGU, DEGV, DIM, C, Bv, Bv + (DEGV + 1), Bv + 2 * (DEGV + 1), nderiv, R, R + RB, R + 2 * RB);
#elif METHOD == M_DECASTELJAU
    bz_dc_tensor_rows(DEGU, DEGV, DIM, C, sv, rv, nderiv, W, t, R, R + RB, R + 2 * RB);
#elif METHOD == M_COMPENSATED
    /* points compensated; derivatives (when asked) by plain de Casteljau */
    if (nderiv > 0) bz_dc_tensor_rows(DEGU, DEGV, DIM, C, sv, rv, nderiv, W, t, R, R + RB, R + 2 * RB);
    bz_comp_tensor_rows(DEGU, DEGV, DIM, C, sv, W, D, R + 3 * RB, R + 4 * RB);
#elif METHOD == M_HORNER
    /* the v expansion nearest to v, for both u expansions (cols_at picks one) */
    const int fv = sv >= (real)0.5 ? 1 : 0;
    for (int fu = 0; fu < 2; ++fu)
        for (int a = 0; a <= DEGU; ++a)
            bz_horner_curve(DEGV, DIM, A + (fu * 2 + fv) * NPTS * DIM + a * (DEGV + 1) * DIM, DIM, fv ? rv : sv,
                            R + fu * RB + a * DIM);
#elif METHOD == M_VS
    for (int a = 0; a <= DEGU; ++a)
        bz_vs_curve(DEGV, DIM, C + a * (DEGV + 1) * DIM, DIM, binv, sv, rv, 1, R + a * DIM);
#else
#error "unknown METHOD"
#endif
}

void cols_at(const real* R, const real* binu, real su, real ru, int nderiv, real* S2, real* h) {
    real* W = S2;
    real* D = W + BIG;
    real* t = D + BIG;
#if METHOD == M_BERNSTEIN
    real* Bu = W;
    bz_bernstein(DEGU, su, ru, nderiv, Bu, Bu + (DEGU + 1), Bu + 2 * (DEGU + 1));
    bz_bern_tensor_cols(DEGU, DIM, R, R + RB, R + 2 * RB, Bu, Bu + (DEGU + 1), Bu + 2 * (DEGU + 1), nderiv, h);
#elif METHOD == M_DECASTELJAU
    bz_dc_tensor_cols(DEGU, DIM, R, R + RB, R + 2 * RB, su, ru, nderiv, W, t, h);
#elif METHOD == M_COMPENSATED
    if (nderiv > 0) bz_dc_tensor_cols(DEGU, DIM, R, R + RB, R + 2 * RB, su, ru, nderiv, W, t, h);
    bz_comp_tensor_cols(DEGU, DIM, R + 3 * RB, R + 4 * RB, su, W, D, t, h);
#elif METHOD == M_HORNER
    const int fu = su >= (real)0.5 ? 1 : 0;
    bz_horner_curve(DEGU, DIM, R + fu * RB, DIM, fu ? ru : su, h);
#elif METHOD == M_VS
    bz_vs_curve(DEGU, DIM, R, DIM, binu, su, ru, 1, h);
#endif
}

/* The working parameters (s, r) of the caller's (q, qr) on a patch reparametrised with factor c
 * (tensor_patch: map_param, then both rounded from double), and the map m; p[2], the normal
 * rule's offset, stays the caller's. */
void sf_param(preal q, preal qr, preal c, real* p, preal* m) {
#if STDFORM
    PREP(sf_map)(q, qr, c, m);
    p[0] = (real)m[0];
    p[1] = (real)m[1];
#endif
}

/* ---------------------------------------------------------------------------------------------
 * One sample: project, chain rule (standard form), normal (the limit normal from second
 * derivatives at degenerate points), store -- tensor_patch's tail. Returns false where the
 * weight vanishes. */

bool finish(const real* C, const real* A, const real* binu, const real* binv, const real* fr, const real* pu,
            const real* pv, const real* h, int act, const preal* mu, const preal* mv, real* S2,
            __global OUT_T* out, long stride, long idx) {
    real e[18], nn[3];
    for (int q = 0; q < 18; ++q) e[q] = (real)0;
    if (!bz_project(DIM, NEED, fr[1], h, e)) return false;
    if (act) chain(e, mu, mv);
    put_point_derivs(out, stride, idx, e);
#if NORMALS
#if NEED < 2
    real cr[3];
    bz_cross(e + 3, e + 6, cr);
    if (!(bz_dot3(cr, cr) > fr[0] * fr[0])) {
        /* degenerate point: the limit normal needs second derivatives (as on the CPU, in the
         * reparametrised patch's own parameters: a positive rescaling there) */
        real R2[RSIZE], h2[24];
        rows_at(C, A, binv, pv[0], pv[1], 2, S2, R2);
        cols_at(R2, binu, pu[0], pu[1], 2, S2, h2);
        bz_project(DIM, 2, fr[1], h2, e);
    }
#endif
    bz_unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, pu[2], pv[2], fr[0], fr + 2, nn);
    put3(out, stride, 1, idx, nn);
#endif
    return true;
}

/* ---------------------------------------------------------------------------------------------
 * Kernels. */

/* count = N; upar = vpar = the N grid triples (dpar: their (s, r) in double). Work-item (p, j):
 * the grid line v = v_j. */
__kernel void grid(KERNEL_ARGS) {
    const int N = count;
    TASK(N);
    LOAD_PATCH(p);
    real S2[S2SIZE], R[RSIZE];
    const real* binu = bins;
    const real* binv = bins + DEGU + 1;
    const int j = k;
    real pv[3] = {vpar[3 * j], vpar[3 * j + 1], vpar[3 * j + 2]};
    preal mu[BZ_SF_MAP_N], mv[BZ_SF_MAP_N];
    if (act) sf_param(dpar[2 * j], dpar[2 * j + 1], sform[3 * p + 2], pv, mv);
    rows_at(C, A, binv, pv[0], pv[1], NEED, S2, R);
    for (int i = 0; i < N; ++i) {
        real pu[3] = {upar[3 * i], upar[3 * i + 1], upar[3 * i + 2]};
        if (act) sf_param(dpar[2 * i], dpar[2 * i + 1], sform[3 * p + 1], pu, mu);
        real h[24];
        cols_at(R, binu, pu[0], pu[1], NEED, S2, h);
        if (!finish(C, A, binu, binv, fr, pu, pv, h, act, mu, mv, S2, out, stride, (long)p * N * N + (long)i * N + j)) {
            FAIL(p);
            return;
        }
    }
}

/* count = K; upar, vpar: the K triples of u and of v (dpar: (u, v) in double). Work-item
 * (p, k): point k. */
__kernel void points(KERNEL_ARGS) {
    TASK(count);
    LOAD_PATCH(p);
    real S2[S2SIZE], R[RSIZE];
    const real* binu = bins;
    const real* binv = bins + DEGU + 1;
    real pu[3] = {upar[3 * k], upar[3 * k + 1], upar[3 * k + 2]};
    real pv[3] = {vpar[3 * k], vpar[3 * k + 1], vpar[3 * k + 2]};
    preal mu[BZ_SF_MAP_N], mv[BZ_SF_MAP_N];
    if (act) {
        sf_param(dpar[2 * k], (preal)1 - dpar[2 * k], sform[3 * p + 1], pu, mu);
        sf_param(dpar[2 * k + 1], (preal)1 - dpar[2 * k + 1], sform[3 * p + 2], pv, mv);
    }
    real h[24];
    rows_at(C, A, binv, pv[0], pv[1], NEED, S2, R);
    cols_at(R, binu, pu[0], pu[1], NEED, S2, h);
    if (!finish(C, A, binu, binv, fr, pu, pv, h, act, mu, mv, S2, out, stride, (long)p * count + k)) FAIL(p);
}

#else /* TRI */
/* ---------------------------------------------------------------------------------------------
 * Triangles: one sample at barycentric (u, v, w) with the normal rule's offsets (ov, ow) --
 * triangle_patch of eval_methods.cpp: the point by METHOD, the derivatives (where asked) by
 * bz_tri_eval, project, chain rule (standard form), the normal (the limit normal from second
 * derivatives at degenerate points), store. Returns false where the weight vanishes. */
bool tri_sample(const real* C, const real* A, const real* bins, const real* fr, real u, real v, real w, real ov,
                real ow, int act, const preal* tm, __global OUT_T* out, long stride, long idx) {
    real h[24], e[18], pt[4], T[NPTS];
    for (int q = 0; q < 18; ++q) e[q] = (real)0;
#if METHOD == M_BERNSTEIN || NEED > 0
    bz_tri_eval(DEGU, DIM, C, u, v, w, NEED, T, h);
#endif
#if METHOD == M_DECASTELJAU
    real W[NPTS * DIM];
    bz_dc_triangle(DEGU, DIM, C, u, v, w, W, pt);
    for (int c = 0; c < DIM; ++c) h[c] = pt[c];
#elif METHOD == M_HORNER
    const int corner = bz_tri_corner(u, v, w);
    const real x1 = corner == 0 ? v : (corner == 1 ? w : u);
    const real x2 = corner == 0 ? w : (corner == 1 ? u : v);
    bz_tri_horner(DEGU, DIM, A + corner * NPTS * DIM, x1, x2, pt);
    for (int c = 0; c < DIM; ++c) h[c] = pt[c];
#elif METHOD == M_VS
    bz_tri_vs(DEGU, DIM, C, bins, u, v, w, pt);
    for (int c = 0; c < DIM; ++c) h[c] = pt[c];
#elif METHOD == M_COMPENSATED
    real W[2 * NPTS * DIM];
    bz_comp_triangle(DEGU, DIM, C, u, v, w, W, W + NPTS * DIM, pt);
    for (int c = 0; c < DIM; ++c) h[c] = pt[c];
#endif
    if (!bz_project(DIM, NEED, fr[1], h, e)) return false;
    if (act) chain(e, tm, tm);
    put_point_derivs(out, stride, idx, e);
#if NORMALS
    real cr[3], nn[3];
    bz_cross(e + 3, e + 6, cr);
#if NEED < 2
    if (!(bz_dot3(cr, cr) > fr[0] * fr[0])) {
        real h2[24];
        bz_tri_eval(DEGU, DIM, C, u, v, w, 2, T, h2);
        for (int c = 0; c < DIM; ++c) h2[c] = h[c];
        bz_project(DIM, 2, fr[1], h2, e);
    }
#endif
    bz_unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, ov, ow, fr[0], fr + 2, nn);
    put3(out, stride, 1, idx, nn);
#endif
    return true;
}

/* The mapped barycentrics of the caller's (ud, vd, wd) (double) on a reparametrised triangle
 * (triangle_patch: tri_map_param, then rounded), the offsets from the mapped values, and the map. */
void tri_sf_param(preal ud, preal vd, preal wd, __global const preal* f, real* x, preal* tm) {
#if STDFORM
    PREP(tri_sf_map)(ud, vd, wd, f[1], f[2], tm);
    x[0] = (real)tm[0];
    x[1] = (real)tm[1];
    x[2] = (real)tm[2];
    x[3] = (real)((preal)1 / (preal)3 - tm[1]);
    x[4] = (real)((preal)1 / (preal)3 - tm[2]);
#endif
}

long tri_row_start(int a, int N) { return (long)a * N - (long)a * (a - 1) / 2; }

/* count = N; upar: the N grid triples (s, r, 1/3 - s) (dpar: (s, r) in double). Work-item (p, a):
 * the grid row a, w = s[a], b = 0 .. N-1-a, in BezierView order. */
__kernel void grid(KERNEL_ARGS) {
    const int N = count;
    TASK(N);
    LOAD_PATCH(p);
    const int a = k;
    const long base = (long)p * N * (N + 1) / 2 + tri_row_start(a, N);
    for (int b = 0; b < N - a; ++b) {
        real x[5] = {upar[3 * (a + b) + 1], upar[3 * b], upar[3 * a], upar[3 * b + 2], upar[3 * a + 2]};
        preal tm[BZ_TRI_SF_MAP_N];
        if (act) tri_sf_param(dpar[2 * (a + b) + 1], dpar[2 * b], dpar[2 * a], sform + 3 * (long)p, x, tm);
        if (!tri_sample(C, A, bins, fr, x[0], x[1], x[2], x[3], x[4], act, tm, out, stride, base + b)) {
            FAIL(p);
            return;
        }
    }
}

/* count = K; upar: (u, v, w), vpar: (1/3 - v, 1/3 - w, 0) per point (dpar: (u, v, w) in double). */
__kernel void points(KERNEL_ARGS) {
    TASK(count);
    LOAD_PATCH(p);
    real x[5] = {upar[3 * k], upar[3 * k + 1], upar[3 * k + 2], vpar[3 * k], vpar[3 * k + 1]};
    preal tm[BZ_TRI_SF_MAP_N];
    if (act) tri_sf_param(dpar[3 * k], dpar[3 * k + 1], dpar[3 * k + 2], sform + 3 * (long)p, x, tm);
    if (!tri_sample(C, A, bins, fr, x[0], x[1], x[2], x[3], x[4], act, tm, out, stride, (long)p * count + k)) FAIL(p);
}
#endif /* TRI */
#endif /* METHOD != M_FORWARD */

#if METHOD == M_FORWARD
#if !PREP_FP64
#error "forward differencing needs fp64 for its start tables"
#endif
/* ---------------------------------------------------------------------------------------------
 * Forward differencing: forward_curve and tensor_forward_patch of eval_methods.cpp. Each curve
 * runs from both ends (half the drift, exact ends); its start table comes from bz_fd_start in
 * double, rounded once to float, and the steps are bz_fd_step in float. */
#define FN MAXI(DEGU, DEGV)

/* One sample of a curve run: mode 0 stores the DIM values at Q[qidx]; mode 1 projects them
 * and stores the point at output sample idx (false where the weight vanishes). */
bool fwd_emit(int mode, const real* v, __global real* Q, long qidx, real wtiny, __global OUT_T* out, long stride,
              long idx) {
    if (mode == 0) {
        for (int c = 0; c < DIM; ++c) Q[qidx + c] = v[c];
        return true;
    }
    real e[18];
    if (!bz_project(DIM, 0, wtiny, v, e)) return false;
    put3(out, stride, 0, idx, e);
    return true;
}

/* `steps` steps from the end at s = 0 of the control points P (stride ps), sample j going to
 * position first + dir * j (Q: qbase + position * qstep; output: obase + position). */
bool fwd_run(int n, const double* P, int ps, int N, int steps, int first, int dir, int mode, __global real* Q,
             long qbase, long qstep, real wtiny, __global OUT_T* out, long stride, long obase) {
    double W[(FN + 1) * DIM], Wd[(FN + 1) * DIM], tmp[3 * DIM], F[(FN + 1) * DIM], L[(FN + 1) * DIM];
    real D[(FN + 1) * DIM], v[DIM];
    bzd_fd_start(n, DIM, P, ps, N, W, Wd, tmp, F, L);
    for (int q = 0; q < (n + 1) * DIM; ++q) D[q] = (real)(F[q] + L[q]);
    for (int c = 0; c < DIM; ++c) v[c] = (real)P[c]; /* p(0) = b_0 exactly */
    if (!fwd_emit(mode, v, Q, qbase + first * qstep, wtiny, out, stride, obase + first)) return false;
    for (int j = 1; j <= steps; ++j) {
        bz_fd_step(n, DIM, D);
        const int at = first + dir * j;
        if (!fwd_emit(mode, D, Q, qbase + at * qstep, wtiny, out, stride, obase + at)) return false;
    }
    return true;
}

bool fwd_curve(int n, const double* P, int N, int mode, __global real* Q, long qbase, long qstep, real wtiny,
               __global OUT_T* out, long stride, long obase) {
    if (N == 1) {
        real v[DIM];
        for (int c = 0; c < DIM; ++c) v[c] = (real)P[c];
        return fwd_emit(mode, v, Q, qbase, wtiny, out, stride, obase);
    }
    const int nh = (N - 1) / 2; /* steps from s = 0 (`half` is a type in OpenCL C) */
    if (!fwd_run(n, P, DIM, N, nh, 0, 1, mode, Q, qbase, qstep, wtiny, out, stride, obase)) return false;
    double rev[(FN + 1) * DIM];
    for (int i = 0; i <= n; ++i)
        for (int c = 0; c < DIM; ++c) rev[i * DIM + c] = P[(n - i) * DIM + c];
    return fwd_run(n, rev, DIM, N, N - 2 - nh, N - 1, -1, mode, Q, qbase, qstep, wtiny, out, stride, obase);
}

#if !TRI
/* Work-item (p, b): control column b (as given, double) in u into Q[p][i][b][.], i < N. */
__kernel void fwd_cols(__global const double* src, __global real* Q, const int count, const int npatch) {
    const int N = count;
    TASK(DEGV + 1);
    const int b = k;
    double col[(DEGU + 1) * DIM];
    for (int a = 0; a <= DEGU; ++a)
        for (int c = 0; c < DIM; ++c) col[a * DIM + c] = src[((long)p * NPTS + a * (DEGV + 1) + b) * DIM + c];
    fwd_curve(DEGU, col, N, 0, Q, ((long)p * N * (DEGV + 1) + b) * DIM, (DEGV + 1) * DIM, 0.0f, 0, 0, 0);
}

/* Work-item (p, i): grid row i, the float values Q[p][i][.] (widened to double) in v. */
__kernel void fwd_rows(__global real* Q, __global const real* frames, const int count, const long stride,
                       __global OUT_T* out, __global int* bad, const int p_base, const int npatch) {
    const int N = count;
    TASK(N);
    const int i = k;
    double row[(DEGV + 1) * DIM];
    for (int q = 0; q < (DEGV + 1) * DIM; ++q) row[q] = (double)Q[((long)p * N + i) * (DEGV + 1) * DIM + q];
    if (!fwd_curve(DEGV, row, N, 1, Q, 0, 0, frames[(long)p * FRAME + 1], out, stride, ((long)p * N + i) * N))
        FAIL(p);
}
#else /* TRI */
double dgrid_s(int j, int N) { return N > 1 ? (double)j / (double)(N - 1) : 0.0; }
double dgrid_r(int j, int N) { return N > 1 ? (double)(N - 1 - j) / (double)(N - 1) : 1.0; }

/* Work-item (p, a): grid row a of a triangle (w = a/(N-1), N - a points), the degree-d curve from
 * (1-w, 0, w) to (0, 1-w, w) whose control points are the blossoms b[A^(d-j), B^j] in double
 * (triangle_row_curve), stepped by fwd_curve -- triangle_forward_patch of eval_methods.cpp. */
__kernel void fwd_tri(__global const double* src, __global const real* frames, const int count, const long stride,
                      __global OUT_T* out, __global int* bad, const int p_base, const int npatch) {
    const int N = count;
    TASK(N);
    const int a = k;
    double Cd[NPTS * DIM], W[NPTS * DIM], Q[(DEGU + 1) * DIM];
    for (int q = 0; q < NPTS * DIM; ++q) Cd[q] = src[(long)p * NPTS * DIM + q];
    const double wv = dgrid_s(a, N), rv = dgrid_r(a, N);
    const double A[3] = {rv, 0.0, wv}, B[3] = {0.0, rv, wv};
    for (int j = 0; j <= DEGU; ++j) bzd_tri_blossom(DEGU, DIM, Cd, A, B, j, W, Q + j * DIM);
    const long base = (long)p * N * (N + 1) / 2 + ((long)a * N - (long)a * (a - 1) / 2);
    if (!fwd_curve(DEGU, Q, N - a, 1, 0, 0, 0, frames[(long)p * FRAME + 1], out, stride, base)) FAIL(p);
}
#endif /* TRI */
#endif /* METHOD == M_FORWARD */
