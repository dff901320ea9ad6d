// Internal: rational nets with zero weights (points at infinity, as in the semicircle with
// weights 1, 0, 1) made boundable. The bounds of net_bounds.hpp take Euclidean points, which a
// zero weight does not have; raising the degree describes the same surface by a net whose
// weights are averages of neighbouring ones, so a zero between positive weights turns positive.
#pragma once
#include <vector>

namespace bezcore::tess {

// A control point in homogeneous coordinates (x w, y w, z w, w), as the file gives it.
struct HomogeneousPoint {
    double h[4];
};

// Steps of raising at most; a net that still has a zero weight keeps the fallback level
// (docs/TESSELLATION.md).
constexpr int kMaxZeroWeightElevations = 4;

bool has_zero_weight(const std::vector<HomogeneousPoint>& net);

// The same surface of degree (m + 1, n): row-major net, u outer (rows of n + 1 points); a curve
// is the case n = 0. Inner point i of a column is (i P[i-1] + (m + 1 - i) P[i]) / (m + 1), the
// ends are copied, so a curve and its reverse give mirrored nets bit for bit.
std::vector<HomogeneousPoint> elevate_u(const std::vector<HomogeneousPoint>& net, int m, int n);
// The same surface of degree (m, n + 1).
std::vector<HomogeneousPoint> elevate_v(const std::vector<HomogeneousPoint>& net, int m, int n);

// Raises the degree of a net with a zero weight (each step in v if a zero lies off the first
// and last columns, and in u if one lies off the first and last rows on the first or last
// column; curves, n = 0, in u) until none is zero, at most kMaxZeroWeightElevations steps and to kMaxEvalDegree; true when
// none is left (false: net, m and n are raised as far as they went). A net without zero
// weights is left as it is.
bool elevate_past_zero_weights(std::vector<HomogeneousPoint>& net, int& m, int& n);

}  // namespace bezcore::tess
