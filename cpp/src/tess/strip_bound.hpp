// Internal: the bound of a stitch's strip triangles (stitch.hpp), the triangles between a side
// and the inner grid or lattice that the cell bound does not cover (docs/TESSELLATION.md,
// "Strips of tensor patches", "Strips of triangular patches").
#pragma once
#include <vector>

#include "net_bounds.hpp"
#include "stitch.hpp"

namespace bezcore::tess {

// How far across side s's strip of a stitch with an inner grid reaches: the distance of its
// line (the grid's outer row) from the side.
double strip_depth(const LocalMesh& m, int side);

// Whether every triangle of side s's strip is within its tolerance by the interpolation bound
// (strip_bound.cpp): R^2 / 2 for the triangle's least enclosing circle in the metric of
// (M_aa + t M_ac) a^2 + (M_cc + M_ac / t) c^2 (a, c along and across the side), at most the box
// bound (1/8)(a^2 M_aa + 2 a c M_ac + c^2 M_cc) of its extents. The M are the largest sups of
// the strip pieces it overlaps (TensorNetBounds::strip(side, strip_depth(m, side)), or pieces
// that hold them), the tolerance their least eps. A triangle whose pieces all lie outside one
// frustum plane (PieceView) passes; one whose pieces include a clamped one otherwise fails.
// False when a piece is not bounded.
bool strip_certified(const LocalMesh& m, int side, const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps);

// Triangular patches: the largest ratio, over the triangles of tris[3 * begin .. 3 * end), of
// the edge-direction bound (triangle_interp_bound) to the tolerance, with the largest sups and
// least tolerance of the pieces that hold each triangle: of triangle_pieces, those whose ranges
// of s, t and s + t meet the triangle's; or of triangle_strip(side, depth), those whose range
// along the side meets the triangle's. Infinity for a triangle reaching farther than depth from
// the side or needing a piece without a bound (or a clamped one, unless its pieces all lie
// outside one frustum plane: then it counts 0); 0 for none. At most 1: within the tolerance.
double triangles_ratio(const LocalMesh& m, int begin, int end, const std::vector<SurfacePiece>& pieces,
                       const std::vector<double>& eps);
double triangles_ratio(const LocalMesh& m, int begin, int end, int side, double depth,
                       const std::vector<TriangleStripPiece>& pieces, const std::vector<double>& eps);

}  // namespace bezcore::tess
