// Internal: conservative culling tests on a patch's control net (positive weights only; a net
// with a weight <= 0 is never culled).
#pragma once
#include "net_bounds.hpp"

namespace bezcore::tess {

// True when every control point lies strictly outside one plane of the view frustum (left,
// right, bottom, top, near; reversed z has no far plane): the convex hull, and so the patch,
// is then off-screen. world_to_clip: row-major 4x4.
bool outside_frustum(const NetPoint* P, int count, const double* world_to_clip);

// True when the patch faces away from `eye` everywhere: every Bernstein coefficient of
// D = G . (G_u x G_v), G the net w_i (X_i - eye), is positive. D = w^3 (S - E) . (S_u x S_v), so
// D > 0 means the oriented normal S_u x S_v points away from the eye. Tensor degree (m, n),
// triangles degree d (n ignored). Degrees above 10 are never culled (the product has degree 3m-1).
bool faces_away(const NetPoint* P, int m, int n, bool triangular, const double* eye);

}  // namespace bezcore::tess
