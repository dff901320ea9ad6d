// Sides that two patches share with other control points (a degree-elevated copy of the side,
// or its points rounded apart, as in data written with few digits) joined to one curve, so
// that both patches take one level and one set of vertices along it: without this their
// levels and bits differ and the mesh cracks there (docs/TESSELLATION.md, "Joined sides").
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/adaptive_tessellation.hpp"

namespace bezcore {

// For one batch: the curves its sides take instead of their own (TessBatch::side_degree).
struct JoinedSides {
    std::vector<std::int32_t> degree;  // P x 4: the curve's degree, -1 for the side's own
    std::vector<double> points;        // P x 4 x (max_degree + 1) x 3, in the side's direction
    int max_degree = 0;
    long joined = 0;  // sides of this batch that take another patch's curve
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
    double gap = 0;  // the largest distance between such a side's control points and the curve's, at one degree
};

// Sides of every batch compared with each other: polynomial ones (a rational side of one weight
// throughout as the polynomial curve of its Euclidean points), not collapsed to a point, with
// two different end points. Sides with the same two end points (the same values) whose control
// points, the lower degree raised to the higher, lie within `tolerance` (scene units, >= 0) of
// each other are one curve: the lowest degree's (the first in batch, patch and side order among
// equals). Where the sides' points are already the same, nothing changes.
std::vector<JoinedSides> join_sides(const std::vector<TessBatch>& batches, double tolerance, JoinReport* report);

}  // namespace bezcore
