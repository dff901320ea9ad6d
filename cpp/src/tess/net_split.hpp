// Internal: Bezier nets cut at parameter 1/2 (de Casteljau). The bounds' pieces (net_bounds.cpp)
// and tessellate's sub-patches (split=) use this one midpoint split, so a side shared by two
// patches is cut into the same halves, bit for bit, from either patch and in either direction.
#pragma once
#include <vector>

namespace bezcore::tess {

// De Casteljau at 1/2 of the curve c[0..n] into left[0..n] and right[0..n]: points of `dim`
// doubles (at most 4), `stride` doubles apart in all three arrays. Each step is (a + b) / 2,
// symmetric in a and b, so a reversed curve gives the mirrored halves bit for bit.
void halve_curve(const double* c, int n, long stride, int dim, double* left, double* right);

// The same steps on n + 1 rows of `width` doubles each, one after another (row i at c + i *
// width): every double of the rows as halve_curve computes it, so the same bits, but each step
// runs along whole rows (many curves at once: a net's columns, say), not point by point. `right`
// is the work array, so c may be `left` (not `right`).
void halve_rows(const double* c, int n, long width, double* left, double* right);

// The rows of c (as halve_rows) cut at 1/4, 1/2 and 3/4 by halving twice: piece p (0 to 3) is the
// n + 1 rows at out + p * (n + 1) * width.
void quarter_rows(const double* c, int n, long width, double* out);

// A tensor net of degree (m, n) (points of `dim` doubles, row-major a * (n + 1) + b) cut into
// 4 x 4 pieces: quarter_rows along u on its rows as they lie, then along v on each strip's
// columns laid out as rows. Piece pu * 4 + pv (pu along u) is the (m + 1) (n + 1) points at
// out + (pu * 4 + pv) * (m + 1) * (n + 1) * dim.
void quarter_net(const double* net, int m, int n, int dim, double* out);

// rows x cols points of `dim` doubles, row-major, into cols x rows.
void transpose_points(const double* in, int rows, int cols, int dim, double* out);

// The k x k sub-patches (k a power of two, 1 to 64) of P tensor nets of degree (m, n), points
// row-major a * (n + 1) + b (a along u) of `dim` doubles (homogeneous for rational nets).
// Sub-patch (i, j), the parameters [i, i + 1] / k x [j, j + 1] / k of patch p, is patch
// p * k * k + i * k + j of the result. Halving k times in each direction (u, then v, per
// halving), so every sub-patch side on a patch side is that side's own halves of halves.
std::vector<double> split_tensor_nets(const double* ctrl, long P, int m, int n, int dim, int k);

}  // namespace bezcore::tess
