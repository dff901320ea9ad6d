// Internal: conservative culling tests on a patch's control net (positive weights only; a net
// with a weight <= 0 is never culled).
#pragma once
#include "net_bounds.hpp"

namespace bezcore::tess {

// The planes of the view frustum (bit 0 left, 1 right, 2 bottom, 3 top, 4 near; reversed z has
// no far plane) that every control point lies strictly outside of: the convex hull, and so the
// patch or piece, is then outside each of them. 0 when none (or a weight is not positive).
// world_to_clip: row-major 4x4.
unsigned outside_planes(const NetPoint* P, int count, const double* world_to_clip);
// The same for a net on screen (the tessellator's to_screen: x, y in pixels from the centre,
// weights w W > 0, every point in front of the near plane): the side planes at x = -+half_w,
// y = -+half_h, the same bits.
unsigned outside_screen(const NetPoint* P, int count, double half_w, double half_h);
// The patch is off-screen: outside_planes is not 0.
bool outside_frustum(const NetPoint* P, int count, const double* world_to_clip);

// True when the patch faces away from `eye` everywhere: every Bernstein coefficient of
// D = G . (G_u x G_v), G the net w_i (X_i - eye), is positive. D = w^3 (S - E) . (S_u x S_v), so
// D > 0 means the oriented normal S_u x S_v points away from the eye. Tensor degree (m, n),
// triangles degree d (n ignored). Degrees above 10 are never culled (the product has degree 3m-1).
bool faces_away(const NetPoint* P, int m, int n, bool triangular, const double* eye);

// The same per piece of a tensor patch (kPieces x kPieces, index pu * kPieces + pv over
// [pu, pu + 1] / kPieces x [pv, pv + 1] / kPieces, as tensor_pieces): back[k] when D's
// coefficients on piece k (de Casteljau) are all positive, with the whole patch's margin, so
// the surface over that piece faces away. False (and every back[k] false) when none does.
bool back_facing_pieces(const NetPoint* P, int m, int n, const double* eye, bool back[kPieces * kPieces]);

}  // namespace bezcore::tess
