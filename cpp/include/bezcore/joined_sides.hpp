// Sides that two patches share with other control points (a degree-elevated copy of the side,
// or its points rounded apart, as in data written with few digits) joined to one curve, so
// that both patches take one level and one set of vertices along it: without this their
// levels and bits differ and the mesh cracks there (docs/TESSELLATION.md, "Joined sides").
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/adaptive_tessellation.hpp"

namespace bezcore {

// For one batch: the curves its sides take instead of their own (TessBatch::side_curve).
struct JoinedSides {
    std::vector<std::int32_t> curve;   // P x 4: the side's curve in the lists below, -1 for its own
    std::vector<std::int32_t> degree;  // J: each curve's degree
    std::vector<double> points;        // J x (max_degree + 1) x 3, each in its side's direction
    int max_degree = 0;
};

// One side joined to another's curve: batch, patch and side of each, and whether the two run
// in opposite directions.
struct SideJoin {
    int batch = 0, side = 0, curve_batch = 0, curve_side = 0;
    long patch = 0, curve_patch = 0;
    bool opposite = false;
};

struct JoinReport {
    std::vector<SideJoin> joins;  // every side that takes another patch's curve
    double gap = 0;        // the largest distance between such a side's control points and the curve's, at one degree,
                           // or between a moved corner and where it moved (below)
    double gap_ratio = 0;  // the largest such distance over the curve's size
    // Corners moved where sides were joined whose end points differ: M x 6 doubles, a point
    // (Euclidean, as the side gave it) and the point every patch corner there takes instead,
    // sorted by the first (point_order). TessBatch::corner_moves.
    std::vector<double> corner_moves;
};

// The order corner_moves is sorted in: x, then y, then z (-0 and +0 the same).
bool point_order(const double* a, const double* b);

// Where corner_moves (count pairs) moves the point p: its `to`, or null.
const double* moved_corner(const double* moves, long count, const double* p);

// Sides of every batch compared with each other: polynomial ones (a rational side of one weight
// throughout as the polynomial curve of its Euclidean points), with finite points (and a
// finite size and point at 1/2: not within a factor of two of the largest double) and two
// different end points. Sides with the same two end points (the same values) whose control
// points, the lower degree raised, lie within `tolerance` (>= 0) times the size of the lower
// degree's curve (the diagonal of its control points' box) of each other are one curve: the
// lowest degree's (the first in batch, patch and side order among equals). Where the sides'
// points are already the same, nothing changes. Then the sides that found no partner so are
// compared the same way with end points that differ (within the tolerance, as the other
// points): a rational side of one weight w whose x w / w is not x, or end points rounded apart.
// Their corners then move onto the curve's end points (report.corner_moves, which the
// tessellation takes with the curves).
std::vector<JoinedSides> join_sides(const std::vector<TessBatch>& batches, double tolerance, JoinReport& report);

}  // namespace bezcore
