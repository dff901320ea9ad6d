// The strip triangles' bound (strip_bound.hpp).
//
// For a triangle T with vertices x_i and a point x = sum l_i x_i of it, Taylor's theorem with
// d_i = x_i - x gives S(x_i) = S(x) + DS(x) d_i + R_i, |R_i| <= (1/2) sup_T |D^2 S[d_i, d_i]|,
// and sum l_i d_i = 0, so the linear interpolant is off by at most
// (1/2) sum l_i (M_aa a_i^2 + 2 M_ac |a_i c_i| + M_cc c_i^2) (a_i, c_i: d_i along and across).
// With 2 |a_i c_i| <= t a_i^2 + c_i^2 / t for any t > 0 that is at most (1/2) sum l_i q(d_i)
// for the quadratic form q(d) = A a^2 + C c^2, A = M_aa + t M_ac, C = M_cc + M_ac / t. The
// largest sum l_i q(x_i - x) over the triangle is the squared radius R^2 of its least enclosing
// circle in q's metric (the dual of the least enclosing ball): half the longest side where the
// triangle is right or obtuse there, the circumradius otherwise. So the bound is
// min over t of R_t^2 / 2. At t = c / a (a, c the triangle's extents) R^2 is at most a quarter
// of the box's squared diagonal, (a^2 A + c^2 C) / 4, which makes the cell bound's form
// (1/8)(a^2 M_aa + 2 a c M_ac + c^2 M_cc); a fan triangle flat in the metric does better, at
// half its base.
#include "strip_bound.hpp"

#include <algorithm>
#include <cmath>

namespace bezcore::tess {

namespace {

// R^2 / 2 of the least circle around the triangle p[0..2] in the metric A a^2 + C c^2.
double circle_bound(const double* const p[3], int along, double A, double C) {
    double e2[3];  // squared sides, e2[k] opposite vertex k
    for (int k = 0; k < 3; ++k) {
        const double* x = p[(k + 1) % 3];
        const double* y = p[(k + 2) % 3];
        const double da = x[along] - y[along], dc = x[1 - along] - y[1 - along];
        e2[k] = A * da * da + C * dc * dc;
    }
    const int k = static_cast<int>(std::max_element(e2, e2 + 3) - e2);
    const double rest = e2[(k + 1) % 3] + e2[(k + 2) % 3];
    if (e2[k] >= rest) return e2[k] / 8;  // right or obtuse: the longest side is a diameter
    // circumradius: R^2 = e0 e1 e2 / (16 area^2), the metric's area sqrt(A C) times the
    // parameter plane's (Heron's form of the squared sides cancels on triangles that are
    // needles in the metric and came out up to 2x low, found in review); never under half the
    // longest side
    const double cross = (p[1][along] - p[0][along]) * (p[2][1 - along] - p[0][1 - along]) -
                         (p[1][1 - along] - p[0][1 - along]) * (p[2][along] - p[0][along]);
    const double area16 = 4 * A * C * cross * cross;
    if (!(area16 > 0)) return INFINITY;
    return std::max(e2[k] / 8, e2[0] * e2[1] * e2[2] / area16 / 2);
}

// A region holding a triangle: its sups in its own parameters, the map of (s, t) vectors into
// them (null: the patch's own), its view and its tolerance.
struct Holding {
    const SurfaceBounds* b;
    const double (*to_local)[2];
    const PieceView* view;
    double eps;
};

// The edge-direction bound of triangle q with the largest sups along each of its edges over the
// regions holding it, over their least tolerance (infinity where a region has no bound, or
// where a clamped one's tolerance would be in use; 0 where they lie off the view together with no
// tolerance there).
double holding_ratio(const double* const q[3], const std::vector<Holding>& holding) {
    if (holding.empty()) return INFINITY;
    WindowTolerance tol;
    for (const Holding& h : holding) tol.add(*h.view, h.eps);
    if (tol.free()) return 0;
    if (tol.clamped_in_use()) return INFINITY;
    double M[3] = {0, 0, 0};
    const double e = tol.eps();
    for (const Holding& h : holding) {
        if (!h.b->ok) return INFINITY;
        for (int k = 0; k < 3; ++k) {
            double a = q[(k + 2) % 3][0] - q[(k + 1) % 3][0], c = q[(k + 2) % 3][1] - q[(k + 1) % 3][1];
            if (h.to_local) {
                const double la = h.to_local[0][0] * a + h.to_local[0][1] * c;
                c = h.to_local[1][0] * a + h.to_local[1][1] * c;
                a = la;
            }
            M[k] = std::max(M[k], triangle_direction_bound(*h.b, a, c));
        }
    }
    const double ratio = edge_interp_bound(M) / e;
    return ratio >= 0 ? ratio : INFINITY;  // NaN: no bound
}

// Slack on the ranges that pick the regions (the parameters' rounding): a region picked for
// nothing only makes the bound larger.
constexpr double kRangeSlack = 1e-12;

const double* corner(const LocalMesh& m, int t, int k) { return m.verts[m.tris[3 * t + k]].p; }

}  // namespace

double triangles_ratio(const LocalMesh& m, int begin, int end, const std::vector<SurfacePiece>& pieces,
                       const std::vector<double>& eps) {
    if (pieces.size() != eps.size()) return INFINITY;
    double worst = 0;
    std::vector<Holding> holding;
    for (int t = begin; t < end; ++t) {
        const double* q[3] = {corner(m, t, 0), corner(m, t, 1), corner(m, t, 2)};
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (const double* p : q) {
            const double x[3] = {p[0], p[1], p[0] + p[1]};  // s = v, t = w, v + w
            for (int a = 0; a < 3; ++a) {
                lo[a] = std::min(lo[a], x[a]);
                hi[a] = std::max(hi[a], x[a]);
            }
        }
        holding.clear();
        for (std::size_t k = 0; k < pieces.size(); ++k) {
            bool meets = true;
            for (int a = 0; a < 3; ++a) {
                const double plo = static_cast<double>(pieces[k].cell[a]) / kPieces, phi = plo + 1.0 / kPieces;
                meets = meets && plo <= hi[a] + kRangeSlack && phi >= lo[a] - kRangeSlack;
            }
            if (meets) holding.push_back({&pieces[k].b, nullptr, &pieces[k].view, eps[k]});
        }
        worst = std::max(worst, holding_ratio(q, holding));
    }
    return worst;
}

double triangles_ratio(const LocalMesh& m, int begin, int end, int side, double depth,
                       const std::vector<TriangleStripPiece>& pieces, const std::vector<double>& eps) {
    if (pieces.empty() || pieces.size() != eps.size()) return INFINITY;
    double worst = 0;
    const int A = kTriangleSide[side][0], B = kTriangleSide[side][1], D = kTriangleSide[side][2];
    std::vector<Holding> holding;
    for (int t = begin; t < end; ++t) {
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < 3; ++k) {
            const double* b = m.verts[m.tris[3 * t + k]].bary;
            if (!(b[D] <= depth)) return INFINITY;
            const double along = b[B] / (b[A] + b[B]);
            lo = std::min(lo, along);
            hi = std::max(hi, along);
        }
        holding.clear();
        for (std::size_t k = 0; k < pieces.size(); ++k)
            if (pieces[k].lo <= hi + kRangeSlack && pieces[k].hi >= lo - kRangeSlack)
                holding.push_back({&pieces[k].piece.b, pieces[k].to_local, &pieces[k].piece.view, eps[k]});
        const double* q[3] = {corner(m, t, 0), corner(m, t, 1), corner(m, t, 2)};
        worst = std::max(worst, holding_ratio(q, holding));
    }
    return worst;
}

double strip_depth(const LocalMesh& m, int side) {
    switch (side) {
        case 0: return m.grid_v.front();
        case 2: return 1 - m.grid_v.back();
        case 3: return m.grid_u.front();
        default: return 1 - m.grid_u.back();
    }
}

bool strip_certified(const LocalMesh& m, int side, const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps) {
    if (pieces.size() != static_cast<std::size_t>(kPieces) || eps.size() != pieces.size()) return false;
    for (const SurfacePiece& p : pieces)
        if (!p.b.ok) return false;
    const int along = side % 2 == 0 ? 0 : 1, across = 1 - along;
    for (int t = m.strip_begin[side]; t < m.strip_end[side]; ++t) {
        const double* p[3] = {m.verts[m.tris[3 * t]].p, m.verts[m.tris[3 * t + 1]].p, m.verts[m.tris[3 * t + 2]].p};
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
        for (int k = 0; k < 3; ++k)
            for (int c = 0; c < 2; ++c) {
                lo[c] = std::min(lo[c], p[k][c]);
                hi[c] = std::max(hi[c], p[k][c]);
            }
        const double a = hi[along] - lo[along], c = hi[across] - lo[across];
        // the pieces the triangle's extent along the side overlaps
        const int k0 = std::clamp(static_cast<int>(std::floor(lo[along] * kPieces)), 0, kPieces - 1);
        const int k1 = std::clamp(static_cast<int>(std::ceil(hi[along] * kPieces)) - 1, k0, kPieces - 1);
        double Maa = 0, Mac = 0, Mcc = 0;
        WindowTolerance tol;
        for (int k = k0; k <= k1; ++k) {
            const SurfaceBounds& b = pieces[k].b;
            Maa = std::max(Maa, along == 0 ? b.uu : b.vv);
            Mcc = std::max(Mcc, along == 0 ? b.vv : b.uu);
            Mac = std::max(Mac, b.uv);
            tol.add(pieces[k].view, eps[k]);
        }
        if (tol.free()) continue;                // its vertices lie on pieces outside one frustum plane
        if (tol.clamped_in_use()) return false;  // a depth clamped to the near plane certifies nothing
        const double e = tol.eps();
        if ((a * a * Maa + 2 * a * c * Mac + c * c * Mcc) / 8 <= e) continue;  // the box, t = c / a
        bool within = false;
        if (Mac > 0) {
            for (double f : {1.0, 0.5, 2.0, 0.25, 4.0})
                if (!within) {
                    const double t = f * c / a;
                    within = circle_bound(p, along, Maa + t * Mac, Mcc + Mac / t) <= e;
                }
        } else {
            within = circle_bound(p, along, Maa, Mcc) <= e;
        }
        if (!within) {
            // the edge-direction bound, with each edge's sup along it (tensor_direction_bound:
            // the diagonal bounds, where the pieces have them, see what the sums do not)
            double M[3] = {0, 0, 0};
            for (int e2 = 0; e2 < 3; ++e2) {
                const double* x = p[(e2 + 1) % 3];
                const double* y = p[(e2 + 2) % 3];
                for (int k = k0; k <= k1; ++k)
                    M[e2] = std::max(M[e2], tensor_direction_bound(pieces[k], x[0] - y[0], x[1] - y[1]));
            }
            within = edge_interp_bound(M) <= e;
        }
        if (!within) return false;  // also for NaN bounds
    }
    return true;
}

}  // namespace bezcore::tess
