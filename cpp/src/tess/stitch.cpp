// Stitched patch topology in the parameter domain (stitch.hpp).
#include "stitch.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <array>
#include <map>

namespace bezcore::tess {
namespace {

// A run of vertices along one side: their indices and positions pos[i] / den along the side.
struct Polyline {
    std::vector<int> idx;
    std::vector<long> pos;
    long den = 1;
    void add(int v, long p) {
        idx.push_back(v);
        pos.push_back(p);
    }
};

int add_vertex(LocalMesh& m, double p0, double p1, int side, long k, long E) {
    LocalVertex v;
    v.p[0] = p0;
    v.p[1] = p1;
    v.bary[0] = v.bary[1] = v.bary[2] = 0;
    v.side = side;
    v.k = k;
    v.E = E;
    m.verts.push_back(v);
    return static_cast<int>(m.verts.size()) - 1;
}

// Triangle barycentric lattice point (a, b, c) / n (a + b + c = n): each coordinate its own quotient.
int add_lattice(LocalMesh& m, long a, long b, long c, long n, int side, long k, long E) {
    const int i = add_vertex(m, static_cast<double>(b) / n, static_cast<double>(c) / n, side, k, E);
    m.verts[i].bary[0] = static_cast<double>(a) / n;
    m.verts[i].bary[1] = m.verts[i].p[0];
    m.verts[i].bary[2] = m.verts[i].p[1];
    return i;
}

// Appends a triangle counter-clockwise in the parameter plane.
void add_triangle(LocalMesh& m, int a, int b, int c) {
    const double* pa = m.verts[a].p;
    const double* pb = m.verts[b].p;
    const double* pc = m.verts[c].p;
    const double area = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
    if (area == 0) return;  // cannot happen for the lattices below; kept as a guard
    if (area < 0) std::swap(b, c);
    m.tris.insert(m.tris.end(), {a, b, c});
}

// Triangulates the strip between two runs that go the same way: each step advances the run
// whose next segment has the nearer midpoint (exact integer comparison, so deterministic).
void join(const Polyline& outer, const Polyline& inner, LocalMesh& m) {
    std::size_t a = 0, b = 0;
    while (a + 1 < outer.idx.size() || b + 1 < inner.idx.size()) {
        bool advance_outer;
        if (a + 1 == outer.idx.size()) advance_outer = false;
        else if (b + 1 == inner.idx.size()) advance_outer = true;
        else advance_outer = (outer.pos[a] + outer.pos[a + 1]) * inner.den <= (inner.pos[b] + inner.pos[b + 1]) * outer.den;
        if (advance_outer) {
            add_triangle(m, outer.idx[a], outer.idx[a + 1], inner.idx[b]);
            ++a;
        } else {
            add_triangle(m, outer.idx[a], inner.idx[b + 1], inner.idx[b]);
            ++b;
        }
    }
}

// Tensor side s (stitch.hpp) from corner vertex a to corner vertex b in E segments: its inner
// vertices at k / E along the side's own direction.
Polyline square_side(LocalMesh& m, int s, int a, int b, long E) {
    static const double start[4][2] = {{0, 0}, {1, 0}, {0, 1}, {0, 0}};
    const int along = s % 2;  // sides 0, 2 run along u, sides 1, 3 along v
    Polyline line;
    line.den = E;
    line.add(a, 0);
    for (long k = 1; k < E; ++k) {
        double p[2] = {start[s][0], start[s][1]};
        p[along] = static_cast<double>(k) / E;
        line.add(add_vertex(m, p[0], p[1], s, k, E), k);
    }
    line.add(b, E);
    return line;
}

// Side r's near row at distance `near` (stitch_triangle): each vertex of the thin row `row`
// (lattice points of step 1 / (4 n) at distance 1 / (4 n), in the side's direction) moved
// towards the side on the ray from the opposite corner. Its position along the side is kept,
// b_B / (b_A + b_B) = pos / (4 n - 1) exactly (the thin row's pos / (4 n) only orders it).
Polyline near_row(LocalMesh& m, int r, const Polyline& row, double near, long n) {
    const int A = kTriangleSide[r][0], B = kTriangleSide[r][1], D = kTriangleSide[r][2];
    Polyline out;
    out.den = 4 * n - 1;
    for (std::size_t i = 0; i < row.idx.size(); ++i) {
        const double* b = m.verts[row.idx[i]].bary;
        const long x = std::lround(b[A] * 4 * n), y = std::lround(b[B] * 4 * n);
        double q[3];
        q[A] = (1 - near) * (static_cast<double>(x) / static_cast<double>(x + y));
        q[B] = (1 - near) * (static_cast<double>(y) / static_cast<double>(x + y));
        q[D] = near;
        const int v = add_vertex(m, q[1], q[2], -1, 0, 0);
        for (int c = 0; c < 3; ++c) m.verts[v].bary[c] = q[c];
        out.add(v, row.pos[i]);
    }
    return out;
}

}  // namespace

StripLines default_strip_lines(const long edges[4], long nu, long nv) {
    nu = std::max({nu, edges[0], edges[2], 1L});
    nv = std::max({nv, edges[1], edges[3], 1L});
    StripLines lines;
    for (int s = 0; s < 4; ++s) {
        const long across = s % 2 == 0 ? nv : nu, along = s % 2 == 0 ? nu : nv;
        lines.thin[s] = thin_strip(edges[s], along);
        lines.width[s] = 1.0 / (4 * across);
    }
    return lines;
}

void stitch_tensor(const long edges[4], long nu, long nv, LocalMesh& m, const StripLines* given) {
    if (!m.verts.empty() || !m.tris.empty()) throw std::invalid_argument("stitch_tensor fills an empty LocalMesh");
    const StripLines lines = given ? *given : default_strip_lines(edges, nu, nv);
    nu = std::max({nu, edges[0], edges[2], 1L});
    nv = std::max({nv, edges[1], edges[3], 1L});
    const long E0 = edges[0], E1 = edges[1], E2 = edges[2], E3 = edges[3];
    m.verts.reserve(E0 + E1 + E2 + E3);
    // Corners and sides (a corner is the end of two sides; either gives the same control point).
    const int c00 = add_vertex(m, 0, 0, 0, 0, E0), c10 = add_vertex(m, 1, 0, 0, E0, E0);
    const int c01 = add_vertex(m, 0, 1, 2, 0, E2), c11 = add_vertex(m, 1, 1, 2, E2, E2);
    Polyline side[4] = {square_side(m, 0, c00, c10, E0), square_side(m, 1, c10, c11, E1),
                        square_side(m, 2, c01, c11, E2), square_side(m, 3, c00, c01, E3)};

    // One row of cells (flat across v, both u-sides single segments) whose two long sides carry
    // the interior level: the grid itself, as one strip.
    if (nv == 1 && E0 == nu && E2 == nu) {
        join(side[0], side[2], m);
        return;
    }
    if (nu == 1 && E1 == nv && E3 == nv) {
        join(side[3], side[1], m);
        return;
    }
    // Otherwise an inner grid with a ring of strips. The grid's lines are at i / nu (0 < i <
    // nu), plus a line a quarter cell from each side much coarser than the grid along it
    // (1 / (4 nu) or 1 - 1 / (4 nu)): the strip between that side and the grid is then thin,
    // so its error is the side's chord error plus terms of its width (a strip a whole cell
    // wide fans a coarse side across surface the side's own level knows nothing of). The thin
    // cells only shrink the grid's. Positions are in units of 1 / (4 n).
    // Only a side coarser than the grid along it needs the thin strip (a side as fine as the
    // grid makes a strip of cell-like triangles).
    auto grid_lines = [](long n, bool thin_lo, bool thin_hi) {
        std::vector<long> q;
        if (thin_lo) q.push_back(1);
        for (long i = 1; i < n; ++i) q.push_back(4 * i);
        if (thin_hi) q.push_back(4 * n - 1);
        if (q.empty()) q.push_back(2);  // one cell: a middle line
        return q;
    };
    const std::vector<long> qu = grid_lines(nu, lines.thin[3], lines.thin[1]);
    const std::vector<long> qv = grid_lines(nv, lines.thin[0], lines.thin[2]);
    const long ku = static_cast<long>(qu.size()), kv = static_cast<long>(qv.size());
    // the grid's cells, and each strip's segments on both of its runs
    m.verts.reserve(m.verts.size() + ku * kv);
    m.tris.reserve(3 * (2 * (ku - 1) * (kv - 1) + E0 + E1 + E2 + E3 + 2 * (ku + kv)));
    const int first = static_cast<int>(m.verts.size());
    m.grid_first = first;
    for (long q : qu) m.grid_u.push_back(static_cast<double>(q) / (4 * nu));
    for (long q : qv) m.grid_v.push_back(static_cast<double>(q) / (4 * nv));
    // A thin line nearer its side than the quarter cell where the caller asks (the rings keep
    // its quarter-cell position for the joins: only the order along them matters there).
    auto nearer = [](double& line, double side, double width) {
        if (width > 0 && width < std::fabs(line - side)) line = side == 0 ? width : 1 - width;
    };
    if (lines.thin[3]) nearer(m.grid_u.front(), 0, lines.width[3]);
    if (lines.thin[1]) nearer(m.grid_u.back(), 1, lines.width[1]);
    if (lines.thin[0]) nearer(m.grid_v.front(), 0, lines.width[0]);
    if (lines.thin[2]) nearer(m.grid_v.back(), 1, lines.width[2]);
    for (long i = 0; i < ku; ++i)
        for (long j = 0; j < kv; ++j) add_vertex(m, m.grid_u[i], m.grid_v[j], -1, 0, 0);
    auto inner = [&](long i, long j) { return first + static_cast<int>(i * kv + j); };
    for (long i = 0; i + 1 < ku; ++i)
        for (long j = 0; j + 1 < kv; ++j) {
            add_triangle(m, inner(i, j), inner(i + 1, j), inner(i + 1, j + 1));
            add_triangle(m, inner(i, j), inner(i + 1, j + 1), inner(i, j + 1));
        }
    Polyline ring[4];
    ring[0].den = ring[2].den = 4 * nu;
    ring[1].den = ring[3].den = 4 * nv;
    for (long i = 0; i < ku; ++i) {
        ring[0].add(inner(i, 0), qu[i]);
        ring[2].add(inner(i, kv - 1), qu[i]);
    }
    for (long j = 0; j < kv; ++j) {
        ring[1].add(inner(ku - 1, j), qv[j]);
        ring[3].add(inner(0, j), qv[j]);
    }
    for (int s = 0; s < 4; ++s) {
        m.strip_begin[s] = static_cast<int>(m.tris.size() / 3);
        join(side[s], ring[s], m);
        m.strip_end[s] = static_cast<int>(m.tris.size() / 3);
    }
}

void stitch_triangle(const long edges[3], long n, LocalMesh& m, const double* near_rows) {
    if (!m.verts.empty() || !m.tris.empty()) throw std::invalid_argument("stitch_triangle fills an empty LocalMesh");
    const long E0 = edges[0], E1 = edges[1], E2 = edges[2];
    n = std::max({n, E0, E1, E2, 1L});
    if (n == 1) {
        const int u = add_lattice(m, 1, 0, 0, 1, 0, 0, 1), v = add_lattice(m, 0, 1, 0, 1, 0, 1, 1);
        const int w = add_lattice(m, 0, 0, 1, 1, 1, 1, 1);
        add_triangle(m, u, v, w);
        return;
    }
    if (E0 == n && E1 == n && E2 == n) {
        // Every side at the lattice's level: the plain lattice, every triangle a cell. (The
        // strips below, joined to the ring, would cut each corner's two cells along the long
        // diagonal instead, a triangle the cell bound does not hold: 0.58 px for 0.5 on a
        // quarter of a tri1 patch, whose strips the tessellator leaves unchecked here.)
        std::vector<int> idx((n + 1) * (n + 1), -1);
        auto at = [&](long j, long k) -> int& { return idx[j * (n + 1) + k]; };
        for (long k = 0; k <= n; ++k)
            for (long j = 0; j + k <= n; ++j) {
                const long i = n - j - k;
                int side = -1;
                long kk = 0;
                if (k == 0) {
                    side = 0;
                    kk = j;
                } else if (j == 0) {
                    side = 2;
                    kk = k;
                } else if (i == 0) {
                    side = 1;
                    kk = k;
                }
                at(j, k) = add_lattice(m, i, j, k, n, side, kk, n);
            }
        for (long k = 0; k < n; ++k)
            for (long j = 0; j + k < n; ++j) add_triangle(m, at(j, k), at(j + 1, k), at(j, k + 1));
        for (long k = 0; k + 1 < n; ++k)
            for (long j = 0; j + k + 1 < n; ++j) add_triangle(m, at(j + 1, k), at(j + 1, k + 1), at(j, k + 1));
        return;
    }
    n = std::max(n, 3L);
    const int U = add_lattice(m, 1, 0, 0, 1, 0, 0, E0), V = add_lattice(m, 0, 1, 0, 1, 0, E0, E0);
    const int W = add_lattice(m, 0, 0, 1, 1, 1, E1, E1);
    Polyline side[3];
    side[0].den = E0;
    side[0].add(U, 0);
    for (long k = 1; k < E0; ++k) side[0].add(add_lattice(m, E0 - k, k, 0, E0, 0, k, E0), k);
    side[0].add(V, E0);
    side[1].den = E1;
    side[1].add(V, 0);
    for (long k = 1; k < E1; ++k) side[1].add(add_lattice(m, 0, E1 - k, k, E1, 1, k, E1), k);
    side[1].add(W, E1);
    side[2].den = E2;
    side[2].add(U, 0);
    for (long k = 1; k < E2; ++k) side[2].add(add_lattice(m, E2 - k, 0, k, E2, 2, k, E2), k);
    side[2].add(W, E2);
    // Inner lattice (j, k) / n with j, k >= 1 and j + k <= n - 1: a triangle grid of level n - 3.
    const long L = n - 3;
    std::vector<int> inner((L + 1) * (L + 1), -1);
    auto at = [&](long j, long k) -> int& { return inner[(j - 1) * (L + 1) + (k - 1)]; };
    for (long k = 1; k + 1 <= n - 1; ++k)
        for (long j = 1; j + k <= n - 1; ++j) at(j, k) = add_lattice(m, n - j - k, j, k, n, -1, 0, 0);
    for (long k = 1; k <= n - 1; ++k)
        for (long j = 1; j + k <= n - 2; ++j) {
            add_triangle(m, at(j, k), at(j + 1, k), at(j, k + 1));
            if (j + k + 1 <= n - 2) add_triangle(m, at(j + 1, k), at(j + 1, k + 1), at(j, k + 1));
        }
    // The strips, each side r in its own frame: local barycentric (x, y, z) in units of 1 / (4n),
    // z the distance to the side, the side running from local corner x = 1 to corner y = 1 in
    // the cyclic order U V, V W, W U (side 2 is built the other way round and reversed at the
    // end). The lattice's outer row along the side (the ring) is z = 4. Next to a thin side
    // (thin_strips_triangle: all sides once one is coarser than n) a row of new vertices at z = 1, the ring's moved 3/4 cell
    // towards the side along a lattice direction, makes the strip next to the side thin, so its
    // error is the side's chord error plus terms of its width. Between the row and the ring are
    // quads cut by one diagonal (their shapes are triangle_strip_bound's in net_bounds.cpp)
    // and, at the corners, lattice triangles of legs 3/4 cell; a corner point is made once (by
    // its coordinates), so two strips meeting there share it.
    std::map<std::array<long, 3>, int> made;
    auto point = [&](int r, long x, long y, long z) {
        std::array<long, 3> g = r == 0 ? std::array<long, 3>{x, y, z} : r == 1 ? std::array<long, 3>{z, x, y}
                                                                              : std::array<long, 3>{y, z, x};
        if (g[0] % 4 == 0 && g[1] % 4 == 0 && g[2] % 4 == 0 && g[0] > 0 && g[1] > 0 && g[2] > 0)
            return at(g[1] / 4, g[2] / 4);
        auto it = made.find(g);
        if (it != made.end()) return it->second;
        const int i = add_lattice(m, g[0], g[1], g[2], 4 * n, -1, 0, 0);
        made.emplace(g, i);
        return i;
    };
    bool thin[3];
    for (int r = 0; r < 3; ++r) thin[r] = thin_strips_triangle(edges, n);
    for (int r = 0; r < 3; ++r) {
        const bool prev = thin[(r + 2) % 3], next = thin[(r + 1) % 3];
        Polyline run;  // what side r joins: the ring, or the row when r is thin
        run.den = 4 * n;
        // position along side r in its code direction: y (sides 0, 1) or x (side 2)
        auto add = [&](long x, long y, long z) { run.add(point(r, x, y, z), r == 2 ? x : y); };
        if (!thin[r]) {
            if (prev) add(4 * n - 5, 1, 4);  // the previous side's row ends on this ring line
            for (long k = 1; k <= n - 2; ++k) add(4 * (n - 1 - k), 4 * k, 4);
            if (next) add(1, 4 * n - 5, 4);  // the next side's row starts on this ring line
        } else {
            if (prev) add(4 * n - 2, 1, 1);  // where the two rows cross
            for (long k = 1; k <= n - 2; ++k) add(4 * (n - 1 - k) + 3, 4 * k, 1);
            add(4, 4 * n - 5, 1);  // on the next side's ring line
            if (next) add(1, 4 * n - 2, 1);
            for (long k = 1; k + 1 <= n - 2; ++k) {
                const int P0 = point(r, 4 * (n - 1 - k), 4 * k, 4), P1 = point(r, 4 * (n - 2 - k), 4 * (k + 1), 4);
                const int R0 = point(r, 4 * (n - 1 - k) + 3, 4 * k, 1), R1 = point(r, 4 * (n - 2 - k) + 3, 4 * (k + 1), 1);
                add_triangle(m, R0, R1, P0);
                add_triangle(m, P0, R1, P1);
            }
            add_triangle(m, point(r, 4, 4 * (n - 2), 4), point(r, 7, 4 * (n - 2), 1), point(r, 4, 4 * n - 5, 1));
            if (prev) {  // the corner between the two rows, from the ring's corner point
                const int P = point(r, 4 * (n - 2), 4, 4), Ep = point(r, 4 * n - 5, 1, 4);
                const int R = point(r, 4 * n - 5, 4, 1), Z = point(r, 4 * n - 2, 1, 1);
                add_triangle(m, P, Ep, R);
                add_triangle(m, Ep, Z, R);
            }
        }
        if (r == 2) {
            std::reverse(run.idx.begin(), run.idx.end());
            std::reverse(run.pos.begin(), run.pos.end());
        }
        const double near = thin[r] && near_rows ? near_rows[r] : 0;
        if (near > 0 && !(near < 1.0 / (4 * n)))
            throw std::invalid_argument("stitch_triangle: a near row must be nearer its side than the thin row");
        m.strip_begin[r] = static_cast<int>(m.tris.size() / 3);
        if (near > 0) {
            Polyline row = near_row(m, r, run, near, n);
            join(side[r], row, m);
            m.strip_end[r] = m.near_begin[r] = static_cast<int>(m.tris.size() / 3);
            // the ladder between the two rows (each vertex paired with the one it was moved
            // from), and at each end the triangle between the side's corner and the two rows'
            // ends (the neighbouring strip joins its side to the row's end)
            row.pos = run.pos;
            row.den = run.den;
            join(row, run, m);
            add_triangle(m, side[r].idx.front(), row.idx.front(), run.idx.front());
            add_triangle(m, side[r].idx.back(), row.idx.back(), run.idx.back());
            m.near_end[r] = static_cast<int>(m.tris.size() / 3);
            m.tri_depth[r] = near;
        } else {
            join(side[r], run, m);
            m.strip_end[r] = m.near_begin[r] = m.near_end[r] = static_cast<int>(m.tris.size() / 3);
            m.tri_depth[r] = thin[r] ? 1.0 / (4 * n) : 1.0 / n;
        }
    }
}

}  // namespace bezcore::tess
