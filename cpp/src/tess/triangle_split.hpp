// Internal: triangular nets cut into k^2 sub-triangles on the lattice of step 1 / k (tessellate's
// split= for triangular patches). A sub-triangle side on a side of its patch is that side's own
// halves of halves (net_split.hpp), the pieces a tensor or triangular patch across makes of the
// same side, bit for bit; a side between two sub-triangles is one curve, written into both.
#pragma once
#include <vector>

namespace bezcore::tess {

// A sub-triangle: its corners u, v, w (BezierView order) on the lattice, (S, T) with s = S / k,
// t = T / k in its patch's parameters (barycentric (1 - s - t, s, t)). Every sub-triangle runs
// the same way round as its patch.
struct SubTriangle {
    int corner[3][2];
};

// The k^2 sub-triangles of the lattice of step 1 / k, in split_triangle_nets' order: row by row
// (T = b from 0), in each row the upright triangle (a, b), (a + 1, b), (a, b + 1) and then,
// while a + b < k - 1, the inverted one (a + 1, b), (a + 1, b + 1), (a, b + 1), for a from 0.
std::vector<SubTriangle> triangle_lattice(int k);

// Which side of its patch side r of sub-triangle t lies on (stitch.hpp's kTriangleSide order:
// 0: w = 0, 1: u = 0, 2: v = 0), or -1 (between sub-triangles). On one, *piece is its place along
// the patch side's own direction (0 to k - 1), which is the sub-triangle side's direction too.
int patch_side_of(const SubTriangle& t, int r, int k, int* piece);

// Whether a lattice point lies on a side of the patch.
inline bool on_patch_boundary(const int p[2], int k) { return p[0] == 0 || p[1] == 0 || p[0] + p[1] == k; }

// The k^2 sub-triangles (k a power of two, 1 to 64) of P triangular nets of degree d, points of
// `dim` doubles (homogeneous for rational nets) in BezierView order. Sub-triangle i of patch p
// (triangle_lattice's order) is net p * k * k + i of the result. Points off the sub-triangle
// sides are blossoms of the patch at the corners (sub_triangle_net), in float64.
std::vector<double> split_triangle_nets(const double* ctrl, long P, int d, int dim, int k);

// The control net of the sub-triangle with barycentric corners a, b, c of a triangular net of
// degree d, points of 4 doubles (homogeneous), tri_index order: point (j, k) is the blossom at
// a^i b^j c^k, the net stepped i times at a, then j times at b, then k times at c (each step
// tri_lerp's). The steps at a and at b are shared by the points that need them: the same
// arithmetic in the same order as stepping each point from the whole net, so the same bits, at
// about a fifth of the work. The bounds' pieces (net_bounds.cpp) take their nets from it too.
void sub_triangle_net(const double* net, int d, const double* a, const double* b, const double* c, double* out);

}  // namespace bezcore::tess
