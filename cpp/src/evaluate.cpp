// Evaluation dispatcher: checks the job, prepares the grid bases, refuses rational patches
// whose weight vanishes, then runs the kernels of the active instruction set over the patches
// on OpenMP threads (static schedule; every patch is independent, so results do not depend on
// the thread count).
#include "bezcore/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bezcore/bezier_math.hpp"
#include "bezcore/cpu_features.hpp"
#include "bezcore/errors.hpp"
#include "bezcore/limits.hpp"
#include "method_eval.hpp"
#include "standard_form.hpp"
#include "eval_plan.hpp"
#include "patch_threads.hpp"
#include "weight_sign.hpp"


namespace bezcore {

double grid_s(int j, int N) { return N > 1 ? static_cast<double>(j) / (N - 1) : 0.0; }
double grid_r(int j, int N) { return N > 1 ? static_cast<double>(N - 1 - j) / (N - 1) : 1.0; }

// Out of line on purpose: the per-ISA kernel files call it, and an inline copy compiled with
// their flags could be the one the linker keeps for every caller.
void report_bad_weight(std::atomic<long>& bad, long p) {
    long cur = bad.load();
    while ((cur < 0 || p < cur) && !bad.compare_exchange_weak(cur, p)) {
    }
}

void GridBasis::build(int degree, int samples) {
    n = degree;
    N = samples;
    s.resize(N);
    r.resize(N);
    for (int j = 0; j < N; ++j) {
        s[j] = grid_s(j, N);
        r[j] = grid_r(j, N);
    }
    fill();
}

void GridBasis::build(int degree, const double* values, int count) {
    n = degree;
    N = count;
    s.assign(values, values + count);
    r.resize(N);
    for (int j = 0; j < N; ++j) r[j] = 1.0 - s[j];
    fill();
}

void GridBasis::fill() {
    std::vector<double> b0(n + 1), b1(n + 1), b2(n + 1);
    for (int d = 0; d < 3; ++d) {
        lane[d].assign(static_cast<std::size_t>(n + 1) * N, 0.0);
        point[d].assign(static_cast<std::size_t>(n + 1) * N, 0.0);
    }
    for (int j = 0; j < N; ++j) {
        f64::bernstein(n, s[j], r[j], 2, b0.data(), b1.data(), b2.data());
        const double* src[3] = {b0.data(), b1.data(), b2.data()};
        for (int d = 0; d < 3; ++d)
            for (int b = 0; b <= n; ++b) {
                lane[d][static_cast<std::size_t>(b) * N + j] = src[d][b];
                point[d][static_cast<std::size_t>(j) * (n + 1) + b] = src[d][b];
            }
    }
}

long samples_per_patch(const EvalJob& job, bool triangular) {
    if (job.grid_nu > 0 || job.grid_nv > 0) return static_cast<long>(job.grid_nu) * job.grid_nv;
    if (job.grid > 0)
        return triangular ? static_cast<long>(job.grid) * (job.grid + 1) / 2
                          : static_cast<long>(job.grid) * job.grid;
    return job.nparams;
}

namespace {

void check_job(const EvalJob& job, bool triangular) {
    auto fail = [](const std::string& s) { throw EvaluationError(s); };
    if (job.degu < 1 || job.degu > kMaxEvalDegree || (!triangular && (job.degv < 1 || job.degv > kMaxEvalDegree)))
        fail("degrees must be between 1 and " + std::to_string(kMaxEvalDegree));
    if (job.dim != 3 && job.dim != 4) fail("control points must have 3 (x, y, z) or 4 (homogeneous) components");
    if (job.derivatives < 0 || job.derivatives > 2) fail("derivatives must be 0, 1 or 2");
    if (job.grid < 0 || job.grid > 1 << 15) fail("grid must be between 1 and 32768");
    if (job.grid == 0 && job.nparams > 0 && !job.params) fail("no parameters given");
    if (job.grid_nu > 0 || job.grid_nv > 0 || job.grid_u || job.grid_v) {
        if (triangular || job.grid > 0 || job.params || job.nparams > 0)
            fail("a product grid is for tensor patches, without a regular grid or parameters");
        if (job.grid_nu < 1 || job.grid_nv < 1 || !job.grid_u || !job.grid_v) fail("a product grid needs both directions");
        if (job.method == Method::Forward) fail("method 'forward' needs a regular grid, not a product grid");
        for (int k = 0; k < job.grid_nu + job.grid_nv; ++k) {
            const double t = k < job.grid_nu ? job.grid_u[k] : job.grid_v[k - job.grid_nu];
            if (!(t >= 0 && t <= 1)) fail("product grid parameters must lie in [0, 1]");
        }
    }
    if (job.normal_ctrl && (job.ndegu < 1 || job.ndegu > kMaxEvalDegree ||
                            (!triangular && (job.ndegv < 1 || job.ndegv > kMaxEvalDegree))))
        fail("normal patch degrees must be between 1 and " + std::to_string(kMaxEvalDegree));
}

double ctrl_value(const EvalJob& job, long i) {
    return job.ctrl_type == Real::F64 ? static_cast<const double*>(job.ctrl)[i]
                                      : static_cast<const float*>(job.ctrl)[i];
}

// Non-finite control points are refused; so is a rational weight that vanishes or changes
// sign in the domain (an error, not inf/NaN in the results).
void check_weights(const EvalJob& job, bool triangular) {
    const long npts = triangular ? static_cast<long>(job.degu + 1) * (job.degu + 2) / 2
                                 : static_cast<long>(job.degu + 1) * (job.degv + 1);
    for (long i = 0; i < job.patches * npts * job.dim; ++i)
        if (!std::isfinite(ctrl_value(job, i)))
            throw EvaluationError("patch " + std::to_string(i / (npts * job.dim)) + " has a non-finite control point");
    if (job.normal_ctrl) {
        const long nn = triangular ? static_cast<long>(job.ndegu + 1) * (job.ndegu + 2) / 2
                                   : static_cast<long>(job.ndegu + 1) * (job.ndegv + 1);
        for (long i = 0; i < job.patches * nn * 3; ++i) {
            double x = job.ctrl_type == Real::F64 ? static_cast<const double*>(job.normal_ctrl)[i]
                                                  : static_cast<const float*>(job.normal_ctrl)[i];
            if (!std::isfinite(x))
                throw EvaluationError("patch " + std::to_string(i / (nn * 3)) + " has a non-finite normal coefficient");
        }
    }
    if (job.dim != 4) return;
    std::vector<double> w(npts);
    for (long p = 0; p < job.patches; ++p) {
        for (long i = 0; i < npts; ++i) w[i] = ctrl_value(job, (p * npts + i) * 4 + 3);
        bool bad = triangular ? triangle_weight_may_vanish(w.data(), job.degu)
                              : tensor_weight_may_vanish(w.data(), job.degu, job.degv);
        if (bad)
            throw EvaluationError("patch " + std::to_string(p) +
                                  ": the rational weight vanishes or changes sign inside the domain" +
                                  (triangular ? " (triangular patches need weights of one sign)" : ""));
    }
}

// Rational patches (tensor or triangular) whose corner weights differ by more than kStandardFormRatio go the
// per-point way, reparametrised to standard form (standard_form.hpp).
bool huge_weight_ratio(const EvalJob& job, bool triangular) {
    if (job.dim != 4) return false;
    const long npts = triangular ? static_cast<long>(job.degu + 1) * (job.degu + 2) / 2
                                 : static_cast<long>(job.degu + 1) * (job.degv + 1);
    const long corner[4] = {0, triangular ? job.degu : job.degv,
                            triangular ? npts - 1 : static_cast<long>(job.degu) * (job.degv + 1), npts - 1};
    for (long p = 0; p < job.patches; ++p) {
        double lo = INFINITY, hi = 0;
        for (long k : corner) {
            const double w = std::fabs(ctrl_value(job, (p * npts + k) * 4 + 3));
            lo = std::min(lo, w);
            hi = std::max(hi, w);
        }
        if (lo > 0 && hi > kStandardFormRatio * lo) return true;
    }
    return false;
}

void run(const EvalJob& job, bool triangular) {
    check_job(job, triangular);
    if (job.patches == 0 || samples_per_patch(job, triangular) == 0) return;
    check_weights(job, triangular);
    if (job.grid_nu > 0 && (job.method != Method::Bernstein || job.precision != Real::F64 || huge_weight_ratio(job, triangular))) {
        // Only the Bernstein kernels have a product grid: the other ways take its points.
        std::vector<double> uv(static_cast<std::size_t>(job.grid_nu) * job.grid_nv * 2);
        for (int i = 0; i < job.grid_nu; ++i)
            for (int j = 0; j < job.grid_nv; ++j) {
                uv[(static_cast<std::size_t>(i) * job.grid_nv + j) * 2] = job.grid_u[i];
                uv[(static_cast<std::size_t>(i) * job.grid_nv + j) * 2 + 1] = job.grid_v[j];
            }
        EvalJob points = job;
        points.grid_u = points.grid_v = nullptr;
        points.grid_nu = points.grid_nv = 0;
        points.params = uv.data();
        points.nparams = static_cast<long>(job.grid_nu) * job.grid_nv;
        return run(points, triangular);
    }
    if (job.method != Method::Bernstein || job.precision != Real::F64 || huge_weight_ratio(job, triangular)) {
        // Every other method and precision: per point in eval_methods.cpp.
        evaluate_with_method(job, triangular, usable_threads(job.threads));
        return;
    }
    EvalPlan plan;
    plan.job = &job;
    plan.need = std::max(job.derivatives, job.normals ? 1 : 0);
    if (!triangular && job.grid > 0) {
        plan.bu.build(job.degu, job.grid);
        plan.bv.build(job.degv, job.grid);
    } else if (job.grid_nu > 0) {
        plan.bu.build(job.degu, job.grid_u, job.grid_nu);
        plan.bv.build(job.degv, job.grid_v, job.grid_nv);
    }
    KernelFn fn = nullptr, grid_units = nullptr;
    PointsFn points = nullptr;
    switch (active_isa()) {
#ifdef BEZCORE_X86_KERNELS
        case Isa::AVX512: fn = triangular ? isa_avx512::triangle_range : isa_avx512::tensor_range; points = triangular ? isa_avx512::triangle_points : isa_avx512::tensor_points; grid_units = isa_avx512::tensor_grid_units; break;
        case Isa::AVX2: fn = triangular ? isa_avx2::triangle_range : isa_avx2::tensor_range; points = triangular ? isa_avx2::triangle_points : isa_avx2::tensor_points; grid_units = isa_avx2::tensor_grid_units; break;
#endif
        default: fn = triangular ? isa_scalar::triangle_range : isa_scalar::tensor_range; points = triangular ? isa_scalar::triangle_points : isa_scalar::tensor_points; grid_units = isa_scalar::tensor_grid_units; break;
    }
    const int threads = usable_threads(job.threads);
    const bool tensor_points = !triangular && job.grid == 0 && job.grid_nu == 0;
    const long blocks = triangular ? triangle_blocks(job) : tensor_points ? (job.nparams + kPointBlock - 1) / kPointBlock : 0;
    const long grid_units_total = !triangular && plan.bu.N > 0 ? job.patches * grid_column_chunks(plan) : 0;
    if (job.patches < threads && blocks > job.patches) {
        // Points (or a triangle grid's points) on fewer patches than threads, in more blocks
        // than patches: the threads share out the blocks.
        for_patch_blocks(blocks, threads, [&](long b0, long b1) { points(plan, 0, job.patches, b0, b1); });
    } else if (job.patches < threads && grid_units_total > job.patches) {
        // A tensor grid on fewer patches than threads: the threads share out its column chunks.
        for_patch_blocks(grid_units_total, threads, [&](long u0, long u1) { grid_units(plan, u0, u1); });
    } else {
        for_patch_blocks(job.patches, threads, [&](long p0, long p1) { fn(plan, p0, p1); });
    }
    long bad = plan.bad_weight.load();
    if (bad >= 0)
        throw EvaluationError("patch " + std::to_string(bad) +
                              ": the rational weight vanishes at a sample point (|w| at most 1e-12 of the patch's largest |weight|)");
}

}  // namespace

void evaluate_tensor(const EvalJob& job) { run(job, false); }
void check_evaluation(const EvalJob& job, bool triangular) {
    check_job(job, triangular);
    check_weights(job, triangular);
}
void evaluate_triangles(const EvalJob& job) { run(job, true); }

}  // namespace bezcore
