// Sides shared with other control points joined to one curve (joined_sides.hpp).
#include "bezcore/joined_sides.hpp"

#include <algorithm>
#include <cmath>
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

// The curve `pts` raised to degree `to` (float64; the comparison's only, never a vertex).
std::vector<double> raised(std::vector<double> pts, int to) {
    for (int n = static_cast<int>(pts.size() / 3) - 1; n < to; ++n) {
        std::vector<double> q((n + 2) * 3);
        for (int c = 0; c < 3; ++c) {
            q[c] = pts[c];
            q[(n + 1) * 3 + c] = pts[n * 3 + c];
        }
        for (int i = 1; i <= n; ++i) {
            const double a = static_cast<double>(i) / (n + 1);
            for (int c = 0; c < 3; ++c) q[i * 3 + c] = a * pts[(i - 1) * 3 + c] + (1 - a) * pts[i * 3 + c];
        }
        pts.swap(q);
    }
    return pts;
}

// The largest distance between the control points of `lower` (raised) and `higher`.
double gap(const Side& lower, const Side& higher) {
    const std::vector<double> r = raised(lower.pts, higher.degree());
    double g = 0;
    for (std::size_t i = 0; i < r.size(); i += 3)
        g = std::max(g, std::hypot(r[i] - higher.pts[i], r[i + 1] - higher.pts[i + 1], r[i + 2] - higher.pts[i + 2]));
    return g;
}

}  // namespace

std::vector<JoinedSides> join_sides(const std::vector<TessBatch>& batches, double tolerance, JoinReport* report) {
    if (!(tolerance >= 0) || !std::isfinite(tolerance)) throw std::invalid_argument("the join tolerance must be >= 0");
    std::vector<Side> sides;
    std::vector<double> pts;
    for (std::size_t bi = 0; bi < batches.size(); ++bi) {
        const TessBatch& b = batches[bi];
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
                sides.push_back(std::move(side));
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
    // each side's curve: the first side of its group, in that order, within the tolerance
    std::vector<std::pair<const Side*, const Side*>> joins;  // (side, the curve it takes)
    double widest = 0;
    for (std::size_t g = 0; g < sides.size();) {
        std::size_t end = g + 1;
        while (end < sides.size() && !ends_less(sides[g], sides[end])) ++end;
        std::vector<const Side*> curves;
        for (std::size_t i = g; i < end; ++i) {
            const Side* taken = nullptr;
            for (const Side* c : curves) {
                const double d = gap(*c, sides[i]);
                if (d <= tolerance) {
                    taken = c;
                    if (c->pts != sides[i].pts) {
                        joins.emplace_back(&sides[i], c);
                        widest = std::max(widest, d);
                    }
                    break;
                }
            }
            if (!taken) curves.push_back(&sides[i]);
        }
        g = end;
    }
    std::vector<JoinedSides> out(batches.size());
    for (const auto& j : joins) out[j.first->batch].max_degree = std::max(out[j.first->batch].max_degree, j.second->degree());
    for (std::size_t bi = 0; bi < batches.size(); ++bi) {
        bool any = false;
        for (const auto& j : joins) any = any || j.first->batch == static_cast<int>(bi);
        if (!any) continue;
        out[bi].degree.assign(batches[bi].patches * 4, -1);
        out[bi].points.assign(batches[bi].patches * 4 * (out[bi].max_degree + 1) * 3, 0.0);
    }
    for (const auto& [side, curve] : joins) {
        JoinedSides& o = out[side->batch];
        const long at = side->patch * 4 + side->side;
        const int n = curve->degree();
        o.degree[at] = n;
        for (int i = 0; i <= n; ++i) {
            const int from = side->reversed ? n - i : i;  // back to the side's own direction
            for (int c = 0; c < 3; ++c) o.points[(at * (o.max_degree + 1) + i) * 3 + c] = curve->pts[from * 3 + c];
        }
        ++o.joined;
    }
    if (report) {
        report->joins.clear();
        for (const auto& [side, curve] : joins)
            report->joins.push_back({side->batch, side->side, curve->batch, curve->side, side->patch, curve->patch,
                                     side->reversed != curve->reversed});
        report->gap = widest;
    }
    return out;
}

}  // namespace bezcore
