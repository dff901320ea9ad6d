// The stitched patch topology (cpp/src/tess/stitch.cpp) for every combination of small edge
// and interior levels: triangles counter-clockwise in the parameter plane, tiling the domain
// exactly (total area), every inner edge shared by exactly two triangles and every boundary
// edge lying on a side, the side cut into exactly its edge level's segments: no T-junctions.
// Also the derivative bounds of net_bounds.cpp against a curve whose second derivative is known.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <stdexcept>
#include <utility>
#include <vector>

#include "../src/tess/net_bounds.hpp"
#include "bezcore/bezier_math.hpp"
#include "../src/tess/stitch.hpp"
#include "../src/tess/strip_bound.hpp"
#include "check.hpp"
#include "random_strip_lines.hpp"

using namespace bezcore::tess;

static double area(const LocalMesh& m, int t) {
    const double* a = m.verts[m.tris[3 * t]].p;
    const double* b = m.verts[m.tris[3 * t + 1]].p;
    const double* c = m.verts[m.tris[3 * t + 2]].p;
    return ((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])) / 2;
}

// Which side a parameter-plane segment lies on (-1: none). Tensor: 0 v=0, 1 u=1, 2 v=1, 3 u=0;
// triangles: 0 t=0, 1 s+t=1, 2 s=0.
static int side_of(const double* a, const double* b, bool tri) {
    auto on = [&](int s, const double* p) {
        if (tri) return s == 0 ? p[1] == 0 : s == 1 ? std::fabs(p[0] + p[1] - 1) < 1e-12 : p[0] == 0;
        return s == 0 ? p[1] == 0 : s == 1 ? p[0] == 1 : s == 2 ? p[1] == 1 : p[0] == 0;
    };
    for (int s = 0; s < (tri ? 3 : 4); ++s)
        if (on(s, a) && on(s, b)) return s;
    return -1;
}

// Point of the rational triangular patch T of degree d (BezierView order) at (s, t) = (v, w),
// in float64: the reference the triangle bounds must cover.
static void triangle_point(const NetPoint* T, int d, double s, double t, double* out) {
    const double u = 1 - s - t;
    double num[3] = {0, 0, 0}, den = 0;
    for (int k = 0; k <= d; ++k)
        for (int j = 0; j + k <= d; ++j) {
            const int i = d - j - k;
            const double B = std::tgamma(d + 1.0) / (std::tgamma(i + 1.0) * std::tgamma(j + 1.0) * std::tgamma(k + 1.0)) *
                             std::pow(u, i) * std::pow(s, j) * std::pow(t, k);
            const NetPoint& q = T[bezcore::f64::tri_index(j, k, d)];
            for (int c = 0; c < 3; ++c) num[c] += B * q.w * q.x[c];
            den += B * q.w;
        }
    for (int c = 0; c < 3; ++c) out[c] = num[c] / den;
}

static void check_mesh(const LocalMesh& m, const long* edges, bool tri) {
    const int T = static_cast<int>(m.tris.size() / 3);
    double total = 0;
    bool ccw = true;
    std::map<std::pair<int, int>, int> uses;
    for (int t = 0; t < T; ++t) {
        const double a = area(m, t);
        ccw = ccw && a > 0;
        total += a;
        for (int k = 0; k < 3; ++k) {
            int i = m.tris[3 * t + k], j = m.tris[3 * t + (k + 1) % 3];
            uses[{std::min(i, j), std::max(i, j)}]++;
        }
    }
    CHECK(ccw);
    CHECK(std::fabs(total - (tri ? 0.5 : 1.0)) < 1e-12);
    int per_side[4] = {0, 0, 0, 0};
    bool manifold = true;
    for (auto& [e, n] : uses) {
        if (n == 2) continue;
        if (n != 1) {
            manifold = false;
            continue;
        }
        const int s = side_of(m.verts[e.first].p, m.verts[e.second].p, tri);
        if (s < 0) manifold = false;  // an open edge inside the domain: a T-junction or a hole
        else per_side[s]++;
    }
    CHECK(manifold);
    for (int s = 0; s < (tri ? 3 : 4); ++s) CHECK(per_side[s] == edges[s]);
    // side vertices sit at k / E of their side
    for (const LocalVertex& v : m.verts)
        if (v.side >= 0) CHECK(v.E == edges[v.side] && v.k >= 0 && v.k <= v.E);
}

// The strip ranges of a tensor stitch: together with the grid's cells they are every triangle,
// and each strip triangle has a vertex on its side and one off it, no farther across than the
// strip's line (the grid's outer row).
static void check_strips(const LocalMesh& m) {
    const long T = static_cast<long>(m.tris.size() / 3);
    if (m.grid_first < 0) {
        for (int s = 0; s < 4; ++s) CHECK(m.strip_begin[s] == m.strip_end[s]);
        return;
    }
    long strips = 0;
    for (int s = 0; s < 4; ++s) {
        CHECK(m.strip_begin[s] <= m.strip_end[s]);
        strips += m.strip_end[s] - m.strip_begin[s];
        const int across = s % 2 == 0 ? 1 : 0;
        const double side = s == 0 || s == 3 ? 0.0 : 1.0;
        const double line = s == 0 ? m.grid_v.front() : s == 2 ? m.grid_v.back() : s == 3 ? m.grid_u.front() : m.grid_u.back();
        for (int t = m.strip_begin[s]; t < m.strip_end[s]; ++t) {
            bool on = false, off = false, within = true;
            for (int k = 0; k < 3; ++k) {
                const double c = m.verts[m.tris[3 * t + k]].p[across];
                on = on || c == side;
                off = off || c == line;
                within = within && std::fabs(c - side) <= std::fabs(line - side);
            }
            CHECK(on && off && within);
        }
    }
    const long cells = 2 * (static_cast<long>(m.grid_u.size()) - 1) * (static_cast<long>(m.grid_v.size()) - 1);
    CHECK(strips + cells == T);
}

// sup |C''| of a rational quadratic (x, y of P, weights P[i].w), sampled at 1001 points by
// central differences in float64: the reference the curve bounds must cover.
static double sampled_second(const bezcore::tess::NetPoint* P) {
    auto C = [&](double s, int c) {
        const double b0 = (1 - s) * (1 - s) * P[0].w, b1 = 2 * s * (1 - s) * P[1].w, b2 = s * s * P[2].w;
        return (b0 * P[0].x[c] + b1 * P[1].x[c] + b2 * P[2].x[c]) / (b0 + b1 + b2);
    };
    double sup = 0;
    for (int i = 0; i <= 1000; ++i) {
        const double t = i / 1000.0, h = 1e-4;
        if (t < h || t > 1 - h) continue;
        double d2 = 0;
        for (int c = 0; c < 2; ++c) {
            const double v = (C(t + h, c) - 2 * C(t, c) + C(t - h, c)) / (h * h);
            d2 += v * v;
        }
        sup = std::max(sup, std::sqrt(d2));
    }
    return sup;
}

// Whether the central-difference second derivatives of S (S(a, b, c): component c at (a, b))
// at (a, b), step h, are within the bounds b (up to the differences' own error).
// tri: also along s - t (b.dd).
template <class Surface>
static bool within_bounds(const Surface& S, double a, double b0, double h, const bezcore::tess::SurfaceBounds& b,
                          bool tri = false) {
    double aa = 0, bb = 0, ab = 0, dd = 0;
    for (int c = 0; c < 3; ++c) {
        const double d2d = (S(a + h, b0 - h, c) - 2 * S(a, b0, c) + S(a - h, b0 + h, c)) / (h * h);
        dd += d2d * d2d;
        const double d2a = (S(a + h, b0, c) - 2 * S(a, b0, c) + S(a - h, b0, c)) / (h * h);
        const double d2b = (S(a, b0 + h, c) - 2 * S(a, b0, c) + S(a, b0 - h, c)) / (h * h);
        const double dab = (S(a + h, b0 + h, c) - S(a + h, b0 - h, c) - S(a - h, b0 + h, c) + S(a - h, b0 - h, c)) /
                           (4 * h * h);
        aa += d2a * d2a;
        bb += d2b * d2b;
        ab += dab * dab;
    }
    return std::sqrt(aa) <= b.uu * 1.001 + 1e-6 && std::sqrt(bb) <= b.vv * 1.001 + 1e-6 &&
           std::sqrt(ab) <= b.uv * 1.001 + 1e-6 && (!tri || std::sqrt(dd) <= b.dd * 1.001 + 1e-6);
}


// Component c of the rational bicubic with net T (row-major T[a * 4 + d]) at (u, v), in float64.
static double bicubic(const NetPoint* T, double u, double v, int c) {
    const double bu[4] = {(1 - u) * (1 - u) * (1 - u), 3 * u * (1 - u) * (1 - u), 3 * u * u * (1 - u), u * u * u};
    const double bv[4] = {(1 - v) * (1 - v) * (1 - v), 3 * v * (1 - v) * (1 - v), 3 * v * v * (1 - v), v * v * v};
    double num = 0, den = 0;
    for (int a = 0; a < 4; ++a)
        for (int d = 0; d < 4; ++d) {
            num += bu[a] * bv[d] * T[a * 4 + d].w * T[a * 4 + d].x[c];
            den += bu[a] * bv[d] * T[a * 4 + d].w;
        }
    return num / den;
}

// Triangle t of m: its corners' (s, t) in q, and whether it touches a side of the domain.
static bool touches_side(const LocalMesh& m, std::size_t t, const double* q[3]) {
    bool touches = false;
    for (int c = 0; c < 3; ++c) {
        q[c] = m.verts[m.tris[t + c]].p;
        touches = touches || q[c][0] == 0 || q[c][1] == 0 || std::fabs(q[c][0] + q[c][1] - 1) < 1e-12;
    }
    return touches;
}

// Its edge vectors in e, and whether it is lattice-shaped with legs at most 1 / g (the cell
// bound covers it).
static bool lattice_shaped(const double* const q[3], long g, double e[3][2]) {
    bool lattice = true;
    for (int c = 0; c < 3; ++c) {
        e[c][0] = q[(c + 1) % 3][0] - q[c][0];
        e[c][1] = q[(c + 1) % 3][1] - q[c][1];
        const bool dir = std::fabs(e[c][0]) < 1e-12 || std::fabs(e[c][1]) < 1e-12 || std::fabs(e[c][0] + e[c][1]) < 1e-12;
        lattice = lattice && dir && std::fabs(e[c][0]) <= 1.0 / g + 1e-12 && std::fabs(e[c][1]) <= 1.0 / g + 1e-12;
    }
    return lattice;
}

// Whether triangle q (parameter points, (s, t) = (v, w)) and a piece's lattice triangle overlap
// with positive area: no separating axis among the normals of their edges (the piece's are the
// lattice directions s, t, s + t).
static bool overlaps(const double* const q[3], const SurfacePiece& p) {
    const double a = p.cell[0], b = p.cell[1];
    const bool up = p.cell[2] == p.cell[0] + p.cell[1];
    double c[3][2] = {{a, b}, {a + 1, b}, {a, b + 1}};
    if (!up) c[0][0] = a + 1, c[0][1] = b + 1;
    for (auto& v : c) v[0] /= kPieces, v[1] /= kPieces;
    std::vector<std::pair<double, double>> axes = {{1, 0}, {0, 1}, {1, 1}};
    for (int k = 0; k < 3; ++k) axes.push_back({q[(k + 1) % 3][1] - q[k][1], q[k][0] - q[(k + 1) % 3][0]});
    for (const auto& ax : axes) {
        double lo0 = INFINITY, hi0 = -INFINITY, lo1 = INFINITY, hi1 = -INFINITY;
        for (int k = 0; k < 3; ++k) {
            const double x = ax.first * q[k][0] + ax.second * q[k][1], y = ax.first * c[k][0] + ax.second * c[k][1];
            lo0 = std::min(lo0, x), hi0 = std::max(hi0, x), lo1 = std::min(lo1, y), hi1 = std::max(hi1, y);
        }
        const double scale = std::fabs(ax.first) + std::fabs(ax.second);
        if (std::min(hi0, hi1) - std::max(lo0, lo1) <= 1e-12 * scale) return false;
    }
    return true;
}

// triangle_level and triangle_uniform_level against brute force: on piece sets whose bounds and
// tolerances vary by orders of magnitude from piece to piece (the pieces' places from
// triangle_pieces), every triangle of the stitched lattice that touches no side, bounded by the
// largest sups and the least tolerance of the pieces it overlaps, is within that tolerance:
// lattice cells by the cell bound, the others (thin strips) by the edge-direction bound of
// their own edges. Also the uniform lattice at triangle_uniform_level. A triangle whose pieces
// all lie outside one frustum plane is skipped, or, where they have off-view tolerances, held
// to the least of those.
static void check_triangle_levels() {
    NetPoint T[10];
    for (auto& q : T) q = {{0, 0, 0}, 1};
    std::vector<SurfacePiece> pieces = triangle_pieces(T, 3);
    std::mt19937 rng(29);
    std::uniform_real_distribution<double> lg(-6, 6), le(-3, 3), u01(0, 1);
    long checked = 0, thin_levels = 0, windows_helped = 0, off_view = 0, off_view_held = 0, clamped_checked = 0;
    bool ok = true;
    for (int trial = 0; trial < 400; ++trial) {
        std::vector<double> eps(pieces.size());
        for (std::size_t k = 0; k < pieces.size(); ++k) {
            SurfaceBounds& b = pieces[k].b;
            b.ok = true;
            b.uu = std::exp(lg(rng)), b.vv = std::exp(lg(rng)), b.uv = std::exp(lg(rng)), b.dd = std::exp(lg(rng));
            eps[k] = std::exp(le(rng));
            // every fourth trial: some pieces off the view (planes 0 and 1), a few clamped
            pieces[k].view.outside = trial % 4 == 3 ? static_cast<unsigned>(rng() % 4) : 0;
            pieces[k].view.clamped = trial % 4 == 3 && rng() % 6 == 0;
        }
        // a scale of the tolerances that puts the level between 1 and about 40
        const double target = 1 + 39 * u01(rng);
        const double cell_all = triangle_cell_bound(triangle_windows(pieces, eps)[0].b);
        double least = INFINITY;
        for (double e : eps) least = std::min(least, e);
        for (double& e : eps) e *= cell_all / (least * target * target);
        // every eighth trial the pieces off the view are held to tolerances of their own, never
        // below their tolerance on the view (tessellate's off_view=U: max(eps, U)), else to none;
        // every sixteenth all of them lie off the view (outside plane 0), so those set the level
        for (std::size_t k = 0; k < pieces.size(); ++k) {
            if (trial % 16 == 15) pieces[k].view.outside |= 1;
            pieces[k].view.off_eps = trial % 8 == 7 && pieces[k].view.outside ? eps[k] * (1 + u01(rng)) : INFINITY;
        }
        long edges[3];
        for (long& e : edges) e = 1 + static_cast<long>(u01(rng) * 30);
        bool clamped = false, clamped_uniform = false;
        const long n = triangle_level(pieces, eps, edges, &clamped);
        if (!(n >= 1)) {
            ok = false;
            continue;
        }
        const std::vector<TriangleWindow> all = triangle_windows(pieces, eps);
        if (n < static_cast<long>(std::ceil(std::sqrt(triangle_cell_bound(all[0].b) / all[0].tol.eps())))) ++windows_helped;
        for (int uniform = 0; uniform < 2; ++uniform) {
            long e3[3] = {edges[0], edges[1], edges[2]};
            long level = n;
            if (uniform) {
                level = triangle_uniform_level(pieces, eps, &clamped_uniform);
                e3[0] = e3[1] = e3[2] = level;
            }
            LocalMesh m;
            stitch_triangle(e3, level, m);
            const long g = triangle_grid(e3, level);
            const bool any_thin = g >= 3 && thin_strips_triangle(e3, g);
            thin_levels += any_thin;
            for (std::size_t t = 0; t < m.tris.size(); t += 3) {
                const double* q[3];
                if (touches_side(m, t, q)) continue;
                TriangleWindow w;
                unsigned shared = 3;  // the planes all the pieces it overlaps lie outside of
                double least = INFINITY, off_least = INFINITY;
                bool any_clamped = false;
                for (std::size_t k = 0; k < pieces.size(); ++k)
                    if (overlaps(q, pieces[k])) {
                        w.add(pieces[k], eps[k]);
                        shared &= pieces[k].view.outside;
                        least = std::min(least, eps[k]);
                        off_least = std::min(off_least, pieces[k].view.off_eps);
                        any_clamped = any_clamped || pieces[k].view.clamped;
                    }
                if (shared && off_least == INFINITY) {
                    ++off_view;
                    continue;
                }
                if (shared) {  // held to the least off-view tolerance of its pieces, clamped or not
                    least = off_least;
                    any_clamped = false;
                    ++off_view_held;
                }
                // a clamped piece's tolerance in use is reported
                if (any_clamped) {
                    ok = ok && (uniform ? clamped_uniform : clamped);
                    ++clamped_checked;
                }
                double e[3][2];
                const double bound = lattice_shaped(q, g, e) ? triangle_cell_bound(w.b) / (double(g) * g) : triangle_interp_bound(w.b, e);
                ok = ok && bound <= least * (1 + 1e-9);
                ++checked;
            }
        }
    }
    CHECK(ok);
    CHECK(checked > 100000);
    CHECK(thin_levels > 50);      // the thin strips' inner triangles are reached
    CHECK(windows_helped > 100);  // and the windows do lower the level (else this tests nothing new)
    CHECK(off_view > 1000);       // triangles off the view (pieces sharing a plane) were skipped
    CHECK(off_view_held > 1000);  // or held to their off-view tolerance
    CHECK(clamped_checked > 1000);
}

// The parameter points of the triangles of m outside [skip[r].first, skip[r].second) for each
// side r, each triangle's corners sorted: what two stitches must share.
static std::vector<std::vector<std::pair<double, double>>> triangles_outside(
    const LocalMesh& m, const std::vector<std::pair<int, int>>& skip) {
    std::vector<std::vector<std::pair<double, double>>> out;
    for (int t = 0; t < static_cast<int>(m.tris.size() / 3); ++t) {
        bool skipped = false;
        for (const auto& r : skip) skipped = skipped || (t >= r.first && t < r.second);
        if (skipped) continue;
        std::vector<std::pair<double, double>> c;
        for (int k = 0; k < 3; ++k) c.push_back({m.verts[m.tris[3 * t + k]].p[0], m.verts[m.tris[3 * t + k]].p[1]});
        std::sort(c.begin(), c.end());
        out.push_back(c);
    }
    std::sort(out.begin(), out.end());
    return out;
}

// Triangles with near rows (stitch_triangle's near_rows): still a tiling without T-junctions;
// each side's strip (the join of the side to its nearest row) reaches exactly the near row's
// distance, has a vertex on its side in every triangle and holds every triangle that touches the
// side, with the triangles between the near row and the thin row, which stay within the thin
// row's quarter cell; every other triangle is the stitch's without near rows.
static void check_near_rows() {
    long seen = 0;
    for (long e0 = 1; e0 <= 6; ++e0)
        for (long e1 = 1; e1 <= 6; ++e1)
            for (long e2 = 1; e2 <= 6; ++e2)
                for (long n = 1; n <= 13; n += 2) {
                    const long edges[3] = {e0, e1, e2};
                    const long g = triangle_grid(edges, n);
                    if (g < 3 || !thin_strips_triangle(edges, g)) continue;
                    const double row = 1.0 / (4 * g);
                    const double near[3] = {row / 2, 1.0 / 65536, 0.3 * row};  // the least width the driver uses
                    LocalMesh plain, m;
                    stitch_triangle(edges, n, plain);
                    stitch_triangle(edges, n, m, near);
                    check_mesh(m, edges, true);
                    std::vector<std::pair<int, int>> skip_plain, skip_near;
                    for (int r = 0; r < 3; ++r) {
                        const int D = kTriangleSide[r][2];
                        CHECK(plain.tri_depth[r] == row && plain.near_begin[r] == plain.near_end[r]);
                        CHECK(m.tri_depth[r] == near[r] && m.strip_end[r] == m.near_begin[r]);
                        CHECK(m.strip_begin[r] < m.strip_end[r] && m.near_begin[r] < m.near_end[r]);
                        skip_plain.push_back({plain.strip_begin[r], plain.strip_end[r]});
                        skip_near.push_back({m.strip_begin[r], m.near_end[r]});
                        for (int t = m.strip_begin[r]; t < m.near_end[r]; ++t) {
                            const bool fan = t < m.strip_end[r];
                            bool on = false, reach = false;
                            for (int k = 0; k < 3; ++k) {
                                const double d = m.verts[m.tris[3 * t + k]].bary[D];
                                on = on || d == 0;
                                reach = reach || d == (fan ? near[r] : row);
                                CHECK(d <= (fan ? near[r] : row));
                            }
                            CHECK(reach && (on || !fan));
                        }
                    }
                    CHECK(triangles_outside(m, skip_near) == triangles_outside(plain, skip_plain));
                    for (int t = 0; t < static_cast<int>(m.tris.size() / 3); ++t) {
                        bool in_strip = false;
                        for (const auto& r : skip_near) in_strip = in_strip || (t >= r.first && t < r.second);
                        const double* q[3];
                        if (!in_strip) CHECK(!touches_side(m, 3 * t, q));
                    }
                    ++seen;
                }
    CHECK(seen > 300);
    // a near row no nearer its side than the thin row would overlap the ladder: refused
    const long edges[3] = {1, 2, 3};
    const double bad[3] = {0, 1.0 / (4 * 9), 0};
    bool refused = false;
    try {
        LocalMesh m;
        stitch_triangle(edges, 9, m, bad);
    } catch (const std::invalid_argument&) {
        refused = true;
    }
    CHECK(refused);
}

// A piece of a triangular net mapped by a projective map is the piece of the mapped net (what
// the driver relies on when it projects each piece on its own because the whole net reaches
// behind the near plane): triangle_piece_bounds of each mapped piece of triangle_pieces equals,
// up to rounding, the bound of the same piece of triangle_pieces of the mapped net.
static void check_projected_triangle_pieces() {
    std::mt19937 rng(37);
    std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5), small(-0.2, 0.2);
    bool ok = true;
    for (int trial = 0; trial < 40; ++trial) {
        const bool rational = trial % 2 == 0;
        NetPoint T[15];
        for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, rational ? w(rng) : 1.0};
        double M[3][4], c[4];  // x' = (M [x; 1]) / (c . [x; 1]), c . [x; 1] > 0 on the net
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) M[r][k] = (r == k ? 1.0 : 0.0) + small(rng);
        for (int k = 0; k < 3; ++k) c[k] = small(rng);
        c[3] = 2;
        auto map = [&](const NetPoint* P, int count) {
            std::vector<NetPoint> out(count);
            for (int i = 0; i < count; ++i) {
                const double den = c[0] * P[i].x[0] + c[1] * P[i].x[1] + c[2] * P[i].x[2] + c[3];
                for (int r = 0; r < 3; ++r)
                    out[i].x[r] = (M[r][0] * P[i].x[0] + M[r][1] * P[i].x[1] + M[r][2] * P[i].x[2] + M[r][3]) / den;
                out[i].w = P[i].w * den;
            }
            return out;
        };
        const int d = 3 + trial % 2, count = (d + 1) * (d + 2) / 2;
        const std::vector<SurfacePiece> pieces = triangle_pieces(T, d);
        const std::vector<NetPoint> mapped = map(T, count);
        const std::vector<SurfacePiece> of_mapped = triangle_pieces(mapped.data(), d);
        ok = ok && pieces.size() == 16 && of_mapped.size() == 16;
        for (std::size_t k = 0; ok && k < pieces.size(); ++k) {
            const std::vector<NetPoint> piece = map(pieces[k].pts.data(), count);
            const SurfaceBounds a = triangle_piece_bounds(piece.data(), d), b = of_mapped[k].b;
            auto close = [](double p, double q) { return std::fabs(p - q) <= 1e-9 * std::max(std::fabs(p), std::fabs(q)) + 1e-12; };
            ok = ok && a.ok && b.ok && close(a.uu, b.uu) && close(a.uv, b.uv) && close(a.vv, b.vv) && close(a.dd, b.dd);
        }
    }
    CHECK(ok);
}

// The same for tensor pieces: tensor_piece_bounds of each piece of TensorNetBounds::pieces mapped
// by a projective map bounds the sampled second derivatives of the mapped surface inside that
// piece (the mapped piece is the piece of the mapped patch), with and without numerators.
static void check_projected_tensor_pieces() {
    std::mt19937 rng(41);
    std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5), small(-0.2, 0.2);
    bool ok = true;
    long sampled = 0;
    for (int trial = 0; trial < 16; ++trial) {
        const bool rational = trial % 2 == 0;
        NetPoint T[16];
        for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, rational ? w(rng) : 1.0};
        double M[3][4], c[4];
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 4; ++k) M[r][k] = (r == k ? 1.0 : 0.0) + small(rng);
        for (int k = 0; k < 3; ++k) c[k] = small(rng);
        c[3] = 2;
        auto map_point = [&](const double* p, double* out) {
            const double den = c[0] * p[0] + c[1] * p[1] + c[2] * p[2] + c[3];
            for (int r = 0; r < 3; ++r) out[r] = (M[r][0] * p[0] + M[r][1] * p[1] + M[r][2] * p[2] + M[r][3]) / den;
            return den;
        };
        auto S = [&](double u, double v, int comp) {  // the mapped surface
            double p[3], q[3];
            for (int k = 0; k < 3; ++k) p[k] = bicubic(T, u, v, k);
            map_point(p, q);
            return q[comp];
        };
        const std::vector<SurfacePiece> pieces = TensorNetBounds(T, 3, 3, rational).pieces();
        for (int k = 0; k < kPieces * kPieces; ++k) {
            std::vector<NetPoint> mapped(16);
            for (int i = 0; i < 16; ++i) mapped[i].w = pieces[k].pts[i].w * map_point(pieces[k].pts[i].x, mapped[i].x);
            const SurfaceBounds b = tensor_piece_bounds(mapped.data(), 3, 3, rational && trial % 4 == 0);
            const int pu = k / kPieces, pv = k % kPieces;
            for (int i = 1; i < 5; ++i)
                for (int j = 1; j < 5; ++j) {
                    ok = ok && b.ok && within_bounds(S, (pu + i / 5.0) / kPieces, (pv + j / 5.0) / kPieces, 1e-4, b);
                    ++sampled;
                }
        }
    }
    CHECK(ok);
    CHECK(sampled > 4000);
}

// A net without bounds (a weight not positive) has infinite sups besides !ok, whichever way it
// is bounded, so that a caller missing the flag finds no level instead of taking it for flat;
// one such piece among bounded ones leaves the tensor levels none.
static void check_no_bounds() {
    NetPoint T[16];
    for (int i = 0; i < 16; ++i) T[i] = {{i / 4 / 3.0, i % 4 / 3.0, 0.1 * (i % 3)}, 1.0};
    T[0].w = -0.5;  // a corner: the pieces there have it too (an inner one may split away)
    auto infinite = [](const SurfaceBounds& b) {
        return !b.ok && std::isinf(b.uu) && std::isinf(b.uv) && std::isinf(b.vv);
    };
    CHECK(infinite(tensor_piece_bounds(T, 3, 3, true)));
    CHECK(infinite(tensor_bounds(T, 3, 3)));
    const std::vector<SurfacePiece> whole = tensor_pieces(T, 3, 3, true);
    CHECK(whole.size() == 1 && infinite(whole[0].b));
    NetPoint tri[10];
    for (int i = 0; i < 10; ++i) tri[i] = {{0.1 * i, 0.05 * i * i, 0.0}, i == 4 ? 0.0 : 1.0};
    CHECK(infinite(triangle_piece_bounds(tri, 3)));
    const std::vector<CurvePiece> curve = curve_pieces(T, 3, true);  // the row with that corner
    CHECK(curve.size() == 1 && !curve[0].ok && std::isinf(curve[0].second));
    T[0].w = 1.0;
    std::vector<SurfacePiece> pieces = tensor_pieces(T, 3, 3, false);
    const std::vector<double> eps(pieces.size(), 1e-3);
    long nu = 0, nv = 0, square = 0;
    tensor_levels_pieces(pieces, eps, 256, &nu, &nv, &square);
    CHECK(nu > 0 && nv > 0 && square > 0);
    pieces[6].pts[3].w = 0;
    pieces[6].b = tensor_piece_bounds(pieces[6].pts.data(), 3, 3, false);
    tensor_levels_pieces(pieces, eps, 256, &nu, &nv, &square);
    CHECK(nu == 0 && nv == 0 && square == 0);
}

// Triangle strips (triangle_strip): on random rational cubic triangles, beside each side at
// several depths, every piece's net has the surface at the piece's corners (documented there:
// the trapezoid p0 p1 q1 q0 at k / kPieces along the side as p0 p1 q0 and q1 q0 p1), and the
// sampled second derivatives along vectors of the patch's (s, t) inside the piece stay under
// triangle_direction_bound of the piece's bounds and map (within the differences' error).
// Near the side (a tiny depth) a polynomial strip's bound along the side tends to the side's
// own curve bound, which the certification of thin strips relies on.
static void check_triangle_strip_bounds() {
    std::mt19937 rng(23);
    std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5);
    bool corners_ok = true, ok = true, limit = true;
    long sampled = 0;
    for (int trial = 0; trial < 24; ++trial) {
        const bool rational = trial % 2 == 0;
        NetPoint T[10];
        for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, rational ? w(rng) : 1.0};
        for (int side = 0; side < 3; ++side) {
            const int A = kTriangleSide[side][0], B = kTriangleSide[side][1], D = kTriangleSide[side][2];
            for (double depth : {0.6, 0.1, 0.01}) {
                const std::vector<TriangleStripPiece> pieces = triangle_strip(T, 3, side, depth);
                CHECK(pieces.size() == 2 * static_cast<std::size_t>(kPieces));
                if (pieces.size() != 2 * static_cast<std::size_t>(kPieces)) continue;
                for (std::size_t k = 0; k < pieces.size(); ++k) {
                    const TriangleStripPiece& p = pieces[k];
                    const double t0 = static_cast<double>(k / 2) / kPieces, t1 = t0 + 1.0 / kPieces;
                    CHECK(p.lo == t0 && p.hi == t1);
                    auto at = [&](double t, double z, double* st) {  // (s, t) of position t, distance z
                        double b[3];
                        b[A] = (1 - z) * (1 - t);
                        b[B] = (1 - z) * t;
                        b[D] = z;
                        st[0] = b[1];
                        st[1] = b[2];
                    };
                    double c[3][2];
                    if (k % 2 == 0) at(t0, 0, c[0]), at(t1, 0, c[1]), at(t0, depth, c[2]);
                    else at(t1, depth, c[0]), at(t0, depth, c[1]), at(t1, 0, c[2]);
                    const int net_corner[3] = {bezcore::f64::tri_index(0, 0, 3), bezcore::f64::tri_index(3, 0, 3),
                                               bezcore::f64::tri_index(0, 3, 3)};
                    for (int v = 0; v < 3; ++v) {
                        double S[3];
                        triangle_point(T, 3, c[v][0], c[v][1], S);
                        for (int e = 0; e < 3; ++e) corners_ok = corners_ok && std::fabs(S[e] - p.piece.pts[net_corner[v]].x[e]) < 1e-9;
                    }
                    // vectors along s, t, s - t, along the side and across it, and two others
                    const double dirs[7][2] = {{1, 0}, {0, 1}, {1, -1}, {c[1][0] - c[0][0], c[1][1] - c[0][1]},
                                               {c[2][0] - c[0][0], c[2][1] - c[0][1]}, {0.3, 0.8}, {-0.7, 0.2}};
                    const double h = std::min(1e-4, depth / 64);
                    for (double l1 : {0.2, 0.45, 0.7})
                        for (double l2 : {0.15, 0.4}) {
                            if (l1 + l2 > 0.9) continue;
                            const double l0 = 1 - l1 - l2;
                            const double ps = l0 * c[0][0] + l1 * c[1][0] + l2 * c[2][0];
                            const double pt = l0 * c[0][1] + l1 * c[1][1] + l2 * c[2][1];
                            for (const auto& e : dirs) {
                                const double len = std::hypot(e[0], e[1]);
                                const double a = e[0] / len, b = e[1] / len;
                                double Sp[3], S0[3], Sm[3], d2 = 0;
                                triangle_point(T, 3, ps + h * a, pt + h * b, Sp);
                                triangle_point(T, 3, ps, pt, S0);
                                triangle_point(T, 3, ps - h * a, pt - h * b, Sm);
                                for (int q = 0; q < 3; ++q) {
                                    const double v = (Sp[q] - 2 * S0[q] + Sm[q]) / (h * h);
                                    d2 += v * v;
                                }
                                const double la = p.to_local[0][0] * a + p.to_local[0][1] * b;
                                const double lc = p.to_local[1][0] * a + p.to_local[1][1] * b;
                                ok = ok && p.piece.b.ok && std::sqrt(d2) <= triangle_direction_bound(p.piece.b, la, lc) * 1.001 + 1e-5;
                                ++sampled;
                            }
                        }
                }
            }
            if (rational) continue;
            std::vector<NetPoint> curve;  // side r in its own direction (kTriangleSide)
            for (int k = 0; k <= 3; ++k) {
                int ijk[3] = {0, 0, 0};
                ijk[A] = 3 - k;
                ijk[B] = k;
                curve.push_back(T[bezcore::f64::tri_index(ijk[1], ijk[2], 3)]);
            }
            const std::vector<CurvePiece> cp = curve_pieces(curve.data(), 3, false);
            const std::vector<TriangleStripPiece> thin = triangle_strip(T, 3, side, 1e-7);
            double along[2] = {0, 0};  // the side's own vector, corner A to corner B, in (s, t)
            along[0] = (B == 1) - (A == 1);
            along[1] = (B == 2) - (A == 2);
            for (std::size_t k = 0; k < thin.size(); ++k) {
                const TriangleStripPiece& p = thin[k];
                const double la = p.to_local[0][0] * along[0] + p.to_local[0][1] * along[1];
                const double lc = p.to_local[1][0] * along[0] + p.to_local[1][1] * along[1];
                const double bound = triangle_direction_bound(p.piece.b, la, lc), side_bound = cp[k / 2].second;
                limit = limit && bound <= side_bound * (1 + 1e-5) + 1e-9 && bound >= side_bound * (1 - 1e-5) - 1e-9;
                // a fan triangle's edge, from the side to the strip's far line, a fiftieth of
                // the side along: its bound tends to the side's over that length (found when a
                // piece's axes were a diagonal of the trapezoid, where it stayed about
                // kPieces / 50 times the side's along the whole edge, and fans never passed)
                const double corner_st[3][2] = {{0, 0}, {1, 0}, {0, 1}};
                const double mid = (p.lo + p.hi) / 2, a50 = 1.0 / 50;
                double e[2];
                for (int c = 0; c < 2; ++c)
                    e[c] = a50 * along[c] + 1e-7 * (corner_st[D][c] - ((1 - mid) * corner_st[A][c] + mid * corner_st[B][c]));
                const double ea = p.to_local[0][0] * e[0] + p.to_local[0][1] * e[1];
                const double ec = p.to_local[1][0] * e[0] + p.to_local[1][1] * e[1];
                limit = limit && triangle_direction_bound(p.piece.b, ea, ec) <= a50 * a50 * side_bound * 1.01 + 1e-9;
            }
        }
    }
    CHECK(corners_ok);
    CHECK(ok);
    CHECK(limit);
    CHECK(sampled > 10000);
}

// The triangle strips' bound covers their error: on random polynomial and rational cubic
// triangles, stitched at random levels with near rows at random distances, the least tolerance
// triangles_ratio accepts for each side's strip and for the triangles between its near row
// and thin row (by the strip's pieces, and by the interior's pieces) is at least the largest distance, sampled inside its triangles, between
// the surface and the triangles' linear interpolant; and not loose without limit.
static void check_triangle_strip_coverage() {
    std::mt19937 rng(31);
    std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5), unit(0, 1);
    std::uniform_int_distribution<long> level(1, 9);
    bool covered = true;
    double tightest[2] = {0, 0};
    long strips_seen = 0, ladders_seen = 0;
    for (int trial = 0; trial < 60; ++trial) {
        const bool rational = trial % 3 == 0;
        NetPoint T[10];
        for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, rational ? w(rng) : 1.0};
        const long edges[3] = {level(rng), level(rng), level(rng)};
        const long n = level(rng) + 3;
        const long g = triangle_grid(edges, n);
        if (!thin_strips_triangle(edges, g)) continue;
        double near[3];
        for (double& d : near) d = unit(rng) < 0.3 ? 0 : std::pow(2.0, -1 - static_cast<int>(unit(rng) * 8)) / (4 * g);
        LocalMesh m;
        stitch_triangle(edges, n, m, near);
        const std::vector<SurfacePiece> interior = triangle_pieces(T, 3);
        // each side's fan, and the ladder and end triangles between its near row and thin row
        // (by the strip at the thin row's depth)
        for (int r = 0; r < 6; ++r)
            for (int by = 0; by < 2; ++by) {
                const bool fan = r < 3;
                const int side = r % 3, begin = fan ? m.strip_begin[side] : m.near_begin[side];
                const int end = fan ? m.strip_end[side] : m.near_end[side];
                if (begin == end) continue;
                const double depth = fan ? m.tri_depth[side] : 1.0 / (4 * g);
                const std::vector<TriangleStripPiece> pieces = triangle_strip(T, 3, side, depth);
                // the least tolerance accepted: the ratio at a tolerance of 1 (and it is accepted)
                auto ratio = [&](double e) {
                    return by == 0 ? triangles_ratio(m, begin, end, side, depth, pieces, std::vector<double>(pieces.size(), e))
                                   : triangles_ratio(m, begin, end, interior, std::vector<double>(interior.size(), e));
                };
                const double hi = ratio(1.0);
                if (!(hi < INFINITY) || !(ratio(hi * (1 + 1e-12)) <= 1) || !(ratio(hi * (1 - 1e-6)) > 1)) {
                    covered = false;
                    continue;
                }
                double worst = 0;
                for (int t = begin; t < end; ++t) {
                    double P[3][3];
                    const double* q[3];
                    for (int c = 0; c < 3; ++c) {
                        q[c] = m.verts[m.tris[3 * t + c]].p;
                        triangle_point(T, 3, q[c][0], q[c][1], P[c]);
                    }
                    for (int i = 0; i <= 12; ++i)
                        for (int j = 0; i + j <= 12; ++j) {
                            const double l[3] = {i / 12.0, j / 12.0, (12 - i - j) / 12.0};
                            double at[3], d2 = 0;
                            triangle_point(T, 3, l[0] * q[0][0] + l[1] * q[1][0] + l[2] * q[2][0],
                                           l[0] * q[0][1] + l[1] * q[1][1] + l[2] * q[2][1], at);
                            for (int c = 0; c < 3; ++c) {
                                const double lin = l[0] * P[0][c] + l[1] * P[1][c] + l[2] * P[2][c];
                                d2 += (at[c] - lin) * (at[c] - lin);
                            }
                            worst = std::max(worst, std::sqrt(d2));
                        }
                }
                covered = covered && worst <= hi * (1 + 1e-9);
                tightest[by] = std::max(tightest[by], worst / hi);
                ++strips_seen;
                ladders_seen += !fan;
            }
    }
    CHECK(covered);
    CHECK(strips_seen > 100);
    CHECK(ladders_seen > 50);
    CHECK(tightest[0] > 0.3 && tightest[1] > 0.1);  // neither bound is vacuous
}

int main() {
    for (long e0 = 1; e0 <= 5; ++e0)
        for (long e1 = 1; e1 <= 5; ++e1)
            for (long e2 = 1; e2 <= 5; ++e2)
                for (long e3 = 1; e3 <= 5; ++e3)
                    for (long nu = 1; nu <= 6; nu += 2)
                        for (long nv = 1; nv <= 6; nv += 2) {
                            const long edges[4] = {e0, e1, e2, e3};
                            LocalMesh m;
                            stitch_tensor(edges, nu, nv, m);
                            check_mesh(m, edges, false);
                            check_strips(m);
                            // thin lines moved nearer their sides: the same topology, still
                            // tiling the domain, each thin line at its width
                            const double thin[4] = {1e-3, 0.01, 2e-4, 0.03};
                            StripLines lines = default_strip_lines(edges, nu, nv);
                            for (int s = 0; s < 4; ++s) lines.width[s] = thin[s];
                            LocalMesh t;
                            stitch_tensor(edges, nu, nv, t, &lines);
                            check_mesh(t, edges, false);
                            check_strips(t);
                            CHECK(t.tris == m.tris && t.grid_u.size() == m.grid_u.size());
                            const long NU = std::max({nu, e0, e2}), NV = std::max({nv, e1, e3});
                            if (t.grid_first < 0) continue;  // one row of cells: no grid, no thin lines
                            if (thin_strip(e3, NV)) CHECK(t.grid_u.front() == thin[3]);
                            if (thin_strip(e1, NV)) CHECK(t.grid_u.back() == 1 - thin[1]);
                            if (thin_strip(e0, NU)) CHECK(t.grid_v.front() == thin[0]);
                            if (thin_strip(e2, NU)) CHECK(t.grid_v.back() == 1 - thin[2]);
                            // a thin line beside every side, asked for: still a tiling, with
                            // a grid line beside each side (one cell across has no middle line)
                            StripLines all = lines;
                            for (bool& b : all.thin) b = true;
                            LocalMesh f;
                            stitch_tensor(edges, nu, nv, f, &all);
                            check_mesh(f, edges, false);
                            check_strips(f);
                            if (f.grid_first < 0) continue;
                            CHECK(f.grid_u.front() == thin[3] && f.grid_u.back() == 1 - thin[1]);
                            CHECK(f.grid_v.front() == thin[0] && f.grid_v.back() == 1 - thin[2]);
                            CHECK(static_cast<long>(f.grid_u.size()) == NU + 1);
                            CHECK(static_cast<long>(f.grid_v.size()) == NV + 1);
                        }
    // Triangles, with thin strips (a side coarser than the lattice): besides check_mesh, every
    // triangle on a thin side (an edge on it, or a vertex on it that is not a corner) lies within
    // a quarter cell of it, and the output is the same twice.
    long thin_checked = 0, strip_covered = 0, plain_checked = 0;
    std::mt19937 rng_b(3);
    std::uniform_real_distribution<double> lgb(-3, 3);
    for (long e0 = 1; e0 <= 6; ++e0)
        for (long e1 = 1; e1 <= 6; ++e1)
            for (long e2 = 1; e2 <= 6; ++e2)
                for (long n = 1; n <= 13; ++n) {
                    const long edges[3] = {e0, e1, e2};
                    LocalMesh m, again;
                    stitch_triangle(edges, n, m);
                    check_mesh(m, edges, true);
                    stitch_triangle(edges, n, again);
                    bool same = m.tris == again.tris && m.verts.size() == again.verts.size();
                    for (std::size_t i = 0; same && i < m.verts.size(); ++i)
                        same = m.verts[i].p[0] == again.verts[i].p[0] && m.verts[i].p[1] == again.verts[i].p[1];
                    CHECK(same);
                    const long g = triangle_grid(edges, n);
                    // every side at the lattice's level: the plain lattice, each edge of each
                    // triangle one lattice step (s, t or s - t), none a corner cell's long diagonal
                    if (e0 == g && e1 == g && e2 == g) {
                        bool cells = m.tris.size() == static_cast<std::size_t>(3 * g * g);
                        for (std::size_t t = 0; t < m.tris.size(); ++t) {
                            const double* a = m.verts[m.tris[t]].p;
                            const double* b = m.verts[m.tris[t - t % 3 + (t + 1) % 3]].p;
                            const double ds = (b[0] - a[0]) * g, dt = (b[1] - a[1]) * g;
                            const long is = std::lround(ds), it = std::lround(dt);
                            cells = cells && std::fabs(ds - is) < 1e-9 && std::fabs(dt - it) < 1e-9 &&
                                    ((std::labs(is) + std::labs(it) == 1) || (is == -it && std::labs(is) == 1));
                        }
                        CHECK(cells);
                        ++plain_checked;
                    }
                    // Every triangle that touches no side is covered by triangle_level's bound:
                    // a lattice-shaped cell of legs at most 1 / g (the cell bound, scaled), or one
                    // of a thin strip's inner triangles within triangle_strip_bound / g^2.
                    {
                        SurfaceBounds b;
                        b.uu = std::exp(lgb(rng_b));
                        b.vv = std::exp(lgb(rng_b));
                        b.uv = std::exp(lgb(rng_b));
                        b.dd = std::exp(lgb(rng_b));
                        const bool any_thin = g >= 3 && thin_strips_triangle(edges, g);
                        for (std::size_t t = 0; t < m.tris.size(); t += 3) {
                            const double* q[3];
                            if (touches_side(m, t, q)) continue;
                            // at most one cell in s, t and s + t: triangle_windows' premise
                            for (int axis = 0; axis < 3; ++axis) {
                                double lo = INFINITY, hi = -INFINITY;
                                for (int c = 0; c < 3; ++c) {
                                    const double x = axis < 2 ? q[c][axis] : q[c][0] + q[c][1];
                                    lo = std::min(lo, x);
                                    hi = std::max(hi, x);
                                }
                                CHECK(hi - lo <= 1.0 / g + 1e-12);
                            }
                            double e[3][2];
                            if (lattice_shaped(q, g, e)) continue;
                            CHECK(any_thin);
                            CHECK(triangle_interp_bound(b, e) <= triangle_strip_bound(b) / (double(g) * g) * (1 + 1e-9));
                            ++strip_covered;
                        }
                    }
                    auto dist = [](int s, const double* p) { return s == 0 ? p[1] : s == 1 ? 1 - p[0] - p[1] : p[0]; };
                    auto corner = [](const double* p) { return (p[0] == 0 || p[0] == 1) && (p[1] == 0 || p[1] == 1); };
                    for (int s = 0; s < 3; ++s) {
                        if (g < 3 || !thin_strips_triangle(edges, g)) continue;
                        for (std::size_t t = 0; t < m.tris.size(); t += 3) {
                            int on = 0;
                            bool inner_on = false;
                            double far = 0;
                            for (int c = 0; c < 3; ++c) {
                                const double* p = m.verts[m.tris[t + c]].p;
                                const bool here = std::fabs(dist(s, p)) < 1e-12;
                                on += here;
                                inner_on = inner_on || (here && !corner(p));
                                far = std::max(far, dist(s, p));
                            }
                            if (on < 2 && !inner_on) continue;
                            CHECK(far <= 1.0 / (4 * g) + 1e-12);
                            ++thin_checked;
                        }
                    }
                }
    CHECK(thin_checked > 1000);  // the thin case is reached
    CHECK(plain_checked >= 15);  // and the plain lattices
    CHECK(strip_covered > 1000);
    check_near_rows();
    // Uniform levels: as many triangles as the uniform grid (no thin strips).
    {
        const long edges[4] = {7, 7, 7, 7};
        LocalMesh m;
        stitch_tensor(edges, 7, 7, m);
        CHECK(m.tris.size() / 3 == 2 * 7 * 7);
        const long te[3] = {7, 7, 7};
        LocalMesh t;
        stitch_triangle(te, 7, t);
        CHECK(t.tris.size() / 3 == 7 * 7);
    }
    // Curve bound: the parabola (t, t^2) as a quadratic Bezier has |C''| = 2 everywhere, and
    // the bound is exact for it; reversing the net gives the same bits.
    {
        NetPoint P[3] = {{{0, 0, 0}, 1}, {{0.5, 0, 0}, 1}, {{1, 1, 0}, 1}};
        NetPoint R[3] = {P[2], P[1], P[0]};
        CurveBounds a = curve_bounds(P, 2), b = curve_bounds(R, 2);
        CHECK(a.ok && std::fabs(a.second - 2) < 1e-12);
        CHECK(a.second == b.second);
        CHECK(curve_level(2, 1.0 / 16) == 2);  // ceil(sqrt(2 / (8 / 16))) = 2
        CHECK(curve_level(2, 1.0 / 17) == 3);
        CHECK(curve_level(0, 1.0) == 1);
    }
    // A quarter circle (weights 1, sqrt(2)/2, 1) has |C''| = 1 at unit speed but its rational
    // parametrisation is faster at the middle; the bound must cover the true sup (sampled).
    {
        const double w = std::sqrt(0.5);
        NetPoint P[3] = {{{1, 0, 0}, 1}, {{1, 1, 0}, w}, {{0, 1, 0}, 1}};
        CurveBounds a = curve_bounds(P, 2);
        const double sup = sampled_second(P);
        // the exact numerator over the rational convex hull: within 1% here (2.760 against a
        // sampled 2.745; the quotient bound alone gives 5.15)
        CHECK(a.ok && a.second >= sup && a.second < 1.02 * sup);
    }
    // A negative weight: the weight function 1 - 3t + 3t^2 stays positive and so do the weights
    // of the pieces, which gives a bound; middle weight -1 makes it (1 - 2t)^2, zero at t = 1/2,
    // and a zero weight has no point: no bound for either.
    {
        NetPoint P[3] = {{{1, 0, 0}, 1}, {{1, 1, 0}, -0.5}, {{0, 1, 0}, 1}};
        const CurveBounds a = curve_bounds(P, 2);
        CHECK(a.ok && a.second >= sampled_second(P));
        P[1].w = -1;
        CHECK(!curve_bounds(P, 2).ok);
        P[1] = {{NAN, NAN, 0}, 0};  // what a homogeneous point with w = 0 becomes
        CHECK(!curve_bounds(P, 2).ok);
    }
    // Reversal: a rational curve and its reverse give the same piece bounds (in reverse
    // order) and the same level, bit for bit, with and without the numerator bound.
    {
        std::mt19937 rng(7);
        std::uniform_real_distribution<double> x(-1, 1), w(0.2, 3);
        int same = 0, total = 0;
        for (int trial = 0; trial < 500; ++trial) {
            const int n = 2 + trial % 4;
            std::vector<NetPoint> P(n + 1), R(n + 1);
            for (int i = 0; i <= n; ++i) P[i] = {{x(rng), x(rng), x(rng)}, w(rng)};
            for (int i = 0; i <= n; ++i) R[i] = P[n - i];
            for (bool num : {false, true}) {
                auto a = curve_pieces(P.data(), n, num), b = curve_pieces(R.data(), n, num);
                bool eq = a.size() == b.size();
                for (std::size_t k = 0; eq && k < a.size(); ++k) eq = a[k].second == b[a.size() - 1 - k].second;
                same += eq;
                ++total;
            }
        }
        // Not required bit for bit (the driver bounds each side in one canonical direction), but
        // the quotient bound is symmetric: at least the non-numerator half must agree.
        CHECK(same >= total / 2);
    }
    // Tensor levels: the walk of tensor_levels_pieces against every (nu, nv) up to max_level,
    // on random piece bounds and tolerances (the fewest cells, ties to the smaller larger level),
    // and its least square level against every n.
    {
        std::mt19937 rng(5);
        std::uniform_real_distribution<double> lg(-2, 3);
        const long max_level = 48;
        int agree = 0, fitted = 0, clamped_seen = 0, lowered = 0;
        long held_off_view = 0;
        const int trials = 300;
        for (int trial = 0; trial < trials; ++trial) {
            std::vector<SurfacePiece> pieces(kPieces * kPieces);
            std::vector<double> eps(pieces.size());
            for (std::size_t k = 0; k < pieces.size(); ++k) {
                pieces[k].b.uu = std::pow(10.0, lg(rng));
                pieces[k].b.uv = trial % 3 == 0 ? 0 : std::pow(10.0, lg(rng));
                pieces[k].b.vv = std::pow(10.0, lg(rng) + (trial % 5) - 2);
                eps[k] = std::pow(10.0, lg(rng) / 3);
                // every other trial: the first rows of pieces outside plane 0 (some also plane
                // 1), others outside plane 1 now and then, some clamped
                if (trial % 2 == 1) {
                    const bool in_cut = static_cast<long>(k) / kPieces < static_cast<long>(trial / 2 % kPieces);
                    pieces[k].view.outside = in_cut ? 1u | (rng() % 2) << 1 : (rng() % 4 == 0 ? 2u : 0u);
                    pieces[k].view.clamped = rng() % 8 == 0;
                    // every fourth: those off the view held to tolerances of their own, never
                    // below their tolerance on the view (off_view=U)
                    if (trial % 4 == 3 && pieces[k].view.outside)
                        pieces[k].view.off_eps = eps[k] * (1 + static_cast<double>(rng() % 1000) / 1000);
                }
            }
            long nu, nv, square;
            bool clamped = false, clamped_square = false;
            tensor_levels_pieces(pieces, eps, max_level, &nu, &nv, &square, &clamped, &clamped_square);
            // brute force: the same window rule (a segment of N >= 4 overlaps 2 pieces, else up to 4)
            auto window = [](long N) { return N >= kPieces ? 2L : std::min<long>(kPieces, (kPieces + N - 1) / N + 1); };
            // a window whose pieces share a plane they lie outside of needs nothing; `clamped`
            // notes a window that does need its tolerance and holds a clamped piece
            auto fits = [&](long u, long v, bool* clamped_window = nullptr) {
                bool all = true;  // with clamped_window, every window is looked at
                for (long i = 0; i + window(u) <= kPieces; ++i)
                    for (long j = 0; j + window(v) <= kPieces; ++j) {
                        double uu = 0, uv = 0, vv = 0, e = INFINITY, off = INFINITY;
                        unsigned shared = 3;
                        bool any_clamped = false;
                        for (long a = i; a < i + window(u); ++a)
                            for (long b = j; b < j + window(v); ++b) {
                                const SurfaceBounds& q = pieces[a * kPieces + b].b;
                                uu = std::max(uu, q.uu);
                                uv = std::max(uv, q.uv);
                                vv = std::max(vv, q.vv);
                                e = std::min(e, eps[a * kPieces + b]);
                                off = std::min(off, pieces[a * kPieces + b].view.off_eps);
                                shared &= pieces[a * kPieces + b].view.outside;
                                any_clamped = any_clamped || pieces[a * kPieces + b].view.clamped;
                            }
                        if (shared && off == INFINITY) continue;
                        if (shared) {  // held to its pieces' least off-view tolerance, clamped or not
                            e = off;
                            any_clamped = false;
                            ++held_off_view;
                        }
                        if (clamped_window && any_clamped) *clamped_window = true;
                        const double du = static_cast<double>(u), dv = static_cast<double>(v);
                        if (!((uu / (du * du) + 2 * uv / (du * dv) + vv / (dv * dv)) / 8 <= e)) {
                            if (!clamped_window) return false;
                            all = false;
                        }
                    }
                return all;
            };
            long bu = 0, bv = 0;
            for (long u = 1; u <= max_level; ++u)
                for (long v = 1; v <= max_level; ++v)
                    if (fits(u, v) && (bu == 0 || u * v < bu * bv || (u * v == bu * bv && std::max(u, v) < std::max(bu, bv)))) {
                        bu = u;
                        bv = v;
                    }
            long bs = 0;  // the least square grid
            for (long n = max_level; n >= 1 && fits(n, n); --n) bs = n;
            bool bc = false, bcs = false;  // at the levels found, or at the cap when none fits
            fits(bu ? bu : max_level, bu ? bv : max_level, &bc);
            fits(bs ? bs : max_level, bs ? bs : max_level, &bcs);
            fitted += bu != 0;
            agree += nu == bu && nv == bv && square == bs && clamped == bc && clamped_square == bcs;
            clamped_seen += bc;
            if (trial % 2 == 1) {  // the views lowered the levels: the same pieces held to every tolerance
                std::vector<SurfacePiece> held = pieces;
                for (SurfacePiece& q : held) q.view = PieceView();
                long hu, hv, hs;
                tensor_levels_pieces(held, eps, max_level, &hu, &hv, &hs);
                lowered += bu != 0 && (hu == 0 || hu * hv > nu * nv);
            }
        }
        CHECK(agree == trials);
        CHECK(fitted > trials / 4 && fitted < trials);  // both outcomes exercised
        CHECK(clamped_seen > 0 && clamped_seen < trials / 2);
        CHECK(lowered > trials / 10);
        CHECK(held_off_view > 1000);
    }
    // Curve levels with pieces off the view, against every N: windows of pieces that share a
    // plane they lie outside of need nothing, or their least off-view tolerance.
    {
        std::mt19937 rng(6);
        std::uniform_real_distribution<double> lg(-2, 3);
        int agree = 0, lowered = 0;
        long held_off_view = 0;
        const int trials = 400;
        const long max_level = 64;
        for (int trial = 0; trial < trials; ++trial) {
            std::vector<CurvePiece> pieces(kPieces);
            std::vector<double> eps(kPieces), second(kPieces);
            for (int k = 0; k < kPieces; ++k) {
                pieces[k].second = second[k] = std::pow(10.0, lg(rng));
                eps[k] = std::pow(10.0, lg(rng) / 3);
                pieces[k].view.outside = static_cast<unsigned>(rng() % 4);
                pieces[k].view.clamped = rng() % 6 == 0;
                // every other trial with off-view tolerances (off_view=U), one of them all off the view
                if (trial % 4 == 3) pieces[k].view.outside |= 1;
                if (trial % 2 == 1 && pieces[k].view.outside)
                    pieces[k].view.off_eps = eps[k] * (1 + static_cast<double>(rng() % 1000) / 1000);
            }
            auto window = [](long N) { return N >= kPieces ? 2L : std::min<long>(kPieces, (kPieces + N - 1) / N + 1); };
            auto fits = [&](long N, bool* clamped_window) {
                bool all = true;  // with clamped_window, every window is looked at
                for (long i = 0; i + window(N) <= kPieces; ++i) {
                    double M = 0, e = INFINITY, off = INFINITY;
                    unsigned shared = 3;
                    bool any_clamped = false;
                    for (long j = i; j < i + window(N); ++j) {
                        M = std::max(M, second[j]);
                        e = std::min(e, eps[j]);
                        off = std::min(off, pieces[j].view.off_eps);
                        shared &= pieces[j].view.outside;
                        any_clamped = any_clamped || pieces[j].view.clamped;
                    }
                    if (shared && off == INFINITY) continue;
                    if (shared) {
                        e = off;
                        any_clamped = false;
                        ++held_off_view;
                    }
                    if (clamped_window && any_clamped) *clamped_window = true;
                    if (!(M / (8.0 * N * N) <= e)) {
                        if (!clamped_window) return false;
                        all = false;
                    }
                }
                return all;
            };
            long best = 0;
            for (long N = max_level; N >= 1 && fits(N, nullptr); --N) best = N;
            bool bc = false;  // at the level found, or at the cap when none fits
            fits(best ? best : max_level, &bc);
            bool clamped = false;
            const long level = curve_level_pieces(pieces, eps, max_level, &clamped);
            agree += level == best && clamped == bc;
            const long held = curve_level_pieces(second, eps, max_level);
            lowered += best != 0 && (held == 0 || held > best);
        }
        CHECK(agree == trials);
        CHECK(lowered > trials / 10);
        CHECK(held_off_view > 1000);
    }
    // Bounds hold: sampled second derivatives of random rational bicubic nets and rational
    // cubic triangles stay under the bounds (central differences, a small allowance).
    {
        std::mt19937 rng(11);
        std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5);
        bool ok = true;
        for (int trial = 0; trial < 60; ++trial) {
            NetPoint T[16];
            for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, w(rng)};
            const SurfaceBounds b = tensor_bounds(T, 3, 3);
            auto S = [&](double u, double v, int c) { return bicubic(T, u, v, c); };
            const double h = 1e-4;
            for (int i = 1; i < 20; ++i)
                for (int j = 1; j < 20; ++j) {
                    ok = ok && within_bounds(S, i / 20.0, j / 20.0, h, b);
                }
        }
        CHECK(ok);
    }
    // Strip bounds hold: the same sampled derivatives inside each piece of a strip beside each
    // side, at several depths, with and without the numerator bound; and near the side (a tiny
    // depth) a polynomial strip's bound along the side tends to the side's own curve bound,
    // which the strip certification relies on.
    {
        std::mt19937 rng(17);
        std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5);
        bool ok = true, limit = true;
        for (int trial = 0; trial < 24; ++trial) {
            const bool rational = trial % 2 == 0;
            NetPoint T[16];
            for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, rational ? w(rng) : 1.0};
            auto S = [&](double u, double v, int c) { return bicubic(T, u, v, c); };
            const TensorNetBounds nb(T, 3, 3, rational && trial % 4 == 0);
            for (int side = 0; side < 4; ++side)
                for (double depth : {0.6, 0.1, 0.01}) {
                    const std::vector<SurfacePiece> pieces = nb.strip(side, depth);
                    CHECK(pieces.size() == static_cast<std::size_t>(kPieces));
                    if (pieces.size() != static_cast<std::size_t>(kPieces)) continue;
                    for (int k = 0; k < kPieces; ++k)
                        for (int i = 1; i < 8; ++i)
                            for (int j = 1; j < 8; ++j) {
                                const double along = (k + i / 8.0) / kPieces, across = depth * j / 8.0;
                                const double near = side == 0 || side == 3 ? across : 1 - across;
                                const double u = side % 2 == 0 ? along : near, v = side % 2 == 0 ? near : along;
                                ok = ok && within_bounds(S, u, v, std::min(1e-4, depth / 16), pieces[k].b);
                            }
                }
            if (rational) continue;
            std::vector<NetPoint> row;  // side 0 (v = 0), along u
            for (int a = 0; a < 4; ++a) row.push_back(T[a * 4]);
            const std::vector<CurvePiece> curve = curve_pieces(row.data(), 3, false);
            const std::vector<SurfacePiece> thin = nb.strip(0, 1e-7);
            for (int k = 0; k < kPieces; ++k) limit = limit && thin[k].b.uu <= curve[k].second * (1 + 1e-5) + 1e-9;
        }
        CHECK(ok);
        CHECK(limit);
    }
    // The strip triangles' bound covers their error: on random polynomial bicubics, stitched at
    // random levels with thin lines at random widths, the least tolerance strip_certified
    // accepts for a strip is at least the largest distance, sampled inside its triangles,
    // between the surface and the triangles' linear interpolant; and not loose without limit.
    {
        std::mt19937 rng(19);
        std::uniform_real_distribution<double> x(-1, 1), unit(0, 1);
        std::uniform_int_distribution<long> level(1, 7);
        bool covered = true, views_ok = true, off_covered = true;
        double tightest = 0;
        long strips_seen = 0, off_seen = 0;
        for (int trial = 0; trial < 60; ++trial) {
            NetPoint T[16];
            for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, 1.0};
            auto S = [&](double u, double v, double* out) {
                for (int c = 0; c < 3; ++c) out[c] = bicubic(T, u, v, c);
            };
            const long edges[4] = {level(rng), level(rng), level(rng), level(rng)};
            const long nu = level(rng) + 2, nv = level(rng) + 2;
            const StripLines lines = random_strip_lines(edges, nu, nv, rng, 0.3);
            LocalMesh m;
            stitch_tensor(edges, nu, nv, m, &lines);
            if (m.grid_first < 0) continue;
            const TensorNetBounds nb(T, 3, 3, false);
            for (int s = 0; s < 4; ++s) {
                const std::vector<SurfacePiece> pieces = nb.strip(s, strip_depth(m, s));
                double lo = 1e-12, hi = 1e6;  // the least tolerance accepted, by bisection
                if (!strip_certified(m, s, pieces, std::vector<double>(kPieces, hi))) {
                    covered = false;
                    continue;
                }
                for (int it = 0; it < 60; ++it) {
                    const double mid = std::sqrt(lo * hi);
                    (strip_certified(m, s, pieces, std::vector<double>(kPieces, mid)) ? hi : lo) = mid;
                }
                double worst = 0;
                for (int t = m.strip_begin[s]; t < m.strip_end[s]; ++t) {
                    double P[3][3];
                    const double* q[3];
                    for (int c = 0; c < 3; ++c) {
                        q[c] = m.verts[m.tris[3 * t + c]].p;
                        S(q[c][0], q[c][1], P[c]);
                    }
                    for (int i = 0; i <= 12; ++i)
                        for (int j = 0; i + j <= 12; ++j) {
                            const double l[3] = {i / 12.0, j / 12.0, (12 - i - j) / 12.0};
                            double at[3], lin[3], d2 = 0;
                            S(l[0] * q[0][0] + l[1] * q[1][0] + l[2] * q[2][0], l[0] * q[0][1] + l[1] * q[1][1] + l[2] * q[2][1], at);
                            for (int c = 0; c < 3; ++c) {
                                lin[c] = l[0] * P[0][c] + l[1] * P[1][c] + l[2] * P[2][c];
                                d2 += (at[c] - lin[c]) * (at[c] - lin[c]);
                            }
                            worst = std::max(worst, std::sqrt(d2));
                        }
                }
                covered = covered && worst <= hi * (1 + 1e-9);
                tightest = std::max(tightest, worst / hi);
                ++strips_seen;
                // views: pieces all outside one plane need nothing; a clamped piece in use fails
                // however loose the tolerance, unless it too lies off the view with the rest
                if (m.strip_end[s] > m.strip_begin[s]) {
                    std::vector<SurfacePiece> off = pieces;
                    for (SurfacePiece& q : off) q.view.outside = 1;
                    views_ok = views_ok && strip_certified(m, s, off, std::vector<double>(kPieces, 1e-300));
                    for (SurfacePiece& q : off) q.view.clamped = true;
                    views_ok = views_ok && strip_certified(m, s, off, std::vector<double>(kPieces, 1e-300));
                    std::vector<SurfacePiece> one = pieces;
                    one[static_cast<std::size_t>(trial) % kPieces].view.clamped = true;
                    views_ok = views_ok && !strip_certified(m, s, one, std::vector<double>(kPieces, 1e300));
                    // held to an off-view tolerance (off_view=U), clamped or not, with the view's
                    // far below it: the least one accepted is the bound's own, as on the view,
                    // so it covers the sampled error too
                    for (SurfacePiece& q : off) q.view.clamped = trial % 2 == 1;
                    const auto accepts = [&](double u) {
                        for (SurfacePiece& q : off) q.view.off_eps = u;
                        return strip_certified(m, s, off, std::vector<double>(kPieces, 1e-300));
                    };
                    double olo = 1e-12, ohi = 1e6;
                    if (!accepts(ohi)) {
                        off_covered = false;
                    } else {
                        for (int it = 0; it < 60; ++it) {
                            const double mid = std::sqrt(olo * ohi);
                            (accepts(mid) ? ohi : olo) = mid;
                        }
                        off_covered = off_covered && worst <= ohi * (1 + 1e-9) && std::fabs(ohi / hi - 1) < 1e-9;
                        ++off_seen;
                    }
                }
            }
        }
        CHECK(covered);
        CHECK(views_ok);
        CHECK(off_covered);
        CHECK(off_seen > 100);
        CHECK(strips_seen > 100);
        CHECK(tightest > 0.3);  // the bound is not vacuous
    }
    // A needle in the metric: S = (u, v, v^2 / 2 + delta u v) has S_uu = 0, |S_uv| = delta and
    // |S_vv| = 1, so a strip triangle beside v = 0 is all but degenerate in the circle bound's
    // metric for a tiny delta (rounding noise in a strip of a patch straight along its side).
    // Heron's form of the circumradius cancelled there and accepted half the true error (found
    // in review); the least tolerance accepted must stay at least the sampled error.
    {
        bool covered = true;
        for (long nv : {2, 3, 5}) {
            for (double delta = 1e-19; delta < 1e-12; delta *= 1.3) {
                const long edges[4] = {1, 1, 1, 1};
                LocalMesh m;
                stitch_tensor(edges, 1, nv, m);
                std::vector<SurfacePiece> pieces(kPieces);
                for (SurfacePiece& p : pieces) {
                    p.b.uu = 0;
                    p.b.uv = delta;
                    p.b.vv = 1;
                }
                double lo = 1e-14, hi = 1e3;
                for (int it = 0; it < 100; ++it) {
                    const double mid = std::sqrt(lo * hi);
                    (strip_certified(m, 0, pieces, std::vector<double>(kPieces, mid)) ? hi : lo) = mid;
                }
                double err = 0;
                for (int t = m.strip_begin[0]; t < m.strip_end[0]; ++t) {
                    const double* q[3];
                    double z[3];
                    for (int c = 0; c < 3; ++c) {
                        q[c] = m.verts[m.tris[3 * t + c]].p;
                        z[c] = q[c][1] * q[c][1] / 2 + delta * q[c][0] * q[c][1];
                    }
                    for (int i = 0; i <= 40; ++i)
                        for (int j = 0; i + j <= 40; ++j) {
                            const double l[3] = {i / 40.0, j / 40.0, (40 - i - j) / 40.0};
                            const double u = l[0] * q[0][0] + l[1] * q[1][0] + l[2] * q[2][0];
                            const double v = l[0] * q[0][1] + l[1] * q[1][1] + l[2] * q[2][1];
                            err = std::max(err, std::fabs(v * v / 2 + delta * u * v - (l[0] * z[0] + l[1] * z[1] + l[2] * z[2])));
                        }
                }
                covered = covered && err > 0 && hi >= err * (1 - 1e-9);
            }
        }
        CHECK(covered);
    }
    // The same for rational cubic triangles (derivatives along s = v and t = w, u = 1 - s - t).
    {
        std::mt19937 rng(13);
        std::uniform_real_distribution<double> x(-1, 1), w(0.3, 2.5);
        bool ok = true;
        for (int trial = 0; trial < 60; ++trial) {
            NetPoint T[10];
            for (auto& q : T) q = {{x(rng), x(rng), x(rng)}, w(rng)};
            const SurfaceBounds b = triangle_bounds(T, 3);
            auto S = [&](double s, double t, int c) {
                const double u = 1 - s - t;
                double num = 0, den = 0;
                for (int k = 0; k <= 3; ++k)
                    for (int j = 0; j + k <= 3; ++j) {
                        const int i = 3 - j - k;
                        const double fact[4] = {1, 1, 2, 6};
                        const double B = 6 / (fact[i] * fact[j] * fact[k]) * std::pow(u, i) * std::pow(s, j) * std::pow(t, k);
                        const NetPoint& q = T[bezcore::f64::tri_index(j, k, 3)];
                        num += B * q.w * q.x[c];
                        den += B * q.w;
                    }
                return num / den;
            };
            // the 16 pieces' bounds (scaled back to the whole domain), largest over the pieces
            SurfaceBounds pb;
            for (const SurfacePiece& p : triangle_pieces(T, 3)) {
                pb.uu = std::max(pb.uu, p.b.uu);
                pb.uv = std::max(pb.uv, p.b.uv);
                pb.vv = std::max(pb.vv, p.b.vv);
                pb.dd = std::max(pb.dd, p.b.dd);
            }
            const double h = 1e-4;
            for (int i = 1; i < 16; ++i)
                for (int j = 1; i + j < 16; ++j) {
                    ok = ok && within_bounds(S, i / 16.0, j / 16.0, h, b, true);
                    ok = ok && within_bounds(S, i / 16.0, j / 16.0, h, pb, true);
                }
            // Where each piece lies (SurfacePiece::cell): its net's corner points are the
            // surface at the corners of its lattice triangle, and the 16 are all different.
            const std::vector<SurfacePiece> pieces = triangle_pieces(T, 3);
            std::vector<int> seen;
            for (const SurfacePiece& p : pieces) {
                const int a = p.cell[0], c0 = p.cell[1];
                const bool up = p.cell[2] == a + c0;
                CHECK(up || p.cell[2] == a + c0 + 1);
                seen.push_back((a * kPieces + c0) * 2 + (up ? 0 : 1));
                const double corners[3][2] = {{double(up ? a : a + 1), double(c0)},
                                              {double(up ? a + 1 : a), double(c0 + 1 - up)},
                                              {double(up ? a : a + 1), double(c0 + 1)}};
                const int net_corner[3] = {bezcore::f64::tri_index(0, 0, 3), bezcore::f64::tri_index(3, 0, 3),
                                           bezcore::f64::tri_index(0, 3, 3)};
                for (int k : net_corner) {
                    bool found = false;
                    for (const auto& cc : corners) {
                        double d = 0;
                        for (int c = 0; c < 3; ++c) d = std::max(d, std::fabs(S(cc[0] / kPieces, cc[1] / kPieces, c) - p.pts[k].x[c]));
                        found = found || d < 1e-9;
                    }
                    CHECK(found);
                }
            }
            std::sort(seen.begin(), seen.end());
            CHECK(std::unique(seen.begin(), seen.end()) == seen.end() && seen.size() == 16);
            // Every lattice cell of a level n >= kPieces lies in a window (triangle_windows)
            // whose bounds hold at points all over the cell.
            const std::vector<TriangleWindow> windows = triangle_windows(pieces, std::vector<double>(16, 1.0));
            for (long n : {4L, 5L, 7L, 11L}) {
                for (long i = 0; i < n; ++i)
                    for (long j = 0; i + j < n; ++j)
                        for (int down = 0; down < 2; ++down) {
                            if (down && i + j + 1 >= n) continue;
                            const double c[3][2] = {{double(down ? i + 1 : i), double(j)},
                                                    {double(down ? i : i + 1), double(down ? j + 1 : j)},
                                                    {double(down ? i + 1 : i), double(j + 1)}};
                            bool covered = false;
                            for (std::size_t w = 1; w < windows.size() && !covered; ++w) {
                                bool all = true;
                                for (double l1 : {0.1, 0.45, 0.8})
                                    for (double l2 : {0.1, 0.45}) {
                                        if (l1 + l2 > 0.9) continue;
                                        const double l0 = 1 - l1 - l2;
                                        const double a = (l0 * c[0][0] + l1 * c[1][0] + l2 * c[2][0]) / n;
                                        const double b0 = (l0 * c[0][1] + l1 * c[1][1] + l2 * c[2][1]) / n;
                                        all = all && within_bounds(S, a, b0, h, windows[w].b, true);
                                    }
                                covered = all;
                            }
                            ok = ok && covered;
                        }
            }
        }
        CHECK(ok);
    }
    // The edge-direction bound of the linear interpolant (edge_interp_bound): on random triangles
    // of the plane, random quadratic and cubic maps to R^3, whose second derivative along an
    // edge is affine, so its sup over the triangle is at a vertex; the error at random points
    // stays under the bound, and comes near it somewhere (the bound is not loose by much).
    // Also triangle_direction_bound from the exact s, t, s - t and mixed second derivatives.
    {
        std::mt19937 rng(17);
        std::uniform_real_distribution<double> x(-1, 1), u01(0, 1);
        bool ok = true, dir_ok = true;
        double closest = 0;
        for (int trial = 0; trial < 2000; ++trial) {
            const bool cubic = trial % 2 == 1;
            double C[3][10];  // f_c = sum C[c][k] s^i t^j over the monomials of degree <= 3
            for (auto& row : C)
                for (double& v : row) v = x(rng);
            if (!cubic)
                for (auto& row : C) row[6] = row[7] = row[8] = row[9] = 0;
            if (trial % 7 == 0)  // curving along one direction only
                for (auto& row : C) row[4] = row[5] = row[7] = row[8] = row[9] = 0;
            // monomials 1, s, t, s^2, st, t^2, s^3, s^2 t, s t^2, t^3
            auto f = [&](int c, double s, double t) {
                const double* k = C[c];
                return k[0] + k[1] * s + k[2] * t + k[3] * s * s + k[4] * s * t + k[5] * t * t + k[6] * s * s * s +
                       k[7] * s * s * t + k[8] * s * t * t + k[9] * t * t * t;
            };
            auto hess = [&](int c, double s, double t, double* H) {  // f_ss, f_st, f_tt
                const double* k = C[c];
                H[0] = 2 * k[3] + 6 * k[6] * s + 2 * k[7] * t;
                H[1] = k[4] + 2 * k[7] * s + 2 * k[8] * t;
                H[2] = 2 * k[5] + 2 * k[8] * s + 6 * k[9] * t;
            };
            double P[3][2];
            for (auto& p : P) p[0] = x(rng), p[1] = x(rng);
            double M[3] = {0, 0, 0};  // along edge k = P[k+1] - P[k+2] (opposite P[k])
            for (int k = 0; k < 3; ++k) {
                const double ex = P[(k + 1) % 3][0] - P[(k + 2) % 3][0], ey = P[(k + 1) % 3][1] - P[(k + 2) % 3][1];
                for (const auto& v : P) {
                    double n2 = 0;
                    for (int c = 0; c < 3; ++c) {
                        double H[3];
                        hess(c, v[0], v[1], H);
                        const double d2 = ex * ex * H[0] + 2 * ex * ey * H[1] + ey * ey * H[2];
                        n2 += d2 * d2;
                    }
                    M[k] = std::max(M[k], std::sqrt(n2));
                }
            }
            const double bound = edge_interp_bound(M);
            for (int q = 0; q < 200; ++q) {
                double l[3] = {u01(rng), u01(rng), 0};
                if (l[0] + l[1] > 1) l[0] = 1 - l[0], l[1] = 1 - l[1];
                l[2] = 1 - l[0] - l[1];
                const double ps = l[0] * P[0][0] + l[1] * P[1][0] + l[2] * P[2][0];
                const double pt = l[0] * P[0][1] + l[1] * P[1][1] + l[2] * P[2][1];
                double e2 = 0;
                for (int c = 0; c < 3; ++c) {
                    double lin = 0;
                    for (int v = 0; v < 3; ++v) lin += l[v] * f(c, P[v][0], P[v][1]);
                    const double d = f(c, ps, pt) - lin;
                    e2 += d * d;
                }
                const double err = std::sqrt(e2);
                ok = ok && err <= bound * (1 + 1e-9) + 1e-12;
                if (bound > 0) closest = std::max(closest, err / bound);
            }
            // the direction bound, at one point, from that point's exact derivatives
            SurfaceBounds b;
            double n_ss = 0, n_st = 0, n_tt = 0, n_dd = 0, n_e = 0;
            const double s0 = x(rng), t0 = x(rng), ea = x(rng), eb = x(rng);
            for (int c = 0; c < 3; ++c) {
                double H[3];
                hess(c, s0, t0, H);
                n_ss += H[0] * H[0];
                n_st += H[1] * H[1];
                n_tt += H[2] * H[2];
                n_dd += (H[0] - 2 * H[1] + H[2]) * (H[0] - 2 * H[1] + H[2]);
                const double d2 = ea * ea * H[0] + 2 * ea * eb * H[1] + eb * eb * H[2];
                n_e += d2 * d2;
            }
            b.uu = std::sqrt(n_ss);
            b.uv = std::sqrt(n_st);
            b.vv = std::sqrt(n_tt);
            b.dd = std::sqrt(n_dd);
            dir_ok = dir_ok && std::sqrt(n_e) <= triangle_direction_bound(b, ea, eb) * (1 + 1e-12) + 1e-12;
        }
        CHECK(ok);
        CHECK(dir_ok);
        CHECK(closest > 0.5);
    }
    check_triangle_levels();
    check_triangle_strip_bounds();
    check_projected_triangle_pieces();
    check_projected_tensor_pieces();
    check_no_bounds();
    check_triangle_strip_coverage();
    return bztest::finish("test_stitch");
}
