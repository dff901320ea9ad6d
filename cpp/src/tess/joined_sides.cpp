// Sides shared with other control points joined to one curve (joined_sides.hpp).
#include "bezcore/joined_sides.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>

#include "patch_sides.hpp"

namespace bezcore {
namespace {

struct Side {
    int batch = 0;
    long patch = 0;
    int side = 0;
    bool reversed = false;    // pts run from the side's last control point to its first
    std::vector<double> pts;  // Euclidean, (degree + 1) x 3, the smaller end point first
    double extent = 0;        // the diagonal of the points' box: the curve's size
    double mid[3] = {0, 0, 0};  // the curve at 1/2, for the grid search
    int degree() const { return static_cast<int>(pts.size() / 3) - 1; }
};

bool point_less(const double* a, const double* b) {
    for (int c = 0; c < 3; ++c)
        if (a[c] != b[c]) return a[c] < b[c];
    return false;
}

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
bool measure(Side& s) {
    double lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = s.pts[c];
    for (std::size_t i = 0; i < s.pts.size(); i += 3)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], s.pts[i + c]);
            hi[c] = std::max(hi[c], s.pts[i + c]);
        }
    s.extent = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
    std::vector<double> x(s.pts.size() / 3);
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

// The largest distance between the control points of `lower` (raised) and `higher`.
double gap(const Side& lower, const Side& higher, std::vector<double>& raised, std::vector<double>& scratch) {
    raise(lower.pts, higher.degree(), raised, scratch);
    double g = 0;
    for (std::size_t i = 0; i < raised.size(); i += 3)
        g = std::max(g, std::hypot(raised[i] - higher.pts[i], raised[i + 1] - higher.pts[i + 1],
                                   raised[i + 2] - higher.pts[i + 2]));
    return g;
}

}  // namespace

std::vector<JoinedSides> join_sides(const std::vector<TessBatch>& batches, double tolerance, JoinReport* report) {
    if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw std::invalid_argument("the join tolerance must be >= 0");
    std::vector<Side> sides;
    std::vector<double> pts;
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
                side.reversed = point_less(pts.data() + pts.size() - 3, pts.data());
                side.pts = pts;
                if (side.reversed)
                    for (std::size_t i = 0, j = pts.size() - 3; i < pts.size(); i += 3, j -= 3)
                        std::copy(pts.begin() + j, pts.begin() + j + 3, side.pts.begin() + i);
                if (measure(side)) sides.push_back(std::move(side));
            }
        }
    }
    // by end points, then degree, then order in the scene: a group's candidate curves first
    auto ends_less = [](const Side& a, const Side& b) {
        const double* a1 = a.pts.data() + a.pts.size() - 3;
        const double* b1 = b.pts.data() + b.pts.size() - 3;
        if (!point_equal(a.pts.data(), b.pts.data())) return point_less(a.pts.data(), b.pts.data());
        return point_less(a1, b1);
    };
    std::stable_sort(sides.begin(), sides.end(), [&](const Side& a, const Side& b) {
        if (ends_less(a, b) || ends_less(b, a)) return ends_less(a, b);
        if (a.degree() != b.degree()) return a.degree() < b.degree();
        if (a.batch != b.batch) return a.batch < b.batch;
        return a.patch != b.patch ? a.patch < b.patch : a.side < b.side;
    });
    // Each side's curve: the first side of its group, in that order, within the tolerance. Two
    // curves that close have their points at 1/2 within the gap too, so only the curves whose
    // point there lies in the same or a neighbouring cell of a grid as wide as the group's
    // widest tolerance are compared (many curves between two points, as the gores of a
    // sphere, would otherwise compare each with each).
    std::vector<std::pair<const Side*, const Side*>> joins;  // (side, the curve it takes)
    double widest = 0, widest_ratio = 0;
    std::vector<double> raised, scratch;
    for (std::size_t g = 0; g < sides.size();) {
        std::size_t end = g + 1;
        while (end < sides.size() && !ends_less(sides[g], sides[end])) ++end;
        if (end - g >= 2) {
            double window = 0, scale = 0;
            for (std::size_t i = g; i < end; ++i) {
                window = std::max(window, tolerance * sides[i].extent);
                for (double x : sides[i].pts) scale = std::max(scale, std::fabs(x));
            }
            // (the rounding of the points at 1/2, down to subnormal ones)
            window += 1e-9 * scale + 64 * std::numeric_limits<double>::denorm_min();
            std::map<std::array<std::int64_t, 3>, std::vector<std::size_t>> curves;  // cell -> curves
            for (std::size_t i = g; i < end; ++i) {
                const Side& s = sides[i];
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
                        const Side& c = sides[ci];
                        const double d = gap(c, s, raised, scratch);
                        if (d <= tolerance * c.extent) {
                            taken = ci;
                            taken_gap = d;
                        }
                    }
                }
                if (taken == end) {
                    curves[at].push_back(i);
                } else if (sides[taken].pts != s.pts) {
                    joins.emplace_back(&s, &sides[taken]);
                    widest = std::max(widest, taken_gap);
                    if (sides[taken].extent > 0) widest_ratio = std::max(widest_ratio, taken_gap / sides[taken].extent);
                }
            }
        }
        g = end;
    }
    std::vector<JoinedSides> out(batches.size());
    for (const auto& [side, curve] : joins) out[side->batch].max_degree = std::max(out[side->batch].max_degree, curve->degree());
    for (const auto& [side, curve] : joins) {
        JoinedSides& o = out[side->batch];
        if (o.curve.empty()) o.curve.assign(batches[side->batch].patches * 4, -1);
        o.curve[side->patch * 4 + side->side] = static_cast<std::int32_t>(o.degree.size());
        const int n = curve->degree();
        o.degree.push_back(n);
        const std::size_t at = o.points.size();
        o.points.resize(at + (o.max_degree + 1) * 3, 0.0);
        for (int i = 0; i <= n; ++i) {
            const int from = side->reversed ? n - i : i;  // back to the side's own direction
            for (int c = 0; c < 3; ++c) o.points[at + i * 3 + c] = curve->pts[from * 3 + c];
        }
    }
    if (report) {
        report->joins.clear();
        for (const auto& [side, curve] : joins)
            report->joins.push_back({side->batch, side->side, curve->batch, curve->side, side->patch, curve->patch,
                                     side->reversed != curve->reversed});
        report->gap = widest;
        report->gap_ratio = widest_ratio;
    }
    return out;
}

}  // namespace bezcore
