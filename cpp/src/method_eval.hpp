// Internal: evaluation with the methods other than the float64 Bernstein fast path
// (eval_methods.cpp), per point in the job's working precision.
#pragma once
#include <vector>

#include "bezcore/evaluate.hpp"

namespace bezcore {

// Runs a checked job (weights already checked) over its patches on `threads` threads.
// Throws EvaluationError for a method/option it does not support or a weight vanishing at a point.
void evaluate_with_method(const EvalJob& job, bool triangular, int threads);

// Binomial rows C(q, 0..q), q = 0..n, in double (exact for n <= kMaxExactBinomialDegree),
// as the (n+1)^2 table bz_to_power reads.
std::vector<double> binomial_table(int n);
constexpr int kMaxExactBinomialDegree = 56;
// Triangles' Horner conversion multiplies two binomials (a multinomial <= 3^d): exact in
// double while 3^d < 2^53.
constexpr int kMaxTriangleHornerDegree = 33;

// Power-basis coefficients of a triangle C (degree d, BezierView order, double) about each
// corner in its cyclic frame (bz_tri_to_power): 3 sets of (d+1)(d+2)/2 * dim values.
std::vector<double> triangle_power_coefficients(const double* C, int d, int dim);

// Bernstein control points ((d+1) * dim, double) of row a of an N-point triangular grid
// (w = a/(N-1)), from (1-w, 0, w) to (0, 1-w, w).
std::vector<double> triangle_row_curve(const double* C, int d, int dim, int a, int N);

// The net of a tensor patch C (row-major, double) mirrored in u when fu and in v when fv:
// Horner expands about the corner nearest the point, so each corner gets its own net.
std::vector<double> flipped_net(const double* C, int m, int n, int dim, bool fu, bool fv);

// Power-basis coefficients A[(k*(n+1) + l)*dim + c] of a tensor patch C (row-major, double).
std::vector<double> power_coefficients(const double* C, int m, int n, int dim);

// One curve (n+1 control points P[i*stride + c], dim components, double) by forward
// differencing on the grid s_j = j/(N-1) in the working precision T, into out (N x dim).
// two_sided: the second half steps back from s = 1 (exact ends, half the drift).
template <typename T>
void forward_curve(int n, int dim, const double* P, int stride, int N, bool two_sided, T* out);

}  // namespace bezcore
