// Internal: a-priori bounds on the derivatives of a Bezier curve or patch from its control net,
// and the tessellation levels they imply (docs/TESSELLATION.md).
//
// Rational nets are handled through f = S - c = Q / w with Q the net w_i (X_i - c), c the centre
// of the net's box: |f| <= R (the net's radius about c), |f'| <= (|Q'| + |w'| R) / w_min and
// |f''| <= (|Q''| + 2 |w'| |f'| + |w''| R) / w_min, each |Q^(k)| bounded by the degree factor
// times the largest k-th difference of the net. Polynomial nets (w = 1) reduce to Wang's bounds.
// Every formula is symmetric under reversing the net, so the two patches on a shared edge
// compute the same bits.
#pragma once
#include <limits>
#include <memory>
#include <vector>

namespace bezcore::tess {

// A control point as a Euclidean point and its weight (1 for polynomial nets).
struct NetPoint {
    double x[3];
    double w;
};

// Bounds over the whole parameter domain. Curve and tensor nets are cut into 4 (x 4) pieces (de
// Casteljau at 1/2, twice per direction) and the pieces' bounds combined: much tighter. `ok` is
// false when some weight is not positive (the convex-hull argument behind the bounds needs
// positive weights); the sups are infinite then, so that a net without bounds is never taken
// for a flat one.
struct CurveBounds {
    bool ok = true;
    double second = 0;  // sup |C''|
};
struct SurfaceBounds {
    bool ok = true;
    double uu = 0, uv = 0, vv = 0;  // sup |S_uu|, |S_uv|, |S_vv| (triangles: s, t)
    double dd = 0;                  // triangles only: sup |S_ss - 2 S_st + S_tt| (along s - t)
};

// Pieces per direction the bounds are taken on: each piece's own bounds (scaled back to the
// whole domain) and its own control points, for the depth the screen tolerance needs there.
constexpr int kPieces = 4;
// What the view makes of a piece, set by the tessellator (the bounds leave both clear):
// `outside`, the frustum planes whose outer side holds the piece's whole hull (bit p as
// outside_planes, patch_cull.hpp; 0 where the parts off the view are held to the tolerance
// too), and `clamped`, whether its depth was clamped to the near plane for its tolerance.
struct PieceView {
    unsigned outside = 0;
    bool clamped = false;
    // the tolerance the piece is held to as it lies off the view (outside != 0; world units;
    // infinity: none, as coarse as the joins allow). Never below its tolerance on the view, so
    // a window that mixes pieces on and off the view, held to their least tolerance, holds
    // each to at most this.
    double off_eps = std::numeric_limits<double>::infinity();
};
struct CurvePiece {
    bool ok = true;
    double second = 0;  // sup |C''| over the piece, in the whole curve's parameter
    std::vector<NetPoint> pts;
    PieceView view;
};
// The second derivative along any (a, c) of the (u, v) plane, a^2 S_uu + 2 a c S_uv + c^2 S_vv,
// over one tensor piece: a grid cell of 1/nu x 1/nv has its diagonal along (1/nu, 1/nv). The
// sum of the three sups (the cell bound of Filip, Magedson and Markot) takes the three as if
// they pointed one way; this bounds their combination coefficient by coefficient (the convex
// hull, the three nets raised to one degree), which is where the sum loses: S_uu and S_vv
// across each other, or S_uv against them.
struct DiagonalSecond {
    // The quotient rule on f = Q / w, as the piece's other bounds: D^2 f[d, d] = (Q_dd - 2 w_d f_d
    // - w_dd f) / w. q: Q_uu, Q_uv, Q_vv's coefficients at degree (m, n), 9 doubles each; the
    // weights' derivative sups (degree factors in), f's first-derivative sups, R and w_min.
    std::vector<double> q;
    double wu = 0, wv = 0, wuu = 0, wuv = 0, wvv = 0, fu = 0, fv = 0, R = 0, wmin = 1;
    double su = 1, sv = 1;  // a patch's (a, c) is the piece's (su a, sv c)
    // Where the net has them, the exact numerators over w^3 (numerator_nets, in the patch's
    // parameters): N_uu, N_uv, N_vv and (w^3)_j, 10 doubles a coefficient, num_size doubles
    // in all, at num (within num_owner: the cut of the whole net, which its pieces share).
    std::shared_ptr<const std::vector<double>> num_owner;
    const double* num = nullptr;
    std::size_t num_size = 0;
    // sup |D^2 S[(a, c), (a, c)]| over the piece, (a, c) in the patch's parameters
    double along(double a, double c) const;
};

struct SurfacePiece {
    SurfaceBounds b;
    // tensor pieces of TensorNetBounds::pieces: the bound along any diagonal (null: none, and
    // the cell bound keeps to the sum of the sups)
    std::shared_ptr<const DiagonalSecond> diagonal;
    std::vector<NetPoint> pts;
    // Triangle pieces: where the piece lies, the least v, w and v + w of its corners in units
    // of 1 / kPieces (barycentric (u, v, w), tri_index's exponents (i, j, k)).
    int cell[3] = {0, 0, 0};
    PieceView view;
};
// sup |D^2 S[(a, c), (a, c)]| over a tensor piece: the smaller of the sum of its sups and, where
// it has one, its diagonal bound.
double tensor_direction_bound(const SurfacePiece& p, double a, double c);
// The tolerance of a set of pieces (a window, or the pieces holding a triangle): every mesh
// vertex there is a surface point of one of them, so where they all lie outside one frustum
// plane, so do the triangles, and nothing there reaches the image: their least off-view
// tolerance (infinity: none). Otherwise their least tolerance, which certifies nothing where a
// piece's was clamped.
struct WindowTolerance {
    unsigned outside = ~0u;
    bool clamped = false;
    double least = std::numeric_limits<double>::infinity();
    double off_least = std::numeric_limits<double>::infinity();
    void add(const PieceView& v, double eps) {
        outside &= v.outside;
        clamped = clamped || v.clamped;
        least = eps < least ? eps : least;
        off_least = v.off_eps < off_least ? v.off_eps : off_least;
    }
    bool off_view() const { return outside != 0 && outside != ~0u; }  // ~0u: no piece added
    double eps() const { return off_view() ? off_least : least; }
    bool clamped_in_use() const { return clamped && !off_view(); }
    // off the view with no tolerance: no level needed at all
    bool free() const { return off_view() && !(off_least < std::numeric_limits<double>::infinity()); }
};
// Curve of degree n: points P[0..n], cut into kPieces in order (one whole piece, !ok, when a
// weight is not positive). `numerators`: also try the exact-numerator bound on pieces whose
// weights vary (costly; worth it for rational patches, whose quotient bound is loose).
std::vector<CurvePiece> curve_pieces(const NetPoint* P, int n, bool numerators);
CurveBounds curve_bounds(const NetPoint* P, int n);  // the largest over the pieces
// Tensor patch of degree (m, n), row-major P[a * (n + 1) + b]: kPieces x kPieces pieces,
// index pu * kPieces + pv (one whole piece, !ok, when a weight is not positive).
std::vector<SurfacePiece> tensor_pieces(const NetPoint* P, int m, int n, bool numerators);
SurfaceBounds tensor_bounds(const NetPoint* P, int m, int n);
// A tensor net made ready for bounds once (homogeneous, its weights scaled, and with
// `numerators` the numerator nets of a rational one): its kPieces x kPieces pieces (as
// tensor_pieces), and its strips beside the sides (stitch.hpp's numbering) for the bound of
// the strip triangles: strip(side, depth) is the region within `depth` (0 < depth <= 1) of the
// side, cut into kPieces along it (piece k at [k, k + 1] / kPieces), each piece's bounds in the
// whole patch's parameters and its control points; empty when a piece cannot be bounded.
class TensorNetBounds {
public:
    TensorNetBounds(const NetPoint* P, int m, int n, bool numerators);
    std::vector<SurfacePiece> pieces() const;
    std::vector<SurfacePiece> strip(int side, double depth) const;

private:
    std::vector<NetPoint> scaled_;            // the net, weights scaled (unit_weights)
    std::vector<double> net_;                 // homogeneous points, 4 doubles each
    // with numerators: N_uu, N_uv, N_vv and (w^3)_j, 10 doubles a coefficient (as DiagonalSecond::num)
    std::vector<double> num_;
    int m_, n_, a_ = 0, b_ = 0;               // (a, b): the numerators' degrees, 0 when none
};
// The bounds, in the whole patch's parameters, of one piece of a strip beside `side` of
// `depth` given by its control points (TensorNetBounds::strip's, or those mapped by a
// projective map, as onto the screen: the map's image of a piece is the piece of its image):
// the net's own bounds on its pieces, scaled from the piece's parameters.
SurfaceBounds strip_piece_bounds(const NetPoint* P, int m, int n, bool numerators, int side, double depth);
// The same for one of TensorNetBounds::pieces (a kPieces-th of the patch each way).
SurfaceBounds tensor_piece_bounds(const NetPoint* P, int m, int n, bool numerators);
// Triangular patch of degree d in BezierView order (tri_index), on the whole net.
SurfaceBounds triangle_bounds(const NetPoint* P, int d);
// The same on 16 sub-triangles (midpoint splits twice, by blossoming), scaled back to the whole
// domain: any grid cell lies in the union of pieces, so the largest piece bound serves.
std::vector<SurfacePiece> triangle_pieces(const NetPoint* P, int d);
// The bounds of one of those pieces from its control points (its net's bounds scaled to the
// whole patch's parameters), or of their image by a projective map (as onto the screen: the
// map's image of a piece is the piece of the map's image).
SurfaceBounds triangle_piece_bounds(const NetPoint* P, int d);

// One piece of a triangular patch's strip beside a side (triangle_strip): its net and its
// bounds in its own (s, t) (the corners a, b, c of sub_triangle: s towards b, t towards c), the
// map of an (s, t) vector of the whole patch into its own parameters, and the range of
// positions along the side it covers (kTriangleSide's position, from the side's first corner).
struct TriangleStripPiece {
    SurfacePiece piece;
    double to_local[2][2];
    double lo = 0, hi = 1;
};
// The strip of a triangular patch of degree d (BezierView order) within `depth` of side r
// (stitch.hpp's numbering; 0 < depth < 1, in the barycentric coordinate that vanishes on the
// side): cut by the rays from the opposite corner at k / kPieces along the side into kPieces
// trapezoids, each as two sub-triangles (2 kPieces pieces, in order along the side). Empty when
// a piece cannot be bounded (a weight not positive).
std::vector<TriangleStripPiece> triangle_strip(const NetPoint* P, int d, int side, double depth);

// Segments that keep the chords of a curve with sup |C''| = second within eps (Wang):
// ceil(sqrt(second / (8 eps))), at least 1. Returns 0 when no finite level exists.
long curve_level(double second, double eps);
// The least number of equal segments whose chords stay within each piece's eps: every segment
// lies in a window of consecutive pieces (2 when N >= kPieces), bounded by the window's largest
// sup |C''| and smallest eps: M / (8 N^2) <= eps (Wang). 0 when even max_level does not fit.
long curve_level_pieces(const std::vector<double>& second, const std::vector<double>& eps, long max_level);
// The same with each piece's view (windows off the view need no level); `clamped`: whether a
// window that the level must meet holds a clamped piece.
long curve_level_pieces(const std::vector<CurvePiece>& pieces, const std::vector<double>& eps, long max_level,
                        bool* clamped);
// Levels (Nu, Nv) with the fewest cells whose grid triangles stay within eps by the cell bound
// (1/8)(h_u^2 M_uu + 2 h_u h_v M_uv + h_v^2 M_vv) (Filip, Magedson and Markot), h = 1 / N, each
// cell bounded by the window of pieces it can overlap. (0, 0) when max_level does not fit.
// `edges` (if given: the four side levels): the grid stitch_tensor makes is at least the sides'
// levels, max(Nu, E0, E2) x max(Nv, E1, E3); the levels returned are then those of that grid,
// and where the pieces have diagonal bounds, a grid of at least 2 x 2 may be certified instead
// by the edge-direction bound of its triangles (edge_interp_bound with the sups along u, v and
// the cell's diagonal), the smaller of the two bounds per window. The cells beside a side can
// be thinner (stitch_tensor's thin lines: at least 3/4 of a cell), so the windows there take
// the diagonal's sup loosened to cover any such cell (tensor_cell_bound). Without `edges`, or
// without diagonal bounds, the sum bound alone, as before.
// `square` (if given): the least n with an n x n grid within eps by the sum bound alone (0:
// none; monotone in n, so every level above it holds too), the level a uniform grid of the
// patch needs.
// Windows off the view (WindowTolerance) need no level; `clamped` (if given): whether a window
// that the levels found must meet holds a clamped piece (all windows when none fits);
// `clamped_square` the same for the square level.
void tensor_levels_pieces(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps, long max_level,
                          long* nu, long* nv, long* square = nullptr, bool* clamped = nullptr,
                          bool* clamped_square = nullptr, const long* edges = nullptr);
// The bound of a grid cell's two triangles (diagonal from (i, j) to (i + 1, j + 1), as
// stitch_tensor and the uniform grids cut them), from the sups over the cell along u
// (M_u = h_u^2 sup |S_uu|), along v, along the diagonal (M_d = sup |D^2 S[(h_u, h_v)]|) and the
// mixed one (M_uv = h_u h_v sup |S_uv|); the smaller of the sum bound (M_u + 2 M_uv + M_v) / 8 and
// the edge-direction bound. `thin`: for any cell of a x b cells' size, a, b in [3/4, 1] (the
// cells beside thin lines): there D^2 S[(a h_u, b h_v)] = a b D + a (a - b) S_uu h_u^2 +
// b (b - a) S_vv h_v^2 pointwise, so M_d + (M_u + M_v) / 4 bounds its diagonal's sup.
double tensor_cell_bound(double Mu, double Mv, double Md, double Muv, bool thin);
// sup |D^2 S[e, e]| for e = (a, c) in (s, t), from the bounds along s, t, s - t (and S_st).
double triangle_direction_bound(const SurfaceBounds& b, double a, double c);
// A bound on the distance from S to its linear interpolant on a triangle of the (s, t) plane with
// edge vectors e[0], e[1], e[2] (the edge-direction bound, docs/TESSELLATION.md): with M_k the
// sup of the second derivative along e[k], min over k of (A + 2B)^2 / (8 (A + B)),
// A = max(M_{k+1}, M_{k+2}), B = M_k / 4.
double edge_interp_bound(const double M[3]);  // the same from the three sups themselves
double triangle_interp_bound(const SurfaceBounds& b, const double e[3][2]);
// Times 1 / n^2: the bound of a lattice cell of stitch_triangle at level n (legs 1 / n), the
// smaller of the circumradius bound (1/4)(max(M_ss, M_tt) + M_st) and the edge bound.
double triangle_cell_bound(const SurfaceBounds& b);
// Times 1 / n^2: the largest bound of the triangles between a thin strip's row and the lattice.
double triangle_strip_bound(const SurfaceBounds& b);
// The sups and least tolerance over a set of triangle pieces.
struct TriangleWindow {
    SurfaceBounds b;
    WindowTolerance tol;
    void add(const SurfacePiece& p, double e);
};
// [0]: every piece; then the windows of a triangle of extent at most 1 / kPieces in v, w and
// v + w: the pieces with v in [a, a + 2], w in [b, b + 2] and v + w in [c, c + 2] / kPieces (at
// most six; such a triangle lies in one of them). eps: each piece's tolerance.
std::vector<TriangleWindow> triangle_windows(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps);
// Level n of stitch_triangle whose triangles that touch no side are within eps (the cells, and
// the thin strips' inner triangles when a side of `edges` is thin at that level), from the
// pieces of triangle_pieces and each piece's tolerance: those triangles span at most 1 / n in
// each barycentric coordinate, so from n = kPieces on each is bounded by the few pieces around
// it (a window), not by all of them. 0: none (also when a piece is not ok).
// Windows off the view (WindowTolerance) need no level; `clamped` (if given): whether a window
// that the level must meet holds a clamped piece.
long triangle_level(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps, const long edges[3],
                    bool* clamped = nullptr);
// The level of a uniform lattice (every side at it: no thin strips) within eps. 0: none.
long triangle_uniform_level(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps,
                            bool* clamped = nullptr);

}  // namespace bezcore::tess
