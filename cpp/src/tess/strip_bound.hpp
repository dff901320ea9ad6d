// Internal: the bound of a tensor stitch's strip triangles (stitch.hpp), the triangles between a
// side and the inner grid that the grid's cell bound does not cover (docs/TESSELLATION.md,
// "Strips of tensor patches").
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
// that hold them), the tolerance their least eps. False when a piece is not bounded.
bool strip_certified(const LocalMesh& m, int side, const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps);

}  // namespace bezcore::tess
