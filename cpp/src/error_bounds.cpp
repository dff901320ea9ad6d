// A-priori error bounds of the evaluation methods (docs/METHODS.md), from the control points
// alone: with B_j >= 0 summing to 1, the condition sum |b_j| B_j(s) is at most max |b_j|, so
// every bound below is (a method's factor) x max|b| and holds at every point of the domain.
// Used by method="auto" with tol= to pick the fastest method that is certain to meet it.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "bezcore/errors.hpp"
#include "bezcore/eval_methods.hpp"
#include "bezcore/evaluate.hpp"
#include "method_eval.hpp"
#include "standard_form.hpp"

namespace bezcore {
namespace {

double unit_roundoff(Real r) { return r == Real::F32 ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53); }

double gamma(double k, double u) {
    const double ku = k * u;
    return ku < 1 ? ku / (1 - ku) : INFINITY;
}

// Relative factor (times max|b|) of a method for total degree n (tensor: m + n).
double method_factor(Method method, int n, double u, int grid, int m_dir, int n_dir) {
    switch (method) {
        case Method::DeCasteljau: return gamma(3.0 * n, u);
        case Method::Bernstein: return gamma(3.0 * n + 2, u);   // basis recurrence + sums
        case Method::VS: {
            // Per direction of degree k, the term C(k,j) b_j t^j r^k meets: the binomial
            // product (1), its entering sum (1, none for j = k), the 2j roundings of the later
            // Horner steps, the quotient t = s/r raised to j (j), the final product by the
            // scale (1) and the scale r^k itself (k - 1): 3j + k + 2 <= 4k + 1. Two directions
            // in sequence: 4 (m + n) + 2. In float32 binomials above 2^24 (degree > 26) are
            // rounded once from double: one more per direction.
            const int round_binom = (u == unit_roundoff(Real::F32) && std::max(m_dir, n_dir) > 26) ? 1 : 0;
            const int dirs = n_dir >= 0 ? 2 : 1;
            return gamma(4.0 * n + dirs * (1 + round_binom), u);
        }
        case Method::Compensated: return u + 4 * gamma(3.0 * n + 2, u) * gamma(3.0 * n + 2, u);
        case Method::Forward: {
            // Each stepped difference carries its rounding into p: about steps * u * |Delta^k|
            // with |Delta^k| <= (2n/N)^k n^k/k! max|b| -> 2 steps u sum_k (2n)^k / k! per direction.
            const double steps = grid > 1 ? std::ceil((grid - 1) / 2.0) : 0.0;
            auto dir = [&](int d) {
                double s = 0, t = 1;
                for (int k = 0; k <= d; ++k) { s += t; t *= 2.0 * d / (k + 1); }
                return 2 * (steps + d + 1) * u * s;
            };
            return dir(m_dir) + (n_dir >= 0 ? dir(n_dir) : 0.0);
        }
        case Method::Horner: return 0;  // per patch from the power coefficients, below
    }
    return INFINITY;
}

}  // namespace

double error_bound(const EvalJob& job, bool triangular) {
    check_evaluation(job, triangular);
    const double u = unit_roundoff(job.precision);
    const double uout = job.out_type == Real::F32 ? unit_roundoff(Real::F32) : unit_roundoff(Real::F64);
    const int m = job.degu, n = triangular ? job.degu : job.degv, dim = job.dim;
    const int total = triangular ? m : m + n;
    const long npts = triangular ? static_cast<long>(m + 1) * (m + 2) / 2 : static_cast<long>(m + 1) * (n + 1);
    std::vector<double> C(npts * dim);
    double worst = 0;
    for (long p = 0; p < job.patches; ++p) {
        for (long i = 0; i < npts * dim; ++i)
            C[i] = job.ctrl_type == Real::F64 ? static_cast<const double*>(job.ctrl)[p * npts * dim + i]
                                              : static_cast<const float*>(job.ctrl)[p * npts * dim + i];
        if (dim == 4 && !triangular && job.method != Method::Forward) to_standard_form(C.data(), m, n);
        if (dim == 4 && triangular && job.method != Method::Forward) tri_to_standard_form(C.data(), m);
        double mh = 0, mx = 0, wmin = INFINITY;  // max |homogeneous|, max |x/w|, min |w|
        for (long i = 0; i < npts; ++i) {
            const double w = dim == 4 ? std::fabs(C[i * dim + 3]) : 1.0;
            wmin = std::min(wmin, w);
            for (int c = 0; c < dim; ++c) mh = std::max(mh, std::fabs(C[i * dim + c]));
            for (int c = 0; c < 3; ++c) mx = std::max(mx, std::fabs(C[i * dim + c]) / (w > 0 ? w : 1.0));
        }
        double eh;  // bound on the error of each homogeneous component
        if (triangular && job.method == Method::Horner) {
            // Nested Horner: term a_pq x1^p x2^q meets at most 2p + 2q + 2 <= 2d + 2 roundings,
            // so gamma_{2d+2} sum |a_pq| (|x1|, |x2| <= 1), plus u sum |a_pq| for rounding the
            // a_pq to T, worst of the three corner expansions. The conversion in double: a_pq =
            // M_pq (2-D difference of b) with d + 3 roundings, sum_pq M_pq 2^(p+q) = 5^d.
            const std::vector<double> A = triangle_power_coefficients(C.data(), m, dim);
            double sa = 0;
            for (int corner = 0; corner < 3; ++corner)
                for (int c = 0; c < dim; ++c) {
                    double s = 0;
                    for (long i = 0; i < npts; ++i) s += std::fabs(A[(corner * npts + i) * dim + c]);
                    sa = std::max(sa, s);
                }
            eh = (gamma(2.0 * m + 2, u) + u) * sa + gamma(m + 4.0, unit_roundoff(Real::F64)) * std::pow(5.0, m) * mh;
        } else if (triangular && job.method == Method::VS) {
            // t1 = x1/x0, t2 = x2/x0 in [0, 1] (x0 the largest coordinate): the term (j, k) meets
            // the binomial products (2), Horner (2j + 2k + 2), the powers of t1, t2 (j + k) and
            // x0^d (d - 1 products, and the final one): 3j + 3k + d + 4 <= 4d + 4 roundings,
            // relative to the non-negative sum, i.e. cond. In float32 binomials above 2^24
            // (d > 26) are rounded once from double: two more.
            eh = gamma(4.0 * m + 4 + (job.precision == Real::F32 && m > 26 ? 2 : 0), u) * mh;
        } else if (triangular && job.method == Method::Forward) {
            // Every grid row is a degree-d curve (control points from the blossom in double:
            // convex combinations, gamma_{3d+2}(double) max|b|) stepped by forward_curve over at
            // most N points: the tensor's per-direction factor once.
            eh = method_factor(job.method, m, u, job.grid, m, -1) * mh +
                 gamma(3.0 * m + 2, unit_roundoff(Real::F64)) * mh;
        } else if (job.method == Method::Horner) {
            // Horner's error is gamma_2n sum |a_kl|; the conversion in double adds about
            // gamma_{n+4} 3^n max|b| (double), and rounding the a_kl to T adds u sum |a_kl|.
            // The evaluator expands about the nearest corner: take the worst of the four.
            double sa = 0;
            for (int fu = 0; fu < 2; ++fu)
                for (int fv = 0; fv < 2; ++fv) {
                    const std::vector<double> F = flipped_net(C.data(), m, n, dim, fu, fv);
                    const std::vector<double> A = power_coefficients(F.data(), m, n, dim);
                    for (int c = 0; c < dim; ++c) {
                        double s = 0;
                        for (long i = 0; i < npts; ++i) s += std::fabs(A[i * dim + c]);
                        sa = std::max(sa, s);
                    }
                }
            eh = (gamma(2.0 * total + 2, u) + u) * sa + gamma(total + 4.0, unit_roundoff(Real::F64)) * std::pow(3.0, total) * mh;
        } else {
            eh = method_factor(job.method, total, u, job.grid, m, n) * mh;
        }
        // S = X / W: (|dX| + |S| |dW|) / |W| plus the division's rounding; then the output's.
        // In float32 the parameters themselves round (s, and r on grids): |dp| <= u |s p'(s)|
        // + u |r dp/dr| <= 2 u (2 total) max|b|.
        if (job.precision == Real::F32) eh += 4.0 * total * u * mh;
        double bound = dim == 4 ? (eh + mx * eh) / wmin + u * mx : eh;
        bound += uout * mx;
        worst = std::max(worst, bound);
    }
    return worst;
}

}  // namespace bezcore
