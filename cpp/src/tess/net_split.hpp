// Internal: Bezier nets cut at parameter 1/2 (de Casteljau). The bounds' pieces (net_bounds.cpp)
// and tessellate's sub-patches (split=) use this one midpoint split, so a side shared by two
// patches is cut into the same halves, bit for bit, from either patch and in either direction.
#pragma once
#include <vector>

namespace bezcore::tess {

// De Casteljau at 1/2 of the curve c[0..n] into left[0..n] and right[0..n]: points of `dim`
// doubles (at most 4), `stride` doubles apart in all three arrays. Each step is (a + b) / 2,
// symmetric in a and b, so a reversed curve gives the mirrored halves bit for bit.
void halve_curve(const double* c, int n, long stride, int dim, double* left, double* right);

// The k x k sub-patches (k a power of two, 1 to 64) of P tensor nets of degree (m, n), points
// row-major a * (n + 1) + b (a along u) of `dim` doubles (homogeneous for rational nets).
// Sub-patch (i, j), the parameters [i, i + 1] / k x [j, j + 1] / k of patch p, is patch
// p * k * k + i * k + j of the result. Halving k times in each direction (u, then v, per
// halving), so every sub-patch side on a patch side is that side's own halves of halves.
std::vector<double> split_tensor_nets(const double* ctrl, long P, int m, int n, int dim, int k);

}  // namespace bezcore::tess
