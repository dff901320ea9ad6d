/* evaluate.cl -- points, derivatives and normals of Bezier patches: the OpenCL twin of the CPU's
 * cpp/src/eval_kernels.inl, with the same sampling, normal rules and operation order, so that in
 * double precision both backends give the same bits. All math comes from bezier_math.h; this
 * file only arranges it per work-item.
 *
 * Specialised at build time (-D):
 *   BZ_FP64           1: compute in double (what the CPU core does), 0: in float (devices
 *                     without fp64)
 *   OUT_T             float or double, the type of the outputs
 *   TRI               0: tensor-product patches of degree (DEGU, DEGV); 1: triangular of degree DEGU
 *   DIM               3, or 4 for homogeneous rational control points (x*w, y*w, z*w, w)
 *   DERIVS            0, 1 or 2: which derivative outputs are written
 *   NORMALS           0 or 1
 *   PN_DEGU, PN_DEGV  degree of the PN normal patches, 0 when there are none
 *   LINE              parameter points per work-item of the "row" strategy's params kernel
 *   LANES             8 for the "vector" strategy's grid_lanes kernel (see there), else undefined
 *
 * Outputs: one buffer per slot, in the order points, normals, du, dv, duu, duv, dvv (only those
 * asked for; the kernel arguments out0..out6 of the slots not asked for may be any buffer), each
 * indexed [patch][sample][xyz]. One buffer each lets the host hand its own arrays to a device
 * that shares host memory (PoCL), with no copy.
 *
 * Kernels (same arguments for all but `frames`), each over a 1-D range of at least
 * npatch * width work-items (item g: patch g / width, task g % width; the rest return), so that
 * the work-group size can stay fixed whatever the sampling:
 *   frames          per patch: the degeneracy thresholds and fallback normal (the CPU's patch_frame)
 *   grid_global     one grid sample per work-item                   width: samples per patch
 *   grid_row        tensor: the N samples of one grid line v = v_j;  width: N
 *                   triangle: one row of the BezierView grid
 *   params_global   one (u, v) / barycentric point per work-item   width: K
 *   params_row      LINE consecutive points per work-item          width: ceil(K / LINE)
 * Every work-item copies its patch into private memory, which is what bezier_math.h works on.
 * With LANES defined (the "vector" strategy, tensor patches without PN normals) there is also
 *   grid_lanes      LANES consecutive samples of one grid line u = u_i per vector, a block of
 *                   LANES lines v_j..v_j+LANES-1 per work-item    width: ceil(N / LANES)
 * With LOCAL_T and LOCAL_S defined (the "local" strategy) there are instead, besides `frames`:
 *   grid_local, params_local   de Casteljau in local memory, LOCAL_T work-items per sample and
 *                   LOCAL_S samples per work-group (see the end of this file)
 */
#pragma OPENCL FP_CONTRACT OFF
#ifdef __clang__
/* bezier_math.h asks for fully unrolled loops; where the unroller declines (some degrees) the
 * code is the same, only slower: no warning on the user's terminal */
#pragma clang diagnostic ignored "-Wpass-failed"
#endif

#if BZ_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#define BZ_REAL double
#define LIT(x) x
#else
#define BZ_REAL float
#define LIT(x) x##f
#endif
#define BZ_NS(name) bz_##name
#include "bezier_math.h"

typedef BZ_REAL real;

#if TRI
#define NPTS ((DEGU + 1) * (DEGU + 2) / 2)
#define PN_NPTS ((PN_DEGU + 1) * (PN_DEGU + 2) / 2)
#else
#define NPTS ((DEGU + 1) * (DEGV + 1))
#define PN_NPTS ((PN_DEGU + 1) * (PN_DEGV + 1))
#endif
#define NEED (DERIVS > NORMALS ? DERIVS : NORMALS) /* derivative order computed */
#define FRAME 5                                    /* reals per patch frame: tiny, wtiny, fallback */
#define MAXI(a, b) ((a) > (b) ? (a) : (b))
/* bz_tensor_scratch(m, n, dim) as a constant, for the surface and for the PN normal patch */
#define TSCRATCH(m, n, dim) (3 * ((m) + 1) + 3 * ((n) + 1) + 3 * ((m) + 1) * (dim))
#define TRI_SCRATCH MAXI(NPTS, PN_NPTS)

/* Grid parameters j/(N-1) and (N-1-j)/(N-1), each rounded once (mirror-symmetric, as on the CPU). */
real grid_s(int j, int N) { return N > 1 ? (real)j / (real)(N - 1) : (real)0; }
real grid_r(int j, int N) { return N > 1 ? (real)(N - 1 - j) / (real)(N - 1) : (real)1; }

void load(__global const real* src, int count, real* dst) {
    for (int i = 0; i < count; ++i) dst[i] = src[i];
}

/* ---------------------------------------------------------------------------------------------
 * Per-patch constants of the normal rule (bz_patch_frame, as on the CPU). */
__kernel void frames(__global const real* ctrl, const int npatch, __global real* frames) {
    const int p = get_global_id(0);
    if (p >= npatch) return;
    real C[NPTS * DIM], f[FRAME];
    load(ctrl + (long)p * NPTS * DIM, NPTS * DIM, C);
#if TRI
    bz_patch_frame(NPTS, DIM, C, 0, DEGU, NPTS - 1, NPTS - 1, f);
#else
    bz_patch_frame(NPTS, DIM, C, 0, DEGU * (DEGV + 1), DEGV, NPTS - 1, f);
#endif
    for (int k = 0; k < FRAME; ++k) frames[(long)p * FRAME + k] = f[k];
}

/* ---------------------------------------------------------------------------------------------
 * Shared tail of every sample: homogeneous -> Euclidean, normal, store. */

/* Homogeneous -> Euclidean blocks (bz_project); false where the weight vanishes. */
bool project(int need, real wtiny, const real* h, real* e) { return bz_project(DIM, need, wtiny, h, e) != 0; }

/* Whether S_u x S_v (blocks 1, 2 of e) counts as degenerate: then the normal needs S_uu, S_uv, S_vv. */
bool degenerate(const real* e, real tiny) {
    real c[3];
    bz_cross(e + 3, e + 6, c);
    return !(bz_dot3(c, c) > tiny * tiny);
}

/* The output slots of a kernel call (see the top of the file). */
typedef struct {
    __global OUT_T* slot[7];
} Outputs;

void put3(Outputs out, int slot, long idx, const real* v) {
    __global OUT_T* o = out.slot[slot] + idx * 3;
    o[0] = (OUT_T)v[0];
    o[1] = (OUT_T)v[1];
    o[2] = (OUT_T)v[2];
}

void store(Outputs out, long idx, const real* e, const real* n) {
    put3(out, 0, idx, e);
#if NORMALS
    put3(out, 1, idx, n);
#endif
#if DERIVS >= 1
    put3(out, 1 + NORMALS, idx, e + 3);
    put3(out, 2 + NORMALS, idx, e + 6);
#endif
#if DERIVS >= 2
    put3(out, 3 + NORMALS, idx, e + 9);
    put3(out, 4 + NORMALS, idx, e + 12);
    put3(out, 5 + NORMALS, idx, e + 15);
#endif
}

#if !TRI
/* ---------------------------------------------------------------------------------------------
 * Tensor-product patches. */

/* h: homogeneous blocks of bz_tensor_eval at (su, ru, sv, rv). Projects, takes the normal,
 * stores sample idx. Returns false where the weight vanishes. Cg, NCg: the patch and its PN
 * normal patch in global memory, read only by the branches that need them (every strategy
 * passes the same data, so the bits do not depend on where the caller keeps its copy). */
bool tensor_finish(__global const real* Cg, __global const real* NCg, const real* fr, real su, real ru, real sv,
                   real rv, const real* h, Outputs out, long idx) {
    real e[18], nn[3];
    if (!project(NEED, fr[1], h, e)) return false;
#if NORMALS
    bool done = false;
#if PN_DEGU
    real NC[PN_NPTS * 3], sc[TSCRATCH(PN_DEGU, PN_DEGV, 3)];
    load(NCg, PN_NPTS * 3, NC);
    bz_tensor_eval(PN_DEGU, PN_DEGV, 3, NC, su, ru, sv, rv, 0, sc, nn);
    done = bz_pn_normal(nn) != 0;
#endif
    if (!done) {
        if (NEED < 2 && degenerate(e, fr[0])) {
            /* a collapsed edge: second derivatives for the limit normal */
            real C[NPTS * DIM], sc2[TSCRATCH(DEGU, DEGV, DIM)], h2[6 * DIM];
            load(Cg, NPTS * DIM, C);
            bz_tensor_eval(DEGU, DEGV, DIM, C, su, ru, sv, rv, 2, sc2, h2);
            project(2, fr[1], h2, e);
        }
        bz_unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, LIT(0.5) - su, LIT(0.5) - sv, fr[0], fr + 2, nn);
    }
#endif
    store(out, idx, e, nn);
    return true;
}

bool tensor_sample(const real* C, __global const real* Cg, __global const real* NCg, const real* fr, real su,
                   real ru, real sv, real rv, Outputs out, long idx) {
    real sc[TSCRATCH(DEGU, DEGV, DIM)], h[6 * DIM];
    bz_tensor_eval(DEGU, DEGV, DIM, C, su, ru, sv, rv, NEED, sc, h);
    return tensor_finish(Cg, NCg, fr, su, ru, sv, rv, h, out, idx);
}
#else
/* ---------------------------------------------------------------------------------------------
 * Triangular patches. */

/* Control points of boundary curve `edge` in the CPU's canonical direction: edge 0 (w = 0) by j,
 * edge 1 (v = 0) by k, edge 2 (u = 0) by k. */
void tri_edge(const real* C, int edge, real* E) {
    for (int t = 0; t <= DEGU; ++t) {
        const int idx = edge == 0 ? bz_tri_index(t, 0, DEGU)
                      : edge == 1 ? bz_tri_index(0, t, DEGU) : bz_tri_index(DEGU - t, t, DEGU);
        for (int c = 0; c < DIM; ++c) E[t * DIM + c] = C[idx * DIM + c];
    }
}

/* h: homogeneous blocks of bz_tri_eval at barycentric (u, v, w). Projects, takes the normal,
 * stores sample idx (as tensor_finish; Cg, NCg in global memory for the rare branches). */
bool tri_finish(__global const real* Cg, __global const real* NCg, const real* fr, real u, real v, real w,
                const real* h, Outputs out, long idx) {
    real T[TRI_SCRATCH], e[18], nn[3];
    if (!project(NEED, fr[1], h, e)) return false;
#if NORMALS
    bool done = false;
#if PN_DEGU
    real NC[PN_NPTS * 3];
    load(NCg, PN_NPTS * 3, NC);
    bz_tri_eval(PN_DEGU, 3, NC, u, v, w, 0, T, nn);
    done = bz_pn_normal(nn) != 0;
#endif
    if (!done) {
        if (NEED < 2 && degenerate(e, fr[0])) {
            real C[NPTS * DIM], h2[6 * DIM];
            load(Cg, NPTS * DIM, C);
            bz_tri_eval(DEGU, DIM, C, u, v, w, 2, T, h2);
            for (int c = 0; c < DIM; ++c) h2[c] = h[c]; /* keep the boundary curve's point */
            project(2, fr[1], h2, e);
        }
        bz_unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, (real)1 / (real)3 - v, (real)1 / (real)3 - w,
                       fr[0], fr + 2, nn);
    }
#endif
    store(out, idx, e, nn);
    return true;
}

/* One sample at barycentric (u, v, w); on a boundary (edge >= 0) the point comes from that edge's
 * curve at (es, er), so neighbouring patches agree bit for bit. */
bool tri_sample(const real* C, __global const real* Cg, __global const real* NCg, const real* fr, real u, real v,
                real w, int edge, real es, real er, Outputs out, long idx) {
    real T[TRI_SCRATCH], h[6 * DIM];
    bz_tri_eval(DEGU, DIM, C, u, v, w, NEED, T, h);
    if (edge >= 0) {
        real E[(DEGU + 1) * DIM], cs[DEGU + 1];
        tri_edge(C, edge, E);
        bz_curve_eval(DEGU, DIM, E, DIM, es, er, cs, h);
    }
    return tri_finish(Cg, NCg, fr, u, v, w, h, out, idx);
}

/* Barycentric (u, v, w) of BezierView grid sample (a, b): row a (w = a/(N-1)) of N - a points. */
void tri_grid_bary(int a, int b, int N, real* u, real* v, real* w) {
    *u = N > 1 ? (real)(N - 1 - a - b) / (real)(N - 1) : (real)1;
    *v = grid_s(b, N);
    *w = grid_s(a, N);
}

/* BezierView grid sample (a, b): row a (w = a/(N-1)) of N - a points, b along the row. */
bool tri_grid_sample(const real* C, __global const real* Cg, __global const real* NCg, const real* fr, int a, int b,
                     int N, Outputs out, long idx) {
    real u, v, w;
    tri_grid_bary(a, b, N, &u, &v, &w);
    int edge = -1;
    real es = 0, er = 0;
    if (N > 1) {
        if (a == 0) { edge = 0; es = grid_s(b, N); er = grid_r(b, N); }
        else if (b == 0) { edge = 1; es = grid_s(a, N); er = grid_r(a, N); }
        else if (a + b == N - 1) { edge = 2; es = grid_s(a, N); er = grid_r(a, N); }
    }
    return tri_sample(C, Cg, NCg, fr, u, v, w, edge, es, er, out, idx);
}

/* First index of row a in the BezierView grid of N points per side. */
long tri_row_start(int a, int N) { return (long)a * N - (long)a * (a - 1) / 2; }

/* Row of grid sample k: the largest a with tri_row_start(a) <= k. */
int tri_row_of(long k, int N) {
    int a = (int)(((real)(2 * N + 1) - sqrt((real)(2 * N + 1) * (real)(2 * N + 1) - (real)8 * (real)k)) / 2);
    a = a < 0 ? 0 : (a >= N ? N - 1 : a);
    while (a > 0 && tri_row_start(a, N) > k) --a;
    while (a + 1 < N && tri_row_start(a + 1, N) <= k) ++a;
    return a;
}
#endif

/* ---------------------------------------------------------------------------------------------
 * Kernels. */

#define KERNEL_ARGS                                                                                 \
    __global const real *ctrl, __global const real *nctrl, __global const real *frames,             \
        __global const real *params, const int count, __global OUT_T *out0, __global OUT_T *out1,   \
        __global OUT_T *out2, __global OUT_T *out3, __global OUT_T *out4, __global OUT_T *out5,         \
        __global OUT_T *out6, __global int *bad, const int p_base, const int npatch

/* The kernel's output slots as one value, for the functions above. */
#define OUTPUTS const Outputs out = {{out0, out1, out2, out3, out4, out5, out6}}

/* Patch p: its control points Cg and PN normal patch NCg in global memory; C, fr: its control
 * points and frame copied into private memory. */
#define PATCH_PTRS(p)                                                                               \
    __global const real* Cg = ctrl + (long)(p) * NPTS * DIM;                                        \
    __global const real* NCg = PN_DEGU ? nctrl + (long)(p) * PN_NPTS * 3 : nctrl
#define LOAD_PATCH(p)                                                                               \
    PATCH_PTRS(p);                                                                                  \
    real C[NPTS * DIM], fr[FRAME];                                                                  \
    load(Cg, NPTS * DIM, C);                                                                        \
    load(frames + (long)(p) * FRAME, FRAME, fr)

#define FAIL(p) atomic_min(bad, p_base + (p))

/* This work-item's patch p and task k (sample, line or block) of `width` per patch. */
#define TASK(width)                                                                                 \
    const long g_ = get_global_id(0), w_ = (width);                                                 \
    if (g_ >= w_ * npatch) return;                                                                  \
    const int p = (int)(g_ / w_), k = (int)(g_ - (long)p * w_)

/* count = N: samples N x N (tensor) or N (N + 1) / 2 (triangle). */
__kernel void grid_global(KERNEL_ARGS) {
    OUTPUTS;
    const int N = count;
#if TRI
    const long S = (long)N * (N + 1) / 2;
#else
    const long S = (long)N * N;
#endif
    TASK(S);
    LOAD_PATCH(p);
#if TRI
    const int a = tri_row_of(k, N), b = (int)(k - tri_row_start(a, N));
    if (!tri_grid_sample(C, Cg, NCg, fr, a, b, N, out, (long)p * S + k)) FAIL(p);
#else
    const int i = k / N, j = k % N;
    if (!tensor_sample(C, Cg, NCg, fr, grid_s(i, N), grid_r(i, N), grid_s(j, N), grid_r(j, N), out, p * S + k))
        FAIL(p);
#endif
}

__kernel void grid_row(KERNEL_ARGS) {
    OUTPUTS;
    const int N = count;
    TASK(N);
    LOAD_PATCH(p);
#if TRI
    const long S = (long)N * (N + 1) / 2;
    const int a = k;
    for (int b = 0; b < N - a; ++b)
        if (!tri_grid_sample(C, Cg, NCg, fr, a, b, N, out, (long)p * S + tri_row_start(a, N) + b)) {
            FAIL(p);
            return;
        }
#else
    /* Grid line v = v_j: bz_tensor_eval's first stage (the rows of the net contracted with the v
     * basis) is done once for the line, its second stage per sample. Same bz_bernstein and
     * bz_sym_dot calls in the same order as bz_tensor_eval, so the bits are those of tensor_sample. */
    const int j = k;
    const real sv = grid_s(j, N), rv = grid_r(j, N);
    real B0[MAXI(DEGU, DEGV) + 1], B1[MAXI(DEGU, DEGV) + 1], B2[MAXI(DEGU, DEGV) + 1];
    real R0[(DEGU + 1) * DIM], R1[(DEGU + 1) * DIM], R2[(DEGU + 1) * DIM];
    bz_bernstein(DEGV, sv, rv, NEED, B0, B1, B2);
    for (int a = 0; a <= DEGU; ++a)
        for (int c = 0; c < DIM; ++c) {
            const real* row = C + a * (DEGV + 1) * DIM + c;
            R0[a * DIM + c] = bz_sym_dot(DEGV, row, DIM, B0, 1);
            if (NEED >= 1) R1[a * DIM + c] = bz_sym_dot(DEGV, row, DIM, B1, 1);
            if (NEED >= 2) R2[a * DIM + c] = bz_sym_dot(DEGV, row, DIM, B2, 1);
        }
    for (int i = 0; i < N; ++i) {
        const real su = grid_s(i, N), ru = grid_r(i, N);
        real h[6 * DIM];
        bz_bernstein(DEGU, su, ru, NEED, B0, B1, B2);
        for (int c = 0; c < DIM; ++c) {
            h[c] = bz_sym_dot(DEGU, R0 + c, DIM, B0, 1);
            if (NEED >= 1) {
                h[DIM + c] = bz_sym_dot(DEGU, R0 + c, DIM, B1, 1);
                h[2 * DIM + c] = bz_sym_dot(DEGU, R1 + c, DIM, B0, 1);
            }
            if (NEED >= 2) {
                h[3 * DIM + c] = bz_sym_dot(DEGU, R0 + c, DIM, B2, 1);
                h[4 * DIM + c] = bz_sym_dot(DEGU, R1 + c, DIM, B1, 1);
                h[5 * DIM + c] = bz_sym_dot(DEGU, R2 + c, DIM, B0, 1);
            }
        }
        if (!tensor_finish(Cg, NCg, fr, su, ru, sv, rv, h, out, (long)p * N * N + (long)i * N + j)) {
            FAIL(p);
            return;
        }
    }
#endif
}

/* One parameter point k of patch p; count = K. Tensor: (u, v) with r = 1 - s; triangle: (u, v, w). */
bool params_sample(const real* C, __global const real* Cg, __global const real* NCg, const real* fr,
                   __global const real* params, int k, int p, int K, Outputs out) {
    const long idx = (long)p * K + k;
#if TRI
    return tri_sample(C, Cg, NCg, fr, params[3 * k], params[3 * k + 1], params[3 * k + 2], -1, 0, 0, out, idx);
#else
    const real u = params[2 * k], v = params[2 * k + 1];
    return tensor_sample(C, Cg, NCg, fr, u, (real)1 - u, v, (real)1 - v, out, idx);
#endif
}

__kernel void params_global(KERNEL_ARGS) {
    OUTPUTS;
    TASK(count);
    LOAD_PATCH(p);
    if (!params_sample(C, Cg, NCg, fr, params, k, p, count, out)) FAIL(p);
}

__kernel void params_row(KERNEL_ARGS) {
    OUTPUTS;
    TASK((count + LINE - 1) / LINE);
    LOAD_PATCH(p);
    for (int q = k * LINE; q < (k + 1) * LINE && q < count; ++q)
        if (!params_sample(C, Cg, NCg, fr, params, q, p, count, out)) {
            FAIL(p);
            return;
        }
}

#if defined(LANES) && !TRI && !PN_DEGU
/* ---------------------------------------------------------------------------------------------
 * The "vector" strategy: bezier_math.h again, on OpenCL vectors of LANES reals, one sample per
 * lane. Each work-item takes the block of grid lines v_j0..v_j0+LANES-1 of one patch: the rows of
 * the net are contracted with the block's v bases once (stage 1 of bz_tensor_eval, a lane per
 * line), then every u_i is one stage 2 for all lanes. Lane by lane these are the scalar
 * operations of tensor_sample, so the bits are those of the other strategies; the explicit
 * vectors are what makes PoCL use SIMD (it does not vectorise the other kernels across
 * work-items). Lanes that need a branch (a weight at or below wtiny, a degenerate normal) are
 * redone by tensor_sample, which overwrites the block's store. */
#if LANES != 8
#error "grid_lanes is written for LANES == 8"
#endif
#define VEC_(t, n) t##n
#define VEC(t, n) VEC_(t, n)
typedef VEC(BZ_REAL, LANES) realv;
typedef VEC(OUT_T, LANES) outv;
typedef VEC(OUT_T, 16) outv16;
/* outv at any 4- or 8-byte aligned address: the 24 values of a block start anywhere */
typedef OUT_T outv_unaligned __attribute__((ext_vector_type(LANES), aligned(sizeof(OUT_T))));

/* Square root lane by lane with the scalar builtin of the working precision: inlined (PoCL's
 * vector sqrt is a call, and every call spills the vector registers), correctly rounded as the
 * scalar sqrt. */
#if BZ_FP64
#define BZ_LANE_SQRT __builtin_sqrt
#else
#define BZ_LANE_SQRT __builtin_sqrtf
#endif
realv sqrt_lanes(realv x) {
    realv r;
#pragma unroll
    for (int l = 0; l < LANES; ++l) r[l] = BZ_LANE_SQRT(x[l]);
    return r;
}

#undef BZ_REAL
#undef BZ_NS
#undef BZ_SQRT
#define BZ_LANES LANES
#define BZ_REAL realv
#define BZ_NS(name) bzv_##name
#define BZ_SQRT sqrt_lanes
#include "bezier_math.h"
#undef BZ_REAL
#define BZ_REAL real

#if BZ_FP64
typedef VEC(long, LANES) maskv; /* what comparing two realv gives */
#else
typedef VEC(int, LANES) maskv;
#endif

/* Whether any lane of a comparison result is set (OpenCL's any() is a call in PoCL). */
bool any_lane(maskv m) {
    long acc = 0;
#pragma unroll
    for (int l = 0; l < LANES; ++l) acc |= (long)m[l];
    return acc != 0;
}

/* Output slot `slot` of `lanes` consecutive samples from idx: x, y, z of every lane, interleaved. */
void put3_lanes(Outputs out, int slot, long idx, const realv* v, int lanes) {
    __global OUT_T* o = out.slot[slot] + idx * 3;
    const outv x = __builtin_convertvector(v[0], outv), y = __builtin_convertvector(v[1], outv),
               z = __builtin_convertvector(v[2], outv);
    if (lanes == LANES) {
        const outv16 xy = __builtin_shufflevector(x, y, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        const outv16 zz = __builtin_shufflevector(z, z, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
        __global outv_unaligned* d = (__global outv_unaligned*)o;
        d[0] = __builtin_shufflevector(xy, zz, 0, 8, 16, 1, 9, 17, 2, 10);
        d[1] = __builtin_shufflevector(xy, zz, 18, 3, 11, 19, 4, 12, 20, 5);
        d[2] = __builtin_shufflevector(xy, zz, 13, 21, 6, 14, 22, 7, 15, 23);
        return;
    }
    for (int l = 0; l < lanes; ++l) {
        o[3 * l] = x[l];
        o[3 * l + 1] = y[l];
        o[3 * l + 2] = z[l];
    }
}

/* store() for a block of lanes. */
void store_lanes(Outputs out, long idx, const realv* e, const realv* n, int lanes) {
    put3_lanes(out, 0, idx, e, lanes);
#if NORMALS
    put3_lanes(out, 1, idx, n, lanes);
#endif
#if DERIVS >= 1
    put3_lanes(out, 1 + NORMALS, idx, e + 3, lanes);
    put3_lanes(out, 2 + NORMALS, idx, e + 6, lanes);
#endif
#if DERIVS >= 2
    put3_lanes(out, 3 + NORMALS, idx, e + 9, lanes);
    put3_lanes(out, 4 + NORMALS, idx, e + 12, lanes);
    put3_lanes(out, 5 + NORMALS, idx, e + 15, lanes);
#endif
}

__kernel void grid_lanes(KERNEL_ARGS) {
    OUTPUTS;
    const int N = count;
    TASK((N + LANES - 1) / LANES);
    LOAD_PATCH(p);
    const int j0 = k * LANES, lanes = min(LANES, N - j0);
    realv Pv[NPTS * DIM], sv, rv;
    for (int q = 0; q < NPTS * DIM; ++q) Pv[q] = (realv)(C[q]);
#pragma unroll
    for (int l = 0; l < LANES; ++l) { /* lanes past the grid repeat its last line */
        const int j = min(j0 + l, N - 1);
        sv[l] = grid_s(j, N);
        rv[l] = grid_r(j, N);
    }
    realv B0[MAXI(DEGU, DEGV) + 1], B1[MAXI(DEGU, DEGV) + 1], B2[MAXI(DEGU, DEGV) + 1];
    realv R0[(DEGU + 1) * DIM], R1[(DEGU + 1) * DIM], R2[(DEGU + 1) * DIM];
    bzv_bernstein(DEGV, sv, rv, NEED, B0, B1, B2);
    bzv_bern_tensor_rows(DEGU, DEGV, DIM, Pv, B0, B1, B2, NEED, R0, R1, R2);
    for (int i = 0; i < N; ++i) {
        const real su = grid_s(i, N), ru = grid_r(i, N);
        realv h[6 * DIM], e[18], nn[3];
        bzv_bernstein(DEGU, (realv)(su), (realv)(ru), NEED, B0, B1, B2);
        bzv_bern_tensor_cols(DEGU, DIM, R0, R1, R2, B0, B1, B2, NEED, h);
        bool redo = false;
#if DIM == 4
        const realv w = h[3];
        redo = any_lane(!((w < (real)0 ? -w : w) > fr[1])); /* bz_project's test */
        bzv_rational_derivs(NEED, h, h + 4, h + 8, h + 12, h + 16, h + 20, e, e + 3, e + 6, e + 9, e + 12, e + 15);
#else
#pragma unroll
        for (int q = 0; q < 3 * (NEED >= 2 ? 6 : (NEED >= 1 ? 3 : 1)); ++q) e[q] = h[q];
#endif
#if NORMALS
        bzv_cross(e + 3, e + 6, nn);
        const realv len2 = bzv_dot3(nn, nn);
        redo = redo || any_lane(!(len2 > fr[0] * fr[0])); /* bz_unit_normal's test */
        bzv_normalize(nn, len2);
#endif
        const long idx = ((long)p * N + i) * N + j0;
        store_lanes(out, idx, e, nn, lanes);
        if (redo)
            for (int l = 0; l < lanes; ++l)
                if (!tensor_sample(C, Cg, NCg, fr, su, ru, grid_s(j0 + l, N), grid_r(j0 + l, N), out, idx + l))
                    FAIL(p);
    }
}
#endif

#ifdef LOCAL_T
/* ---------------------------------------------------------------------------------------------
 * The "local" strategy: de Casteljau in local memory, LOCAL_T work-items per sample (the seed
 * blog's variant: 9 for a bicubic, one per point of the first level), LOCAL_S samples per
 * work-group. Each sample's slot of local memory gets its own patch's net (the samples of one
 * work-group may belong to different patches: each slot computes its patch from its own global
 * sample index), then every level is one pass over the level's points by the slot's items and a
 * barrier; every item reaches every barrier, also those past the end of the range. The levels
 * stop at the net of degree min(deg, NEED) per direction, which one item evaluates with
 * bz_tensor_eval / bz_tri_eval: that net is the blossom b[x^(m-k), . ^k], so its derivatives,
 * times m/k and m(m-1)/(k(k-1)), are the patch's. Results are within rounding of the other
 * strategies, not bit-identical (different operation order). */
#define LBUF (NPTS * DIM) /* reals per net in local memory */

#if TRI
#define LK (DEGU < NEED ? DEGU : NEED)
#define LSTEPS (DEGU - LK)
#else
#define LKU (DEGU < NEED ? DEGU : NEED)
#define LKV (DEGV < NEED ? DEGV : NEED)
#define LSTEPS MAXI(DEGU - LKU, DEGV - LKV)
#endif

/* Scale of a derivative of the kept net of degree k to the patch's of degree m (order 1 or 2). */
real dc_scale(int m, int k, int order) {
    if (order == 1) return k > 0 ? (real)m / (real)k : (real)1;
    return k > 1 ? (real)(m * (m - 1)) / (real)(k * (k - 1)) : (real)1;
}

#if !TRI
/* One level of slot item t: (a, b) points -> (a - du, b - dv), bilinear (v first, then u) or linear. */
void dc_level(__local const real* src, __local real* dst, int a, int b, int du, int dv, real su, real ru, real sv,
              real rv, int t) {
    const int na = a - du, nb = b - dv;
    for (int q = t; q < na * nb; q += LOCAL_T) {
        const int i = q / nb, j = q - i * nb;
        __local const real* x = src + (i * b + j) * DIM;
        for (int c = 0; c < DIM; ++c) {
            real y0 = dv ? bz_lerp(x[c], x[DIM + c], sv, rv) : x[c];
            if (du) {
                const real y1 = dv ? bz_lerp(x[b * DIM + c], x[(b + 1) * DIM + c], sv, rv) : x[b * DIM + c];
                y0 = bz_lerp(y0, y1, su, ru);
            }
            dst[q * DIM + c] = y0;
        }
    }
}
#else
/* One level of slot item t: degree e -> e - 1. */
void dc_level(__local const real* src, __local real* dst, int e, real u, real v, real w, int t) {
    const int count = e * (e + 1) / 2;
    for (int q = t; q < count; q += LOCAL_T) {
        int k = 0, j = q;
        while (j >= e - k) { j -= e - k; ++k; } /* row k of degree e - 1 has e - k points */
        __local const real* x0 = src + bz_tri_index(j, k, e) * DIM;
        __local const real* x1 = src + bz_tri_index(j + 1, k, e) * DIM;
        __local const real* x2 = src + bz_tri_index(j, k + 1, e) * DIM;
        for (int c = 0; c < DIM; ++c)
            dst[bz_tri_index(j, k, e - 1) * DIM + c] = bz_tri_lerp(x0[c], x1[c], x2[c], u, v, w);
    }
}
#endif

/* The body of both local kernels for this item's slot; A, B: the slot's two nets. */
void local_sample(__global const real* ctrl, __global const real* nctrl, __global const real* frames,
                  __global const real* params, const int count, Outputs out,
                  __global int* bad, const int p_base, const int npatch, int is_grid, __local real* A,
                  __local real* B) {
    const int t = (int)(get_local_id(0) % LOCAL_T);
    const long gs = (long)get_group_id(0) * LOCAL_S + (long)(get_local_id(0) / LOCAL_T);
#if TRI
    const long S = is_grid ? (long)count * (count + 1) / 2 : count;
#else
    const long S = is_grid ? (long)count * count : count;
#endif
    const bool valid = gs < S * npatch;
    const int p = valid ? (int)(gs / S) : 0;
    const long k = valid ? gs - (long)p * S : 0;
    PATCH_PTRS(p);
    for (int q = t; q < LBUF; q += LOCAL_T) A[q] = Cg[q];
    barrier(CLK_LOCAL_MEM_FENCE);
    __local real* src = A;
    __local real* dst = B;
#if TRI
    real u, v, w;
    if (!is_grid) {
        u = params[3 * k]; v = params[3 * k + 1]; w = params[3 * k + 2];
    } else {
        const int a = tri_row_of(k, count);
        tri_grid_bary(a, (int)(k - tri_row_start(a, count)), count, &u, &v, &w);
    }
    for (int e = DEGU; e > LK; --e) {
        dc_level(src, dst, e, u, v, w, t);
        barrier(CLK_LOCAL_MEM_FENCE);
        __local real* tmp = src; src = dst; dst = tmp;
    }
    if (t != 0 || !valid) return;
    real Q[(LK + 1) * (LK + 2) / 2 * DIM], T[(LK + 1) * (LK + 2) / 2], h[6 * DIM], fr[FRAME];
    for (int q = 0; q < (LK + 1) * (LK + 2) / 2 * DIM; ++q) Q[q] = src[q];
    bz_tri_eval(LK, DIM, Q, u, v, w, NEED, T, h);
    for (int q = DIM; q < (NEED >= 2 ? 6 : (NEED >= 1 ? 3 : 1)) * DIM; ++q)
        h[q] = h[q] * dc_scale(DEGU, LK, q < 3 * DIM ? 1 : 2);
    load(frames + (long)p * FRAME, FRAME, fr);
    if (!tri_finish(Cg, NCg, fr, u, v, w, h, out, (long)p * S + k)) FAIL(p);
#else
    real su, ru, sv, rv;
    if (is_grid) {
        const int i = (int)(k / count), j = (int)(k % count);
        su = grid_s(i, count); ru = grid_r(i, count); sv = grid_s(j, count); rv = grid_r(j, count);
    } else {
        su = params[2 * k]; ru = (real)1 - su; sv = params[2 * k + 1]; rv = (real)1 - sv;
    }
    int a = DEGU + 1, b = DEGV + 1;
    for (int step = 0; step < LSTEPS; ++step) {
        const int du = a > LKU + 1, dv = b > LKV + 1;
        dc_level(src, dst, a, b, du, dv, su, ru, sv, rv, t);
        barrier(CLK_LOCAL_MEM_FENCE);
        a -= du; b -= dv;
        __local real* tmp = src; src = dst; dst = tmp;
    }
    if (t != 0 || !valid) return;
    real Q[(LKU + 1) * (LKV + 1) * DIM], sc[TSCRATCH(LKU, LKV, DIM)], h[6 * DIM], fr[FRAME];
    for (int q = 0; q < (LKU + 1) * (LKV + 1) * DIM; ++q) Q[q] = src[q];
    bz_tensor_eval(LKU, LKV, DIM, Q, su, ru, sv, rv, NEED, sc, h);
    const real scale[6] = {(real)1, dc_scale(DEGU, LKU, 1), dc_scale(DEGV, LKV, 1), dc_scale(DEGU, LKU, 2),
                           dc_scale(DEGU, LKU, 1) * dc_scale(DEGV, LKV, 1), dc_scale(DEGV, LKV, 2)};
    for (int q = DIM; q < (NEED >= 2 ? 6 : (NEED >= 1 ? 3 : 1)) * DIM; ++q) h[q] = h[q] * scale[q / DIM];
    load(frames + (long)p * FRAME, FRAME, fr);
    if (!tensor_finish(Cg, NCg, fr, su, ru, sv, rv, h, out, (long)p * S + k)) FAIL(p);
#endif
}

/* count = N (grid) or K (parameter points); range: LOCAL_T items per sample, whole work-groups
 * of LOCAL_S * LOCAL_T items. */
__kernel __attribute__((reqd_work_group_size(LOCAL_S * LOCAL_T, 1, 1))) void grid_local(KERNEL_ARGS) {
    OUTPUTS;
    __local real A[LOCAL_S][LBUF], B[LOCAL_S][LBUF];
    const int slot = (int)(get_local_id(0) / LOCAL_T);
    local_sample(ctrl, nctrl, frames, params, count, out, bad, p_base, npatch, 1, A[slot], B[slot]);
}

__kernel __attribute__((reqd_work_group_size(LOCAL_S * LOCAL_T, 1, 1))) void params_local(KERNEL_ARGS) {
    OUTPUTS;
    __local real A[LOCAL_S][LBUF], B[LOCAL_S][LBUF];
    const int slot = (int)(get_local_id(0) / LOCAL_T);
    local_sample(ctrl, nctrl, frames, params, count, out, bad, p_base, npatch, 0, A[slot], B[slot]);
}
#endif
