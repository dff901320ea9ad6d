// Sides shared with other control points joined to one curve (joined_sides.hpp).
#include "bezcore/joined_sides.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <tuple>

#include "patch_sides.hpp"

namespace bezcore {

bool point_order(const double* a, const double* b) {
    for (int c = 0; c < 3; ++c)
        if (a[c] != b[c]) return a[c] < b[c];
    return false;
}

const double* moved_corner(const double* moves, long count, const double* p) {
    long lo = 0, hi = count;  // the first pair whose `from` is not before p
    while (lo < hi) {
        const long mid = lo + (hi - lo) / 2;
        if (point_order(moves + mid * 6, p)) lo = mid + 1;
        else hi = mid;
    }
    if (lo == count) return nullptr;
    const double* from = moves + lo * 6;
    return from[0] == p[0] && from[1] == p[1] && from[2] == p[2] ? from + 3 : nullptr;
}

namespace {

struct Side {
    int batch = 0;
    long patch = 0;
    int side = 0;
    bool reversed = false;    // pts run from the side's last control point to its first
    std::vector<double> pts;  // Euclidean, (degree + 1) x 3, the smaller end point first
    double extent = 0;        // the diagonal of the points' box: the curve's size
    double mid[3] = {0, 0, 0};  // the curve at 1/2, for the grid search
    bool paired = false;        // joined to another side, or the same points as one
    int degree() const { return static_cast<int>(pts.size() / 3) - 1; }
    const double* first() const { return pts.data(); }
    const double* last() const { return pts.data() + pts.size() - 3; }
};

// A side that takes another's curve; `flip`: the curve's points run the other way from the
// side's (only where their end points differ: equal ones sort alike).
struct Join {
    const Side* side;
    const Side* curve;
    bool flip;
    double gap;
    bool near_ends = false;  // made by the second step (end points that may differ)
};

bool point_equal(const double* a, const double* b) { return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; }

// Side s of patch p as Euclidean points in its own direction, or false where it does not take
// part: a rational side whose weights vary, points not finite, or end points that coincide.
bool side_points(const TessBatch& b, const std::vector<int>& idx, long p, std::vector<double>& out) {
    const long npts = b.triangular ? static_cast<long>(b.degu + 1) * (b.degu + 2) / 2
                                   : static_cast<long>(b.degu + 1) * (b.degv + 1);
    const double* ctrl = b.ctrl + p * npts * b.dim;
    out.clear();
    const double w0 = b.dim == 4 ? ctrl[idx[0] * 4 + 3] : 1.0;
    if (!(w0 != 0) || !std::isfinite(w0)) return false;
    for (int i : idx) {
        if (b.dim == 4 && ctrl[i * 4 + 3] != w0) return false;
        for (int c = 0; c < 3; ++c) {
            // (the tessellator's division: a side of one weight is ctrl / w there too)
            const double x = b.dim == 4 ? ctrl[i * 4 + c] / ctrl[i * 4 + 3] : ctrl[i * 3 + c];
            if (!std::isfinite(x)) return false;
            out.push_back(x);
        }
    }
    return !point_equal(out.data(), out.data() + out.size() - 3);
}

// The curve's size and its point at 1/2 (de Casteljau, halves added so that nothing
// overflows), for the grid search; false where either is not finite (such a side stays its
// own: its points are within a factor of two of the largest double).
bool measure(Side& s, std::vector<double>& x) {
    double lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = s.pts[c];
    for (std::size_t i = 0; i < s.pts.size(); i += 3)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], s.pts[i + c]);
            hi[c] = std::max(hi[c], s.pts[i + c]);
        }
    s.extent = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    x.resize(s.pts.size() / 3);
    for (int c = 0; c < 3; ++c) {
        for (std::size_t i = 0; i < x.size(); ++i) x[i] = s.pts[i * 3 + c];
        for (std::size_t r = 1; r < x.size(); ++r)
            for (std::size_t i = 0; i + r < x.size(); ++i) x[i] = 0.5 * x[i] + 0.5 * x[i + 1];
        s.mid[c] = x[0];
    }
    return std::isfinite(s.extent) && std::isfinite(s.mid[0]) && std::isfinite(s.mid[1]) && std::isfinite(s.mid[2]);
}

// The grid cell of a point, cells `size` wide (indices clamped: a cell shared by far points
// costs comparisons, never a join).
std::array<std::int64_t, 3> cell(const double* p, double size) {
    std::array<std::int64_t, 3> k{};
    for (int c = 0; c < 3; ++c) k[c] = static_cast<std::int64_t>(std::clamp(std::floor(p[c] / size), -4e18, 4e18));
    return k;
}

// `pts` raised to degree `to` into `out` (float64; the comparison's only, never a vertex).
void raise(const std::vector<double>& pts, int to, std::vector<double>& out, std::vector<double>& scratch) {
    out = pts;
    for (int n = static_cast<int>(pts.size() / 3) - 1; n < to; ++n) {
        scratch.assign((n + 2) * 3, 0.0);
        for (int c = 0; c < 3; ++c) {
            scratch[c] = out[c];
            scratch[(n + 1) * 3 + c] = out[n * 3 + c];
        }
        for (int i = 1; i <= n; ++i) {
            const double a = static_cast<double>(i) / (n + 1);
            for (int c = 0; c < 3; ++c) scratch[i * 3 + c] = a * out[(i - 1) * 3 + c] + (1 - a) * out[i * 3 + c];
        }
        out.swap(scratch);
    }
}

// The largest distance between the control points of `lower` (raised; run backwards where
// `flip`) and `higher`.
double gap(const Side& lower, const Side& higher, std::vector<double>& raised, std::vector<double>& scratch,
           bool flip = false) {
    raise(lower.pts, higher.degree(), raised, scratch);
    double g = 0;
    const std::size_t n = raised.size();
    for (std::size_t i = 0; i < n; i += 3) {
        const double* r = raised.data() + (flip ? n - 3 - i : i);
        g = std::max(g, std::hypot(r[0] - higher.pts[i], r[1] - higher.pts[i + 1], r[2] - higher.pts[i + 2]));
    }
    return g;
}

double distance(const double* a, const double* b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

// Where the point at 1/2 may lie from another curve's within `reach` of its points: also the
// two points' rounding. Each of at most 64 halvings (kMaxEvalDegree) rounds by half an ulp of
// the largest coordinate, so 2^-44 of it covers both four times over (and 64 subnormal steps
// the smallest points). 1e-9 of it, as before, put every side of a scene far from the origin
// (sizes below 1e-9 of the coordinates) in one cell: 32,000 sides compared each with each.
double mid_window(double reach, const Side& s) {
    double scale = 0;
    for (double x : s.pts) scale = std::max(scale, std::fabs(x));
    return reach + std::ldexp(scale, -44) + 64 * std::numeric_limits<double>::denorm_min();
}

bool side_order(const Side* a, const Side* b) {
    if (a->degree() != b->degree()) return a->degree() < b->degree();
    if (a->batch != b->batch) return a->batch < b->batch;
    return a->patch != b->patch ? a->patch < b->patch : a->side < b->side;
}


// Sides with the same two end points, joined within the tolerance (join_sides' first step).
// `sides` sorted by end points, then side_order.
void join_equal_ends(const std::vector<Side*>& order, double tolerance, std::vector<Join>& joins) {
    auto ends_less = [](const Side& a, const Side& b) {
        if (!point_equal(a.first(), b.first())) return point_order(a.first(), b.first());
        return point_order(a.last(), b.last());
    };
    auto sides = [&](std::size_t i) -> Side& { return *order[i]; };
    // Each side's curve: the first side of its group, in that order, within the tolerance. Two
    // curves that close have their points at 1/2 within the gap too, so only the curves whose
    // point there lies in the same or a neighbouring cell of a grid as wide as the group's
    // widest tolerance are compared (many curves between two points, as the gores of a
    // sphere, would otherwise compare each with each).
    std::vector<double> raised, scratch;
    for (std::size_t g = 0; g < order.size();) {
        std::size_t end = g + 1;
        while (end < order.size() && !ends_less(sides(g), sides(end))) ++end;
        if (end - g >= 2) {
            double window = 0;
            for (std::size_t i = g; i < end; ++i) window = std::max(window, mid_window(tolerance * sides(i).extent, sides(i)));
            std::map<std::array<std::int64_t, 3>, std::vector<std::size_t>> curves;  // cell -> curves
            for (std::size_t i = g; i < end; ++i) {
                Side& s = sides(i);
                std::size_t taken = end;
                double taken_gap = 0;
                const std::array<std::int64_t, 3> at = cell(s.mid, window);
                for (int n = 0; n < 27; ++n) {
                    std::array<std::int64_t, 3> k = at;
                    k[0] += n % 3 - 1;
                    k[1] += n / 3 % 3 - 1;
                    k[2] += n / 9 - 1;
                    const auto found = curves.find(k);
                    if (found == curves.end()) continue;
                    for (std::size_t ci : found->second) {
                        if (ci > taken) continue;  // the first in order wins
                        const Side& c = sides(ci);
                        const double d = gap(c, s, raised, scratch);
                        if (d <= tolerance * c.extent) {
                            taken = ci;
                            taken_gap = d;
                        }
                    }
                }
                if (taken == end) {
                    curves[at].push_back(i);
                    continue;
                }
                s.paired = sides(taken).paired = true;
                if (sides(taken).pts != s.pts) joins.push_back({&s, &sides(taken), false, taken_gap});
            }
        }
        g = end;
    }
}

// A cell of one of join_near_ends' grids: the power of two of its width, and its indices.
struct CellKey {
    int exponent = 0;
    std::array<std::int64_t, 3> at{};
    bool operator==(const CellKey& o) const { return exponent == o.exponent && at == o.at; }
};

std::uint64_t cell_hash(const CellKey& k) {
    std::uint64_t h = static_cast<std::uint64_t>(k.exponent) * 0x9E3779B97F4A7C15ull;
    for (std::int64_t x : k.at) {  // (splitmix64's finaliser on each index in turn)
        h ^= static_cast<std::uint64_t>(x) + 0x9E3779B97F4A7C15ull + (h << 6) + (h >> 2);
        h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ull;
        h = (h ^ (h >> 27)) * 0x94D049BB133111EBull;
        h ^= h >> 31;
    }
    return h;
}

// Entries filed by cell: an open-addressing table of cells (linear probing, at most half
// full), each the head of a list through `next`, with no allocation per cell or entry.
class CellTable {
public:
    explicit CellTable(std::size_t entries) : next_(entries, -1) {
        std::size_t n = 16;
        while (n < 2 * entries) n *= 2;
        keys_.resize(n);
        heads_.assign(n, -1);
    }
    // The first entry filed in cell k (then next(i)), or -1.
    std::int32_t first(const CellKey& k) const {
        for (std::size_t at = slot(k);; at = (at + 1) & (keys_.size() - 1)) {
            if (heads_[at] < 0) return -1;
            if (keys_[at] == k) return heads_[at];
        }
    }
    std::int32_t next(std::int32_t i) const { return next_[i]; }
    void file(const CellKey& k, std::int32_t i) {
        std::size_t at = slot(k);
        while (heads_[at] >= 0 && !(keys_[at] == k)) at = (at + 1) & (keys_.size() - 1);
        keys_[at] = k;
        next_[i] = heads_[at];
        heads_[at] = i;
    }

private:
    std::size_t slot(const CellKey& k) const { return static_cast<std::size_t>(cell_hash(k)) & (keys_.size() - 1); }
    std::vector<CellKey> keys_;
    std::vector<std::int32_t> heads_, next_;
};

// What join_near_ends reads of a side, side by side in its order (the sides themselves lie
// scattered, each with its points on the heap).
struct Alone {
    double first[3], last[3];
    double extent, reach, window;
    Side* side;
};

// The sides left without a partner compared again with end points that may differ, within the
// tolerance as every other point (join_sides' second step). A side's two ends must lie further
// apart than twice its reach, so that a join never draws them together. The candidates:
// - A curve is filed by each of its two end points (so that a side finds it by its first end
//   point, running either way), in the grid of the power of two 2^e at or above its window
//   (mid_window), whose cells are 16 times as wide. (By the points at 1/2, as the first step
//   files, every side through one point, spokes of a wheel, fell in one cell: 16,000 patches
//   took 2.8 s.)
// - A curve a side takes has its degree or a lower one. Raised, its control points lie in its
//   own points' hull, and they lie within the tolerance times its size of the side's, so its
//   size is at least the side's over 1 + 3.5 times the tolerance (the raising can shrink the
//   box: a quadratic's raised to a cubic is 2/3 as tall, so there is no bound the other way),
//   and at a tolerance up to 0.01 its window at least the side's over 1.0625: a side looks in
//   the grids from the power of two that reaches up (all of them at larger tolerances).
// - In a grid it looks in its cell, and in the next one along each axis where it lies within
//   the grid's widest window (1/16 of a cell) of the cell's edge: 1.4 cells on average, where
//   2 x 2 x 2 cells of a grid as wide as the window cost a look-up each.
void join_near_ends(std::vector<Side>& sides, double tolerance, std::vector<Join>& joins) {
    if (!(tolerance > 0)) return;
    std::vector<Side*> lonely;
    for (Side& s : sides)
        if (!s.paired) lonely.push_back(&s);
    std::sort(lonely.begin(), lonely.end(), side_order);
    std::vector<Alone> alone;
    alone.reserve(lonely.size());
    for (Side* s : lonely) {
        Alone a{};
        std::copy(s->first(), s->first() + 3, a.first);
        std::copy(s->last(), s->last() + 3, a.last);
        a.extent = s->extent;
        a.reach = tolerance * s->extent;
        a.window = mid_window(a.reach, *s);
        a.side = s;
        if (distance(a.first, a.last) > 2 * a.reach) alone.push_back(a);
    }
    if (alone.size() > static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max() / 2))
        throw std::length_error("join_sides: too many sides");
    CellTable cells(2 * alone.size());
    std::vector<int> exponents;  // the grids filed into, ascending
    const double spread = tolerance <= 0.01 ? 1.0625 : std::numeric_limits<double>::infinity();
    std::vector<double> raised, scratch;
    for (std::size_t i = 0; i < alone.size(); ++i) {
        const Alone& s = alone[i];
        int lowest = std::numeric_limits<int>::min();
        if (std::isfinite(spread)) std::frexp(s.window / spread, &lowest);
        std::int32_t taken = -1;
        bool taken_flip = false;
        double taken_gap = 0;
        for (auto e = std::lower_bound(exponents.begin(), exponents.end(), lowest); e != exponents.end(); ++e) {
            const double width = std::ldexp(1.0, *e + 4);
            const double near_edge = 1.0 / 16;  // (in cells: every window filed in this grid is at most 2^e)
            const std::array<std::int64_t, 3> at = cell(s.first, width);
            std::array<std::int64_t, 3> step{};
            for (int c = 0; c < 3; ++c) {
                const double in = s.first[c] / width - static_cast<double>(at[c]);
                step[c] = in < near_edge ? -1 : in > 1 - near_edge ? 1 : 0;
            }
            for (int n = 0; n < 8; ++n) {
                CellKey k{*e, at};
                bool used = true;
                for (int c = 0; c < 3; ++c)
                    if (n >> c & 1) {
                        used = used && step[c] != 0;
                        k.at[c] += step[c];
                    }
                if (!used) continue;
                for (std::int32_t entry = cells.first(k); entry >= 0; entry = cells.next(entry)) {
                    const std::int32_t ci = entry / 2;  // (each curve is filed twice, by either end)
                    if (taken >= 0 && ci > taken) continue;  // the first in order wins
                    const Alone& c = alone[ci];
                    const bool flip = distance(c.first, s.last) < distance(c.first, s.first);
                    const double near = tolerance * c.extent;
                    if (!(distance(c.first, flip ? s.last : s.first) <= near &&
                          distance(c.last, flip ? s.first : s.last) <= near))
                        continue;  // (the end points alone are too far apart)
                    const double d = gap(*c.side, *s.side, raised, scratch, flip);
                    if (d <= near) {
                        taken = ci;
                        taken_flip = flip;
                        taken_gap = d;
                    }
                }
            }
        }
        if (taken < 0) {
            int exponent = 0;
            std::frexp(s.window, &exponent);  // 2^exponent >= the window
            for (int end = 0; end < 2; ++end)
                cells.file({exponent, cell(end ? s.last : s.first, std::ldexp(1.0, exponent + 4))},
                           static_cast<std::int32_t>(2 * i + end));
            const auto e = std::lower_bound(exponents.begin(), exponents.end(), exponent);
            if (e == exponents.end() || *e != exponent) exponents.insert(e, exponent);
            continue;
        }
        s.side->paired = alone[taken].side->paired = true;
        joins.push_back({s.side, alone[taken].side, taken_flip, taken_gap, true});
    }
}

// Where joined sides' end points differ: every such point, and every other point drawn to it
// through a chain of such joins, moves to one point of the group, the least (point_order) of
// the curves' end points there, so that every patch corner there takes one value. Returns
// the largest move, and its ratio to the smallest curve size of the joins in its group;
// `sizes`, per move, that smallest size.
std::pair<double, double> move_corners(const std::vector<Join>& joins, std::vector<double>& moves,
                                       std::vector<double>& sizes) {
    struct Ordered {
        bool operator()(const std::array<double, 3>& a, const std::array<double, 3>& b) const {
            return point_order(a.data(), b.data());
        }
    };
    std::map<std::array<double, 3>, int, Ordered> index;
    std::vector<int> parent;
    std::vector<bool> curve_end;
    std::vector<double> extent;
    auto node = [&](const double* p, bool is_curve, double size) {
        const auto [it, fresh] = index.try_emplace({p[0], p[1], p[2]}, static_cast<int>(parent.size()));
        if (fresh) {
            parent.push_back(it->second);
            curve_end.push_back(false);
            extent.push_back(size);
        }
        curve_end[it->second] = curve_end[it->second] || is_curve;
        extent[it->second] = std::min(extent[it->second], size);
        return it->second;
    };
    auto root = [&](int a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (const Join& j : joins)
        for (int end = 0; end < 2; ++end) {
            const double* p = end == 0 ? j.side->first() : j.side->last();
            const double* q = (end == 0) != j.flip ? j.curve->first() : j.curve->last();
            if (point_equal(p, q)) continue;
            const int a = root(node(p, false, j.curve->extent)), b = root(node(q, true, j.curve->extent));
            parent[std::max(a, b)] = std::min(a, b);
        }
    std::vector<const double*> target(parent.size(), nullptr);
    std::vector<double> smallest(parent.size(), std::numeric_limits<double>::infinity());
    for (const auto& [p, i] : index) {  // in point order: a group's first curve end point is its least
        const int r = root(i);
        if (curve_end[i] && !target[r]) target[r] = p.data();
        smallest[r] = std::min(smallest[r], extent[i]);
    }
    double widest = 0, widest_ratio = 0;
    moves.clear();
    sizes.clear();
    for (const auto& [p, i] : index) {
        const int r = root(i);
        if (point_equal(p.data(), target[r])) continue;
        moves.insert(moves.end(), p.begin(), p.end());
        moves.insert(moves.end(), target[r], target[r] + 3);
        sizes.push_back(smallest[r]);
        const double d = distance(p.data(), target[r]);
        widest = std::max(widest, d);
        if (smallest[r] > 0) widest_ratio = std::max(widest_ratio, d / smallest[r]);
    }
    return {widest, widest_ratio};
}

// The points corners move to (after corner_moves) where a move bends some side of some patch,
// joined or not, by more than the tolerance times that side's size (the diagonal of its
// Euclidean control points' box): two ends of a patch's short side drawn onto one point (a
// strip thinner than the tolerance, its long sides joined to each other), or a chain of joins
// that carries a corner further than a side there can take. A side whose two ends draw
// together is bent by half their distance at least, so only a loop much longer than that
// distance (a seam that closes) may. A side no larger than 1/64 of the moves' reach (the
// tolerance times the smallest curve joined there: `sizes`) counts as a point already and may
// be drawn to one (a pole whose corner was written apart in one patch).
std::vector<std::array<double, 3>> bending_moves(const std::vector<TessBatch>& batches, double tolerance,
                                                 const std::vector<double>& moves, const std::vector<double>& sizes) {
    std::vector<std::array<double, 3>> bent;
    if (moves.empty()) return bent;
    const long count = static_cast<long>(moves.size() / 6);
    std::vector<double> pts;
    for (const TessBatch& b : batches) {
        if (b.patches <= 0) continue;
        const long npts = b.triangular ? static_cast<long>(b.degu + 1) * (b.degu + 2) / 2
                                       : static_cast<long>(b.degu + 1) * (b.degv + 1);
        for (int side = 0; side < (b.triangular ? 3 : 4); ++side) {
            const std::vector<int> idx = tess::side_indices(b, side);
            for (long p = 0; p < b.patches; ++p) {
                const double* ctrl = b.ctrl + p * npts * b.dim;
                pts.clear();
                bool finite = true;
                for (int i : idx)
                    for (int c = 0; c < 3; ++c) {
                        const double x = b.dim == 4 ? ctrl[i * 4 + c] / ctrl[i * 4 + 3] : ctrl[i * 3 + c];
                        finite = finite && std::isfinite(x);
                        pts.push_back(x);
                    }
                const double* ends[2] = {pts.data(), pts.data() + pts.size() - 3};
                if (!finite || point_equal(ends[0], ends[1])) continue;  // (a side collapsed to a point stays one)
                const double* to[2];
                double move = 0, reach = 0;
                for (int e = 0; e < 2; ++e) {
                    to[e] = moved_corner(moves.data(), count, ends[e]);
                    if (!to[e]) continue;
                    move = std::max(move, distance(to[e], ends[e]));
                    reach = std::max(reach, tolerance * sizes[(to[e] - 3 - moves.data()) / 6]);
                }
                if (move == 0) continue;
                double lo[3], hi[3];
                for (int c = 0; c < 3; ++c) lo[c] = hi[c] = pts[c];
                for (std::size_t i = 0; i < pts.size(); i += 3)
                    for (int c = 0; c < 3; ++c) {
                        lo[c] = std::min(lo[c], pts[i + c]);
                        hi[c] = std::max(hi[c], pts[i + c]);
                    }
                const double size = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
                if (move <= tolerance * size || size <= reach / 64) continue;
                for (int e = 0; e < 2; ++e) {
                    const double* q = to[e] ? to[e] : ends[e];
                    bent.push_back({q[0], q[1], q[2]});
                }
            }
        }
    }
    std::sort(bent.begin(), bent.end(), [](const auto& a, const auto& b) { return point_order(a.data(), b.data()); });
    return bent;
}

}  // namespace

std::vector<JoinedSides> join_sides(const std::vector<TessBatch>& batches, double tolerance, JoinReport& report) {
    if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw std::invalid_argument("the join tolerance must be >= 0");
    std::vector<Side> sides;
    std::vector<double> pts, scratch;
    for (std::size_t bi = 0; bi < batches.size(); ++bi) {
        const TessBatch& b = batches[bi];
        if (b.patches <= 0) continue;
        for (int s = 0; s < (b.triangular ? 3 : 4); ++s) {
            const std::vector<int> idx = tess::side_indices(b, s);
            for (long p = 0; p < b.patches; ++p) {
                if (!side_points(b, idx, p, pts)) continue;
                Side side;
                side.batch = static_cast<int>(bi);
                side.patch = p;
                side.side = s;
                side.reversed = point_order(pts.data() + pts.size() - 3, pts.data());
                side.pts = pts;
                if (side.reversed)
                    for (std::size_t i = 0, j = pts.size() - 3; i < pts.size(); i += 3, j -= 3)
                        std::copy(pts.begin() + j, pts.begin() + j + 3, side.pts.begin() + i);
                if (measure(side, scratch)) sides.push_back(std::move(side));
            }
        }
    }
    // by end points, then side_order (a total order: a group's candidate curves first), on
    // compact keys rather than the sides themselves (the sort moved their points' vectors)
    struct Key {
        double ends[6];
        long rank[4];  // degree, batch, patch, side
        Side* side;
    };
    std::vector<Key> keys(sides.size());
    for (std::size_t i = 0; i < sides.size(); ++i) {
        Side& a = sides[i];
        std::copy(a.first(), a.first() + 3, keys[i].ends);
        std::copy(a.last(), a.last() + 3, keys[i].ends + 3);
        keys[i].rank[0] = a.degree();
        keys[i].rank[1] = a.batch;
        keys[i].rank[2] = a.patch;
        keys[i].rank[3] = a.side;
        keys[i].side = &a;
    }
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
        for (int e = 0; e < 2; ++e)
            if (!point_equal(a.ends + 3 * e, b.ends + 3 * e)) return point_order(a.ends + 3 * e, b.ends + 3 * e);
        return std::lexicographical_compare(a.rank, a.rank + 4, b.rank, b.rank + 4);
    });
    std::vector<Side*> order(sides.size());
    for (std::size_t i = 0; i < keys.size(); ++i) order[i] = keys[i].side;
    std::vector<Join> joins;
    join_equal_ends(order, tolerance, joins);
    join_near_ends(sides, tolerance, joins);
    // The second step's joins whose corners would bend a side beyond the tolerance are undone,
    // until none would (each round undoes some, so this ends).
    double moved = 0, moved_ratio = 0;
    std::vector<double> sizes;
    for (;;) {
        std::tie(moved, moved_ratio) = move_corners(joins, report.corner_moves, sizes);
        const std::vector<std::array<double, 3>> bent = bending_moves(batches, tolerance, report.corner_moves, sizes);
        if (bent.empty()) break;
        const long count = static_cast<long>(report.corner_moves.size() / 6);
        auto bends = [&](const double* p) {
            const double* to = moved_corner(report.corner_moves.data(), count, p);
            const double* q = to ? to : p;
            return std::binary_search(bent.begin(), bent.end(), std::array<double, 3>{q[0], q[1], q[2]},
                                      [](const auto& a, const auto& b) { return point_order(a.data(), b.data()); });
        };
        const std::size_t before = joins.size();
        joins.erase(std::remove_if(joins.begin(), joins.end(), [&](const Join& j) {
                        return j.near_ends && (bends(j.side->first()) || bends(j.side->last()) ||
                                               bends(j.curve->first()) || bends(j.curve->last()));
                    }),
                    joins.end());
        if (joins.size() == before) break;  // (bent by joins of the first step alone: cannot happen, they move nothing)
    }
    std::vector<JoinedSides> out(batches.size());
    for (const Join& j : joins) out[j.side->batch].max_degree = std::max(out[j.side->batch].max_degree, j.curve->degree());
    double widest = 0, widest_ratio = 0;
    report.joins.clear();
    for (const Join& j : joins) {
        JoinedSides& o = out[j.side->batch];
        if (o.curve.empty()) o.curve.assign(batches[j.side->batch].patches * 4, -1);
        o.curve[j.side->patch * 4 + j.side->side] = static_cast<std::int32_t>(o.degree.size());
        const int n = j.curve->degree();
        o.degree.push_back(n);
        const std::size_t at = o.points.size();
        o.points.resize(at + (o.max_degree + 1) * 3, 0.0);
        for (int i = 0; i <= n; ++i) {
            const int from = j.side->reversed != j.flip ? n - i : i;  // back to the side's own direction
            for (int c = 0; c < 3; ++c) o.points[at + i * 3 + c] = j.curve->pts[from * 3 + c];
        }
        report.joins.push_back({j.side->batch, j.side->side, j.curve->batch, j.curve->side, j.side->patch,
                                j.curve->patch, (j.side->reversed != j.curve->reversed) != j.flip});
        widest = std::max(widest, j.gap);
        if (j.curve->extent > 0) widest_ratio = std::max(widest_ratio, j.gap / j.curve->extent);
    }
    report.gap = std::max(widest, moved);
    report.gap_ratio = std::max(widest_ratio, moved_ratio);
    return out;
}

}  // namespace bezcore
