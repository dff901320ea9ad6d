/* eval_methods.cl -- the evaluation methods other than float64 Bernstein, in float32 working
 * precision, for tensor-product patches: the OpenCL twin of cpp/src/eval_methods.cpp (its
 * rows_at / cols_at / tensor_patch), with the same parameters, set-up and operation order, so
 * that both backends give the same bits. All math comes from eval_methods.h and
 * bezier_math.h; this file only arranges it per work-item.
 *
 * FP_CONTRACT OFF, and the host never passes -cl-fast-relaxed-math or -cl-mad-enable: the
 * compensated method's error-free transforms are exact only with separately rounded operations.
 *
 * Specialised at build time (-D):
 *   METHOD            1 bernstein, 2 decasteljau, 3 horner, 4 vs, 5 compensated, 6 forward
 *   PREP_FP64         1: the per-patch set-up (frame, power basis, forward differencing's start
 *                     tables) in double, as the CPU core does it; 0: in float (devices without
 *                     fp64; forward differencing then is not built)
 *   OUT_T             float or double, the type of the outputs
 *   DEGU, DEGV, DIM   degree (m, n); 3, or 4 for homogeneous (x*w, y*w, z*w, w) control points
 *   DERIVS, NORMALS   derivative outputs (0, 1, 2) and whether normals are written
 *
 * Parameters come from the host as triples (s, r, o) per grid index or per point, in float:
 * s and r = 1 - s as the CPU core rounds them, and o = 0.5 - s (rounded from double), the
 * normal rule's offset. Outputs: slots as in evaluate.cl (points, normals, du, dv, duu, duv,
 * dvv; only those asked for), slot q at q * stride, indexed [patch][sample][xyz].
 *
 * Kernels:
 *   prepare   per patch: float control points, the degeneracy frame, Horner's power bases
 *   grid      tensor grid line v = v_j per work-item (stage 1 once, stage 2 per sample)  width N
 *   points    one (u, v) point per work-item                                           width K
 *   fwd_cols  forward differencing (METHOD 6, grids, points only): control column b in u  width n+1
 *   fwd_rows  ... then grid row i in v from those values                                   width N
 */
#pragma OPENCL FP_CONTRACT OFF

#define M_BERNSTEIN 1
#define M_DECASTELJAU 2
#define M_HORNER 3
#define M_VS 4
#define M_COMPENSATED 5
#define M_FORWARD 6

#if PREP_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
/* the set-up in double: bezcore::f64 on the CPU */
#define BZ_REAL double
#define BZ_NS(name) bzd_##name
#include "bezier_math.h"
#include "eval_methods.h"
#undef BZ_NS
#undef BZ_REAL
typedef double preal;
#define PREP(name) bzd_##name
#endif

/* the working precision: bezcore::f32 on the CPU */
#define BZ_REAL float
#define BZ_NS(name) bz_##name
#include "bezier_math.h"
#include "eval_methods.h"
typedef float real;
#if !PREP_FP64
typedef float preal;
#define PREP(name) bz_##name
#endif

#define NPTS ((DEGU + 1) * (DEGV + 1))
#define NEED (DERIVS > NORMALS ? DERIVS : NORMALS) /* derivative order computed */
#define FRAME 5                                    /* reals per patch frame: tiny, wtiny, fallback */
#define MAXI(a, b) ((a) > (b) ? (a) : (b))
#define BIG ((MAXI(DEGU, DEGV) + 1) * DIM)
#define RB ((DEGU + 1) * DIM)          /* one stage-1 block */
#define RSIZE (5 * RB)                 /* R0, R1, R2 (values, v-derivatives), RH, RL (compensated) */
#define S2SIZE (2 * BIG + 3 * DIM + 8) /* W, D, t of rows_at / cols_at */
#if METHOD == M_HORNER
#define ASIZE (4 * NPTS * DIM) /* power bases about (u, v) = (0|1, 0|1): set fu*2 + fv */
#else
#define ASIZE 1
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
    PREP(patch_frame)(NPTS, DIM, C, 0, DEGU * (DEGV + 1), DEGV, NPTS - 1, f);
    for (int k = 0; k < FRAME; ++k) frames[(long)p * FRAME + k] = (real)f[k];
#if METHOD == M_HORNER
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
/* ---------------------------------------------------------------------------------------------
 * Stage 1 (the rows in v at one v) and stage 2 (the row results in u): eval_methods.cpp's
 * rows_at / cols_at for METHOD. */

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
    const int fv = sv >= 0.5f ? 1 : 0;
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
    const int fu = su >= 0.5f ? 1 : 0;
    bz_horner_curve(DEGU, DIM, R + fu * RB, DIM, fu ? ru : su, h);
#elif METHOD == M_VS
    bz_vs_curve(DEGU, DIM, R, DIM, binu, su, ru, 1, h);
#endif
}

/* ---------------------------------------------------------------------------------------------
 * One sample: project, normal (the limit normal from second derivatives at degenerate points),
 * store -- tensor_patch's tail. Returns false where the weight vanishes. */

bool finish(const real* C, const real* A, const real* binu, const real* binv, const real* fr, const real* pu,
            const real* pv, const real* h, real* S2, __global OUT_T* out, long stride, long idx) {
    real e[18], nn[3];
    for (int q = 0; q < 18; ++q) e[q] = 0.0f;
    if (!bz_project(DIM, NEED, fr[1], h, e)) return false;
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
#if NORMALS
#if NEED < 2
    real cr[3];
    bz_cross(e + 3, e + 6, cr);
    if (!(bz_dot3(cr, cr) > fr[0] * fr[0])) {
        /* degenerate point: the limit normal needs second derivatives */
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

#define KERNEL_ARGS                                                                                 \
    __global const real *ctrl, __global const real *frames, __global const real *power,             \
        __global const real *binom, __global const real *upar, __global const real *vpar,           \
        const int count, const long stride, __global OUT_T *out, __global int *bad, const int p_base, \
        const int npatch

/* Copies patch p (float control points, frame, power bases) and the binomials into private memory. */
#define LOAD_PATCH(p)                                                                               \
    real C[NPTS * DIM], A[ASIZE], binu[DEGU + 1], binv[DEGV + 1], fr[FRAME], S2[S2SIZE], R[RSIZE];  \
    for (int i_ = 0; i_ < NPTS * DIM; ++i_) C[i_] = ctrl[(long)(p) * NPTS * DIM + i_];              \
    for (int i_ = 0; i_ < FRAME; ++i_) fr[i_] = frames[(long)(p) * FRAME + i_];                     \
    if (METHOD == M_HORNER)                                                                         \
        for (int i_ = 0; i_ < ASIZE; ++i_) A[i_] = power[(long)(p) * ASIZE + i_];                   \
    for (int i_ = 0; i_ <= DEGU; ++i_) binu[i_] = binom[i_];                                        \
    for (int i_ = 0; i_ <= DEGV; ++i_) binv[i_] = binom[DEGU + 1 + i_]

/* count = N; upar = vpar = the N grid triples. Work-item (p, j): the grid line v = v_j. */
__kernel void grid(KERNEL_ARGS) {
    const int N = count;
    TASK(N);
    LOAD_PATCH(p);
    const int j = k;
    const real pv[3] = {vpar[3 * j], vpar[3 * j + 1], vpar[3 * j + 2]};
    rows_at(C, A, binv, pv[0], pv[1], NEED, S2, R);
    for (int i = 0; i < N; ++i) {
        const real pu[3] = {upar[3 * i], upar[3 * i + 1], upar[3 * i + 2]};
        real h[24];
        cols_at(R, binu, pu[0], pu[1], NEED, S2, h);
        if (!finish(C, A, binu, binv, fr, pu, pv, h, S2, out, stride, (long)p * N * N + (long)i * N + j)) {
            FAIL(p);
            return;
        }
    }
}

/* count = K; upar, vpar: the K triples of u and of v. Work-item (p, k): point k. */
__kernel void points(KERNEL_ARGS) {
    TASK(count);
    LOAD_PATCH(p);
    const real pu[3] = {upar[3 * k], upar[3 * k + 1], upar[3 * k + 2]};
    const real pv[3] = {vpar[3 * k], vpar[3 * k + 1], vpar[3 * k + 2]};
    real h[24];
    rows_at(C, A, binv, pv[0], pv[1], NEED, S2, R);
    cols_at(R, binu, pu[0], pu[1], NEED, S2, h);
    if (!finish(C, A, binu, binv, fr, pu, pv, h, S2, out, stride, (long)p * count + k)) FAIL(p);
}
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
#endif /* METHOD == M_FORWARD */
