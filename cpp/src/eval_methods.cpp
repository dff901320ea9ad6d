// Evaluation with the methods of kernels/eval_methods.h (de Casteljau, Horner, Volk-Schumaker,
// forward differencing, compensated de Casteljau) and Bernstein in float32: one scalar loop per
// point in the working precision T. The float64 Bernstein path stays in eval_kernels.inl.
// Every patch is computed alone on one thread, so results do not depend on the thread count.
#include "method_eval.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>

#include "bezcore/eval_methods.hpp"
#include "bezcore/errors.hpp"
#include "eval_plan.hpp"
#include "patch_threads.hpp"
#include "standard_form.hpp"


namespace bezcore {

// The shared math for both precisions, chosen by overload on the argument types.
namespace ops {
using f32::bern_tensor_cols; using f64::bern_tensor_cols;
using f32::bern_tensor_rows; using f64::bern_tensor_rows;
using f32::bernstein; using f64::bernstein;
using f32::pn_normal; using f64::pn_normal;
using f32::comp_curve; using f64::comp_curve;
using f32::comp_triangle; using f64::comp_triangle;
using f32::cross; using f64::cross;
using f32::dc_curve; using f64::dc_curve;
using f32::dc_tensor_rows; using f64::dc_tensor_rows;
using f32::dc_tensor_cols; using f64::dc_tensor_cols;
using f32::comp_tensor_rows; using f64::comp_tensor_rows;
using f32::comp_tensor_cols; using f64::comp_tensor_cols;
using f32::dc_triangle; using f64::dc_triangle;
using f32::dot3; using f64::dot3;
using f32::fd_step; using f64::fd_step;
using f32::horner_curve; using f64::horner_curve;
using f32::project; using f64::project;
using f32::tensor_eval; using f64::tensor_eval;
using f32::tri_eval; using f64::tri_eval;
using f32::unit_normal; using f64::unit_normal;
using f32::vs_curve; using f64::vs_curve;
using f32::tri_corner; using f64::tri_corner;
using f32::tri_horner; using f64::tri_horner;
using f32::tri_vs; using f64::tri_vs;
}  // namespace ops

std::vector<double> flipped_net(const double* C, int m, int n, int dim, bool fu, bool fv) {
    std::vector<double> F(static_cast<std::size_t>(m + 1) * (n + 1) * dim);
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b)
            for (int c = 0; c < dim; ++c)
                F[(a * (n + 1) + b) * dim + c] = C[((fu ? m - a : a) * (n + 1) + (fv ? n - b : b)) * dim + c];
    return F;
}

std::vector<double> power_coefficients(const double* C, int m, int n, int dim) {
    // First every row (v), then every column (u), in double with exact binomials.
    const std::vector<double> bm = binomial_table(m), bn = binomial_table(n);
    const std::size_t npts = static_cast<std::size_t>(m + 1) * (n + 1);
    std::vector<double> R(npts * dim), A(npts * dim);
    for (int a = 0; a <= m; ++a)
        f64::to_power(n, dim, C + a * (n + 1) * dim, dim, bn.data(), R.data() + a * (n + 1) * dim, dim);
    for (int b = 0; b <= n; ++b)
        f64::to_power(m, dim, R.data() + b * dim, (n + 1) * dim, bm.data(), A.data() + b * dim, (n + 1) * dim);
    return A;
}

std::vector<double> triangle_power_coefficients(const double* C, int d, int dim) {
    const std::vector<double> bt = binomial_table(d);
    const std::size_t npts = static_cast<std::size_t>(d + 1) * (d + 2) / 2 * dim;
    std::vector<double> A(3 * npts);
    for (int corner = 0; corner < 3; ++corner) f64::tri_to_power(d, dim, C, corner, bt.data(), A.data() + corner * npts);
    return A;
}

std::vector<double> triangle_row_curve(const double* C, int d, int dim, int a, int N) {
    // Row a of the grid: w = a/(N-1) from (1-w, 0, w) (t = 0) to (0, 1-w, w) (t = 1).
    const double w = grid_s(a, N), r = grid_r(a, N);
    const double A[3] = {r, 0.0, w}, B[3] = {0.0, r, w};
    std::vector<double> W(static_cast<std::size_t>(d + 1) * (d + 2) / 2 * dim), Q(static_cast<std::size_t>(d + 1) * dim);
    for (int j = 0; j <= d; ++j) f64::tri_blossom(d, dim, C, A, B, j, W.data(), Q.data() + j * dim);
    return Q;
}

std::vector<double> binomial_table(int n) {
    std::vector<double> t(static_cast<std::size_t>(n + 1) * (n + 1), 0.0);
    for (int q = 0; q <= n; ++q) f64::binomial_row(q, t.data() + static_cast<std::size_t>(q) * (n + 1));
    return t;
}

template <typename T>
void forward_curve(int n, int dim, const double* P, int stride, int N, bool two_sided, T* out) {
    if (N == 1) {
        for (int c = 0; c < dim; ++c) out[c] = static_cast<T>(P[c]);
        return;
    }
    std::vector<double> F(static_cast<std::size_t>(n + 1) * dim), L(F.size()), W(F.size()), Wd(F.size()),
        rev(F.size()), tmp(2 * dim);
    std::vector<T> D(F.size());
    // One run of `steps` steps from the end at s = 0 of the control points Q (stride qs),
    // writing sample j to out at index first + dir * j.
    auto run = [&](const double* Q, int qs, int steps, int first, int dir) {
        // The start table in double, as if in twice double precision (bz_fd_start), rounded
        // once to T: what remains is the error the stepping adds.
        f64::fd_start(n, dim, Q, qs, N, W.data(), Wd.data(), tmp.data(), F.data(), L.data());
        for (std::size_t q = 0; q < F.size(); ++q) D[q] = static_cast<T>(F[q] + L[q]);
        for (int c = 0; c < dim; ++c) out[first * dim + c] = static_cast<T>(Q[c]);  // p(0) = b_0 exactly
        for (int j = 1; j <= steps; ++j) {
            ops::fd_step(n, dim, D.data());
            for (int c = 0; c < dim; ++c) out[(first + dir * j) * dim + c] = D[c];
        }
    };
    if (!two_sided) {
        run(P, stride, N - 1, 0, 1);
        return;
    }
    const int half = (N - 1) / 2;
    run(P, stride, half, 0, 1);
    for (int i = 0; i <= n; ++i)
        for (int c = 0; c < dim; ++c) rev[i * dim + c] = P[(n - i) * stride + c];
    run(rev.data(), dim, N - 2 - half, N - 1, -1);
}
template void forward_curve<float>(int, int, const double*, int, int, bool, float*);
template void forward_curve<double>(int, int, const double*, int, int, bool, double*);

namespace {

const char* method_name(Method m) {
    switch (m) {
        case Method::Bernstein: return "bernstein";
        case Method::DeCasteljau: return "decasteljau";
        case Method::Horner: return "horner";
        case Method::VS: return "vs";
        case Method::Forward: return "forward";
        case Method::Compensated: return "compensated";
    }
    return "?";
}

void load_double(const EvalJob& job, const void* base, long offset, long count, double* out) {
    if (job.ctrl_type == Real::F64) {
        const double* d = static_cast<const double*>(base) + offset;
        std::copy(d, d + count, out);
    } else {
        const float* f = static_cast<const float*>(base) + offset;
        for (long i = 0; i < count; ++i) out[i] = f[i];
    }
}

template <typename OutT, typename T>
void store3(void* base, long index, const T* v) {
    OutT* o = static_cast<OutT*>(base) + index * 3;
    for (int c = 0; c < 3; ++c) o[c] = static_cast<OutT>(v[c]);
}

// Per patch: the working-precision control points and what the methods precompute.
template <typename T>
struct PatchData {
    std::vector<double> Cd;             // as given (double), reparametrised when rational
    std::vector<T> C;                   // Cd rounded to T
    std::vector<T> A;                   // Horner: power-basis coefficients, 4 sets (below)
    std::vector<T> binu, binv;          // Volk-Schumaker: C(m, .), C(n, .)
    std::vector<T> nctrl;               // PN normal patch
    std::vector<T> scratch, scratch2;
    std::vector<T> rows, grid_rows;     // stage-1 blocks: one sample, every grid column
    StandardForm sf;
    TriStandardForm tsf;
    T tiny = 0, wtiny = 0, fallback[3] = {0, 0, 1};
};

struct Ctx {
    const EvalJob* job;
    bool triangular;
    int need;
    long per;  // samples per patch
    std::atomic<long>* bad;
};

// Parameters of sample k of a tensor patch: (u, 1-u, v, 1-v) in double.
inline void tensor_sample(const EvalJob& job, long k, double* q) {
    if (job.grid > 0) {
        const int i = static_cast<int>(k / job.grid), j = static_cast<int>(k % job.grid);
        q[0] = grid_s(i, job.grid); q[1] = grid_r(i, job.grid);
        q[2] = grid_s(j, job.grid); q[3] = grid_r(j, job.grid);
    } else {
        q[0] = job.params[2 * k]; q[1] = 1.0 - q[0];
        q[2] = job.params[2 * k + 1]; q[3] = 1.0 - q[2];
    }
}

// s and r = 1 - s in T: on grids both rounded from exact quotients (mirror-symmetric); at
// given points r = 1 - s computed in T, which is what the error bounds assume.
template <typename T>
inline void to_working(const EvalJob& job, double s, double r, T& ws, T& wr) {
    ws = static_cast<T>(s);
    wr = job.grid > 0 ? static_cast<T>(r) : static_cast<T>(1) - ws;
}

template <typename T, typename OutT>
void store_all(const EvalJob& job, long idx, const T* e) {
    const EvalOutputs& o = job.out;
    if (o.points) store3<OutT>(o.points, idx, e);
    if (o.du) store3<OutT>(o.du, idx, e + 3);
    if (o.dv) store3<OutT>(o.dv, idx, e + 6);
    if (o.duu) store3<OutT>(o.duu, idx, e + 9);
    if (o.duv) store3<OutT>(o.duv, idx, e + 12);
    if (o.dvv) store3<OutT>(o.dvv, idx, e + 15);
}

template <typename T>
void prepare_patch(const Ctx& x, long p, PatchData<T>& d) {
    const EvalJob& job = *x.job;
    const int m = job.degu, n = job.degv, dim = job.dim;
    const long npts = x.triangular ? static_cast<long>(m + 1) * (m + 2) / 2 : static_cast<long>(m + 1) * (n + 1);
    d.Cd.resize(npts * dim);
    load_double(job, job.ctrl, p * npts * dim, npts * dim, d.Cd.data());
    d.sf = StandardForm();
    if (dim == 4 && !x.triangular && job.method != Method::Forward) d.sf = to_standard_form(d.Cd.data(), m, n);
    d.tsf = TriStandardForm();
    if (dim == 4 && x.triangular && job.method != Method::Forward) d.tsf = tri_to_standard_form(d.Cd.data(), m);
    const long k[4] = {0, x.triangular ? m : static_cast<long>(m) * (n + 1), x.triangular ? npts - 1 : n, npts - 1};
    double f[5];
    f64::patch_frame(static_cast<int>(npts), dim, d.Cd.data(), int(k[0]), int(k[1]), int(k[2]), int(k[3]), f);
    d.tiny = static_cast<T>(f[0]);
    d.wtiny = static_cast<T>(f[1]);
    for (int c = 0; c < 3; ++c) d.fallback[c] = static_cast<T>(f[2 + c]);
    d.C.assign(d.Cd.begin(), d.Cd.end());
    if (job.normal_ctrl) {
        const long nn = x.triangular ? static_cast<long>(job.ndegu + 1) * (job.ndegu + 2) / 2
                                     : static_cast<long>(job.ndegu + 1) * (job.ndegv + 1);
        std::vector<double> tmp(nn * 3);
        load_double(job, job.normal_ctrl, p * nn * 3, nn * 3, tmp.data());
        d.nctrl.assign(tmp.begin(), tmp.end());
    }
    if (x.triangular && job.method == Method::Horner) {
        // Power basis in double with exact binomials and multinomials, about each corner in
        // its cyclic frame (bz_tri_to_power); triangle_patch expands about the corner of the
        // largest barycentric coordinate, so |x1|, |x2| <= 1/2 and the corners are exact.
        const std::vector<double> A = triangle_power_coefficients(d.Cd.data(), m, dim);
        d.A.assign(A.begin(), A.end());
    }
    if (x.triangular && job.method == Method::VS) {
        const std::vector<double> bt = binomial_table(m);
        d.binu.assign(bt.begin(), bt.end());
    }
    if (!x.triangular && job.method == Method::Horner) {
        // Power basis in double with exact binomials, about s = 0 and (reflected) about s = 1 in
        // each direction: set fu*2 + fv expands in u (or 1 - u when fu) and v (or 1 - v when fv),
        // so |s| <= 1/2 in Horner and both ends reproduce the corner points exactly.
        d.A.resize(4 * npts * dim);
        for (int fu = 0; fu < 2; ++fu)
            for (int fv = 0; fv < 2; ++fv) {
                const std::vector<double> F = flipped_net(d.Cd.data(), m, n, dim, fu, fv);
                const std::vector<double> A = power_coefficients(F.data(), m, n, dim);
                std::copy(A.begin(), A.end(), d.A.begin() + (fu * 2 + fv) * npts * dim);
            }
    }
    if (!x.triangular && job.method == Method::VS) {
        const std::vector<double> bm = binomial_table(m), bn = binomial_table(n);
        d.binu.assign(bm.end() - (m + 1), bm.end());
        d.binv.assign(bn.end() - (n + 1), bn.end());
    }
}

// Stage 1 (the rows in v at one v) and stage 2 (the row results in u) of the separable
// methods, so that on a grid stage 1 runs once per column. R holds five blocks of (m+1)*dim:
// R0, R1, R2 (values and v-derivatives), RH, RL (compensated value and correction).
template <typename T>
void rows_at(const EvalJob& job, PatchData<T>& d, T sv, T rv, int nderiv, T* R) {
    const int m = job.degu, n = job.degv, dim = job.dim;
    const int B = (m + 1) * dim, big = (std::max(m, n) + 1) * dim;
    T* W = d.scratch2.data();
    T* D = W + big;
    T* t = D + big;
    switch (job.method) {
        case Method::Bernstein: {
            T* Bv = W;  // the v basis and its derivatives, 3 (n+1) values
            ops::bernstein(n, sv, rv, nderiv, Bv, Bv + (n + 1), Bv + 2 * (n + 1));
            ops::bern_tensor_rows(m, n, dim, d.C.data(), Bv, Bv + (n + 1), Bv + 2 * (n + 1), nderiv, R, R + B, R + 2 * B);
            break;
        }
        case Method::DeCasteljau: ops::dc_tensor_rows(m, n, dim, d.C.data(), sv, rv, nderiv, W, t, R, R + B, R + 2 * B); break;
        case Method::Compensated:
            // Points compensated; derivatives (when asked) by plain de Casteljau in T.
            if (nderiv > 0) ops::dc_tensor_rows(m, n, dim, d.C.data(), sv, rv, nderiv, W, t, R, R + B, R + 2 * B);
            ops::comp_tensor_rows(m, n, dim, d.C.data(), sv, W, D, R + 3 * B, R + 4 * B);
            break;
        case Method::Horner: {
            // The v expansion nearest to v, for both u expansions (cols_at picks one).
            const int fv = sv >= static_cast<T>(0.5) ? 1 : 0;
            const long set = static_cast<long>(m + 1) * (n + 1) * dim;
            for (int fu = 0; fu < 2; ++fu)
                for (int a = 0; a <= m; ++a)
                    ops::horner_curve(n, dim, d.A.data() + (fu * 2 + fv) * set + a * (n + 1) * dim, dim, fv ? rv : sv,
                                      R + fu * B + a * dim);
            break;
        }
        case Method::VS:
            for (int a = 0; a <= m; ++a)
                ops::vs_curve(n, dim, d.C.data() + a * (n + 1) * dim, dim, d.binv.data(), sv, rv, job.vs_reflect ? 1 : 0,
                              R + a * dim);
            break;
        default: break;
    }
}

template <typename T>
void cols_at(const EvalJob& job, PatchData<T>& d, const T* R, T su, T ru, int nderiv, T* h) {
    const int m = job.degu, n = job.degv, dim = job.dim;
    const int B = (m + 1) * dim, big = (std::max(m, n) + 1) * dim;
    T* W = d.scratch2.data();
    T* D = W + big;
    T* t = D + big;
    switch (job.method) {
        case Method::Bernstein: {
            T* Bu = W;
            ops::bernstein(m, su, ru, nderiv, Bu, Bu + (m + 1), Bu + 2 * (m + 1));
            ops::bern_tensor_cols(m, dim, R, R + B, R + 2 * B, Bu, Bu + (m + 1), Bu + 2 * (m + 1), nderiv, h);
            break;
        }
        case Method::DeCasteljau: ops::dc_tensor_cols(m, dim, R, R + B, R + 2 * B, su, ru, nderiv, W, t, h); break;
        case Method::Compensated:
            if (nderiv > 0) ops::dc_tensor_cols(m, dim, R, R + B, R + 2 * B, su, ru, nderiv, W, t, h);
            ops::comp_tensor_cols(m, dim, R + 3 * B, R + 4 * B, su, W, D, t, h);
            break;
        case Method::Horner: {
            const int fu = su >= static_cast<T>(0.5) ? 1 : 0;
            ops::horner_curve(m, dim, R + fu * B, dim, fu ? ru : su, h);
            break;
        }
        case Method::VS: ops::vs_curve(m, dim, R, dim, d.binu.data(), su, ru, job.vs_reflect ? 1 : 0, h); break;
        default: break;
    }
}

// Homogeneous blocks h at one tensor sample by the job's method in T.
template <typename T>
void tensor_point(const EvalJob& job, PatchData<T>& d, T su, T ru, T sv, T rv, int nderiv, T* h) {
    T* R = d.rows.data();
    rows_at(job, d, sv, rv, nderiv, R);
    cols_at(job, d, R, su, ru, nderiv, h);
}

template <typename T, typename OutT>
void tensor_patch(const Ctx& x, long p, PatchData<T>& d) {
    const EvalJob& job = *x.job;
    const int dim = job.dim;
    prepare_patch(x, p, d);
    const int need = x.need;
    const long B5 = 5L * (job.degu + 1) * dim;
    const bool cached = job.grid > 0;
    if (cached) {
        // Stage 1 once per grid column j (v_j), shared by every row i.
        d.grid_rows.resize(static_cast<std::size_t>(job.grid) * B5);
        for (int j = 0; j < job.grid; ++j) {
            MappedParam pv{grid_s(j, job.grid), grid_r(j, job.grid), 1, 0};
            if (d.sf.active) pv = map_param(pv.t, pv.rt, d.sf.cv);
            rows_at(job, d, static_cast<T>(pv.t), static_cast<T>(pv.rt), need, d.grid_rows.data() + j * B5);
        }
    }
    for (long k = 0; k < x.per; ++k) {
        double q[4];
        tensor_sample(job, k, q);
        MappedParam pu{q[0], q[1], 1, 0}, pv{q[2], q[3], 1, 0};
        if (d.sf.active) {
            pu = map_param(q[0], q[1], d.sf.cu);
            pv = map_param(q[2], q[3], d.sf.cv);
        }
        T su, ru, sv, rv;
        to_working(job, pu.t, pu.rt, su, ru);
        to_working(job, pv.t, pv.rt, sv, rv);
        if (d.sf.active) { ru = static_cast<T>(pu.rt); rv = static_cast<T>(pv.rt); }
        T h[24], e[18], nn[3];
        if (cached) cols_at(job, d, d.grid_rows.data() + (k % job.grid) * B5, su, ru, need, h);
        else tensor_point(job, d, su, ru, sv, rv, need, h);
        if (!ops::project(dim, need, d.wtiny, h, e)) {
            report_bad_weight(*x.bad, p);
            return;
        }
        if (d.sf.active && need > 0) {
            double ed[18];
            std::copy(e, e + 18, ed);
            chain_rule(ed, need, pu, pv);
            for (int i = 0; i < 18; ++i) e[i] = static_cast<T>(ed[i]);
        }
        const long idx = p * x.per + k;
        store_all<T, OutT>(job, idx, e);
        if (!job.out.normals) continue;
        if (!d.nctrl.empty()) {
            ops::tensor_eval(job.ndegu, job.ndegv, 3, d.nctrl.data(), static_cast<T>(q[0]), static_cast<T>(q[1]),
                             static_cast<T>(q[2]), static_cast<T>(q[3]), 0, d.scratch.data(), nn);
            if (ops::pn_normal(nn)) {  // else a zero PN normal: the surface normal below
                store3<OutT>(job.out.normals, idx, nn);
                continue;
            }
        }
        T cr[3];
        ops::cross(e + 3, e + 6, cr);
        if (!(ops::dot3(cr, cr) > d.tiny * d.tiny) && need < 2) {
            // Degenerate point: the limit normal needs second derivatives.
            T h2[24];
            tensor_point(job, d, su, ru, sv, rv, 2, h2);
            ops::project(dim, 2, d.wtiny, h2, e);
        }
        ops::unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, static_cast<T>(0.5 - q[0]), static_cast<T>(0.5 - q[2]),
                         d.tiny, d.fallback, nn);
        store3<OutT>(job.out.normals, idx, nn);
    }
}

// Forward differencing on the grid: every control column in u (Q_b(u_i)), then every row of Q
// in v. Points only (checked by the dispatcher).
template <typename T, typename OutT>
void tensor_forward_patch(const Ctx& x, long p, PatchData<T>& d) {
    const EvalJob& job = *x.job;
    const int m = job.degu, n = job.degv, dim = job.dim, N = job.grid;
    prepare_patch(x, p, d);
    std::vector<T> col(static_cast<std::size_t>(N) * dim), Q(static_cast<std::size_t>(N) * (n + 1) * dim),
        row(static_cast<std::size_t>(N) * dim);
    std::vector<double> qd(static_cast<std::size_t>(n + 1) * dim);
    for (int b = 0; b <= n; ++b) {
        forward_curve<T>(m, dim, d.Cd.data() + b * dim, (n + 1) * dim, N, true, col.data());
        for (int i = 0; i < N; ++i)
            for (int c = 0; c < dim; ++c) Q[(static_cast<std::size_t>(i) * (n + 1) + b) * dim + c] = col[i * dim + c];
    }
    for (int i = 0; i < N; ++i) {
        for (std::size_t q = 0; q < qd.size(); ++q) qd[q] = Q[static_cast<std::size_t>(i) * (n + 1) * dim + q];
        forward_curve<T>(n, dim, qd.data(), dim, N, true, row.data());
        for (int j = 0; j < N; ++j) {
            T e[18];
            if (!ops::project(dim, 0, d.wtiny, row.data() + j * dim, e)) {
                report_bad_weight(*x.bad, p);
                return;
            }
            store_all<T, OutT>(job, p * x.per + static_cast<long>(i) * N + j, e);
        }
    }
}

template <typename T, typename OutT>
void triangle_patch(const Ctx& x, long p, PatchData<T>& d) {
    const EvalJob& job = *x.job;
    const int deg = job.degu, dim = job.dim, N = job.grid;
    prepare_patch(x, p, d);
    const int need = x.need;
    long k = 0;
    for (int a = 0; N > 0 ? a < N : k < x.per; ++a) {
        for (int b = 0; N > 0 ? b < N - a : b < 1; ++b, ++k) {
            double ud, vd, wd;
            if (N > 0) {
                ud = N > 1 ? static_cast<double>(N - 1 - a - b) / (N - 1) : 1.0;
                vd = N > 1 ? grid_s(b, N) : 0.0;
                wd = N > 1 ? grid_s(a, N) : 0.0;
            } else {
                ud = job.params[3 * k]; vd = job.params[3 * k + 1]; wd = job.params[3 * k + 2];
            }
            TriMapped tm{};
            if (d.tsf.active) {
                tm = tri_map_param(ud, vd, wd, d.tsf);
                ud = tm.u; vd = tm.v; wd = tm.w;
            }
            const T u = static_cast<T>(ud), v = static_cast<T>(vd), w = static_cast<T>(wd);
            T h[24], e[18], nn[3], pt[4];
            auto derivs = [&](int nd, T* hh) { ops::tri_eval(deg, dim, d.C.data(), u, v, w, nd, d.scratch.data(), hh); };
            if (job.method == Method::Bernstein || need > 0) derivs(need, h);
            if (job.method == Method::DeCasteljau) {
                ops::dc_triangle(deg, dim, d.C.data(), u, v, w, d.scratch2.data(), pt);
                for (int c = 0; c < dim; ++c) h[c] = pt[c];
            } else if (job.method == Method::Horner) {
                const int corner = ops::tri_corner(u, v, w);
                const T x1 = corner == 0 ? v : (corner == 1 ? w : u);
                const T x2 = corner == 0 ? w : (corner == 1 ? u : v);
                const std::size_t np = static_cast<std::size_t>(deg + 1) * (deg + 2) / 2 * dim;
                ops::tri_horner(deg, dim, d.A.data() + corner * np, x1, x2, pt);
                for (int c = 0; c < dim; ++c) h[c] = pt[c];
            } else if (job.method == Method::VS) {
                ops::tri_vs(deg, dim, d.C.data(), d.binu.data(), u, v, w, pt);
                for (int c = 0; c < dim; ++c) h[c] = pt[c];
            } else if (job.method == Method::Compensated) {
                const std::size_t np = static_cast<std::size_t>(deg + 1) * (deg + 2) / 2 * dim;
                ops::comp_triangle(deg, dim, d.C.data(), u, v, w, d.scratch2.data(), d.scratch2.data() + np, pt);
                for (int c = 0; c < dim; ++c) h[c] = pt[c];
            }
            if (!ops::project(dim, need, d.wtiny, h, e)) {
                report_bad_weight(*x.bad, p);
                return;
            }
            if (d.tsf.active && need > 0) {
                double ed[18];
                std::copy(e, e + 18, ed);
                tri_chain_rule(ed, need, tm);
                for (int i = 0; i < 18; ++i) e[i] = static_cast<T>(ed[i]);
            }
            const long idx = p * x.per + k;
            store_all<T, OutT>(job, idx, e);
            if (!job.out.normals) continue;
            if (!d.nctrl.empty()) {
                ops::tri_eval(job.ndegu, 3, d.nctrl.data(), u, v, w, 0, d.scratch.data(), nn);
                if (ops::pn_normal(nn)) {  // else a zero PN normal: the surface normal below
                    store3<OutT>(job.out.normals, idx, nn);
                    continue;
                }
            }
            T cr[3];
            ops::cross(e + 3, e + 6, cr);
            if (!(ops::dot3(cr, cr) > d.tiny * d.tiny) && need < 2) {
                T h2[24];
                derivs(2, h2);
                for (int c = 0; c < dim; ++c) h2[c] = h[c];
                ops::project(dim, 2, d.wtiny, h2, e);
            }
            ops::unit_normal(e + 3, e + 6, e + 9, e + 12, e + 15, static_cast<T>(1.0 / 3.0 - vd),
                             static_cast<T>(1.0 / 3.0 - wd), d.tiny, d.fallback, nn);
            store3<OutT>(job.out.normals, idx, nn);
        }
    }
}

// Forward differencing on the triangular grid: row a (w = a/(N-1), N - a points, BezierView
// order) is the degree-d curve from (1-w, 0, w) to (0, 1-w, w), whose control points come from
// the blossom in double (bz_tri_blossom); forward_curve steps it, two-sided. Points only.
template <typename T, typename OutT>
void triangle_forward_patch(const Ctx& x, long p, PatchData<T>& d) {
    const EvalJob& job = *x.job;
    const int deg = job.degu, dim = job.dim, N = job.grid;
    prepare_patch(x, p, d);
    std::vector<T> row(static_cast<std::size_t>(N) * dim);
    long k = 0;
    for (int a = 0; a < N; ++a) {
        const std::vector<double> Q = triangle_row_curve(d.Cd.data(), deg, dim, a, N);
        forward_curve<T>(deg, dim, Q.data(), dim, N - a, true, row.data());
        for (int b = 0; b < N - a; ++b, ++k) {
            T e[18];
            if (!ops::project(dim, 0, d.wtiny, row.data() + b * dim, e)) {
                report_bad_weight(*x.bad, p);
                return;
            }
            store_all<T, OutT>(job, p * x.per + k, e);
        }
    }
}

template <typename T, typename OutT>
void run_range(const Ctx& x, long p0, long p1) {
    const EvalJob& job = *x.job;
    PatchData<T> d;
    const int m = job.degu, n = job.degv;
    const int big = std::max(m, n) + 1;
    const std::size_t tri = static_cast<std::size_t>(m + 1) * (m + 2) / 2;
    d.scratch.resize(std::max<std::size_t>({static_cast<std::size_t>(f64::tensor_scratch(m, n, 4)),
                                            static_cast<std::size_t>(f64::dc_tensor_scratch(m, n, 4)),
                                            static_cast<std::size_t>(big) * 4 + 8, tri * 4,
                                            static_cast<std::size_t>(f64::tensor_scratch(job.ndegu, job.ndegv, 3))}) + 8);
    d.rows.resize(5 * static_cast<std::size_t>(m + 1) * 4 + 8);
    d.scratch2.resize(std::max<std::size_t>(static_cast<std::size_t>(f64::comp_tensor_scratch(m, n, 4)), 2 * tri * 4) + 8);
    for (long p = p0; p < p1 && still_needed(*x.bad, p); ++p) {
        if (x.triangular && job.method == Method::Forward) triangle_forward_patch<T, OutT>(x, p, d);
        else if (x.triangular) triangle_patch<T, OutT>(x, p, d);
        else if (job.method == Method::Forward) tensor_forward_patch<T, OutT>(x, p, d);
        else tensor_patch<T, OutT>(x, p, d);
    }
}

void check_supported(const EvalJob& job, bool triangular, int need) {
    auto fail = [](const std::string& s) { throw EvaluationError(s); };
    const std::string name = method_name(job.method);
    if (triangular && job.method == Method::Horner && job.degu > kMaxTriangleHornerDegree)
        fail("method 'horner' on triangles needs exact multinomials: degrees up to " +
             std::to_string(kMaxTriangleHornerDegree));
    const bool derivs_ok = job.method == Method::Bernstein || job.method == Method::DeCasteljau ||
                           job.method == Method::Compensated;
    if (need > 0 && !derivs_ok)
        fail("method '" + name + "' computes points only; derivatives and normals need 'bernstein', 'decasteljau' or 'compensated'");
    if (job.method == Method::Forward && job.grid <= 0)
        fail("method 'forward' (forward differencing) works on uniform grids only: give grid=, not uv=");
    if ((job.method == Method::Horner || job.method == Method::VS) &&
        (job.degu > kMaxExactBinomialDegree || job.degv > kMaxExactBinomialDegree))
        fail("method '" + name + "' needs exact binomials: degrees up to " + std::to_string(kMaxExactBinomialDegree));
}

}  // namespace

Method method_from_name(const std::string& name) {
    for (Method m : {Method::Bernstein, Method::DeCasteljau, Method::Horner, Method::VS, Method::Forward, Method::Compensated})
        if (name == method_name(m)) return m;
    throw EvaluationError("unknown method '" + name +
                          "' (expected 'bernstein', 'decasteljau', 'horner', 'vs', 'forward' or 'compensated')");
}

void evaluate_with_method(const EvalJob& job, bool triangular, int threads) {
    const int need = std::max(job.derivatives, job.normals ? 1 : 0);
    check_supported(job, triangular, need);
    std::atomic<long> bad{-1};
    Ctx x{&job, triangular, need, samples_per_patch(job, triangular), &bad};
    auto range = [&](long p0, long p1) {
        const bool f32 = job.precision == Real::F32, o32 = job.out_type == Real::F32;
        if (f32 && o32) run_range<float, float>(x, p0, p1);
        else if (f32) run_range<float, double>(x, p0, p1);
        else if (o32) run_range<double, float>(x, p0, p1);
        else run_range<double, double>(x, p0, p1);
    };
    for_patch_blocks(job.patches, threads, range);
    if (bad.load() >= 0)
        throw EvaluationError("patch " + std::to_string(bad.load()) + ": the rational weight vanishes at a sample point (|w| at most 1e-12 of the patch's largest |weight|)");
}

}  // namespace bezcore
