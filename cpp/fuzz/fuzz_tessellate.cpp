// libFuzzer harness for the adaptive tessellator (bezcore::tessellate_adaptive).
//
// Contract under test (cpp/include/bezcore/adaptive_tessellation.hpp): for any batch of patches
// and any view, the tessellator returns a self-consistent mesh or throws bezcore::EvaluationError
// (a bad patch, as evaluate refuses it) or std::invalid_argument (bad options). Everything else
// is a bug and aborts here: another exception, a crash or sanitizer report (ASan/UBSan), a hang
// (-timeout), or a result that breaks its own invariants (array sizes, indices in range, levels
// within max_level, parameters in the domain, finite vertices for finite moderate input), or a
// crack: when the bytes ask, patch 1 takes a side of patch 0 as one of its own (tensor: patch 0's
// u = 1 as its u = 0; triangles: patch 0's t = 0 as its s = 0; in either direction), and the two
// must then put the same vertices on it, bit for bit; and, rational, when the bytes ask, that
// side gets one weight and patch 1 is tessellated as a polynomial patch too (its Euclidean
// points), which must put the same vertices on it as the rational patch 1.
//
// The input bytes choose everything: tensor or triangular, degrees 1..7, polynomial or rational
// (both kinds)
// (weights positive, negative, zero or tiny), control points (with occasional huge, tiny and
// repeated values: collapsed sides, flat nets), a camera (eye, target, field of view, aspect,
// near plane, image height, tolerance in pixels) or a world tolerance, max_level 1..48 and the
// culling switches. Run through tools/fuzz.sh; see docs/FUZZING.md.
#include <fuzzer/FuzzedDataProvider.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "bezcore/adaptive_tessellation.hpp"
#include "bezcore/errors.hpp"
#include "bezcore/joined_sides.hpp"

namespace {

[[noreturn]] void bug(const std::string& what) {
    std::fprintf(stderr, "\n*** bezcore fuzz: tessellate_adaptive: %s\n", what.c_str());
    std::abort();
}

// A coordinate: mostly in [-8, 8], sometimes one of the values that stress the bounds.
double coordinate(FuzzedDataProvider& in, double previous) {
    switch (in.ConsumeIntegralInRange<int>(0, 15)) {
        case 0: return previous;  // repeated: collapsed sides, flat nets
        case 1: return 0.0;
        case 2: return 1e-30;
        case 3: return 1e15;
        case 4: return -1e15;
        default: return -8.0 + 16.0 * in.ConsumeIntegralInRange<std::uint16_t>(0, 65535) / 65535.0;
    }
}

double weight(FuzzedDataProvider& in) {
    switch (in.ConsumeIntegralInRange<int>(0, 11)) {
        case 0: return 0.0;
        case 1: return -0.5 - 2.0 * in.ConsumeProbability<double>();
        case 2: return 1e-12;
        case 3: return 1e6;
        default: return 0.05 + 4.0 * in.ConsumeProbability<double>();
    }
}

void cross(const double* a, const double* b, double* out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

bool normalise(double* v) {
    const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (!(n > 1e-12) || !std::isfinite(n)) return false;
    for (int i = 0; i < 3; ++i) v[i] /= n;
    return true;
}

// The view a bezcore.Camera gives (camera.py, adaptive.camera_view): look-at, reversed-z
// infinite perspective. False for a degenerate camera (the Python class refuses those).
bool make_view(FuzzedDataProvider& in, bezcore::TessView& view) {
    double eye[3], target[3], up[3] = {0, 0, 1};
    for (double& e : eye) e = -20.0 + 40.0 * in.ConsumeProbability<double>();
    for (double& t : target) t = -5.0 + 10.0 * in.ConsumeProbability<double>();
    if (in.ConsumeBool()) up[0] = 1, up[2] = 0;
    const double fov = 5.0 + 115.0 * in.ConsumeProbability<double>();
    const double aspect = 0.25 + 3.75 * in.ConsumeProbability<double>();
    const double near = 1e-3 + in.ConsumeProbability<double>();
    const int height = in.ConsumeIntegralInRange<int>(16, 2048);
    double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]}, s[3], u[3];
    if (!normalise(f)) return false;
    cross(f, up, s);
    if (!normalise(s)) return false;
    cross(s, f, u);
    double V[16] = {s[0], s[1], s[2], 0, u[0], u[1], u[2], 0, -f[0], -f[1], -f[2], 0, 0, 0, 0, 1};
    for (int r = 0; r < 3; ++r) V[4 * r + 3] = -(V[4 * r] * eye[0] + V[4 * r + 1] * eye[1] + V[4 * r + 2] * eye[2]);
    const double fy = 1.0 / std::tan(fov * M_PI / 360.0);
    double P[16] = {0};
    P[0] = fy / aspect;
    P[5] = fy;
    P[11] = near;
    P[14] = -1.0;
    view.has_camera = true;
    for (int i = 0; i < 16; ++i) view.world_to_view[i] = V[i];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            double acc = 0;
            for (int k = 0; k < 4; ++k) acc += P[4 * r + k] * V[4 * k + c];
            view.world_to_clip[4 * r + c] = acc;
        }
    view.near = near;
    view.f_px = fy * height / 2;
    view.tan_x = 1.0 / P[0];
    view.tan_y = 1.0 / P[5];
    view.tolerance_px = 0.05 + 8.0 * in.ConsumeProbability<double>();
    for (int i = 0; i < 3; ++i) view.eye[i] = eye[i];
    return true;
}

// split: sub-patches per side (a patch side's level is the sum of its split sub-patch sides').
void check(const bezcore::TessResult& r, long patches, int max_level, int split, bool triangular, bool finite_input) {
    const std::size_t V = r.vertices.size() / 3, T = r.triangles.size() / 3;
    if (r.vertices.size() % 3 || r.normals.size() != 3 * V || r.uv.size() != 2 * V || r.triangles.size() % 3 ||
        r.patch.size() != T)
        bug("array sizes disagree");
    if (r.edge_levels.size() != static_cast<std::size_t>(4 * patches) ||
        r.interior_levels.size() != static_cast<std::size_t>(2 * patches) ||
        r.uniform_levels.size() != static_cast<std::size_t>(patches))
        bug("per-patch arrays have the wrong length");
    for (std::int32_t i : r.triangles)
        if (i < 0 || static_cast<std::size_t>(i) >= V) bug("triangle index out of range");
    for (std::int32_t p : r.patch)
        if (p < 0 || p >= patches) bug("triangle patch out of range");
    for (long p = 0; p < patches; ++p)
        for (int s = 0; s < 4; ++s) {
            const std::int32_t e = r.edge_levels[4 * p + s];
            if (triangular && s == 3 ? e != -1 : (e < 0 || e > split * max_level)) bug("edge level out of range");
        }
    for (std::int32_t l : r.interior_levels)
        if (l < 0 || l > max_level) bug("interior level out of range");
    if (r.max_level_used > max_level) bug("max_level_used over max_level");
    for (float c : r.uv)
        if (!(c >= 0.0f && c <= 1.0f)) bug("a vertex parameter outside the domain");
    if (finite_input)
        for (std::size_t i = 0; i < r.vertices.size(); ++i)
            if (!std::isfinite(r.vertices.wide ? r.vertices.f64[i] : r.vertices.f32[i]))
                bug("a non-finite vertex from moderate control points");
}

// The distinct vertices of patch p whose parameter `coord` (0: u) equals `value`, as bit
// patterns of the result's float32 or float64 (so -0 is not +0, NaNs compare, and the sort is
// well defined), sorted. With piece
// >= 0 (tensor patches cut into k sub-patches a side), only those of triangles whose centroid's
// other parameter lies in [piece, piece + 1) / k: one sub-patch's side.
std::vector<std::array<std::uint64_t, 3>> side_vertices(const bezcore::TessResult& r, long p, int coord, float value,
                                                        int k = 1, int piece = -1) {
    auto bits = [&](std::size_t i) -> std::uint64_t {
        if (r.vertices.wide) {
            std::uint64_t u;
            std::memcpy(&u, &r.vertices.f64[i], sizeof u);
            return u;
        }
        std::uint32_t u;
        std::memcpy(&u, &r.vertices.f32[i], sizeof u);
        return u;
    };
    std::vector<std::array<std::uint64_t, 3>> out;
    for (std::size_t t = 0; t < r.patch.size(); ++t) {
        if (r.patch[t] != p) continue;
        if (piece >= 0) {
            double c = 0;
            for (int q = 0; q < 3; ++q) c += r.uv[2 * r.triangles[3 * t + q] + (1 - coord)] / 3.0;
            if (!(c * k >= piece && c * k < piece + 1)) continue;
        }
        for (int q = 0; q < 3; ++q) {
            const std::int32_t v = r.triangles[3 * t + q];
            if (r.uv[2 * v + coord] == value)
                out.push_back({bits(3 * v), bits(3 * v + 1), bits(3 * v + 2)});
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

// Patch 0's side u = 1 (triangles: t = 0) and patch 1's side u = 0 (triangles: s = 0) are the
// same control points: unless one of the two is culled, they carry the same vertices. Cut into
// split sub-patches a side, with culling on, culling may keep a sub-patch beside the side in one patch and not
// in the other (their nets differ), so then each pair of sub-patch sides kept in both is
// compared (the side's piece j is patch 1's piece split - 1 - j when it was copied reversed).
void check_shared_side(const bezcore::TessResult& r, bool triangular, int split, bool reversed, bool culling) {
    const bool kept0 = std::any_of(r.patch.begin(), r.patch.end(), [](std::int32_t p) { return p == 0; });
    const bool kept1 = std::any_of(r.patch.begin(), r.patch.end(), [](std::int32_t p) { return p == 1; });
    if (!kept0 || !kept1) return;
    if (split == 1 || !culling) {
        const auto first = triangular ? side_vertices(r, 0, 1, 0.0f) : side_vertices(r, 0, 0, 1.0f);
        if (first != side_vertices(r, 1, 0, 0.0f)) bug("a shared side has different vertices");
        return;
    }
    for (int j = 0; j < split; ++j) {
        const auto first = side_vertices(r, 0, 0, 1.0f, split, j);
        const auto second = side_vertices(r, 1, 0, 0.0f, split, reversed ? split - 1 - j : j);
        if (!first.empty() && !second.empty() && first != second) bug("a shared sub-patch side has different vertices");
    }
}

// Patch 1 of the result r and patch 0 of rp on their side u = 0 (triangles: s = 0), the same
// curve as other control points (`what`: a rational side of one weight and the polynomial side
// of its points, or a side raised in degree and joined to patch 1's): unless either is culled,
// the same vertices (per sub-patch side kept in both, with sub-patches and culling, as
// check_shared_side).
void check_same_side(const bezcore::TessResult& r, const bezcore::TessResult& rp, int split, bool culling,
                     const std::string& what) {
    const bool kept = std::any_of(r.patch.begin(), r.patch.end(), [](std::int32_t p) { return p == 1; });
    const bool kept_poly = !rp.patch.empty();
    if (!kept || !kept_poly) return;
    if (split == 1 || !culling) {
        if (side_vertices(r, 1, 0, 0.0f) != side_vertices(rp, 0, 0, 0.0f))
            bug(what + " have different vertices");
        return;
    }
    for (int j = 0; j < split; ++j) {
        const auto a = side_vertices(r, 1, 0, 0.0f, split, j), b = side_vertices(rp, 0, 0, 0.0f, split, j);
        if (!a.empty() && !b.empty() && a != b)
            bug(what + " have different vertices on a sub-patch side");
    }
}

// A triangle of m as its patch and its corners' bits (float32 or float64), in corner order.
std::array<std::uint64_t, 10> triangle_key(const bezcore::TessResult& m, std::size_t t) {
    std::array<std::uint64_t, 10> k{};
    k[0] = static_cast<std::uint64_t>(m.patch[t]);
    for (int q = 0; q < 3; ++q)
        for (int c = 0; c < 3; ++c) {
            const std::size_t i = 3 * static_cast<std::size_t>(m.triangles[3 * t + q]) + c;
            if (m.vertices.wide) std::memcpy(&k[1 + 3 * q + c], &m.vertices.f64[i], sizeof(double));
            else {
                std::uint32_t u;
                std::memcpy(&u, &m.vertices.f32[i], sizeof u);
                k[1 + 3 * q + c] = u;
            }
        }
    return k;
}

// The sub-patch (patch, i, j) of split k holding triangle t (by its parameters' centroid).
std::array<long, 3> sub_patch(const bezcore::TessResult& m, std::size_t t, int k) {
    double c[2] = {0, 0};
    for (int q = 0; q < 3; ++q)
        for (int d = 0; d < 2; ++d) c[d] += m.uv[2 * m.triangles[3 * t + q] + d] / 3.0;
    auto cell = [&](double x) { return std::min<long>(k - 1, static_cast<long>(x * k)); };
    return {m.patch[t], cell(c[0]), cell(c[1])};
}

// Back faces dropped within tensor patches (back-face culling and a camera): the mesh `all`
// of the same input without back-face culling has the same levels, so every triangle of r is
// one of its triangles (the same patch, the same vertex bits in the same order), and every
// triangle of `all` that r lacks, in a sub-patch r keeps, faces away from the eye:
// det[A - E, B - E, C - E] > 0 (the tessellator asks for that with a margin, on screen).
void check_subset(const bezcore::TessResult& r, const bezcore::TessResult& all, const bezcore::TessView& view,
                  int split) {
    std::vector<std::array<std::uint64_t, 10>> every, kept;
    for (std::size_t t = 0; t < all.patch.size(); ++t) every.push_back(triangle_key(all, t));
    for (std::size_t t = 0; t < r.patch.size(); ++t) kept.push_back(triangle_key(r, t));
    std::sort(every.begin(), every.end());
    std::sort(kept.begin(), kept.end());
    for (const auto& k : kept)
        if (!std::binary_search(every.begin(), every.end(), k))
            bug("a triangle kept with back faces culled is not one of the mesh without that culling");
    std::vector<std::array<long, 3>> subs;
    for (std::size_t t = 0; t < r.patch.size(); ++t) subs.push_back(sub_patch(r, t, split));
    std::sort(subs.begin(), subs.end());
    for (std::size_t t = 0; t < all.patch.size(); ++t) {
        if (std::binary_search(kept.begin(), kept.end(), triangle_key(all, t)) ||
            !std::binary_search(subs.begin(), subs.end(), sub_patch(all, t, split)))
            continue;  // kept, or in a sub-patch culled whole
        double P[3][3];
        for (int q = 0; q < 3; ++q)
            for (int c = 0; c < 3; ++c) {
                const std::size_t i = 3 * static_cast<std::size_t>(all.triangles[3 * t + q]) + c;
                P[q][c] = (all.vertices.wide ? all.vertices.f64[i] : all.vertices.f32[i]) - view.eye[c];
            }
        const double det = P[0][0] * (P[1][1] * P[2][2] - P[1][2] * P[2][1]) -
                           P[0][1] * (P[1][0] * P[2][2] - P[1][2] * P[2][0]) +
                           P[0][2] * (P[1][0] * P[2][1] - P[1][1] * P[2][0]);
        if (!(det > 0)) bug("a triangle dropped as a back face faces the eye");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    FuzzedDataProvider in(data, size);
    bezcore::TessBatch batch;
    batch.triangular = in.ConsumeBool();
    batch.degu = in.ConsumeIntegralInRange<int>(1, 7);
    batch.degv = batch.triangular ? batch.degu : in.ConsumeIntegralInRange<int>(1, 7);
    batch.dim = in.ConsumeBool() ? 4 : 3;  // rational triangles too (no .bv kind, but the API takes them)
    batch.patches = in.ConsumeIntegralInRange<int>(1, 3);
    const int npts = batch.triangular ? (batch.degu + 1) * (batch.degu + 2) / 2 : (batch.degu + 1) * (batch.degv + 1);
    std::vector<double> ctrl(static_cast<std::size_t>(batch.patches) * npts * batch.dim);
    bool moderate = true;  // no coordinate beyond 1e15 in size and no weight beyond 1e6
    double previous = 0;
    // the Euclidean coordinates drawn, 3 a point (the polynomial copy of a mixed case takes them)
    std::vector<double> euclid(static_cast<std::size_t>(batch.patches) * npts * 3);
    for (std::size_t i = 0, e = 0; i < ctrl.size(); i += batch.dim, e += 3) {
        const double w = batch.dim == 4 ? weight(in) : 1.0;
        for (int c = 0; c < 3; ++c) {
            previous = coordinate(in, previous);
            euclid[e + c] = previous;
            ctrl[i + c] = previous * w;  // homogeneous
        }
        if (batch.dim == 4) ctrl[i + 3] = w;
    }
    // patch 1's side made patch 0's, maybe reversed: tensor rows a = 0 of patch 1 and a = degu of
    // patch 0; triangles points (0, k) of patch 1 and (j, 0) of patch 0 (tri_index order)
    const bool shared = batch.patches >= 2 && in.ConsumeBool();
    bool reversed = false;
    const int side_n = batch.triangular ? batch.degu : batch.degv, m = batch.degu, d = batch.dim;
    // point b of patch 1's side and the point of patch 0 it copies (indices within each patch)
    auto side_pair = [&](int b) {
        const int to = batch.triangular ? b * (m + 1) - b * (b - 1) / 2 : b;  // tri_index(0, b, m)
        const int from =
            batch.triangular ? (reversed ? side_n - b : b) : m * (side_n + 1) + (reversed ? side_n - b : b);
        return std::array<int, 2>{to, from};
    };
    if (shared) {
        reversed = in.ConsumeBool();
        for (int b = 0; b <= side_n; ++b) {
            const auto [to, from] = side_pair(b);
            for (int c = 0; c < d; ++c) ctrl[(npts + to) * d + c] = ctrl[from * d + c];
            for (int c = 0; c < 3; ++c) euclid[(npts + to) * 3 + c] = euclid[from * 3 + c];
        }
    }
    batch.ctrl = ctrl.data();

    bezcore::TessView view;
    if (in.ConsumeBool()) {
        if (!make_view(in, view)) return 0;
    } else {
        view.tolerance_world = 1e-3 + 2.0 * in.ConsumeProbability<double>();
    }
    bezcore::TessOptions opt;
    opt.max_level = in.ConsumeIntegralInRange<int>(1, 48);
    opt.cull_frustum = in.ConsumeBool();
    opt.cull_backface = in.ConsumeBool();
    opt.threads = 1;
    // last, so that inputs from before split= read as before (an input used up reads as 1)
    opt.split = batch.triangular ? 1 : 1 << in.ConsumeIntegralInRange<int>(0, 2);
    // after split, for the same reason (an input used up reads as exact): parts off the view
    // exact, coarse, or held to a world tolerance
    const int off_view = in.ConsumeIntegralInRange<int>(0, 2);
    opt.coarse_off_view = off_view > 0;
    if (off_view == 2) opt.off_view_tolerance = 1e-4 + in.ConsumeProbability<double>();
    // after the off-view fields, for the same reason (an input used up reads as false):
    // polynomial nets on screen with the numerator bounds too (tessellate's tight_bounds)
    opt.screen_numerators = in.ConsumeBool();
    // after that (an input used up reads as not mixed): a rational shared side of one weight
    // (1, 2, 1/2, 3 or 0.1, signed as patch 0's first weight) against patch 1 as a polynomial
    // patch of its Euclidean points (those drawn, the side's made x w / w), in a batch of its
    // own: a polynomial neighbour across that side
    const bool mixed = shared && batch.dim == 4 && in.ConsumeBool();
    bezcore::TessBatch poly = batch;
    std::vector<double> poly_ctrl;
    bool poly_moderate = true;
    if (mixed) {
        const double weights[5] = {1.0, 2.0, 0.5, 3.0, 0.1};
        const double wc = std::copysign(weights[in.ConsumeIntegralInRange<int>(0, 4)], ctrl[3]);
        for (int b = 0; b <= side_n; ++b) {
            const auto [to, from] = side_pair(b);
            for (int c = 0; c < 3; ++c) {
                ctrl[from * 4 + c] = euclid[from * 3 + c] * wc;
                euclid[from * 3 + c] = euclid[(npts + to) * 3 + c] = ctrl[from * 4 + c] / wc;
            }
            ctrl[from * 4 + 3] = wc;
            std::copy(&ctrl[from * 4], &ctrl[from * 4] + 4, &ctrl[(npts + to) * 4]);
        }
        poly.dim = 3;
        poly.patches = 1;
        poly_ctrl.assign(euclid.begin() + npts * 3, euclid.begin() + 2 * npts * 3);
        for (double c : poly_ctrl) poly_moderate = poly_moderate && std::fabs(c) <= 1e15;
        poly.ctrl = poly_ctrl.data();
    }
    // last (an input used up reads as float32): vertices in float64, compared in float64
    opt.float64 = in.ConsumeBool();
    for (double c : ctrl) moderate = moderate && std::fabs(c) <= 1e15;
    // after that (an input used up reads as not raised): patch 1 of a polynomial tensor batch
    // with a shared side raised by one degree in v, in a batch of its own, so that its side u = 0
    // is patch 0's side raised (other points, in float64): join_sides must join it to patch
    // 0's, and then the two carry the same vertices
    const bool raised = shared && !mixed && !batch.triangular && batch.dim == 3 && batch.degv < 7 && in.ConsumeBool();
    bezcore::TessBatch high = batch;
    std::vector<double> high_ctrl;
    std::vector<bezcore::JoinedSides> joins;
    bool compare_raised = false;  // the raised side joined to the shared side's curve
    if (raised) {
        const int n = batch.degv;
        high.patches = 1;
        high.degv = n + 1;
        high_ctrl.resize(static_cast<std::size_t>(m + 1) * (n + 2) * 3);
        const double* net = ctrl.data() + npts * 3;
        for (int a = 0; a <= m; ++a)
            for (int b = 0; b <= n + 1; ++b)
                for (int c = 0; c < 3; ++c) {
                    const double t = static_cast<double>(b) / (n + 1);
                    const double lo = b > 0 ? net[(a * (n + 1) + b - 1) * 3 + c] : 0.0;
                    const double hi = b <= n ? net[(a * (n + 1) + b) * 3 + c] : 0.0;
                    high_ctrl[(a * (n + 2) + b) * 3 + c] = b == 0 ? hi : b == n + 1 ? lo : t * lo + (1 - t) * hi;
                }
        high.ctrl = high_ctrl.data();
        double scale = 0;
        for (double c : high_ctrl) scale = std::max(scale, std::fabs(c));
        bezcore::JoinReport report;
        if (std::isfinite(scale)) joins = bezcore::join_sides({batch, high}, 1e-6, report);
        if (joins.size() == 2 && !joins[1].degree.empty()) {
            high.side_curve = joins[1].curve.data();
            high.curve_degree = joins[1].degree.data();
            high.curve_points = joins[1].points.data();
            high.curves = static_cast<long>(joins[1].degree.size());
            high.curve_max_degree = joins[1].max_degree;
        }
        // A side whose end points coincide (collapsed, or a loop) is not joined; one joined to
        // a third side within the tolerance (repeated points), or with batch 0's own sides
        // joined (r did not take them), is not compared.
        const double* s0 = high_ctrl.data();
        const double* s1 = high_ctrl.data() + (n + 1) * 3;
        const bool ends_differ = s0[0] != s1[0] || s0[1] != s1[1] || s0[2] != s1[2];
        // (the raising's rounding, about 1e-16 of the coordinates, must be well within the
        // tolerance, 1e-6 of the side's size, for the join to be asked for)
        double lo[3], hi[3];
        for (int c = 0; c < 3; ++c) lo[c] = hi[c] = net[c];
        for (int b = 0; b <= n; ++b)
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], net[b * 3 + c]);
                hi[c] = std::max(hi[c], net[b * 3 + c]);
            }
        const bool sizeable = std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) > 1e-6 * scale;
        const bezcore::SideJoin* join = nullptr;
        for (const bezcore::SideJoin& j : report.joins)
            if (j.batch == 1 && j.patch == 0 && j.side == 3) join = &j;
        if (std::isfinite(scale) && ends_differ && sizeable && !join) bug("join_sides did not join a side raised in degree");
        compare_raised = join && joins[0].degree.empty() && join->curve_batch == 0 &&
                         ((join->curve_patch == 0 && join->curve_side == 1) || (join->curve_patch == 1 && join->curve_side == 3));
    }
    // last (an input used up reads as 1, as before triangular patches could be cut):
    // triangular patches cut into the k^2 triangles of their lattice
    if (batch.triangular) opt.split = 1 << in.ConsumeIntegralInRange<int>(0, 2);
    try {
        const bezcore::TessResult r = bezcore::tessellate_adaptive(batch, view, opt);
        check(r, batch.patches, opt.max_level, opt.split, batch.triangular, moderate);
        // Tensor patches seen one-sided drop back faces within them, so a side may keep
        // vertices in one patch only: the sides are compared on the mesh without back-face
        // culling, which r must be a part of (check_subset).
        const bool back_faces = opt.cull_backface && view.has_camera && !batch.triangular;
        bezcore::TessOptions all_opt = opt;
        all_opt.cull_backface = !back_faces && opt.cull_backface;
        // Cut triangles culled beside a shared side in one patch and not in the other leave
        // pieces of it that check_shared_side cannot pair (it pairs tensor sub-patches): their
        // sides are compared on the mesh without culling.
        const bool cut_triangles = batch.triangular && opt.split > 1 && (opt.cull_frustum || opt.cull_backface);
        if (cut_triangles) all_opt.cull_frustum = all_opt.cull_backface = false;
        const bool culling = all_opt.cull_frustum || all_opt.cull_backface;
        const bool compare_all = back_faces || cut_triangles;
        bezcore::TessResult all;
        if (compare_all) {
            all = bezcore::tessellate_adaptive(batch, view, all_opt);
            check(all, batch.patches, opt.max_level, opt.split, batch.triangular, moderate);
            if (back_faces) check_subset(r, all, view, opt.split);
        }
        const bezcore::TessResult& sides = compare_all ? all : r;
        if (shared) check_shared_side(sides, batch.triangular, opt.split, reversed, culling);
        if (mixed) {
            const bezcore::TessResult rp = bezcore::tessellate_adaptive(poly, view, opt);
            check(rp, 1, opt.max_level, opt.split, batch.triangular, poly_moderate);
            bezcore::TessResult rp_all;
            if (compare_all) {
                rp_all = bezcore::tessellate_adaptive(poly, view, all_opt);
                check(rp_all, 1, opt.max_level, opt.split, batch.triangular, poly_moderate);
                if (back_faces) check_subset(rp, rp_all, view, opt.split);
            }
            check_same_side(sides, compare_all ? rp_all : rp, opt.split, culling,
                            "a rational side of one weight and the polynomial side of its points");
        }
        if (compare_raised) {
            bool big = false;
            for (double c : high_ctrl) big = big || std::fabs(c) > 1e15;
            const bezcore::TessResult rh = bezcore::tessellate_adaptive(high, view, back_faces ? all_opt : opt);
            check(rh, 1, opt.max_level, opt.split, false, !big);
            check_same_side(sides, rh, opt.split, culling, "a side and its raised copy, joined,");
        }
    } catch (const bezcore::EvaluationError&) {
    } catch (const std::invalid_argument&) {
    } catch (const std::exception& e) {
        bug(std::string("unexpected exception: ") + e.what());
    }
    return 0;
}
