// Internal: does a rational patch's weight vanish (or change sign) in its domain?
#pragma once

namespace bezcore {

// Tensor-product weights w[a*(n+1) + b]. True when the weight polynomial has a zero in
// [0,1]^2 or cannot be shown zero-free by subdividing to `depth` levels (conservative).
bool tensor_weight_may_vanish(const double* w, int m, int n, int depth = 6);

// Triangular weights in BezierView order: true unless all weights share one strict sign.
bool triangle_weight_may_vanish(const double* w, int d);

}  // namespace bezcore
