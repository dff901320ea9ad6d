// Internal: which control points of a patch lie on each of its sides, in the side's own
// direction (the order stitch.hpp's sides run in).
#pragma once
#include <vector>

#include "bezcore/adaptive_tessellation.hpp"

namespace bezcore::tess {

// Tensor (degree (m, n), points a * (n + 1) + b): 0 v = 0 and 2 v = 1 along u, 3 u = 0 and
// 1 u = 1 along v. Triangles (BezierView order, total degree d): 0 w = 0, 1 u = 0, 2 v = 0.
std::vector<int> side_indices(const TessBatch& b, int side);

}  // namespace bezcore::tess
