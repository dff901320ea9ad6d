// The adaptive tessellation driver (adaptive_tessellation.hpp): per patch, cull, choose levels,
// stitch the topology, evaluate; patches run on threads, each thread taking the next patch, and
// are gathered in patch order, so the mesh does not depend on the thread count.
#include "bezcore/adaptive_tessellation.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "../patch_threads.hpp"
#include "bezcore/bezier_math.hpp"
#include "bezcore/cpu_features.hpp"
#include "bezcore/errors.hpp"
#include "bezcore/evaluate.hpp"
#include "bezcore/joined_sides.hpp"
#include "bezcore/limits.hpp"
#include "net_bounds.hpp"
#include "net_split.hpp"
#include "patch_cull.hpp"
#include "patch_sides.hpp"
#include "stitch.hpp"
#include "strip_bound.hpp"
#include "triangle_split.hpp"
#include "zero_weights.hpp"

namespace bezcore {
namespace {

using tess::HomogeneousPoint;
using tess::NetPoint;

// Levels of a patch whose bounds do not exist (a zero weight, or pieces with weights <= 0): a
// fixed, documented fallback, lowered to max_level when that is less (fallback_level).
constexpr long kUnboundedLevel = 32;
// The share of the tolerance a side's chords may use. The strip triangles between a side and
// the inner grid have their own bound (stitch_certified), which near the side tends to the
// side's chord error: the other half is what lets a thin enough strip pass.
constexpr double kSideShare = 0.5;
// The nearest a thin line comes to its side (stitch_certified), as a fraction of the domain: its
// vertices' parameters stay apart from the side's in float32 (Mesh.uv; 1 - w rounded to 1 below
// about 3e-8, and the fuzzer's shared-side check took such a line for the side).
constexpr double kMinThinWidth = 1.0 / 65536;
// The finest uniform level a split patch reports (tessellate's level= takes at most this).
constexpr long kMaxUniformLevel = 4096;


// A tensor patch's pieces (tensor_pieces) and their tolerances, in world or screen space.
struct PieceBounds {
    std::vector<tess::SurfacePiece> pieces;
    std::vector<double> eps;
};

struct PatchOut {
    Vec3Array vertices, normals;  // in TessOptions::float64's precision
    std::vector<float> uv;
    std::vector<std::int32_t> triangles;
    long edge[4] = {0, 0, 0, 0}, interior[2] = {0, 0};
    long uniform = 0;  // the least level of a uniform grid the bounds certify (0: none up to max_level)
    bool culled_frustum = false, culled_backface = false, near_clamped = false, capped = false;
    bool unbounded = false;  // a net without bounds (a weight <= 0): the fallback level
    bool strips_uncertified = false;  // a strip the bound does not certify at the least width
    long back_dropped = 0;            // triangles dropped as facing away (drop_back_faces)
};

class Tessellator {
public:
    Tessellator(const TessBatch& b, const TessView& v, const TessOptions& o) : batch(b), view(v), opt(o) {
        npts = b.triangular ? (b.degu + 1) * (b.degu + 2) / 2 : (b.degu + 1) * (b.degv + 1);
        nnpts = b.triangular ? (b.ndegu + 1) * (b.ndegu + 2) / 2 : (b.ndegu + 1) * (b.ndegv + 1);
        for (int s = 0; s < (b.triangular ? 3 : 4); ++s) sides.push_back(tess::side_indices(b, s));
        if (b.triangular) {
            lattice = tess::triangle_lattice(o.split);
            lattice_piece.assign(3 * o.split, -1);
            for (long sub = 0; sub < static_cast<long>(lattice.size()); ++sub)
                for (int r = 0; r < 3; ++r) {
                    int piece = 0;
                    const int side = tess::patch_side_of(lattice[sub], r, o.split, &piece);
                    if (side >= 0) lattice_piece[side * o.split + piece] = sub * 4 + r;
                }
        }
    }

    void run(long p, PatchOut& out) const {
        const double* ctrl = batch.ctrl + static_cast<long>(p) * npts * batch.dim;
        std::vector<NetPoint> file_net(npts);
        for (int i = 0; i < npts; ++i) {
            const double w = batch.dim == 4 ? ctrl[i * 4 + 3] : 1.0;
            for (int c = 0; c < 3; ++c) file_net[i].x[c] = ctrl[i * batch.dim + c] / w;
            file_net[i].w = w;
        }
        normalise_weight_sign(file_net);
        // The net the interior is bounded on: the file's, or with a zero weight the same
        // surface at a higher degree (zero_weights.hpp), of degree (m, n).
        int m = batch.degu, n = batch.degv;
        std::vector<NetPoint> net = file_net;
        if (batch.dim == 4 && !batch.triangular) {
            std::vector<HomogeneousPoint> h = homogeneous(ctrl, npts);
            int hm = m, hn = n;
            // when the zeros stay, the file's net (with its 0/0 points) takes the fallback
            if (tess::has_zero_weight(h) && tess::elevate_past_zero_weights(h, hm, hn)) {
                net = euclidean(h);
                normalise_weight_sign(net);
                m = hm;
                n = hn;
            }
        }
        if (view.has_camera && opt.cull_frustum &&
            tess::outside_frustum(net.data(), static_cast<int>(net.size()), view.world_to_clip)) {
            out.culled_frustum = true;
            return;
        }
        const int nsides = batch.triangular ? 3 : 4;
        bool collapsed[4] = {false, false, false, false};
        for (int s = 0; s < nsides; ++s) {
            const std::vector<NetPoint> edge = side_net(p, ctrl, file_net, s);
            collapsed[s] = is_point(edge);
            out.edge[s] = edge_level(edge, polynomial_side(p, ctrl, s), out);
            // (both sub-triangles on such a side ask this, and its curve is the same in both)
            if (lens_side(p, s)) out.edge[s] = std::max(out.edge[s], std::min(2L, static_cast<long>(opt.max_level)));
        }
        // Interior levels from the world-space bound and, where the hull is in front of the
        // camera, from the screen-space one: both bound the distance to the projected mesh, so
        // the cheaper of the two serves. A collapsed side's level here is 1 (its net is one
        // point), so the triangle level counts it as thin: bounding the thin strips too is safe
        // whatever level the side takes below.
        long nu = fallback_level(), nv = fallback_level();
        PatchOut world_flags, screen_flags;
        long uniform_world = 0, uniform_screen = 0;
        // tensor nets made ready for bounds once: the interior's and the strips' (stitch_certified)
        std::unique_ptr<tess::TensorNetBounds> world_bounds, screen_bounds;
        if (!batch.triangular) world_bounds = std::make_unique<tess::TensorNetBounds>(net.data(), m, n, batch.dim == 4);
        PieceBounds world_pieces, screen_pieces;
        interior_levels(net, world_bounds.get(), m, out.edge, false, world_flags, &nu, &nv, &uniform_world, &world_pieces);
        std::vector<NetPoint> screen;
        bool used_screen = false, on_screen = false;
        long su = 0, sv = 0;
        if (to_screen(net, screen)) {
            if (!batch.triangular)
                screen_bounds = std::make_unique<tess::TensorNetBounds>(screen.data(), m, n, screen_numerators());
            interior_levels(screen, screen_bounds.get(), m, out.edge, true, screen_flags, &su, &sv, &uniform_screen,
                            &screen_pieces);
            on_screen = true;
        } else if (project_pieces(world_pieces.pieces, m, n, screen_pieces.pieces)) {
            // The net reaches behind the near plane (a control point far off the surface, as on
            // tri1 at Camera.frame, where world space took 52 for a measured 22), its pieces may
            // not: each projected on its own, as the strips' pieces are.
            if (batch.triangular)
                triangle_interior_levels(screen_pieces.pieces, out.edge, true, screen_flags, &su, &sv, &uniform_screen,
                                         &screen_pieces);
            else
                tensor_interior_levels(screen_pieces.pieces, out.edge, true, screen_flags, &su, &sv, &uniform_screen,
                                       &screen_pieces);
            on_screen = true;
        }
        if (on_screen && prefer(screen_flags, world_flags, static_cast<double>(su) * sv < static_cast<double>(nu) * nv)) {
            nu = su;
            nv = sv;
            used_screen = true;
        }
        merge_flags(out, used_screen ? screen_flags : world_flags);
        // either space's certificate serves a uniform grid (a cell's triangles are all it has);
        // one from depths clamped to the near plane certifies nothing, as for the levels
        if (world_flags.near_clamped) uniform_world = 0;
        out.uniform = uniform_world == 0 ? uniform_screen
                      : uniform_screen == 0 ? uniform_world : std::min(uniform_world, uniform_screen);
        // Back faces: the surface facing away everywhere does not make every chord triangle
        // face away, but within a met tolerance the eye cannot sit between a triangle and the
        // surface; patches whose levels were capped, clamped or guessed are kept.
        if (view.has_camera && opt.cull_backface && !out.capped && !out.near_clamped && !out.unbounded &&
            tess::faces_away(net.data(), m, n, batch.triangular, view.eye)) {
            out.culled_backface = true;
            for (long& e : out.edge) e = 0;
            out.uniform = 0;
            return;
        }
        // Back faces within a tensor patch: where the test above holds piece by piece
        // (back_facing_pieces), the triangles over those pieces go, on the same terms.
        bool back[tess::kPieces * tess::kPieces];
        const bool drop_back = !batch.triangular && view.has_camera && opt.cull_backface && !out.capped &&
                               !out.near_clamped && !out.unbounded &&
                               tess::back_facing_pieces(net.data(), m, n, view.eye, back);
        // A side collapsed to a point (the teapot's lid and bottom) takes the interior level
        // along it: its vertices all coincide, so no neighbour can see a T-junction, and the
        // cells next to it stay grid cells, which the cell bound covers (a fan would not be).
        for (int s = 0; s < nsides; ++s)
            if (collapsed[s]) out.edge[s] = batch.triangular ? nu : ((s == 0 || s == 2) ? nu : nv);
        tess::LocalMesh local;
        if (batch.triangular) {
            stitch_triangle_certified(world_pieces, screen_pieces, net, m, nu, out, local);
            out.interior[0] = out.interior[1] = std::max({nu, out.edge[0], out.edge[1], out.edge[2]});
        } else {
            stitch_certified(world_pieces, screen_pieces, *world_bounds, screen_bounds.get(), m, n, nu, nv, out,
                             local);
            out.interior[0] = std::max({nu, out.edge[0], out.edge[2]});
            out.interior[1] = std::max({nv, out.edge[1], out.edge[3]});
        }
        evaluate_patch(p, ctrl, local, out);
        if (drop_back) drop_back_faces(local, back, out);
    }

private:
    const TessBatch& batch;
    const TessView& view;
    const TessOptions& opt;
    std::vector<tess::SubTriangle> lattice;  // triangular patches: split_triangle_nets' sub-triangles
    std::vector<long> lattice_piece;         // and per patch side s, piece t: sub-triangle * 4 + its side there
    int npts = 0, nnpts = 0;
    std::vector<std::vector<int>> sides;

    // The control points of side s, for its level: the file's (Euclidean, weight sign as the
    // whole net's), or, when the side has a zero weight, the same curve at a higher degree,
    // made from the side's homogeneous points in their canonical direction so that the patch
    // across the side makes the same net (the fallback's NaN points when that fails).
    // A side of one weight throughout, or joined to another patch's curve (polynomial_side),
    // as the polynomial curve it is (side_points, weights 1).
    std::vector<NetPoint> side_net(long p, const double* ctrl, const std::vector<NetPoint>& file_net, int s) const {
        if (joined(p, s)) return side_points(p, ctrl, s);
        std::vector<NetPoint> edge;
        for (int i : sides[s]) edge.push_back(file_net[i]);
        if (batch.dim != 4) return edge;
        if (polynomial_side(p, ctrl, s)) return side_points(p, ctrl, s);
        if (batch.triangular) return edge;
        std::vector<HomogeneousPoint> h;
        for (int i : sides[s]) h.push_back(homogeneous(ctrl + i * 4, 1)[0]);
        if (!tess::has_zero_weight(h)) return edge;
        std::vector<HomogeneousPoint> rev(h.rbegin(), h.rend());
        auto less = [](const HomogeneousPoint& a, const HomogeneousPoint& b) {
            return std::lexicographical_compare(a.h, a.h + 4, b.h, b.h + 4);
        };
        if (std::lexicographical_compare(rev.begin(), rev.end(), h.begin(), h.end(), less)) h.swap(rev);
        int m = static_cast<int>(h.size()) - 1, n = 0;
        if (!tess::elevate_past_zero_weights(h, m, n)) return edge;
        edge = euclidean(h);
        normalise_weight_sign(edge);
        return edge;
    }

    // Whether side s is a polynomial curve: always in a polynomial batch, and in a rational one
    // when the side's weights are all one nonzero value (they cancel). Such a side takes its
    // level and its vertices as a polynomial patch's side of the same points would, from its
    // Euclidean points (the homogeneous ones over their weight), so that a polynomial patch
    // across it gets the same bits: the same points where the division is exact (weight 1, or a
    // power of two; docs/TESSELLATION.md, "Topology without cracks"). A joined side is the
    // polynomial curve it was joined to.
    bool polynomial_side(long p, const double* ctrl, int s) const {
        if (batch.dim != 4 || joined(p, s)) return true;
        const double w0 = ctrl[sides[s][0] * 4 + 3];
        if (!(w0 != 0) || !std::isfinite(w0)) return false;
        for (int i : sides[s])
            if (ctrl[i * 4 + 3] != w0) return false;
        return true;
    }

    static std::vector<HomogeneousPoint> homogeneous(const double* ctrl, int count) {
        std::vector<HomogeneousPoint> h(count);
        for (int i = 0; i < count; ++i)
            for (int c = 0; c < 4; ++c) h[i].h[c] = ctrl[i * 4 + c];
        return h;
    }

    static std::vector<NetPoint> euclidean(const std::vector<HomogeneousPoint>& h) {
        std::vector<NetPoint> net(h.size());
        for (std::size_t i = 0; i < h.size(); ++i) {
            for (int c = 0; c < 3; ++c) net[i].x[c] = h[i].h[c] / h[i].h[3];
            net[i].w = h[i].h[3];
        }
        return net;
    }

    // Side s of patch p (control points ctrl) as Euclidean points of weight 1: ctrl over its
    // weight, or, for a sub-patch side of one weight on a side of the patch it was cut from,
    // TessBatch::euclidean's: the halves of that side's own points (on the sides between
    // sub-patches, or of weights that vary, the Euclidean net's halves are not the surface's).
    std::vector<NetPoint> side_points(long p, const double* ctrl, int s) const {
        std::vector<NetPoint> e;
        if (joined(p, s)) {
            const long j = batch.side_curve[p * 4 + s];
            const double* c = batch.curve_points + j * (batch.curve_max_degree + 1) * 3;
            for (int i = 0; i <= batch.curve_degree[j]; ++i) {
                NetPoint q{};
                for (int k = 0; k < 3; ++k) q.x[k] = c[i * 3 + k];
                q.w = 1;
                e.push_back(q);
            }
            return e;
        }
        const bool halves = batch.dim == 4 && batch.euclidean && opt.split > 1 && on_patch_side(p, s) &&
                            polynomial_side(p, ctrl, s);
        const double* euclid = halves ? batch.euclidean + p * npts * 3 : nullptr;
        for (int i : sides[s]) {
            NetPoint q{};
            for (int c = 0; c < 3; ++c)
                q.x[c] = euclid               ? euclid[i * 3 + c]
                         : batch.dim == 4 ? ctrl[i * 4 + c] / ctrl[i * 4 + 3]
                                          : ctrl[i * 3 + c];
            q.w = 1;
            e.push_back(q);
        }
        return e;
    }

    // Whether side s of patch p takes another patch's curve (TessBatch::side_curve).
    bool joined(long p, int s) const { return batch.side_curve && batch.side_curve[p * 4 + s] >= 0; }

    // The side of its patch that side s of sub-patch p lies on (on_patch_side): the same index
    // for a tensor sub-patch, patch_side_of's for a sub-triangle.
    int patch_side(long p, int s) const {
        const long k = opt.split;
        return batch.triangular ? tess::patch_side_of(lattice[p % (k * k)], s, opt.split, nullptr) : s;
    }

    // Whether side s of sub-patch p (split_tensor_nets' or split_triangle_nets' order) lies on a
    // side of its patch.
    bool on_patch_side(long p, int s) const {
        const long k = opt.split, sub = p % (k * k), i = sub / k, j = sub % k;
        if (batch.triangular) return tess::patch_side_of(lattice[sub], s, opt.split, nullptr) >= 0;
        return s == 0 ? j == 0 : s == 1 ? i == k - 1 : s == 2 ? j == k - 1 : i == 0;
    }

    // The curve side s of patch p's side vertices are evaluated on: Euclidean (dim 3) where the
    // side is of one weight or joined (side_points), else the homogeneous row; point: the side
    // is one point, `at`.
    void vertex_curve(long p, const double* ctrl, int s, std::vector<double>& curve, int& dim, int& degree,
                      bool& point, NetPoint& at) const {
        const std::vector<NetPoint> pts = side_points(p, ctrl, s);
        const bool euclidean = (batch.dim == 4 && polynomial_side(p, ctrl, s)) || joined(p, s);
        dim = euclidean ? 3 : batch.dim;
        degree = static_cast<int>(pts.size()) - 1;
        curve.clear();
        for (std::size_t j = 0; j < pts.size(); ++j)
            for (int c = 0; c < dim; ++c) curve.push_back(euclidean ? pts[j].x[c] : ctrl[sides[s][j] * batch.dim + c]);
        point = is_point(pts);
        at = pts[0];
        // A patch side collapsed to a point is that point in every sub-patch side on it,
        // whatever its weights: its Euclidean halves are that point, while its homogeneous
        // halves, divided, need not be equal, or may all divide to a point an ulp away (some
        // pieces of a side, and not the others: a review's case, cracks at the pole).
        // Asked of the whole patch side (TessBatch::side_collapsed): a piece's halves alone can
        // be one point where the next piece's are not (points an ulp apart: another review's
        // case, cracks at split 2 and 8).
        if (!joined(p, s) && batch.dim == 4 && batch.euclidean && batch.side_collapsed && opt.split > 1 &&
            on_patch_side(p, s) && batch.side_collapsed[(p / (opt.split * opt.split)) * 4 + patch_side(p, s)]) {
            point = true;  // (the halves of one point are that point, bit for bit)
            for (int c = 0; c < 3; ++c) at.x[c] = batch.euclidean[(p * npts + sides[s][0]) * 3 + c];
            at.w = 1;
        }
    }

    // An inverted sub-triangle (triangle_lattice) has corners on its patch's sides but no side
    // along them. Its vertex at such a corner is the point the sub-triangle with a side along it
    // there makes (corner_point's rule: a Euclidean or collapsed side's end point), which a
    // joined curve's piece, a rational side's Euclidean halves or a collapsed side's point can
    // differ from in the last bits. False where that sub-triangle evaluates the homogeneous
    // side, whose end is this sub-triangle's own corner point, bit for bit, and where lv is no
    // such corner.
    bool lattice_side_point(long p, const tess::LocalVertex& lv, NetPoint& q) const {
        if (!batch.triangular || opt.split == 1 || (lv.k != 0 && lv.k != lv.E)) return false;
        const int k = opt.split;
        const long sub = p % (static_cast<long>(k) * k);
        const int* at = lattice[sub].corner[tess::kTriangleSide[lv.side][lv.k == 0 ? 0 : 1]];
        const int side = at[1] == 0 ? 0 : at[0] + at[1] == k ? 1 : at[0] == 0 ? 2 : -1;
        const int pos = side == 0 ? at[0] : at[1];
        if (side < 0 || pos == 0 || pos == k) return false;  // (patch corners: every sub-triangle there has a side on it)
        const long holder = lattice_piece[side * k + pos] / 4, other = p - sub + holder;  // piece pos starts here
        const int r = static_cast<int>(lattice_piece[side * k + pos] % 4);
        std::vector<double> curve;
        int dim = 0, degree = 0;
        bool point = false;
        NetPoint single{};
        vertex_curve(other, batch.ctrl + other * npts * batch.dim, r, curve, dim, degree, point, single);
        if (!(dim == 3 || point)) return false;
        for (int c = 0; c < 3; ++c) q.x[c] = point ? single.x[c] : curve[c];
        return true;
    }

    // Whether side s of sub-triangle p runs between sub-triangles from a patch side collapsed to
    // a point. An upright sub-triangle along such a side has two corners at that point: its two
    // other sides are two curves between the same two points, and at level 1 both would be the
    // same chord, which its inner triangles and its neighbours' would then share: an edge of
    // four triangles. Such a side takes level 2 at least.
    bool lens_side(long p, int s) const {
        if (!batch.triangular || opt.split == 1 || on_patch_side(p, s)) return false;
        const int k = opt.split;
        const long sub = p % (static_cast<long>(k) * k);
        for (int end = 0; end < 2; ++end) {
            const int* at = lattice[sub].corner[tess::kTriangleSide[s][end]];
            const int sides_at[3][2] = {{0, at[0]}, {1, at[1]}, {2, at[1]}};  // (patch side, place along it)
            const bool on[3] = {at[1] == 0, at[0] + at[1] == k, at[0] == 0};
            for (int r = 0; r < 3; ++r) {
                if (!on[r]) continue;
                const long piece = lattice_piece[sides_at[r][0] * k + std::min(sides_at[r][1], k - 1)];
                const long other = p - sub + piece / 4;
                std::vector<double> curve;
                int dim = 0, degree = 0;
                bool point = false;
                NetPoint single{};
                vertex_curve(other, batch.ctrl + other * npts * batch.dim, static_cast<int>(piece % 4), curve, dim,
                             degree, point, single);
                if (point) return true;
            }
        }
        return false;
    }

    // Every point of the side is the same finite point (bit for bit).
    static bool is_point(const std::vector<NetPoint>& e) {
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(e[0].x[c])) return false;
        for (const NetPoint& q : e)
            for (int c = 0; c < 3; ++c)
                if (q.x[c] != e[0].x[c]) return false;
        return true;
    }

    // A weight function negative on the domain describes the same surface as its negative.
    // Evaluation refuses one that vanishes or changes sign there, so a corner's weight (the
    // first point, a corner of the patch and of each side) tells its sign, in every net made
    // from the patch alike.
    static void normalise_weight_sign(std::vector<NetPoint>& net) {
        if (!net.empty() && net[0].w < 0)
            for (NetPoint& q : net) q.w = -q.w;
    }

    // The net seen on screen: a rational net in pixels, point (X / W, Y / W) * (half width,
    // half height) with weight w W (W the clip w, the depth). The projection of the patch is
    // this rational patch, and the projected mesh triangle holds the 2-D linear interpolant of
    // its projected vertices, so bounding this net bounds the screen distance to the mesh
    // directly (error along the line of sight does not count). False (use the world-space
    // bound) when a control point is not in front of the near plane.
    bool to_screen(const std::vector<NetPoint>& pts, std::vector<NetPoint>& out) const {
        if (!view.has_camera) return false;
        const double* M = view.world_to_clip;
        const double sx = view.f_px * view.tan_x, sy = view.f_px * view.tan_y;
        out.resize(pts.size());
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double* x = pts[i].x;
            double c[4];
            for (int r = 0; r < 4; ++r) c[r] = M[4 * r] * x[0] + M[4 * r + 1] * x[1] + M[4 * r + 2] * x[2] + M[4 * r + 3];
            if (!(c[3] > view.near) || !(pts[i].w > 0)) return false;
            out[i].x[0] = c[0] / c[3] * sx;
            out[i].x[1] = c[1] / c[3] * sy;
            out[i].x[2] = 0;
            out[i].w = pts[i].w * c[3];
        }
        return true;
    }

    // The world-space tolerance for points inside the hull of `pts`: from the nearest depth
    // (clamped to the near plane) in screen mode.
    double tolerance(const std::vector<NetPoint>& pts, PatchOut& out) const {
        if (!view.has_camera) return view.tolerance_world;
        const double* V = view.world_to_view;
        double zmin = INFINITY, a = 0, b = 0;
        for (const NetPoint& q : pts) {
            const double x = V[0] * q.x[0] + V[1] * q.x[1] + V[2] * q.x[2] + V[3];
            const double y = V[4] * q.x[0] + V[5] * q.x[1] + V[6] * q.x[2] + V[7];
            const double z = -(V[8] * q.x[0] + V[9] * q.x[1] + V[10] * q.x[2] + V[11]);
            zmin = std::min(zmin, z);
            // x / z is linear-fractional, so over the hull (z > 0) its extremes are at vertices
            if (z > 0) {
                a = std::max(a, std::fabs(x / z));
                b = std::max(b, std::fabs(y / z));
            }
        }
        if (!(zmin >= view.near)) {
            zmin = view.near;
            a = b = INFINITY;
            out.near_clamped = true;
        }
        a = std::min(a, view.tan_x);
        b = std::min(b, view.tan_y);
        return view.tolerance_px * zmin / (view.f_px * std::sqrt(1 + a * a + b * b));
    }

    // A piece's tolerance (screen: in pixels, its points on screen; else in world units, as
    // tolerance()), and what the view makes of it: the frustum planes its hull lies outside of
    // (with coarse_off_view), and whether its depth was clamped to the near plane. `share`: the
    // part of the tolerance given to it (kSideShare for sides), off the view too.
    double piece_tolerance(const std::vector<NetPoint>& pts, bool screen, tess::PieceView& v, double share = 1) const {
        v = tess::PieceView();
        const bool off_view = opt.coarse_off_view && view.has_camera;
        const int count = static_cast<int>(pts.size());
        if (screen) {
            // with an off-view tolerance (in world units) a piece off the screen keeps the
            // camera's, which is the coarser one there or not: within it is within one of them
            if (off_view && !(opt.off_view_tolerance < INFINITY))
                v.outside = tess::outside_screen(pts.data(), count, view.f_px * view.tan_x, view.f_px * view.tan_y);
            return share * view.tolerance_px;
        }
        PatchOut scratch;
        double eps = share * tolerance(pts, scratch);
        v.clamped = scratch.near_clamped;
        if (off_view) {
            v.outside = tess::outside_planes(pts.data(), count, view.world_to_clip);
            // Off the view: the camera's tolerance as if it were on it, or the off-view one,
            // whichever is coarser (within the larger is within one of them); the off-view one
            // where the depth was clamped (the camera's certifies nothing there), and no more
            // than that on the view too, so that off_eps is never below eps (PieceView)
            const double off = share * opt.off_view_tolerance;
            if (v.outside && v.clamped) eps = std::min(eps, off);
            if (v.outside) v.off_eps = v.clamped ? off : std::max(eps, off);
        }
        return eps;
    }

    // The level of one side, from its own control points only (so both patches on it agree):
    // each quarter of the curve bounded with the depth of its own hull.
    // `polynomial`: the side is a polynomial curve (polynomial_side; its weights are 1 here).
    long edge_level(std::vector<NetPoint> edge, bool polynomial, PatchOut& out) const {
        // The side in one canonical direction (the lexicographically smaller of it and its
        // reverse), so the patches on both sides of it run the same arithmetic.
        std::vector<NetPoint> rev(edge.rbegin(), edge.rend());
        if (std::lexicographical_compare(rev.begin(), rev.end(), edge.begin(), edge.end(), less)) edge.swap(rev);
        PatchOut world_flags, screen_flags;
        long level = curve_level(edge, false, !polynomial, world_flags);
        std::vector<NetPoint> screen;
        bool used_screen = false;
        if (to_screen(edge, screen)) {
            const long s = curve_level(screen, true, !polynomial || opt.screen_numerators, screen_flags);
            used_screen = prefer(screen_flags, world_flags, s < level);
            if (used_screen) level = s;
        }
        merge_flags(out, used_screen ? screen_flags : world_flags);
        return level;
    }

    // Whether nets on screen take the numerator bounds: rational ones always (as in world
    // space), polynomial ones (rational on screen) with TessOptions::screen_numerators.
    bool screen_numerators() const { return batch.dim == 4 || opt.screen_numerators; }

    static bool less(const NetPoint& a, const NetPoint& b) {
        for (int c = 0; c < 3; ++c)
            if (a.x[c] != b.x[c]) return a.x[c] < b.x[c];
        return a.w < b.w;
    }

    // Whether levels found with flags `a` should replace those found with `b`: a bounded level
    // beats the fallback whatever its size; otherwise the cheaper one (`cheaper`: a's) serves.
    static bool prefer(const PatchOut& a, const PatchOut& b, bool cheaper) {
        if (a.unbounded != b.unbounded) return b.unbounded;
        return cheaper;
    }

    static void merge_flags(PatchOut& out, const PatchOut& f) {
        out.near_clamped = out.near_clamped || f.near_clamped;
        out.capped = out.capped || f.capped;
        out.unbounded = out.unbounded || f.unbounded;
    }

    // The level a curve needs by its bound: in screen space (`screen`: the net from to_screen,
    // the tolerance in pixels) or in world space (the tolerance from each piece's depth);
    // `numerators`: with the exact-numerator bound too (curve_pieces).
    long curve_level(const std::vector<NetPoint>& e, bool screen, bool numerators, PatchOut& out) const {
        std::vector<tess::CurvePiece> pieces = tess::curve_pieces(e.data(), static_cast<int>(e.size()) - 1, numerators);
        if (!pieces[0].ok) {
            out.unbounded = true;
            return fallback_level();
        }
        std::vector<double> eps;
        for (tess::CurvePiece& p : pieces) eps.push_back(piece_tolerance(p.pts, screen, p.view, kSideShare));
        bool clamped = false;
        const long level = tess::curve_level_pieces(pieces, eps, opt.max_level, &clamped);
        out.near_clamped = out.near_clamped || clamped;
        return clamp_level(level, out);
    }

    // Interior levels by the bound in screen or world space (as curve_level); triangles need the
    // edge levels (a thin strip's inner triangles are bounded too). `uniform`: the least level of
    // a uniform grid within the tolerance by the same bound (0: none up to max_level).
    void interior_levels(const std::vector<NetPoint>& net, const tess::TensorNetBounds* tensor, int m,
                         const long edges[4], bool screen, PatchOut& out, long* nu, long* nv, long* uniform,
                         PieceBounds* kept) const {
        *nu = *nv = fallback_level();
        *uniform = 0;
        if (batch.triangular) {
            triangle_interior_levels(tess::triangle_pieces(net.data(), m), edges, screen, out, nu, nv, uniform, kept);
            return;
        }
        tensor_interior_levels(tensor->pieces(), edges, screen, out, nu, nv, uniform, kept);
    }

    // A tensor patch's levels from its pieces (TensorNetBounds::pieces, or their images on
    // screen): as interior_levels.
    void tensor_interior_levels(std::vector<tess::SurfacePiece> pieces, const long edges[4], bool screen,
                                PatchOut& out, long* nu, long* nv, long* uniform, PieceBounds* kept) const {
        *nu = *nv = fallback_level();
        *uniform = 0;
        // every piece: those projected one by one (project_pieces) are bounded each on its own
        if (!std::all_of(pieces.begin(), pieces.end(), [](const tess::SurfacePiece& p) { return p.b.ok; })) {
            out.unbounded = true;
            return;
        }
        std::vector<double> eps;
        for (tess::SurfacePiece& p : pieces) eps.push_back(piece_tolerance(p.pts, screen, p.view));
        bool clamped = false, clamped_uniform = false;
        tess::tensor_levels_pieces(pieces, eps, opt.max_level, nu, nv, uniform, &clamped, &clamped_uniform, edges);
        out.near_clamped = out.near_clamped || clamped;
        if (clamped_uniform) *uniform = 0;  // a clamped depth certifies no uniform grid either
        *nu = clamp_level(*nu, out);
        *nv = clamp_level(*nv, out);
        kept->pieces = std::move(pieces);  // a copy of kept->pieces when called with it
        kept->eps = std::move(eps);
    }

    // A triangular patch's level from its pieces (triangle_pieces, or their images on screen):
    // as interior_levels.
    void triangle_interior_levels(std::vector<tess::SurfacePiece> pieces, const long edges[4], bool screen,
                                  PatchOut& out, long* nu, long* nv, long* uniform, PieceBounds* kept) const {
        *nu = *nv = fallback_level();
        *uniform = 0;
        if (!std::all_of(pieces.begin(), pieces.end(), [](const tess::SurfacePiece& p) { return p.b.ok; })) {
            out.unbounded = true;
            return;
        }
        std::vector<double> eps;
        for (tess::SurfacePiece& p : pieces) eps.push_back(piece_tolerance(p.pts, screen, p.view));
        bool clamped = false, clamped_uniform = false;
        *nu = *nv = clamp_level(tess::triangle_level(pieces, eps, edges, &clamped), out);
        const long u = tess::triangle_uniform_level(pieces, eps, &clamped_uniform);
        out.near_clamped = out.near_clamped || clamped;
        *uniform = u <= opt.max_level && !clamped_uniform ? u : 0;
        kept->pieces = std::move(pieces);  // a copy of kept->pieces when called with it
        kept->eps = std::move(eps);
    }

    // A patch's pieces (triangle_pieces, TensorNetBounds::pieces; of degree m, or (m, n)) on
    // screen, each projected on its own and bounded there (triangle_piece_bounds,
    // tensor_piece_bounds). False when a piece's net is not in front of the near plane (or
    // there are no pieces with bounds).
    bool project_pieces(const std::vector<tess::SurfacePiece>& world, int m, int n,
                        std::vector<tess::SurfacePiece>& screen) const {
        screen.clear();
        if (!view.has_camera || world.empty() || !world[0].b.ok) return false;
        std::vector<NetPoint> projected;
        for (const tess::SurfacePiece& p : world) {
            if (!to_screen(p.pts, projected)) {
                screen.clear();
                return false;
            }
            tess::SurfacePiece q;
            q.b = batch.triangular ? tess::triangle_piece_bounds(projected.data(), m)
                                   : tess::tensor_piece_bounds(projected.data(), m, n, screen_numerators());
            q.pts = projected;
            std::copy(p.cell, p.cell + 3, q.cell);
            screen.push_back(std::move(q));
        }
        return true;
    }

    // Stitches a tensor patch whose strip triangles are within the tolerance by their own bound
    // (strip_bound.hpp), in world or screen space, whichever certifies them (`screen`: null when
    // the net reaches behind the near plane). A strip that fails gets a thin line where it had
    // none, or its line halves its distance from the side, down to kMinThinWidth: the side's own
    // level keeps its chords within half the tolerance, in one of the two spaces, and near the
    // side the strip's sups tend to the side's, so a thin enough strip passes. Each
    // change moves the neighbouring strips' corner triangles, so every strip is checked again.
    // A patch already uncertified (capped, clamped at the near plane, without bounds) keeps the
    // default lines; one whose strip fails even at the least width counts in strips_uncertified.
    void stitch_certified(const PieceBounds& world_pieces, const PieceBounds& screen_pieces,
                          const tess::TensorNetBounds& world, const tess::TensorNetBounds* screen, int m, int n,
                          long nu, long nv, PatchOut& out, tess::LocalMesh& local) const {
        tess::StripLines lines = tess::default_strip_lines(out.edge, nu, nv);
        tess::stitch_tensor(out.edge, nu, nv, local, &lines);
        if (local.grid_first < 0 || out.capped || out.near_clamped || out.unbounded) return;
        // The bounds in order of cost: the interior's pieces along the side, which hold a strip
        // no deeper than a piece, then the strip's own; each in world space, then on screen.
        auto row_certified = [&](const PieceBounds& pb, int s) {
            if (pb.pieces.size() != static_cast<std::size_t>(tess::kPieces * tess::kPieces)) return false;
            std::vector<tess::SurfacePiece> row;
            std::vector<double> eps;
            for (int k = 0; k < tess::kPieces; ++k) {
                row.push_back(pb.pieces[side_piece(s, k)]);
                eps.push_back(pb.eps[side_piece(s, k)]);
            }
            return tess::strip_certified(local, s, row, eps);
        };
        // per space and side: the strip's own pieces and tolerances, kept while its depth stays
        struct Strip {
            double depth = -1;
            std::vector<tess::SurfacePiece> pieces;
            std::vector<double> eps;
        };
        Strip strips[2][4];
        auto strip_certified = [&](int space, int s, double d) {
            Strip& st = strips[space][s];
            if (st.depth != d) {
                st.depth = d;
                st.pieces = space == 0 || !screen ? world.strip(s, d) : screen->strip(s, d);
                st.eps.assign(st.pieces.size(), view.tolerance_px);
                if (space == 0) {
                    // a piece whose depth is clamped certifies nothing, unless off the view
                    // (strip_certified)
                    for (std::size_t k = 0; k < st.pieces.size(); ++k)
                        st.eps[k] = piece_tolerance(st.pieces[k].pts, false, st.pieces[k].view);
                } else if (!screen) {
                    // the patch's net reaches behind the near plane, a strip's may not: its
                    // pieces on screen one by one (a side whose control points are all in front
                    // takes its level on screen, which world space may not match)
                    std::vector<NetPoint> projected;
                    for (tess::SurfacePiece& p : st.pieces) {
                        if (!to_screen(p.pts, projected)) {
                            st.pieces.clear();
                            break;
                        }
                        p.b = tess::strip_piece_bounds(projected.data(), m, n, screen_numerators(), s, d);
                        p.diagonal = nullptr;  // the world net's: no bound on screen
                        piece_tolerance(projected, true, p.view);
                    }
                } else {
                    for (tess::SurfacePiece& p : st.pieces) piece_tolerance(p.pts, true, p.view);
                }
            }
            return tess::strip_certified(local, s, st.pieces, st.eps);
        };
        for (;;) {
            // the last round checks every strip of the final stitch: its verdict stands
            bool changed = false;
            out.strips_uncertified = false;
            for (int s = 0; s < 4; ++s) {
                const double d = tess::strip_depth(local, s);
                const bool within = (d <= 1.0 / tess::kPieces && (row_certified(world_pieces, s) ||
                                                                   (screen && row_certified(screen_pieces, s)))) ||
                                    strip_certified(0, s, d) || (view.has_camera && strip_certified(1, s, d));
                if (within) continue;
                if (!lines.thin[s]) {
                    lines.thin[s] = changed = true;
                } else {
                    const double next = std::max(std::min(lines.width[s], d) / 2, kMinThinWidth);
                    changed = move_line(lines.width[s], next, out) || changed;
                }
            }
            if (!changed) return;
            local = tess::LocalMesh();
            tess::stitch_tensor(out.edge, nu, nv, local, &lines);
        }
    }

    // A triangular patch's strip beside one side at one depth (triangle_strip), in world space
    // with each piece's tolerance, and on screen (made when first asked for): kept while the
    // depth stays.
    struct TriangleStrip {
        double depth = -1;
        std::vector<tess::TriangleStripPiece> world, screen;
        std::vector<double> world_eps, screen_eps;
        bool screen_made = false;
    };

    // The ratio of bound to tolerance (triangles_ratio) of the triangles [begin, end) of side
    // r's strip by the strip's bound at `depth`, in world space, or on screen where that is
    // over 1. Each piece is projected on its own, so a strip in front of the near plane is
    // bounded on screen where the patch's net is not (as strip_piece_bounds does for tensors).
    double triangle_strip_ratio(TriangleStrip& st, const std::vector<NetPoint>& net, int d, int r, double depth,
                              const tess::LocalMesh& local, int begin, int end) const {
        if (st.depth != depth) {
            st = TriangleStrip();
            st.depth = depth;
            st.world = tess::triangle_strip(net.data(), d, r, depth);
            // a piece whose depth is clamped certifies nothing, unless off the view (triangles_ratio)
            for (tess::TriangleStripPiece& p : st.world)
                st.world_eps.push_back(piece_tolerance(p.piece.pts, false, p.piece.view));
        }
        const double world = tess::triangles_ratio(local, begin, end, r, depth, st.world, st.world_eps);
        if (world <= 1 || !view.has_camera || st.world.empty()) return world;
        if (!st.screen_made) {
            st.screen_made = true;
            std::vector<NetPoint> projected;
            for (const tess::TriangleStripPiece& p : st.world) {
                if (!to_screen(p.piece.pts, projected)) {
                    st.screen.clear();
                    break;
                }
                tess::TriangleStripPiece q = p;
                q.piece.b = tess::triangle_bounds(projected.data(), d);
                piece_tolerance(projected, true, q.piece.view);
                st.screen.push_back(std::move(q));
            }
            st.screen_eps.assign(st.screen.size(), view.tolerance_px);
        }
        return std::min(world, tess::triangles_ratio(local, begin, end, r, depth, st.screen, st.screen_eps));
    }

    // Stitches a triangular patch whose strip triangles are within the tolerance by their own
    // bound (strip_bound.hpp), as stitch_certified does for tensors. The bounds in order of
    // cost: the interior's pieces that hold each triangle, then the strip's own pieces; each in
    // world space, then on screen. A side whose strip fails gets a near row between its thin
    // row and the side (stitch_triangle), then one nearer, down to kMinThinWidth
    // (next_near_row); the triangles between the near row and the thin row are checked too (by
    // the strip at the thin row's depth: a near row only widens them, so where they fail the
    // side stays uncertified). A near row changes only its own side's triangles.
    void stitch_triangle_certified(const PieceBounds& world_pieces, const PieceBounds& screen_pieces,
                                   const std::vector<NetPoint>& net, int d, long n, PatchOut& out,
                                   tess::LocalMesh& local) const {
        tess::stitch_triangle(out.edge, n, local);
        const long grid = tess::triangle_grid(out.edge, n);
        if (grid < 3 || !tess::thin_strips_triangle(out.edge, grid) || out.capped || out.near_clamped || out.unbounded)
            return;
        const double row = 1.0 / (4 * grid);
        TriangleStrip fan[3], ladder[3];
        // the least ratio of bound to tolerance over the bounds, in order of cost, stopping at
        // the first that certifies
        auto ratio = [&](TriangleStrip& st, int r, double depth, int begin, int end) {
            if (begin == end) return 0.0;
            double best = tess::triangles_ratio(local, begin, end, world_pieces.pieces, world_pieces.eps);
            if (best > 1) best = std::min(best, tess::triangles_ratio(local, begin, end, screen_pieces.pieces, screen_pieces.eps));
            if (best > 1) best = std::min(best, triangle_strip_ratio(st, net, d, r, depth, local, begin, end));
            return best;
        };
        double near[3] = {0, 0, 0};
        for (;;) {
            bool changed = false;
            out.strips_uncertified = false;
            for (int r = 0; r < 3; ++r) {
                if (!(ratio(ladder[r], r, row, local.near_begin[r], local.near_end[r]) <= 1)) {
                    out.strips_uncertified = true;
                    continue;
                }
                const double fan_ratio = ratio(fan[r], r, local.tri_depth[r], local.strip_begin[r], local.strip_end[r]);
                if (fan_ratio <= 1) continue;
                if (near[r] == 0) ladder[r] = std::exchange(fan[r], TriangleStrip());  // the thin row's depth
                changed = move_line(near[r], next_near_row(local.tri_depth[r], fan_ratio), out) || changed;
            }
            if (!changed) return;
            local = tess::LocalMesh();
            tess::stitch_triangle(out.edge, n, local, near);
        }
    }

    // A strip's line (a tensor's thin line, a triangle's near row; 0: none yet) moved to `next`,
    // nearer its side, unless it is at kMinThinWidth already: then the patch counts in
    // strips_uncertified. Whether it moved (the patch is stitched again).
    static bool move_line(double& width, double next, PatchOut& out) {
        if (width > 0 && width <= kMinThinWidth) {
            out.strips_uncertified = true;
            return false;
        }
        width = next;
        return true;
    }

    // The next near row's distance from its side, after a strip of width `width` whose fan
    // triangles' bound came out `fan_ratio` times the tolerance. Near the side the fan's bound
    // tends to the side's chord bound, which the side's level keeps within kSideShare of the
    // tolerance (times 1.125 for the edge-direction bound of a fan triangle); taking the rest
    // as growing linearly with the width gives the width where the bound would meet half the
    // remaining margin. At least halving (where the model is off), at most 1/256 of the width
    // in one step, and no nearer than kMinThinWidth. The widths only move the near row's
    // vertices: the triangle count is the same at every width.
    static double next_near_row(double width, double fan_ratio) {
        constexpr double limit = 1.125 * kSideShare + 0.0375;  // 0.6: a little above the chords' share
        const double f = std::isfinite(fan_ratio) && fan_ratio > limit ? 0.5 * (1 - limit) / (fan_ratio - limit) : 0.5;
        return std::max(width * std::clamp(f, 1.0 / 256, 0.5), kMinThinWidth);
    }

    // The index of the k-th of the tensor pieces along side s (kPieces x kPieces, pu * kPieces +
    // pv): side 0 v = 0 (pv 0), 2 v = 1, along u; 3 u = 0 (pu 0), 1 u = 1, along v.
    static int side_piece(int s, int k) {
        const int K = tess::kPieces;
        const int pu = s == 3 ? 0 : s == 1 ? K - 1 : k, pv = s == 0 ? 0 : s == 2 ? K - 1 : k;
        return pu * K + pv;
    }

    long fallback_level() const { return std::min<long>(kUnboundedLevel, opt.max_level); }

    long clamp_level(long level, PatchOut& out) const {
        if (level <= 0 || level > opt.max_level) {
            out.capped = true;
            return opt.max_level;
        }
        return level;
    }

    // Drops the triangles of `out` whose box in the parameter plane lies in pieces that all face
    // away (back_facing_pieces: the surface over them does) and that face away on screen
    // themselves, then the vertices no triangle uses; the others keep their bits. A patch left
    // without triangles counts as culled.
    void drop_back_faces(const tess::LocalMesh& local, const bool* back, PatchOut& out) const {
        constexpr int K = tess::kPieces;
        auto first = [](double x) { return std::clamp(static_cast<int>(std::floor(x * K)), 0, K - 1); };
        auto last = [](double x) { return std::clamp(static_cast<int>(std::ceil(x * K)) - 1, 0, K - 1); };
        std::vector<std::int32_t> kept;
        for (std::size_t t = 0; t < out.triangles.size(); t += 3) {
            double lo[2] = {1, 1}, hi[2] = {0, 0};
            for (int c = 0; c < 3; ++c)
                for (int d = 0; d < 2; ++d) {
                    lo[d] = std::min(lo[d], local.verts[out.triangles[t + c]].p[d]);
                    hi[d] = std::max(hi[d], local.verts[out.triangles[t + c]].p[d]);
                }
            // the closed pieces that cover the box (a side of it on a border between two
            // pieces needs only the one the box lies in)
            const int u0 = first(lo[0]), u1 = std::max(u0, last(hi[0]));
            const int v0 = first(lo[1]), v1 = std::max(v0, last(hi[1]));
            bool away = true;
            for (int pu = u0; pu <= u1 && away; ++pu)
                for (int pv = v0; pv <= v1 && away; ++pv) away = back[pu * K + pv];
            if (!away || !winds_away(out, &out.triangles[t]))
                kept.insert(kept.end(), out.triangles.begin() + t, out.triangles.begin() + t + 3);
        }
        out.back_dropped = static_cast<long>((out.triangles.size() - kept.size()) / 3);
        if (kept.size() == out.triangles.size()) return;
        // the vertices some kept triangle uses, renumbered in their order
        const std::size_t V = out.uv.size() / 2;
        std::vector<std::int32_t> index(V, -1);
        for (std::int32_t i : kept) index[i] = 0;
        std::int32_t next = 0;
        for (std::int32_t& i : index)
            if (i == 0) i = next++;
        for (std::int32_t& i : kept) i = index[i];
        auto compact = [&](auto& data, std::size_t stride) {
            for (std::size_t v = 0; v < V; ++v)
                if (index[v] >= 0)
                    for (std::size_t c = 0; c < stride; ++c) data[index[v] * stride + c] = data[v * stride + c];
            data.resize(static_cast<std::size_t>(next) * stride);
        };
        for (Vec3Array* a : {&out.vertices, &out.normals}) {
            if (a->wide) compact(a->f64, 3);
            else compact(a->f32, 3);
        }
        compact(out.uv, 2);
        out.triangles.swap(kept);
        if (out.triangles.empty()) {  // as the whole patch's test would have culled it
            out.culled_backface = true;
            out.strips_uncertified = false;
            out.back_dropped = 0;  // (counted for the patches kept)
            for (long& e : out.edge) e = 0;
            out.interior[0] = out.interior[1] = 0;
            out.uniform = 0;
        }
    }

    // Whether triangle tri of `out` faces away on screen by more than the rasterizer's rounding
    // could turn: a surface facing away can still have a chord triangle facing the eye (a
    // sliver along a thin line), which an image without culling would draw. In view space
    // P = z (x/z, y/z, -1), so with X = f x/z, Y = f y/z in pixels (y up), det[A - E, B - E,
    // C - E] = -(z_a z_b z_c / f^2) cross(b - a, c - a): the triangle faces away where cross < 0.
    // Snapping to 1/256 pixel moves each vertex by at most sqrt(2)/512 and twice the area by
    // about that times the perimeter: perimeter / 128 + 1/4096 covers it, and float32's
    // projection too. Taken on the stored vertices and, for float64 ones, on their float32
    // copies as well (render rasterizes those). False for a vertex not beyond the near plane
    // or beyond 16 times the image's half-width (the rasterizer's guard band, at 32, clips such
    // triangles into pieces, which can be thin).
    bool winds_away(const PatchOut& out, const std::int32_t* tri) const {
        for (int copy = 0; copy < (out.vertices.wide ? 2 : 1); ++copy) {
            const double* V = view.world_to_view;
            double X[3], Y[3];
            for (int c = 0; c < 3; ++c) {
                double q[3];
                for (int d = 0; d < 3; ++d) {
                    const std::size_t i = static_cast<std::size_t>(tri[c]) * 3 + d;
                    q[d] = !out.vertices.wide ? out.vertices.f32[i]
                           : copy == 0        ? out.vertices.f64[i]
                                              : static_cast<double>(static_cast<float>(out.vertices.f64[i]));
                }
                const double x = V[0] * q[0] + V[1] * q[1] + V[2] * q[2] + V[3];
                const double y = V[4] * q[0] + V[5] * q[1] + V[6] * q[2] + V[7];
                const double z = -(V[8] * q[0] + V[9] * q[1] + V[10] * q[2] + V[11]);
                if (!(z >= view.near && z > 0)) return false;
                if (!(std::fabs(x) <= 16 * view.tan_x * z && std::fabs(y) <= 16 * view.tan_y * z)) return false;
                X[c] = view.f_px * x / z;
                Y[c] = view.f_px * y / z;
            }
            const double cross = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
            const double perimeter = std::hypot(X[1] - X[0], Y[1] - Y[0]) + std::hypot(X[2] - X[1], Y[2] - Y[1]) +
                                     std::hypot(X[0] - X[2], Y[0] - Y[2]);
            if (!(cross < -(perimeter / 128 + 1.0 / 4096))) return false;
        }
        return true;
    }

    void evaluate_patch(long p, const double* ctrl, const tess::LocalMesh& local, PatchOut& out) const {
        const long V = static_cast<long>(local.verts.size());
        // The vertices before a tensor patch's inner grid one by one, the grid as a product
        // grid (the same bits, each row of control points contracted once per column).
        const long G = local.grid_first >= 0 ? static_cast<long>(local.grid_u.size() * local.grid_v.size()) : 0;
        const long single = V - G;
        if (G > 0 && local.grid_first != single) throw std::logic_error("the inner grid must be the last vertices");
        std::vector<double> params(static_cast<std::size_t>(single) * (batch.triangular ? 3 : 2));
        for (long i = 0; i < single; ++i) {
            const tess::LocalVertex& lv = local.verts[i];
            if (batch.triangular)
                for (int c = 0; c < 3; ++c) params[i * 3 + c] = lv.bary[c];
            else {
                params[i * 2] = lv.p[0];
                params[i * 2 + 1] = lv.p[1];
            }
        }
        out.vertices.wide = out.normals.wide = opt.float64;
        out.vertices.resize(V * 3);
        out.normals.resize(V * 3);
        EvalJob job;
        job.ctrl = ctrl;
        job.ctrl_type = Real::F64;
        job.patches = 1;
        job.degu = batch.degu;
        job.degv = batch.triangular ? batch.degu : batch.degv;
        job.dim = batch.dim;
        job.params = params.data();
        job.nparams = single;
        job.normals = true;
        job.out_type = opt.float64 ? Real::F64 : Real::F32;
        job.out.points = out.vertices.at(0);
        job.out.normals = out.normals.at(0);
        job.threads = 1;
        if (batch.normal_ctrl) {
            job.normal_ctrl = batch.normal_ctrl + p * nnpts * 3;
            job.ndegu = batch.ndegu;
            job.ndegv = batch.triangular ? batch.ndegu : batch.ndegv;
        }
        if (batch.triangular) {
            evaluate_triangles(job);
        } else {
            evaluate_tensor(job);
            if (G > 0) {
                EvalJob grid = job;
                grid.params = nullptr;
                grid.nparams = 0;
                grid.grid_u = local.grid_u.data();
                grid.grid_nu = static_cast<int>(local.grid_u.size());
                grid.grid_v = local.grid_v.data();
                grid.grid_nv = static_cast<int>(local.grid_v.size());
                grid.out.points = out.vertices.at(single * 3);
                grid.out.normals = out.normals.at(single * 3);
                evaluate_tensor(grid);
            }
        }
        // Side vertices from the side's own curve at (k / E, (E - k) / E): the neighbour across
        // the side computes the same bits (bz_sym_dot is reversal-invariant). A side of one
        // weight is the polynomial curve of its Euclidean points (polynomial_side). A side
        // collapsed to one point is that point: its level is the interior's, which the patches
        // on it need not share, and the curve's sum at two levels can differ in the last bits.
        const int nsides = batch.triangular ? 3 : 4;
        std::vector<double> curves[4];
        int curve_dim[4] = {0, 0, 0, 0}, curve_degree[4] = {0, 0, 0, 0};
        bool point[4] = {false, false, false, false};
        NetPoint at[4] = {};  // a collapsed side's point
        for (int s = 0; s < nsides; ++s)
            vertex_curve(p, ctrl, s, curves[s], curve_dim[s], curve_degree[s], point[s], at[s]);
        // A corner on a patch's side of one weight (or collapsed to a point) is that side's end
        // point, whichever side the stitch made it on: the crossing side's curve (of weights
        // that vary) would divide by its weight there, and with split the sub-patch corners
        // along such a side are then the neighbour's across it (polynomial or not), which has
        // that side but not the crossing one. Sides between sub-patches are not shared, so
        // they do not count.
        auto corner_point = [&](const tess::LocalVertex& lv, NetPoint& q) {
            if (lv.k != 0 && lv.k != lv.E) return false;
            const int corner = lv.k == 0 ? sides[lv.side].front() : sides[lv.side].back();
            for (int s = 0; s < nsides; ++s) {
                if (!(curve_dim[s] == 3 || point[s]) || !on_patch_side(p, s)) continue;
                const std::vector<int>& idx = sides[s];
                if (idx.front() == corner || idx.back() == corner) {
                    const int j = idx.front() == corner ? 0 : curve_degree[s];
                    for (int c = 0; c < 3; ++c) q.x[c] = point[s] ? at[s].x[c] : curves[s][j * 3 + c];
                    return true;
                }
            }
            return false;
        };
        // A patch corner where joined sides' end points differed takes the one point every
        // patch there takes (TessBatch::corner_moves). So does every vertex of a side collapsed
        // to that point, and every sub-patch corner on the patch's sides (on a side collapsed
        // to a point, the sub-patch corners along it are that point too); the patch across a
        // side makes the same vertices there, and moves them alike.
        const long split_k = opt.split, split_at = p % (split_k * split_k);
        auto patch_corner = [&](const tess::LocalVertex& lv) {
            if (point[lv.side]) return true;
            if (lv.k != 0 && lv.k != lv.E) return false;
            if (split_k == 1) return true;
            if (batch.triangular)
                return tess::on_patch_boundary(lattice[split_at].corner[tess::kTriangleSide[lv.side][lv.k == 0 ? 0 : 1]],
                                               opt.split);
            const double ends[2] = {static_cast<double>(split_at / split_k) + lv.p[0],
                                    static_cast<double>(split_at % split_k) + lv.p[1]};
            return ends[0] == 0 || ends[0] == split_k || ends[1] == 0 || ends[1] == split_k;
        };
        std::vector<double> scratch(std::max({batch.degu, batch.degv, batch.curve_max_degree}) + 1);
        for (long i = 0; i < V; ++i) {
            const tess::LocalVertex& lv = local.verts[i];
            if (lv.side < 0) continue;
            NetPoint q;
            double x[3];
            if (point[lv.side] || corner_point(lv, q) || lattice_side_point(p, lv, q)) {
                const NetPoint& v = point[lv.side] ? at[lv.side] : q;
                // (+ 0: a -0 coordinate as +0, as the curve's sums give it)
                for (int c = 0; c < 3; ++c) x[c] = v.x[c] + 0.0;
            } else {
                const int dim = curve_dim[lv.side];
                double h[4];
                const double s = static_cast<double>(lv.k) / lv.E, r = static_cast<double>(lv.E - lv.k) / lv.E;
                f64::curve_eval(curve_degree[lv.side], dim, curves[lv.side].data(), dim, s, r,
                                scratch.data(), h);
                // (+ 0 after the division too: a negative weight turns a +0 sum into -0)
                for (int c = 0; c < 3; ++c) x[c] = dim == 4 ? h[c] / h[3] + 0.0 : h[c];
            }
            if (batch.corner_move_count > 0 && patch_corner(lv))
                if (const double* to = moved_corner(batch.corner_moves, batch.corner_move_count, x))
                    for (int c = 0; c < 3; ++c) x[c] = to[c] + 0.0;
            for (int c = 0; c < 3; ++c) out.vertices.set(i * 3 + c, x[c]);
        }
        // Mesh.uv in the parameters of the patch the file gave: tensor sub-patch (i, j) of a
        // split covers [i, i + 1] / k x [j, j + 1] / k of it (split_tensor_nets' order), a
        // sub-triangle the lattice triangle of its corners (split_triangle_nets').
        const long k = opt.split, sub = p % (k * k);
        const double offset[2] = {static_cast<double>(sub / k), static_cast<double>(sub % k)};
        out.uv.resize(V * 2);
        for (long i = 0; i < V; ++i)
            for (int c = 0; c < 2; ++c) {
                const tess::LocalVertex& lv = local.verts[i];
                double x = lv.p[c];
                if (k > 1 && batch.triangular) {
                    const tess::SubTriangle& t = lattice[sub];
                    x = (lv.bary[0] * t.corner[0][c] + lv.bary[1] * t.corner[1][c] + lv.bary[2] * t.corner[2][c]) / k;
                } else if (k > 1) {
                    x = (offset[c] + lv.p[c]) / k;
                }
                out.uv[i * 2 + c] = static_cast<float>(x);
            }
        out.triangles.assign(local.tris.begin(), local.tris.end());
    }
};

// The patches of `batch` tessellated one by one (on threads), gathered in patch order. Errors
// name patch p / per (per sub-patches to a patch of the caller's). flags (optional): per
// patch, culled 1 (frustum) or 2 (back-facing), near_clamped 4, capped 8, unbounded 16,
// strips_uncertified 32.
TessResult tessellate_patches(const TessBatch& batch, const TessView& view, const TessOptions& opt, long per,
                              std::vector<unsigned char>* flags = nullptr) {
    TessResult res;
    const long P = batch.patches;
    res.edge_levels.assign(P * 4, 0);
    res.interior_levels.assign(P * 2, 0);
    res.uniform_levels.assign(P, 0);
    Tessellator t(batch, view, opt);
    std::vector<PatchOut> outs(P);
    std::vector<std::string> errors(P);
    const int threads = usable_threads(opt.threads);
    // patches differ in cost (their levels, strips and bounds), so each thread takes the next one
    for_each_patch(P, threads, [&](long p) {
        try {
            t.run(p, outs[p]);
        } catch (const std::exception& e) {
            errors[p] = e.what();
        }
    });
    for (long p = 0; p < P; ++p)  // numbered as the caller's patches
        if (!errors[p].empty()) throw EvaluationError("patch " + std::to_string(p / per) + ": " + errors[p]);

    long nv = 0, nt = 0;
    for (const PatchOut& o : outs) {
        nv += static_cast<long>(o.vertices.size() / 3);
        nt += static_cast<long>(o.triangles.size() / 3);
    }
    if (nv > INT32_MAX) throw std::length_error("the mesh would have more than 2^31 vertices; raise the tolerance");
    res.vertices.wide = res.normals.wide = opt.float64;
    res.vertices.reserve(nv * 3);
    res.normals.reserve(nv * 3);
    res.uv.reserve(nv * 2);
    res.triangles.reserve(nt * 3);
    res.patch.reserve(nt);
    for (long p = 0; p < P; ++p) {
        const PatchOut& o = outs[p];
        const std::int32_t base = static_cast<std::int32_t>(res.vertices.size() / 3);
        res.vertices.append(o.vertices);
        res.normals.append(o.normals);
        res.uv.insert(res.uv.end(), o.uv.begin(), o.uv.end());
        for (std::int32_t i : o.triangles) res.triangles.push_back(base + i);
        res.patch.insert(res.patch.end(), o.triangles.size() / 3, static_cast<std::int32_t>(p));
        for (int s = 0; s < 4; ++s) res.edge_levels[p * 4 + s] = static_cast<std::int32_t>(o.edge[s]);
        if (batch.triangular) res.edge_levels[p * 4 + 3] = -1;
        for (int s = 0; s < 2; ++s) res.interior_levels[p * 2 + s] = static_cast<std::int32_t>(o.interior[s]);
        res.uniform_levels[p] = static_cast<std::int32_t>(o.uniform);
        res.culled_frustum += o.culled_frustum;
        res.culled_backface += o.culled_backface;
        res.kept += !(o.culled_frustum || o.culled_backface);
        res.near_clamped += o.near_clamped;
        res.capped += o.capped;
        res.unbounded += o.unbounded;
        res.strips_uncertified += o.strips_uncertified;
        res.back_faces_dropped += o.back_dropped;
        if (flags)
            flags->push_back(static_cast<unsigned char>(o.culled_frustum | o.culled_backface << 1 | o.near_clamped << 2 |
                                                        o.capped << 3 | o.unbounded << 4 | o.strips_uncertified << 5));
        for (int s = 0; s < 2; ++s) res.max_level_used = std::max(res.max_level_used, static_cast<int>(o.interior[s]));
    }
    return res;
}

// The patch side (-1: none) that side s of sub-patch `sub` lies on: tensor sides v = 0 (j = 0),
// u = 1 (i = k - 1), v = 1 (j = k - 1), u = 0 (i = 0) (split_tensor_nets' order); sub-triangles
// by their lattice corners (split_triangle_nets'; `lattice` null for tensor patches).
int sub_patch_side(const std::vector<tess::SubTriangle>* lattice, long sub, int s, long k) {
    if (lattice) return s > 2 ? -1 : tess::patch_side_of((*lattice)[sub], s, static_cast<int>(k), nullptr);
    const long i = sub / k, j = sub % k;
    const bool on[4] = {j == 0, i == k - 1, j == k - 1, i == 0};
    return on[s] ? s : -1;
}

// The sub-patches' results of a split batch (k x k sub-patches per patch, split_tensor_nets' or
// split_triangle_nets' order) as the patches' own: triangles numbered by patch, levels and
// flags per patch (TessResult's comments say how). `flags` holds each sub-patch's culled,
// near_clamped, capped, unbounded and strips_uncertified bits.
void gather_split(TessResult& res, long P, long k, bool triangular, const std::vector<unsigned char>& flags) {
    const long kk = k * k;
    const std::vector<tess::SubTriangle> lattice = triangular ? tess::triangle_lattice(static_cast<int>(k))
                                                              : std::vector<tess::SubTriangle>();
    for (std::int32_t& p : res.patch) p = static_cast<std::int32_t>(p / kk);
    std::vector<std::int32_t> edge(P * 4, 0), interior(P * 2, 0), uniform(P, 0);
    res.culled_frustum = res.culled_backface = res.near_clamped = res.capped = res.unbounded = res.strips_uncertified = 0;
    for (long p = 0; p < P; ++p) {
        bool all_culled = true, all_backface = true, uniform_ok = true;
        unsigned char any = 0;
        std::int32_t finest_uniform = 0;
        for (long sub = 0; sub < kk; ++sub) {
            const long q = p * kk + sub;
            const unsigned char f = flags[q];
            any |= f;
            all_culled = all_culled && (f & 3);
            all_backface = all_backface && (f & 2);
            for (int s = 0; s < 4; ++s) {
                const int side = sub_patch_side(triangular ? &lattice : nullptr, sub, s, k);
                if (side >= 0) edge[p * 4 + side] += res.edge_levels[q * 4 + s];
            }
            for (int s = 0; s < 2; ++s) interior[p * 2 + s] = std::max(interior[p * 2 + s], res.interior_levels[q * 2 + s]);
            if (!(f & 3)) {
                finest_uniform = std::max(finest_uniform, res.uniform_levels[q]);
                uniform_ok = uniform_ok && res.uniform_levels[q] > 0;
            }
        }
        if (all_culled) {
            (all_backface ? res.culled_backface : res.culled_frustum) += 1;
            for (int s = 0; s < 4; ++s) edge[p * 4 + s] = 0;
        } else if (uniform_ok && finest_uniform * k <= kMaxUniformLevel) {
            uniform[p] = static_cast<std::int32_t>(finest_uniform * k);
        }
        if (triangular) edge[p * 4 + 3] = -1;  // (no fourth side, as without split)
        res.near_clamped += (any & 4) != 0;
        res.capped += (any & 8) != 0;
        res.unbounded += (any & 16) != 0;
        res.strips_uncertified += (any & 32) != 0;
    }
    res.edge_levels.swap(edge);
    res.interior_levels.swap(interior);
    res.uniform_levels.swap(uniform);
}

// The joined sides' curves of the batch's patches (TessBatch::side_curve) cut as
// split_tensor_nets or split_triangle_nets cuts the nets (k x k): a sub-patch side on a joined
// side of its patch takes that curve's piece along it, halves of halves, which is the piece the
// patch across makes of its own side, bit for bit (net_split.hpp).
struct SplitCurves {
    std::vector<std::int32_t> side_curve, degree;
    std::vector<double> points;
};

// Whether a patch side is collapsed (TessBatch::side_collapsed): its Euclidean points (3
// doubles each) one finite point, bit for bit.
static bool collapsed_side(const std::vector<const double*>& pts) {
    for (const double* q : pts)
        for (int c = 0; c < 3; ++c)
            if (!std::isfinite(q[c]) || q[c] != pts[0][c]) return false;
    return true;
}

SplitCurves split_joined_sides(const TessBatch& batch, long k) {
    const long P = batch.patches, kk = k * k, stride = (batch.curve_max_degree + 1) * 3;
    SplitCurves out;
    out.side_curve.assign(P * kk * 4, -1);
    // where piece t of each patch side goes: sub-patch side (sub * 4 + its side)
    std::vector<long> piece_at(4 * k, -1);
    if (batch.triangular) {
        const std::vector<tess::SubTriangle> lattice = tess::triangle_lattice(static_cast<int>(k));
        for (long sub = 0; sub < kk; ++sub)
            for (int r = 0; r < 3; ++r) {
                int t = 0;
                const int side = tess::patch_side_of(lattice[sub], r, static_cast<int>(k), &t);
                if (side >= 0) piece_at[side * k + t] = sub * 4 + r;
            }
    } else {
        // sides 0 (v = 0) and 2 (v = 1) run along u, 1 (u = 1) and 3 (u = 0) along v
        for (int s = 0; s < 4; ++s)
            for (long t = 0; t < k; ++t) {
                const long i = s == 0 || s == 2 ? t : s == 1 ? k - 1 : 0;
                const long jj = s == 1 || s == 3 ? t : s == 0 ? 0 : k - 1;
                piece_at[s * k + t] = (i * k + jj) * 4 + s;
            }
    }
    std::vector<double> pieces, next;
    for (long p = 0; p < P; ++p)
        for (int s = 0; s < 4; ++s) {
            const long j = batch.side_curve[p * 4 + s];
            if (j < 0) continue;
            const int n = batch.curve_degree[j];
            const long size = (n + 1) * 3;
            const double* c = batch.curve_points + j * stride;
            pieces.assign(c, c + size);
            for (long count = 1; count < k; count *= 2) {
                next.assign(2 * count * size, 0.0);
                for (long i = 0; i < count; ++i)
                    tess::halve_curve(pieces.data() + i * size, n, 3, 3, next.data() + 2 * i * size,
                                      next.data() + (2 * i + 1) * size);
                pieces.swap(next);
            }
            for (long t = 0; t < k; ++t) {
                out.side_curve[p * kk * 4 + piece_at[s * k + t]] = static_cast<std::int32_t>(out.degree.size());
                out.degree.push_back(n);
                const std::size_t at = out.points.size();
                out.points.resize(at + stride, 0.0);
                std::copy(pieces.begin() + t * size, pieces.begin() + (t + 1) * size, out.points.begin() + at);
            }
        }
    return out;
}

}  // namespace

TessResult tessellate_adaptive(const TessBatch& batch, const TessView& view, const TessOptions& opt) {
    if (opt.max_level < 1 || opt.max_level > 4096) throw std::invalid_argument("max_level must be between 1 and 4096");
    if (opt.split < 1 || opt.split > 64 || (opt.split & (opt.split - 1)) != 0)
        throw std::invalid_argument("split must be a power of two from 1 to 64");
    if (!(opt.off_view_tolerance > 0))  // (infinity: none)
        throw std::invalid_argument("off_view_tolerance must be positive");
    if (view.has_camera) {
        if (!(view.tolerance_px > 0) || !std::isfinite(view.tolerance_px))
            throw std::invalid_argument("tolerance_px must be a positive number");
        if (!(view.near > 0) || !(view.f_px > 0) || !(view.tan_x > 0) || !(view.tan_y > 0))
            throw std::invalid_argument("bad camera: near, f_px and the half-angle tangents must be positive");
    } else if (!(view.tolerance_world > 0) || !std::isfinite(view.tolerance_world)) {
        throw std::invalid_argument("tolerance must be a positive number");
    }
    const long P = batch.patches;
    if (batch.side_curve) {
        if (batch.curve_max_degree < 1 || batch.curve_max_degree > kMaxEvalDegree || !batch.curve_degree ||
            !batch.curve_points)
            throw std::invalid_argument("joined sides: bad curve degree or no curves");
        for (long j = 0; j < batch.curves; ++j)
            if (batch.curve_degree[j] < 1 || batch.curve_degree[j] > batch.curve_max_degree)
                throw std::invalid_argument("joined sides: a curve's degree is out of range");
        const long npts = batch.triangular ? static_cast<long>(batch.degu + 1) * (batch.degu + 2) / 2
                                           : static_cast<long>(batch.degu + 1) * (batch.degv + 1);
        for (long i = 0; i < P * 4; ++i) {
            const long j = batch.side_curve[i];
            if (j < -1 || j >= batch.curves || (batch.triangular && i % 4 == 3 && j != -1))
                throw std::invalid_argument("joined sides: a side's curve index is out of range");
            if (j < 0) continue;
            // finite points, and the side's own end points (Euclidean) at its ends
            const int n = batch.curve_degree[j];
            const double* c = batch.curve_points + j * (batch.curve_max_degree + 1) * 3;
            for (int k = 0; k < (n + 1) * 3; ++k)
                if (!std::isfinite(c[k])) throw std::invalid_argument("joined sides: a curve point is not finite");
            // (or, where corners moved, the two move to one point: joined_sides.hpp)
            const std::vector<int> idx = tess::side_indices(batch, static_cast<int>(i % 4));
            auto moved = [&](const double* x) {
                const double* to = moved_corner(batch.corner_moves, batch.corner_move_count, x);
                return to ? to : x;
            };
            for (int end = 0; end < 2; ++end) {
                const double* q = batch.ctrl + ((i / 4) * npts + (end ? idx.back() : idx.front())) * batch.dim;
                double own[3];
                for (int k = 0; k < 3; ++k) own[k] = batch.dim == 4 ? q[k] / q[3] : q[k];
                const double *a = moved(own), *b = moved(c + (end ? n : 0) * 3);
                if (a[0] != b[0] || a[1] != b[1] || a[2] != b[2])
                    throw std::invalid_argument("joined sides: a curve's end points are not its side's");
            }
        }
    }
    if (P == 0) {
        TessResult res;
        return res;
    }
    // The checks evaluate makes (degrees, weights), once for the batch, with patch numbers.
    EvalJob check;
    check.ctrl = batch.ctrl;
    check.ctrl_type = Real::F64;
    check.patches = P;
    check.degu = batch.degu;
    check.degv = batch.triangular ? batch.degu : batch.degv;
    check.dim = batch.dim;
    check.grid = 2;
    check_evaluation(check, batch.triangular);
    if (opt.split == 1) return tessellate_patches(batch, view, opt, 1);

    const long k = opt.split, kk = k * k;
    // tensor nets k x k, triangular ones into the lattice's k^2 sub-triangles
    auto split_nets = [&](const double* nets, int degu, int degv, int dim) {
        return batch.triangular ? tess::split_triangle_nets(nets, P, degu, dim, opt.split)
                                : tess::split_tensor_nets(nets, P, degu, degv, dim, opt.split);
    };
    const std::vector<double> ctrl = split_nets(batch.ctrl, batch.degu, batch.degv, batch.dim);
    std::vector<double> normal_ctrl, euclidean;
    std::vector<unsigned char> side_collapsed;
    TessBatch sub = batch;
    sub.ctrl = ctrl.data();
    sub.patches = P * kk;
    if (batch.dim == 4) {  // the Euclidean nets cut alike (TessBatch::euclidean)
        const long npts = batch.triangular ? static_cast<long>(batch.degu + 1) * (batch.degu + 2) / 2
                                           : static_cast<long>(batch.degu + 1) * (batch.degv + 1);
        std::vector<double> whole(static_cast<std::size_t>(P * npts * 3));
        for (long i = 0; i < P * npts; ++i)
            for (int c = 0; c < 3; ++c)
                whole[i * 3 + c] = batch.ctrl[i * 4 + c] / batch.ctrl[i * 4 + 3];
        euclidean = split_nets(whole.data(), batch.degu, batch.degv, 3);
        sub.euclidean = euclidean.data();
        side_collapsed.assign(static_cast<std::size_t>(P * 4), 0);
        for (int s = 0; s < (batch.triangular ? 3 : 4); ++s) {
            const std::vector<int> idx = tess::side_indices(batch, s);
            for (long p = 0; p < P; ++p) {
                std::vector<const double*> pts;
                for (int i : idx) pts.push_back(&whole[(p * npts + i) * 3]);
                side_collapsed[p * 4 + s] = collapsed_side(pts);
            }
        }
        sub.side_collapsed = side_collapsed.data();
    }
    SplitCurves curves;
    if (batch.side_curve) {
        curves = split_joined_sides(batch, k);
        sub.side_curve = curves.side_curve.data();
        sub.curve_degree = curves.degree.data();
        sub.curve_points = curves.points.data();
        sub.curves = static_cast<long>(curves.degree.size());
    }
    if (batch.normal_ctrl) {
        normal_ctrl = split_nets(batch.normal_ctrl, batch.ndegu, batch.ndegv, 3);
        sub.normal_ctrl = normal_ctrl.data();
    }
    std::vector<unsigned char> flags;
    TessResult res = tessellate_patches(sub, view, opt, kk, &flags);
    gather_split(res, P, k, batch.triangular, flags);
    return res;
}

}  // namespace bezcore
