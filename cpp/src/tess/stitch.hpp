// Internal: the triangles of one patch in its parameter domain, from its edge levels and its
// interior level(s): a regular inner grid, and a strip along each side that joins the side's
// own vertices (edge level) to the inner grid's outer row without T-junctions. Every vertex on
// a side is k/E of the way along it, so a neighbour with the same edge level puts its vertices
// on the same parameters of the shared curve.
#pragma once
#include <algorithm>
#include <vector>

namespace bezcore::tess {

struct LocalVertex {
    double p[2];        // tensor (u, v); triangles (s, t)
    double bary[3];     // triangles: (u, v, w) = (1 - s - t, s, t), each from its own integers
    int side = -1;      // the side the vertex lies on (-1: interior)
    long k = 0, E = 0;  // on a side: at parameter k / E along the side's own direction
};

struct LocalMesh {
    std::vector<LocalVertex> verts;
    std::vector<int> tris;  // counter-clockwise in the parameter plane
    // Tensor patches: the inner grid, the last grid_u.size() x grid_v.size() vertices from
    // grid_first on, row-major (u outer), at exactly these parameters (none: grid_first -1).
    int grid_first = -1;
    std::vector<double> grid_u, grid_v;
    // Tensor patches: the triangles of side s's strip (join of the side to the grid's outer
    // row), tris[3 * strip_begin[s] .. 3 * strip_end[s]); none for one row of cells, whose
    // triangles are the grid's own.
    int strip_begin[4] = {0, 0, 0, 0}, strip_end[4] = {0, 0, 0, 0};
    // Triangular patches with thin strips: side r's strip (as above: the join of the side to
    // the row nearest it) reaches tri_depth[r] across it (barycentric); with a near row (see
    // stitch_triangle) tris[3 * near_begin[r] .. 3 * near_end[r]) are the triangles between the
    // near row and the lattice's row, within 1 / (4 n) of the side.
    double tri_depth[3] = {0, 0, 0};
    int near_begin[3] = {0, 0, 0}, near_end[3] = {0, 0, 0};
};

// Triangle side r (below) in barycentric terms b: it runs from corner A = kTriangleSide[r][0]
// to corner B = kTriangleSide[r][1] (its own direction; a point's position along it is
// b[B] / (b[A] + b[B]), constant on the rays from the opposite corner), and b[D],
// D = kTriangleSide[r][2], the distance from the side, vanishes on it.
constexpr int kTriangleSide[3][3] = {{0, 1, 2}, {1, 2, 0}, {0, 2, 1}};

// A side whose level times this is below the grid's level along it gets a thin strip.
constexpr long kThinStrip = 2;
inline bool thin_strip(long edge, long n) { return kThinStrip * edge < n; }
// Triangles: every side, as soon as any side is coarser than the lattice. With the
// edge-direction cell bound the lattice is only a little finer than its sides, and a whole-cell
// strip next to a side of 1/2 to 1 times the lattice's level went to 1.3 times the tolerance on
// tri1 (random views); a whole-cell strip along a side at the lattice's level, where it meets a
// thin side's row at a corner, went to 1.5 times on a random quartic. Thin strips there cost
// under 1% more triangles; a patch whose sides all have the lattice's level stays a plain
// lattice (every triangle a cell).
inline bool thin_strips_triangle(const long edges[3], long n) { return edges[0] < n || edges[1] < n || edges[2] < n; }

// The lattice level stitch_triangle uses for edges and n: n raised to every side's level, and
// to 3 unless it is 1, or 2 with every side 2 (those two are plain lattices).
inline long triangle_grid(const long edges[3], long n) {
    n = std::max({n, edges[0], edges[1], edges[2], 1L});
    if (n == 1 || (n == 2 && edges[0] == 2 && edges[1] == 2 && edges[2] == 2)) return n;
    return std::max(n, 3L);
}

// Both stitch functions fill an empty LocalMesh.
// Tensor sides: 0: v = 0 (u from 0 to 1), 1: u = 1 (v from 0 to 1), 2: v = 1 (u from 0 to 1),
// 3: u = 0 (v from 0 to 1). edges[s] >= 1; nu, nv >= 1, raised to at least the opposite
// sides' levels.
// Per tensor side: whether a thin line runs beside it, and how far from it (a fraction of the
// domain; at most, and by default, a quarter cell of the grid across it).
struct StripLines {
    bool thin[4] = {false, false, false, false};
    double width[4] = {0, 0, 0, 0};
};
// The default: a thin line a quarter cell from each side much coarser than the grid along it
// (thin_strip), with nu, nv raised as stitch_tensor raises them.
StripLines default_strip_lines(const long edges[4], long nu, long nv);
// lines (optional; default_strip_lines when null): where the thin lines run. A side may get
// one the default would not give it (a strip the bounds cannot certify otherwise).
void stitch_tensor(const long edges[4], long nu, long nv, LocalMesh& out, const StripLines* lines = nullptr);

// Triangle sides (BezierView order, barycentric (u, v, w), s = v, t = w): 0: w = 0 (from corner u
// to corner v, parameter s), 1: u = 0 (from v to w, parameter t), 2: v = 0 (from u to w,
// parameter t). n: the interior level, raised to at least every side's level (and to 3 unless
// n = 1, or n = 2 with every side 2). Where every side has that level it is the plain lattice,
// every triangle a cell. When thin_strips_triangle(edges, n) at that level every side gets
// a thin strip: a row of vertices a quarter cell from it. near_rows (optional): near_rows[r] > 0
// (below 1 / (4 n)) puts a near row between side r's thin row and the side, at that distance:
// the row's vertices moved towards the side on the rays from the opposite corner, so the
// strip that joins the side is thinner (its bound may then hold where the row's did not).
void stitch_triangle(const long edges[3], long n, LocalMesh& out, const double* near_rows = nullptr);

}  // namespace bezcore::tess
