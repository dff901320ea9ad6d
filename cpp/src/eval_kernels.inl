// Evaluation kernels, compiled once per instruction set: eval_isa_<name>.cpp defines
// BEZCORE_ISA_NS and includes this file under its own compiler flags. All math comes from
// kernels/bezier_math.h, instantiated here for doubles (f64) and for eight doubles side by side
// (f64x8); this file only arranges it for SIMD lanes and writes the results: tensor grids,
// tensor patches at given (u, v), triangular patches. Every lane performs the scalar operation
// sequence, so results are identical across instruction sets and with OpenCL.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <new>
#include <type_traits>
#include <vector>

#include "bezcore/limits.hpp"
#include "eval_plan.hpp"

namespace bezcore {
namespace BEZCORE_ISA_NS {
namespace {

// This instruction set's own copy of the shared math, with internal linkage. The inline
// functions of bezcore::f64 (bezier_math.hpp) are one copy for the whole program, the one the
// linker happens to keep: one built with this file's AVX-512 flags would then run on a CPU
// without AVX-512.
namespace f64 {
using std::sqrt;
#define BZ_REAL double
#define BZ_NS(name) name
#include "bezier_math.h"
#undef BZ_NS
#undef BZ_REAL
}  // namespace f64

// The buffers' code must have internal linkage too: std::vector<double>'s members are weak
// symbols shared with the rest of the program, and the copy the linker keeps could be this
// file's. An allocator of this namespace makes every Buffer member this file's own.
template <class T>
struct LocalAllocator {
    using value_type = T;
    LocalAllocator() = default;
    template <class U>
    LocalAllocator(const LocalAllocator<U>&) {}  // NOLINT: rebinding, as containers need
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(alignof(T))));
    }
    void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(alignof(T))); }
};
template <class T, class U>
bool operator==(const LocalAllocator<T>&, const LocalAllocator<U>&) { return true; }
template <class T, class U>
bool operator!=(const LocalAllocator<T>&, const LocalAllocator<U>&) { return false; }
template <class T>
using Buffer = std::vector<T, LocalAllocator<T>>;

constexpr int f64_scratch_max = 6 * (kMaxEvalDegree + 1) + 3 * (kMaxEvalDegree + 1) * 4;
constexpr int tri_scratch_max = (kMaxEvalDegree + 1) * (kMaxEvalDegree + 2) / 2;

// Eight points side by side: the shared math instantiated on it (as the OpenCL kernels do on
// double8) runs every operation lane by lane, so each lane gets the scalar function's bits,
// and the compiler makes the lane loops SIMD.
struct alignas(64) Lanes {
    double v[kLanes];
    Lanes() = default;
    Lanes(double x) {  // NOLINT: implicit, as the scalar constants in the shared math need
        for (int l = 0; l < kLanes; ++l) v[l] = x;
    }
};
#define BEZCORE_LANES_OP(op)                                                   \
    inline Lanes operator op(const Lanes& a, const Lanes& b) {                 \
        Lanes r;                                                               \
        for (int l = 0; l < kLanes; ++l) r.v[l] = a.v[l] op b.v[l];            \
        return r;                                                              \
    }
BEZCORE_LANES_OP(+)
BEZCORE_LANES_OP(-)
BEZCORE_LANES_OP(*)
BEZCORE_LANES_OP(/)
#undef BEZCORE_LANES_OP
inline Lanes lanes_sqrt(const Lanes& a) {
    Lanes r;
    for (int l = 0; l < kLanes; ++l) r.v[l] = std::sqrt(a.v[l]);
    return r;
}
namespace f64x8 {
#define BZ_LANES kLanes
#define BZ_REAL Lanes
#define BZ_NS(name) name
#undef BZ_SQRT
#define BZ_SQRT lanes_sqrt
#include "bezier_math.h"
#undef BZ_SQRT
#undef BZ_NS
#undef BZ_REAL
#undef BZ_LANES
}  // namespace f64x8

struct Scratch {
    Buffer<double> ctrl, nctrl, r0, r1, r2, row, tmp;
    Buffer<Lanes> lanes;  // triangles: the control points broadcast, then tri_eval's scratch
};

// f64::sym_dot applied across `cw` SIMD lanes: dst[jj] = sym_dot(n, c_jj, B_jj) where the
// coefficients c (and/or basis values B) are either one value per lane (stride 1 between
// lanes, `cs`/`bs` between terms) or shared by all lanes. Same steps, same order.
template <bool C_LANES, bool B_LANES, int NC>
inline void lanes_sym_dot(int n_rt, const double* c, long cs, const double* B, long bs, int cw, double* dst) {
    const int n = NC >= 0 ? NC : n_rt;
#pragma omp simd
    for (int jj = 0; jj < cw; ++jj) dst[jj] = 0.0;
    const int pairs = (n + 1) / 2;
    for (int i = 0; i < pairs; ++i) {
        const double* c0 = c + i * cs;
        const double* c1 = c + (n - i) * cs;
        const double* b0 = B + i * bs;
        const double* b1 = B + (n - i) * bs;
#pragma omp simd
        for (int jj = 0; jj < cw; ++jj)
            dst[jj] = f64::sym_pair(dst[jj], C_LANES ? c0[jj] : c0[0], B_LANES ? b0[jj] : b0[0],
                                    C_LANES ? c1[jj] : c1[0], B_LANES ? b1[jj] : b1[0]);
    }
    if (n % 2 == 0) {
        const double* cm = c + pairs * cs;
        const double* bm = B + pairs * bs;
#pragma omp simd
        for (int jj = 0; jj < cw; ++jj)
            dst[jj] = f64::sym_middle(dst[jj], C_LANES ? cm[jj] : cm[0], B_LANES ? bm[jj] : bm[0]);
    }
#pragma omp simd
    for (int jj = 0; jj < cw; ++jj) dst[jj] = f64::sym_finish(dst[jj]);
}

void load_ctrl(const void* base, Real type, long offset, long count, double* out) {
    if (type == Real::F64) {
        std::memcpy(out, static_cast<const double*>(base) + offset, sizeof(double) * count);
    } else {
        const float* f = static_cast<const float*>(base) + offset;
        for (long i = 0; i < count; ++i) out[i] = f[i];
    }
}

template <typename OutT>
inline void store3(void* base, long index, const double* v) {
    OutT* o = static_cast<OutT*>(base) + index * 3;
    o[0] = static_cast<OutT>(v[0]);
    o[1] = static_cast<OutT>(v[1]);
    o[2] = static_cast<OutT>(v[2]);
}

// Per-patch constants for the normal rule: the degeneracy threshold and the fallback normal.
struct PatchFrame {
    double tiny = 0;     // |S_u x S_v| at or below this counts as degenerate
    double wtiny = 0;    // |w| at or below this counts as a vanishing weight
    double fallback[3] = {0, 0, 1};
};

// corners: indices of the control points at the (0,0), (m,0), (0,n), (m,n) corners (tensor) or
// the three corners (triangle, last repeated).
PatchFrame patch_frame(const double* C, long npts, int dim, const long corners[4]) {
    double f[5];
    f64::patch_frame(static_cast<int>(npts), dim, C, static_cast<int>(corners[0]), static_cast<int>(corners[1]),
                     static_cast<int>(corners[2]), static_cast<int>(corners[3]), f);
    PatchFrame fr;
    fr.tiny = f[0];
    fr.wtiny = f[1];
    for (int c = 0; c < 3; ++c) fr.fallback[c] = f[2 + c];
    return fr;
}

// Homogeneous blocks (dim values each: H, H_u, H_v, H_uu, H_uv, H_vv) -> Euclidean blocks of 3.
// Returns false where the weight vanishes.
template <int DIM>
inline bool project(const double* h, int need, double wtiny, double* e) {
    return f64::project(DIM, need, wtiny, h, e) != 0;
}

// Unit normal at one point with the degenerate rule; `second` fills e + 9 .. e + 17 (S_uu,
// S_uv, S_vv) on demand, only when the point turns out degenerate.
template <typename Second>
inline void normal_at(double* e, const PatchFrame& fr, double du, double dv, bool have_second,
                      Second second, double* n) {
    double c[3];
    f64::cross(e + 3, e + 6, c);
    if (f64::dot3(c, c) > fr.tiny * fr.tiny) {
        double inv = 1.0 / std::sqrt(f64::dot3(c, c));
        for (int k = 0; k < 3; ++k) n[k] = c[k] * inv;
        return;
    }
    if (!have_second) second(e);
    f64::unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, du, dv, fr.tiny, fr.fallback, n);
}

// ---------------------------------------------------------------------------------------
// The end of a tensor kernel for one block of cw points: from the homogeneous blocks H (S, S_u,
// S_v, S_uu, S_uv, S_vv; DIM components of kChunk lanes) to the Euclidean ones, the normals
// (the degenerate and PN rules per point) and the stores, at output index base + jj.
// params(jj, q) gives the point's (s_u, r_u, s_v, r_v). False where the weight vanishes.
template <typename OutT, int DIM, int NEED, typename Params>
[[gnu::always_inline]] inline bool finish_chunk(const EvalJob& job, const PatchFrame& fr, const double* C, Scratch& s, double* H, int cw,
                  Params params, long base) {
    const int m = job.degu, n = job.degv;
    const bool normals = job.normals;
    const long pn_npts = job.normal_ctrl ? static_cast<long>(job.ndegu + 1) * (job.ndegv + 1) : 0;
    const int blocks = NEED >= 2 ? 6 : (NEED >= 1 ? 3 : 1);
    double* E = H;  // polynomial: already Euclidean
    double* NR = s.row.data() + 18 * kChunk;
    if (DIM != 3) {
        E = s.row.data();
        int bad = 0;
        for (int jj = 0; jj < cw; ++jj) {
            double h[6 * DIM], e[18] = {};
            for (int q = 0; q < blocks * DIM; ++q) h[q] = H[q * kChunk + jj];
            bad |= project<DIM>(h, NEED, fr.wtiny, e) ? 0 : 1;
            for (int q = 0; q < 3 * blocks; ++q) E[q * kChunk + jj] = e[q];
        }
        if (bad) return false;
    }
    int degenerate = 0;
    if (normals && !pn_npts) {
        const double t2 = fr.tiny * fr.tiny;
        const double *sux = E + 3 * kChunk, *suy = E + 4 * kChunk, *suz = E + 5 * kChunk;
        const double *svx = E + 6 * kChunk, *svy = E + 7 * kChunk, *svz = E + 8 * kChunk;
#pragma omp simd reduction(| : degenerate)
        for (int jj = 0; jj < cw; ++jj) {
            const double su[3] = {sux[jj], suy[jj], suz[jj]}, sv[3] = {svx[jj], svy[jj], svz[jj]};
            double nc[3];
            f64::cross(su, sv, nc);
            const double len2 = f64::dot3(nc, nc);
            const bool ok = len2 > t2;
            const double inv = 1.0 / std::sqrt(ok ? len2 : 1.0);
            NR[jj] = ok ? nc[0] * inv : 0.0;
            NR[kChunk + jj] = ok ? nc[1] * inv : 0.0;
            NR[2 * kChunk + jj] = ok ? nc[2] * inv : 0.0;
            degenerate |= ok ? 0 : 1;
        }
        // Degenerate points (a collapsed edge): limit normal from second derivatives.
        for (int jj = 0; degenerate && jj < cw; ++jj) {
            if (NR[jj] != 0.0 || NR[kChunk + jj] != 0.0 || NR[2 * kChunk + jj] != 0.0) continue;
            double q[4], hh[6 * DIM], e[18], nn[3];
            double sc[f64_scratch_max];
            params(jj, q);
            f64::tensor_eval(m, n, DIM, C, q[0], q[1], q[2], q[3], 2, sc, hh);
            project<DIM>(hh, 2, fr.wtiny, e);
            normal_at(e, fr, 0.5 - q[0], 0.5 - q[2], true, [](double*) {}, nn);
            for (int k = 0; k < 3; ++k) NR[k * kChunk + jj] = nn[k];
        }
    }
    if (normals && pn_npts) {
        for (int jj = 0; jj < cw; ++jj) {
            double q[4], sc[f64_scratch_max], nn[3];
            params(jj, q);
            f64::tensor_eval(job.ndegu, job.ndegv, 3, s.nctrl.data(), q[0], q[1], q[2], q[3], 0, sc, nn);
            if (!f64::pn_normal(nn)) {  // a zero PN normal: the surface normal instead
                double hh[6 * DIM], e[18];
                f64::tensor_eval(m, n, DIM, C, q[0], q[1], q[2], q[3], 2, sc, hh);
                project<DIM>(hh, 2, fr.wtiny, e);
                normal_at(e, fr, 0.5 - q[0], 0.5 - q[2], true, [](double*) {}, nn);
            }
            for (int k = 0; k < 3; ++k) NR[k * kChunk + jj] = nn[k];
        }
    }
    // Write the block interleaved (x, y, z per point).
    const EvalOutputs& o = job.out;
    void* outs[7] = {o.points, o.du, o.dv, o.duu, o.duv, o.dvv, o.normals};
    const double* srcs[7] = {E, E + 3 * kChunk, E + 6 * kChunk, E + 9 * kChunk, E + 12 * kChunk, E + 15 * kChunk, NR};
    for (int q = 0; q < 7; ++q) {
        if (!outs[q]) continue;
        OutT* dst = static_cast<OutT*>(outs[q]) + base * 3;
        const double* src = srcs[q];
        for (int jj = 0; jj < cw; ++jj) {
            dst[jj * 3 + 0] = static_cast<OutT>(src[jj]);
            dst[jj * 3 + 1] = static_cast<OutT>(src[kChunk + jj]);
            dst[jj * 3 + 2] = static_cast<OutT>(src[2 * kChunk + jj]);
        }
    }
    return true;
}

// ---------------------------------------------------------------------------------------
// Tensor-product patches on a grid (uniform or product; plan.bu, plan.bv): separable, SIMD
// across the columns of a block.
template <typename OutT, int DIM, int MC, int NC, int NEED>
void tensor_grid_patch(EvalPlan& plan, long p, Scratch& s, long c0, long c1) {  // column chunks [c0, c1)
    const EvalJob& job = *plan.job;
    const int m = MC >= 0 ? MC : job.degu;
    const int n = NC >= 0 ? NC : job.degv;
    const int Nu = plan.bu.N, Nv = plan.bv.N;
    const double *us = plan.bu.s.data(), *ur = plan.bu.r.data(), *vs = plan.bv.s.data(), *vr = plan.bv.r.data();
    const long per = static_cast<long>(Nu) * Nv;
    const long npts = static_cast<long>(m + 1) * (n + 1);
    const bool second_rows = NEED >= 2;  // R2 rows feed S_vv (degenerate normals re-evaluate)
    double* C = s.ctrl.data();
    load_ctrl(job.ctrl, job.ctrl_type, p * npts * DIM, npts * DIM, C);
    const long corners[4] = {0, static_cast<long>(m) * (n + 1), n, npts - 1};
    const PatchFrame fr = patch_frame(C, npts, DIM, corners);
    double* R0 = s.r0.data();
    double* R1 = s.r1.data();
    double* R2 = s.r2.data();
    const long pn_npts = job.normal_ctrl ? static_cast<long>(job.ndegu + 1) * (job.ndegv + 1) : 0;
    if (pn_npts) load_ctrl(job.normal_ctrl, job.ctrl_type, p * pn_npts * 3, pn_npts * 3, s.nctrl.data());

    for (int j0 = static_cast<int>(c0) * kChunk; j0 < Nv && j0 < c1 * kChunk; j0 += kChunk) {
        const int cw = std::min(kChunk, Nv - j0);
        // Stage 1: contract each control row with the v basis, for the block's columns.
        for (int a = 0; a <= m; ++a) {
            for (int c = 0; c < DIM; ++c) {
                const double* row = C + static_cast<long>(a) * (n + 1) * DIM + c;
                const int at = (a * DIM + c) * kChunk;
                lanes_sym_dot<false, true, NC>(n, row, DIM, plan.bv.lane[0].data() + j0, Nv, cw, R0 + at);
                if (NEED >= 1) lanes_sym_dot<false, true, NC>(n, row, DIM, plan.bv.lane[1].data() + j0, Nv, cw, R1 + at);
                if (second_rows) lanes_sym_dot<false, true, NC>(n, row, DIM, plan.bv.lane[2].data() + j0, Nv, cw, R2 + at);
            }
        }
        // Stage 2: contract the rows with the u basis, one output row at a time, into the
        // homogeneous blocks H (S, S_u, S_v, S_uu, S_uv, S_vv; DIM components of kChunk lanes).
        double* H = s.tmp.data();
        for (int i = 0; i < Nu; ++i) {
            const double* bu0 = plan.bu.point[0].data() + static_cast<long>(i) * (m + 1);
            const double* bu1 = plan.bu.point[1].data() + static_cast<long>(i) * (m + 1);
            const double* bu2 = plan.bu.point[2].data() + static_cast<long>(i) * (m + 1);
            const long rs = DIM * kChunk;  // stride between rows a of R
            if constexpr (MC >= 0 && DIM == 3) {
                // Fixed degree: one fused SIMD loop over the lanes (measured: fusing the normals
                // in as well stops GCC 12 vectorizing it, so they stay a loop of their own).
                double* Hw = H;
#pragma omp simd
                for (int jj = 0; jj < cw; ++jj) {
#pragma GCC unroll 3
                    for (int c = 0; c < 3; ++c) {
                        Hw[c * kChunk + jj] = f64::sym_dot(MC, R0 + c * kChunk + jj, rs, bu0, 1);
                        if (NEED >= 1) {
                            Hw[(3 + c) * kChunk + jj] = f64::sym_dot(MC, R0 + c * kChunk + jj, rs, bu1, 1);
                            Hw[(6 + c) * kChunk + jj] = f64::sym_dot(MC, R1 + c * kChunk + jj, rs, bu0, 1);
                        }
                        if (NEED >= 2) {
                            Hw[(9 + c) * kChunk + jj] = f64::sym_dot(MC, R0 + c * kChunk + jj, rs, bu2, 1);
                            Hw[(12 + c) * kChunk + jj] = f64::sym_dot(MC, R1 + c * kChunk + jj, rs, bu1, 1);
                            Hw[(15 + c) * kChunk + jj] = f64::sym_dot(MC, R2 + c * kChunk + jj, rs, bu0, 1);
                        }
                    }
                }
            } else {
                for (int c = 0; c < DIM; ++c) {
                    const int rc = c * kChunk;
                    lanes_sym_dot<true, false, MC>(m, R0 + rc, rs, bu0, 1, cw, H + (0 * DIM + c) * kChunk);
                    if (NEED >= 1) {
                        lanes_sym_dot<true, false, MC>(m, R0 + rc, rs, bu1, 1, cw, H + (1 * DIM + c) * kChunk);
                        lanes_sym_dot<true, false, MC>(m, R1 + rc, rs, bu0, 1, cw, H + (2 * DIM + c) * kChunk);
                    }
                    if (NEED >= 2) {
                        lanes_sym_dot<true, false, MC>(m, R0 + rc, rs, bu2, 1, cw, H + (3 * DIM + c) * kChunk);
                        lanes_sym_dot<true, false, MC>(m, R1 + rc, rs, bu1, 1, cw, H + (4 * DIM + c) * kChunk);
                        lanes_sym_dot<true, false, MC>(m, R2 + rc, rs, bu0, 1, cw, H + (5 * DIM + c) * kChunk);
                    }
                }
            }
            const double u = us[i], r = ur[i];
            const auto params = [&](int jj, double* q) {
                q[0] = u;
                q[1] = r;
                q[2] = vs[j0 + jj];
                q[3] = vr[j0 + jj];
            };
            if (!finish_chunk<OutT, DIM, NEED>(job, fr, C, s, H, cw, params, p * per + static_cast<long>(i) * Nv + j0)) {
                report_bad_weight(plan.bad_weight, p);
                return;
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// Tensor-product patches at arbitrary (u, v), in blocks of kPointBlock points: the block's Bernstein
// values are made once (per thread) and serve every patch of the range, and each chunk of
// kChunk points is contracted SIMD across its points, with f64::tensor_eval's steps lane by
// lane (the bits of that scalar evaluation, which OpenCL runs).

// Bernstein values of degree n (and derivatives up to `need`) at the K parameters s of a block:
// lane[d][b * K + k], the layout of GridBasis::lane, made by f64::bernstein point by point with
// r = 1 - s (as tensor_eval's callers pass it).
struct PointBasis {
    int N = 0;
    double s[kPointBlock], r[kPointBlock];
    Buffer<double> lane[3];
};

template <int NC>
void fill_point_basis(int n_rt, int need, const double* params, int stride, int K, PointBasis& out) {
    const int n = NC >= 0 ? NC : n_rt;  // fixed: the recurrence unrolls
    out.N = K;
    for (int d = 0; d <= need; ++d) out.lane[d].resize(static_cast<std::size_t>(n + 1) * K);
    double b[3][kMaxEvalDegree + 1];
    for (int k = 0; k < K; ++k) {
        const double sk = params[static_cast<long>(k) * stride];
        out.s[k] = sk;
        out.r[k] = 1.0 - sk;
        f64::bernstein(n, sk, out.r[k], need, b[0], b[1], b[2]);
        for (int d = 0; d <= need; ++d)
            for (int i = 0; i <= n; ++i) out.lane[d][static_cast<std::size_t>(i) * K + k] = b[d][i];
    }
}

// Degrees up to kFixedPointDegree run each stage's sums unrolled at compile time, about twice
// the rate of loops over a run-time degree (benchmarks/eval_points.py). Each stage is fixed in
// its own direction's degree alone, so the instantiations grow with the degrees, not with the
// pairs of them (which cost minutes of compile time).
constexpr int kFixedPointDegree = 5;

// call(std::integral_constant<int, n>) for n in 1..kFixedPointDegree, else with -1 (run time).
template <int D = 1, typename Call>
inline void with_point_degree(int n, Call&& call) {
    if constexpr (D > kFixedPointDegree) {
        call(std::integral_constant<int, -1>{});
    } else {
        if (n == D) call(std::integral_constant<int, D>{});
        else with_point_degree<D + 1>(n, call);
    }
}

// Stage 1 (bern_tensor_rows) on one chunk of cw points: each of the m + 1 control rows with the
// v basis (bv[d]: the chunk's values of derivative d), into R[d][(a * DIM + c) * kChunk + jj].
// MC: the u degree when it is fixed too (equal degrees), so that the rows join the SIMD loop.
template <int DIM, int NEED, int NC, int MC = -1>
void points_rows(int m, int n_rt, const double* C, const double* const bv[3], int K, int cw, double* const R[3]) {
    const int n = NC >= 0 ? NC : n_rt;
    if constexpr (MC >= 0 && NC >= 0) {
#pragma omp simd
        for (int jj = 0; jj < cw; ++jj)
            for (int a = 0; a <= MC; ++a)
                for (int c = 0; c < DIM; ++c)
                    for (int d = 0; d <= NEED; ++d)
                        R[d][(a * DIM + c) * kChunk + jj] = f64::sym_dot(NC, C + (a * (NC + 1)) * DIM + c, DIM, bv[d] + jj, K);
        return;
    }
    for (int a = 0; a <= m; ++a) {
        const double* row = C + static_cast<long>(a) * (n + 1) * DIM;
        double* at[3] = {R[0] + a * DIM * kChunk, R[1] + a * DIM * kChunk, R[2] + a * DIM * kChunk};
        if constexpr (NC >= 0) {
#pragma omp simd
            for (int jj = 0; jj < cw; ++jj)
                for (int c = 0; c < DIM; ++c)
                    for (int d = 0; d <= NEED; ++d) at[d][c * kChunk + jj] = f64::sym_dot(NC, row + c, DIM, bv[d] + jj, K);
        } else {
            for (int c = 0; c < DIM; ++c)
                for (int d = 0; d <= NEED; ++d) lanes_sym_dot<false, true, -1>(n, row + c, DIM, bv[d], K, cw, at[d] + c * kChunk);
        }
    }
}

// Stage 2 (bern_tensor_cols): the rows with the u basis, into the blocks S, S_u, S_v, S_uu,
// S_uv, S_vv of H; block q takes the rows R[kRows[q]] and the u basis bu[kU[q]].
template <int DIM, int NEED, int MC>
void points_cols(int m_rt, const double* const R[3], const double* const bu[3], int K, int cw, double* H) {
    static constexpr int kRows[6] = {0, 0, 1, 0, 1, 2}, kU[6] = {0, 1, 0, 2, 1, 0};
    constexpr int blocks = NEED >= 2 ? 6 : (NEED >= 1 ? 3 : 1);
    constexpr long rs = DIM * kChunk;  // stride between rows a of R
    if constexpr (MC >= 0) {
#pragma omp simd
        for (int jj = 0; jj < cw; ++jj)
            for (int q = 0; q < blocks; ++q)
                for (int c = 0; c < DIM; ++c)
                    H[(q * DIM + c) * kChunk + jj] = f64::sym_dot(MC, R[kRows[q]] + c * kChunk + jj, rs, bu[kU[q]] + jj, K);
    } else {
        for (int q = 0; q < blocks; ++q)
            for (int c = 0; c < DIM; ++c)
                lanes_sym_dot<true, true, -1>(m_rt, R[kRows[q]] + c * kChunk, rs, bu[kU[q]], K, cw, H + (q * DIM + c) * kChunk);
    }
}

// MC, NC: both degrees fixed at compile time (the bicubic), which also unrolls the loads and the
// frame: 15% more than the stages' own fixed degrees give.
template <typename OutT, int DIM, int NEED, int MC = -1, int NC = -1>
void tensor_points_patch(EvalPlan& plan, long p, Scratch& s, const PointBasis& bu, const PointBasis& bv, long k0) {
    const EvalJob& job = *plan.job;
    const int m = MC >= 0 ? MC : job.degu, n = NC >= 0 ? NC : job.degv;
    const int K = bu.N;
    const long npts = static_cast<long>(m + 1) * (n + 1);
    double* C = s.ctrl.data();
    load_ctrl(job.ctrl, job.ctrl_type, p * npts * DIM, npts * DIM, C);
    const long corners[4] = {0, static_cast<long>(m) * (n + 1), n, npts - 1};
    const PatchFrame fr = patch_frame(C, npts, DIM, corners);
    const long pn_npts = job.normal_ctrl ? static_cast<long>(job.ndegu + 1) * (job.ndegv + 1) : 0;
    if (pn_npts) load_ctrl(job.normal_ctrl, job.ctrl_type, p * pn_npts * 3, pn_npts * 3, s.nctrl.data());
    double* const R[3] = {s.r0.data(), s.r1.data(), s.r2.data()};
    double* H = s.tmp.data();
    for (int j0 = 0; j0 < K; j0 += kChunk) {
        const int cw = std::min(kChunk, K - j0);
        // Derivatives past NEED are never read: their pointers alias the values' (valid memory).
        const double* const bvd[3] = {bv.lane[0].data() + j0, bv.lane[NEED >= 1].data() + j0, bv.lane[NEED >= 2 ? 2 : 0].data() + j0};
        const double* const bud[3] = {bu.lane[0].data() + j0, bu.lane[NEED >= 1].data() + j0, bu.lane[NEED >= 2 ? 2 : 0].data() + j0};
        with_point_degree(n, [&](auto nc) {
            constexpr int V = decltype(nc)::value;
            if (m == V) points_rows<DIM, NEED, V, V>(m, n, C, bvd, K, cw, R);
            else points_rows<DIM, NEED, V>(m, n, C, bvd, K, cw, R);
        });
        with_point_degree(m, [&](auto mc) { points_cols<DIM, NEED, decltype(mc)::value>(m, R, bud, K, cw, H); });
        const auto params = [&](int jj, double* q) {
            q[0] = bu.s[j0 + jj];
            q[1] = bu.r[j0 + jj];
            q[2] = bv.s[j0 + jj];
            q[3] = bv.r[j0 + jj];
        };
        if (!finish_chunk<OutT, DIM, NEED>(job, fr, C, s, H, cw, params, p * job.nparams + k0 + j0)) {
            report_bad_weight(plan.bad_weight, p);
            return;
        }
    }
}

// ---------------------------------------------------------------------------------------
// Triangular patches, on the BezierView-ordered grid or at barycentric points: blocks of points
// whose bases (degrees d, d - 1, d - 2, in lanes of kLanes points) are made once per thread and
// serve every patch of the range; tri_eval's sums per chunk of kLanes points, in lanes.

struct TriPoint {
    double u, v, w, es, er;  // es, er: the side curve's parameter on a grid's boundary
    int on_edge;              // the side (0: w = 0, 1: v = 0, 2: u = 0) or -1
};

struct TriangleBlock {
    int K = 0, n0 = 0, n1 = 0, n2 = 0;  // points; basis sizes of degrees d, d - 1, d - 2 (as needed)
    Buffer<TriPoint> pts;
    Buffer<Lanes> basis;  // per chunk of kLanes points: n0 + n1 + n2 values
    int a = 0, b = 0;          // the next grid point: row a (w = a/(N-1)), b along it (v = b/(N-1))
};

// The grid position (row a, b along it) of the k-th point of a triangle grid of N points a side:
// where a range of blocks starts.
void start_grid_position(int N, long k, TriangleBlock& blk) {
    blk.a = blk.b = 0;
    for (long row = N; N > 0 && k >= row && row > 0; --row) {
        k -= row;
        ++blk.a;
    }
    blk.b = static_cast<int>(k);
}

// The next K points (from k0) and their bases. Grid points come in order, so `blk` carries the
// grid position from one block to the next (start_grid_position sets it for the first).
void fill_triangle_block(const EvalJob& job, int need, long k0, int K, TriangleBlock& blk) {
    const int d = job.degu, N = job.grid;
    const auto tri = [](int e) { return e >= 0 ? (e + 1) * (e + 2) / 2 : 0; };
    blk.K = K;
    blk.n0 = tri(d);
    blk.n1 = need >= 1 ? tri(d - 1) : 0;
    blk.n2 = need >= 2 && d >= 2 ? tri(d - 2) : 0;
    blk.pts.resize(K);
    const int chunks = (K + kLanes - 1) / kLanes, stride = blk.n0 + blk.n1 + blk.n2;
    blk.basis.resize(static_cast<std::size_t>(chunks) * stride);
    for (int k = 0; k < K; ++k) {
        TriPoint& q = blk.pts[k];
        q = TriPoint{0, 0, 0, 0, 0, -1};
        if (N == 0) {
            q.u = job.params[3 * (k0 + k)];
            q.v = job.params[3 * (k0 + k) + 1];
            q.w = job.params[3 * (k0 + k) + 2];
            continue;
        }
        const int a = blk.a, b = blk.b;
        q.u = N > 1 ? static_cast<double>(N - 1 - a - b) / (N - 1) : 1.0;
        q.v = N > 1 ? grid_s(b, N) : 0.0;
        q.w = N > 1 ? grid_s(a, N) : 0.0;
        if (N > 1) {
            if (a == 0) { q.on_edge = 0; q.es = grid_s(b, N); q.er = grid_r(b, N); }
            else if (b == 0) { q.on_edge = 1; q.es = grid_s(a, N); q.er = grid_r(a, N); }
            else if (a + b == N - 1) { q.on_edge = 2; q.es = grid_s(a, N); q.er = grid_r(a, N); }
        }
        if (++blk.b >= N - a) {
            blk.b = 0;
            ++blk.a;
        }
    }
    for (int c = 0; c < chunks; ++c) {
        Lanes U, V, W;
        for (int l = 0; l < kLanes; ++l) {
            const TriPoint& q = blk.pts[std::min(c * kLanes + l, K - 1)];  // spare lanes repeat the last point
            U.v[l] = q.u;
            V.v[l] = q.v;
            W.v[l] = q.w;
        }
        Lanes* T = blk.basis.data() + static_cast<std::size_t>(c) * stride;
        f64x8::tri_bernstein(d, U, V, W, T);
        if (blk.n1) f64x8::tri_bernstein(d - 1, U, V, W, T + blk.n0);
        if (blk.n2) f64x8::tri_bernstein(d - 2, U, V, W, T + blk.n0 + blk.n1);
    }
}

// Lanes 0..cw-1 of three Lanes (x, y, z) to out[index..index + cw), a coordinate at a time.
template <typename OutT>
inline void store3_lanes(void* base, long index, const Lanes* v, int cw) {
    OutT* o = static_cast<OutT*>(base) + index * 3;
    for (int c = 0; c < 3; ++c)
        for (int l = 0; l < cw; ++l) o[l * 3 + c] = static_cast<OutT>(v[c].v[l]);
}

// tri_eval's three sums on one chunk of lanes, its bases given (TB), into hv (zeroed here).
// D: the degree when fixed at compile time (1 to kFixedPointDegree), so the sums unroll and
// their accumulators stay in registers.
template <int DIM, int D>
inline void triangle_sums(int d_rt, const Lanes* PV, const Lanes* TB, const TriangleBlock& blk, int blocks, Lanes* hv) {
    const int d = D >= 0 ? D : d_rt;
    // Sums into a local array, which nothing else can point to: its lanes stay in registers
    // instead of going back to memory after every term (hv could alias PV and TB).
    Lanes acc[6 * DIM];
    for (int q = 0; q < blocks * DIM; ++q) acc[q] = Lanes(0.0);
    f64x8::tri_sum_points(d, DIM, PV, TB, acc);
    if (blk.n1) f64x8::tri_sum_first(d, DIM, PV, TB + blk.n0, acc);
    if (blk.n2) f64x8::tri_sum_second(d, DIM, PV, TB + blk.n0 + blk.n1, acc);
    for (int q = 0; q < blocks * DIM; ++q) hv[q] = acc[q];
}

// The sums at a degree known only at run time, flattened so that the shared sums see DIM as a
// constant: called out of line with a run-time dimension, GCC vectorised the AVX2 sums across
// the three coordinates instead of the lanes (degree 6 at half the scalar build's speed).
// Fixed degrees keep triangle_sums as it is (flattened, one cubic grid of 1024 went 12% slower).
template <int DIM>
[[gnu::flatten]] void triangle_sums_any_degree(int d, const Lanes* PV, const Lanes* TB, const TriangleBlock& blk,
                                               int blocks, Lanes* hv) {
    triangle_sums<DIM, -1>(d, PV, TB, blk, blocks, hv);
}

template <typename OutT, int DIM>
void triangle_patch(EvalPlan& plan, long p, Scratch& s, const TriangleBlock& blk, long k0) {
    const EvalJob& job = *plan.job;
    const int d = job.degu;
    const long npts = static_cast<long>(d + 1) * (d + 2) / 2;
    double* C = s.ctrl.data();
    load_ctrl(job.ctrl, job.ctrl_type, p * npts * DIM, npts * DIM, C);
    const long corners[4] = {0, d, npts - 1, npts - 1};
    const PatchFrame fr = patch_frame(C, npts, DIM, corners);
    const long pn_npts = job.normal_ctrl ? static_cast<long>(job.ndegu + 1) * (job.ndegu + 2) / 2 : 0;
    if (pn_npts) load_ctrl(job.normal_ctrl, job.ctrl_type, p * pn_npts * 3, pn_npts * 3, s.nctrl.data());
    // The three boundary curves, each from its own control points in one direction:
    // edge 0 (w = 0) by j, edge 1 (v = 0) by k, edge 2 (u = 0) by k.
    double* edge[3] = {s.tmp.data(), s.tmp.data() + (d + 1) * DIM, s.tmp.data() + 2 * (d + 1) * DIM};
    for (int t = 0; t <= d; ++t)
        for (int c = 0; c < DIM; ++c) {
            edge[0][t * DIM + c] = C[f64::tri_index(t, 0, d) * DIM + c];
            edge[1][t * DIM + c] = C[f64::tri_index(0, t, d) * DIM + c];
            edge[2][t * DIM + c] = C[f64::tri_index(d - t, t, d) * DIM + c];
        }
    const int need = plan.need;
    const long count = job.grid > 0 ? static_cast<long>(job.grid) * (job.grid + 1) / 2 : job.nparams;
    const EvalOutputs& o = job.out;
    double T[tri_scratch_max], cs[kMaxEvalDegree + 1];
    // The control points broadcast to all lanes.
    if (s.lanes.size() < static_cast<std::size_t>(npts * DIM)) s.lanes.resize(npts * DIM);  // once per thread
    Lanes* PV = s.lanes.data();
    for (long i = 0; i < npts * DIM; ++i) PV[i] = Lanes(C[i]);
    const int stride = blk.n0 + blk.n1 + blk.n2;
    const int blocks = need >= 2 ? 6 : (need >= 1 ? 3 : 1);
    for (int j0 = 0; j0 < blk.K; j0 += kLanes) {
        const int cw = std::min(kLanes, blk.K - j0);
        const Lanes* TB = blk.basis.data() + static_cast<std::size_t>(j0 / kLanes) * stride;
        Lanes hv[6 * DIM];
        with_point_degree(d, [&](auto dc) {
            constexpr int D = decltype(dc)::value;
            if constexpr (D < 0) triangle_sums_any_degree<DIM>(d, PV, TB, blk, blocks, hv);
            else triangle_sums<DIM, D>(d, PV, TB, blk, blocks, hv);
        });
        // Polynomial points' unit normals, in lanes: normal_at's regular case step by step
        // (cross, dot, 1 / sqrt, scale); degenerate lanes take normal_at below.
        Lanes nl[3];
        bool regular[kLanes] = {};
        if (DIM == 3 && o.normals && !pn_npts) {
            Lanes c[3];
            f64x8::cross(hv + 3, hv + 6, c);
            const Lanes len2 = f64x8::dot3(c, c);
            const Lanes inv = Lanes(1.0) / lanes_sqrt(len2);
            for (int q = 0; q < 3; ++q) nl[q] = c[q] * inv;
            for (int l = 0; l < kLanes; ++l) regular[l] = len2.v[l] > fr.tiny * fr.tiny;
        }
        bool plain = DIM == 3;  // every lane inside the patch with a regular normal (or none asked)
        for (int l = 0; l < cw && plain; ++l) plain = blk.pts[j0 + l].on_edge < 0 && (!o.normals || regular[l]);
        if (plain) {
            // Stored straight from the lanes, one coordinate at a time: the per-point path copies
            // the values into h, whose reads (two at a time) then wait on store forwarding.
            const long idx = p * count + k0 + j0;
            Lanes* const from[7] = {hv, hv + 3, hv + 6, hv + 9, hv + 12, hv + 15, nl};
            void* const to[7] = {o.points, o.du, o.dv, o.duu, o.duv, o.dvv, o.normals};
            for (int q = 0; q < 7; ++q)
                if (to[q]) store3_lanes<OutT>(to[q], idx, from[q], cw);
            continue;
        }
        for (int l = 0; l < cw; ++l) {
            const TriPoint& pt = blk.pts[j0 + l];
            const double u = pt.u, v = pt.v, w = pt.w;
            double h[6 * DIM], ebuf[18], nn[3];
            for (int q = 0; q < blocks * DIM; ++q) h[q] = hv[q].v[l];
            if (pt.on_edge >= 0) f64::curve_eval(d, DIM, edge[pt.on_edge], DIM, pt.es, pt.er, cs, h);
            // A polynomial point is already Euclidean (project's copy, a rep movs for a few values,
            // was most of this loop's time).
            double* e = DIM == 3 ? h : ebuf;
            if (DIM != 3 && !project<DIM>(h, need, fr.wtiny, e)) {
                report_bad_weight(plan.bad_weight, p);
                return;
            }
            const long idx = p * count + k0 + j0 + l;
            if (o.points) store3<OutT>(o.points, idx, e);
            if (o.du) store3<OutT>(o.du, idx, e + 3);
            if (o.dv) store3<OutT>(o.dv, idx, e + 6);
            if (o.duu) store3<OutT>(o.duu, idx, e + 9);
            if (o.duv) store3<OutT>(o.duv, idx, e + 12);
            if (o.dvv) store3<OutT>(o.dvv, idx, e + 15);
            if (!o.normals) continue;
            if (regular[l]) {
                for (int q = 0; q < 3; ++q) nn[q] = nl[q].v[l];
                store3<OutT>(o.normals, idx, nn);
                continue;
            }
            if (pn_npts) {
                f64::tri_eval(job.ndegu, 3, s.nctrl.data(), u, v, w, 0, T, nn);
                if (f64::pn_normal(nn)) {
                    store3<OutT>(o.normals, idx, nn);
                    continue;
                }
            }
            auto second = [&](double* ee) {
                double hh[6 * DIM];
                f64::tri_eval(d, DIM, C, u, v, w, 2, T, hh);
                for (int c = 0; c < DIM; ++c) hh[c] = h[c];
                project<DIM>(hh, 2, fr.wtiny, ee);
            };
            normal_at(e, fr, 1.0 / 3.0 - v, 1.0 / 3.0 - w, need >= 2, second, nn);
            store3<OutT>(o.normals, idx, nn);
        }
    }
}

Scratch make_scratch(const EvalJob& job);

// Blocks of points outer, patches inner: each block's bases serve every patch of the range.
// Blocks [b0, b1) of triangle_block_points(d) points (eval_plan.hpp).
template <typename OutT, int DIM>
void triangle_points_range(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    const EvalJob& job = *plan.job;
    const long count = job.grid > 0 ? static_cast<long>(job.grid) * (job.grid + 1) / 2 : job.nparams;
    const long block = triangle_block_points(job.degu);
    static_assert(sizeof(Lanes) == 8 * kLanes, "triangle_block_points counts 8 bytes a lane");
    Scratch s = make_scratch(job);
    TriangleBlock blk;
    const long k1 = std::min(count, b1 * block);
    for (long k0 = b0 * block; k0 < k1 && still_needed(plan.bad_weight, p0); k0 += block) {
        if (k0 == b0 * block) start_grid_position(job.grid, k0, blk);
        fill_triangle_block(job, plan.need, k0, static_cast<int>(std::min(block, k1 - k0)), blk);
        for (long p = p0; p < p1 && still_needed(plan.bad_weight, p); ++p)
            triangle_patch<OutT, DIM>(plan, p, s, blk, k0);
    }
}

Scratch make_scratch(const EvalJob& job) {
    Scratch s;
    const int m = job.degu, n = job.degv;
    s.ctrl.resize(static_cast<std::size_t>(m + 1) * (n + 1) * job.dim + 8);
    s.nctrl.resize(static_cast<std::size_t>(job.ndegu + 1) * (job.ndegv + 1) * 3 + 8);
    s.r0.resize(static_cast<std::size_t>(m + 1) * job.dim * kChunk);
    s.r1.resize(s.r0.size());
    s.r2.resize(s.r0.size());
    s.row.resize(21 * kChunk);
    s.tmp.resize(std::max<std::size_t>(3 * static_cast<std::size_t>(m + 1) * job.dim + 8, 6 * 4 * kChunk));
    return s;
}

template <typename OutT, int DIM, int MC, int NC>
void tensor_grid_range(EvalPlan& plan, long u0, long u1) {  // units: see eval_plan.hpp
    Scratch s = make_scratch(*plan.job);
    const long chunks = grid_column_chunks(plan);
    for (long u = u0; u < u1;) {
        const long p = u / chunks, c0 = u % chunks, c1 = std::min(chunks, c0 + (u1 - u));
        if (!still_needed(plan.bad_weight, p)) break;
        switch (plan.need) {
            case 0: tensor_grid_patch<OutT, DIM, MC, NC, 0>(plan, p, s, c0, c1); break;
            case 1: tensor_grid_patch<OutT, DIM, MC, NC, 1>(plan, p, s, c0, c1); break;
            default: tensor_grid_patch<OutT, DIM, MC, NC, 2>(plan, p, s, c0, c1); break;
        }
        u += c1 - c0;
    }
}

template <typename OutT, int DIM, int MC = -1, int NC = -1>
void tensor_points_range(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    const EvalJob& job = *plan.job;
    Scratch s = make_scratch(job);
    PointBasis bu, bv;
    const long k1 = std::min(job.nparams, b1 * kPointBlock);
    for (long k0 = b0 * kPointBlock; k0 < k1 && still_needed(plan.bad_weight, p0); k0 += kPointBlock) {
        const int K = static_cast<int>(std::min<long>(kPointBlock, k1 - k0));
        with_point_degree(job.degu, [&](auto mc) { fill_point_basis<decltype(mc)::value>(job.degu, plan.need, job.params + 2 * k0, 2, K, bu); });
        with_point_degree(job.degv, [&](auto nc) { fill_point_basis<decltype(nc)::value>(job.degv, plan.need, job.params + 2 * k0 + 1, 2, K, bv); });
        for (long p = p0; p < p1 && still_needed(plan.bad_weight, p); ++p) {
            switch (plan.need) {
                case 0: tensor_points_patch<OutT, DIM, 0, MC, NC>(plan, p, s, bu, bv, k0); break;
                case 1: tensor_points_patch<OutT, DIM, 1, MC, NC>(plan, p, s, bu, bv, k0); break;
                default: tensor_points_patch<OutT, DIM, 2, MC, NC>(plan, p, s, bu, bv, k0); break;
            }
        }
    }
}

template <typename OutT>
void tensor_grid_typed(EvalPlan& plan, long u0, long u1) {
    const EvalJob& job = *plan.job;
    if (job.dim == 4) return tensor_grid_range<OutT, 4, -1, -1>(plan, u0, u1);
    if (job.degu == 3 && job.degv == 3) return tensor_grid_range<OutT, 3, 3, 3>(plan, u0, u1);
    return tensor_grid_range<OutT, 3, -1, -1>(plan, u0, u1);
}

template <typename OutT>
void tensor_points_typed(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    const EvalJob& job = *plan.job;
    if (job.dim == 4) return tensor_points_range<OutT, 4>(plan, p0, p1, b0, b1);
    if (job.degu == 3 && job.degv == 3) return tensor_points_range<OutT, 3, 3, 3>(plan, p0, p1, b0, b1);
    return tensor_points_range<OutT, 3>(plan, p0, p1, b0, b1);
}

template <typename OutT>
void tensor_range_typed(EvalPlan& plan, long p0, long p1) {
    const EvalJob& job = *plan.job;
    if (plan.bu.N > 0) {  // a uniform or product grid
        return tensor_grid_typed<OutT>(plan, p0 * grid_column_chunks(plan), p1 * grid_column_chunks(plan));
    }
    // scattered points: every block (tensor_points splits them between threads where it helps)
    const long blocks = (job.nparams + kPointBlock - 1) / kPointBlock;
    return tensor_points_typed<OutT>(plan, p0, p1, 0, blocks);
}

template <typename OutT>
void triangle_typed(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    if (plan.job->dim == 4) return triangle_points_range<OutT, 4>(plan, p0, p1, b0, b1);
    return triangle_points_range<OutT, 3>(plan, p0, p1, b0, b1);
}

}  // namespace

void tensor_range(EvalPlan& plan, long p0, long p1) {
    if (plan.job->out_type == Real::F32) tensor_range_typed<float>(plan, p0, p1);
    else tensor_range_typed<double>(plan, p0, p1);
}

void tensor_grid_units(EvalPlan& plan, long u0, long u1) {
    if (plan.job->out_type == Real::F32) tensor_grid_typed<float>(plan, u0, u1);
    else tensor_grid_typed<double>(plan, u0, u1);
}

void tensor_points(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    if (plan.job->out_type == Real::F32) tensor_points_typed<float>(plan, p0, p1, b0, b1);
    else tensor_points_typed<double>(plan, p0, p1, b0, b1);
}

void triangle_range(EvalPlan& plan, long p0, long p1) {
    triangle_points(plan, p0, p1, 0, triangle_blocks(*plan.job));
}

void triangle_points(EvalPlan& plan, long p0, long p1, long b0, long b1) {
    if (plan.job->out_type == Real::F32) triangle_typed<float>(plan, p0, p1, b0, b1);
    else triangle_typed<double>(plan, p0, p1, b0, b1);
}

}  // namespace BEZCORE_ISA_NS
}  // namespace bezcore
