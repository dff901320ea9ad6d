// Adaptive, crack-free tessellation of a batch of patches (one bucket: one kind and degree) for
// a view: per-edge levels from the edges' own control points, interior levels from the whole
// net, interiors stitched to their edges without T-junctions, patches culled off-screen (and
// back-facing, when asked). docs/TESSELLATION.md has the bounds and the stitching rule.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

namespace bezcore {

// What the error tolerance is measured against.
struct TessView {
    // Screen mode (has_camera): world -> view (the camera looks down -z) and world -> clip
    // (reversed z, infinite far), both row-major for column vectors, and the near-plane distance.
    bool has_camera = false;
    double world_to_view[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    double world_to_clip[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    double near = 0;
    // The focal length in pixels and the tangents of the half angles. A displacement e at view
    // depth z and direction (x/z, y/z) = (a, b) moves its projection by at most
    // e * f_px * sqrt(1 + a^2 + b^2) / z pixels; a, b are bounded over each hull (at most the
    // tangents, since only points on screen matter).
    double f_px = 1, tan_x = 1, tan_y = 1;
    double tolerance_px = 0.5;
    // World mode (!has_camera): the tolerance in scene units.
    double tolerance_world = 0;
    double eye[3] = {0, 0, 0};  // for back-face culling
};

struct TessOptions {
    int max_level = 256;          // segments per edge / interior direction at most
    bool cull_frustum = true;     // patches outside one frustum plane give no triangles
    bool cull_backface = false;   // patches facing away everywhere give no triangles
    // Only what the view can show is held to the tolerance: where a patch's pieces lie outside
    // one frustum plane together, its triangles there stay as coarse as the joins allow (they
    // lie outside that plane too). Off for meshes that serve other views (shadow maps).
    bool coarse_off_view = false;
    // With coarse_off_view, what those triangles are held to: world units (a camera view's
    // parts off the view that cast shadows: the shadow map's texels). Infinity: nothing.
    double off_view_tolerance = std::numeric_limits<double>::infinity();
    // Tensor-product patches each cut into split x split sub-patches (a power of two, 1 to 64;
    // de Casteljau at 1/2, net_split.hpp), each tessellated as a patch of its own: levels then
    // follow the view within a patch. Crack-free only when every patch that shares a side is
    // cut alike (the caller gives one split to every bucket). The result stays per patch.
    int split = 1;
    // Polynomial nets on screen are rational (the depths are the weights): bound them by the
    // exact numerators of the quotient rule too, as rational nets always are (fewer triangles,
    // about twice the tessellation time; docs/TESSELLATION.md, "In screen space").
    bool screen_numerators = false;
    int threads = 0;              // 0: the current default
    // Vertices and normals evaluated into float64 (TessResult's .f64) instead of float32 (the
    // same doubles, rounded: the float32 mesh is the float64 one cast, bit for bit).
    bool float64 = false;
};

// V x 3 numbers (vertex positions or normals) in float32, or in float64 where `wide`.
struct Vec3Array {
    bool wide = false;
    std::vector<float> f32;
    std::vector<double> f64;
    std::size_t size() const { return wide ? f64.size() : f32.size(); }
    void resize(std::size_t n) { wide ? f64.resize(n) : f32.resize(n); }
    void reserve(std::size_t n) { wide ? f64.reserve(n) : f32.reserve(n); }
    void* at(std::size_t i) { return wide ? static_cast<void*>(f64.data() + i) : static_cast<void*>(f32.data() + i); }
    void set(std::size_t i, double v) {
        if (wide) f64[i] = v;
        else f32[i] = static_cast<float>(v);
    }
    void append(const Vec3Array& o) {
        if (wide) f64.insert(f64.end(), o.f64.begin(), o.f64.end());
        else f32.insert(f32.end(), o.f32.begin(), o.f32.end());
    }
};

// One bucket of patches, control points in float64 (P x points x dim, dim 4 = homogeneous).
struct TessBatch {
    const double* ctrl = nullptr;
    long patches = 0;
    int degu = 0, degv = 0;  // triangles: degu = total degree
    int dim = 3;
    bool triangular = false;
    const double* normal_ctrl = nullptr;  // PN kinds: the normal patches (dim 3)
    int ndegu = 0, ndegv = 0;
    // Rational sub-patches of split only (set by tessellate_adaptive; null otherwise): the
    // sub-patches of the Euclidean nets (ctrl over its weight, 3 doubles a point), cut alike.
    // A sub-patch side of one weight on a side of its patch takes its points from them, so
    // that they are the halves of that side's own points, as a polynomial neighbour's are.
    const double* euclidean = nullptr;
    // With euclidean: per whole patch and side (4 a patch), 1 where the patch side's Euclidean
    // points are one point, bit for bit. Every sub-patch side on such a side is that point (its
    // Euclidean halves are); asked of the whole side, not of each piece, whose halves can be one
    // point on one piece and not on the next where the side's points differ in the last bits.
    const unsigned char* side_collapsed = nullptr;
    // Sides joined to another patch's curve (joined_sides.hpp; null: every side its own): per
    // patch and side (4 a patch), the index of the polynomial curve the side takes instead of
    // its own, -1 for its own; curve j has degree curve_degree[j] and its points at
    // curve_points + j * (curve_max_degree + 1) * 3, in the side's direction, its end points the
    // side's. Given for whole patches: with split, tessellate_adaptive cuts them as the nets are.
    const std::int32_t* side_curve = nullptr;
    const std::int32_t* curve_degree = nullptr;
    const double* curve_points = nullptr;
    long curves = 0;
    int curve_max_degree = 0;
    // Corners moved where joined sides' end points differ (JoinReport::corner_moves, the same
    // for every batch of a scene): corner_move_count pairs of Euclidean points (from, to),
    // sorted by `from` (point_order). A vertex at a corner of a patch (a sub-patch's only where
    // it is its patch's) at a `from` point takes its `to`; so may a joined curve's end point
    // differ from its side's.
    const double* corner_moves = nullptr;
    long corner_move_count = 0;
};

struct TessResult {
    Vec3Array vertices, normals;  // V x 3 each (TessOptions::float64 says which precision)
    std::vector<float> uv;        // V x 2 (tensor (u, v); triangles (s, t)) of the patch
    std::vector<std::int32_t> triangles;       // T x 3, counter-clockwise about S_u x S_v
    std::vector<std::int32_t> patch;           // T: the patch's index in the batch
    // Per patch: levels of the edges (tensor: v=0, u=1, v=1, u=0; triangles: w=0, u=0, v=0, -1)
    // and of the interior (u, v; triangles: N, N); 0 everywhere for a culled patch. With split:
    // an edge's level is its segments (the sum over the sub-patch sides along it, culled ones
    // 0), the interior's the finest sub-patch grid's (the largest over the sub-patches).
    std::vector<std::int32_t> edge_levels, interior_levels;  // P x 4, P x 2
    // Per patch: the least level of a uniform grid (tessellate's level= mode) that the same
    // bounds keep within the tolerance; 0 for a culled patch or where none up to max_level does.
    // With split: split times the largest over the sub-patches not culled (a grid of that level
    // holds a certified grid in each of them; not always the least), 0 where one of them has
    // none or where that is above 4096 (the uniform mode's limit).
    std::vector<std::int32_t> uniform_levels;  // P
    long culled_frustum = 0, culled_backface = 0;  // patches (with split: every sub-patch culled; back-facing when all were)
    long near_clamped = 0;  // patches whose control hull reaches the near plane (depth clamped)
    long capped = 0;        // patches where some level hit max_level
    long unbounded = 0;     // patches with a net the bounds cannot take (the fallback level)
    long strips_uncertified = 0;  // patches with a strip its bound does not certify at the least width
    int max_level_used = 0;  // the finest grid's level (with split: of a sub-patch)
    long kept = 0;           // patches not culled (with split: sub-patches)
    long back_faces_dropped = 0;  // triangles dropped as facing away within the patches kept (cull_backface)
};

// Throws EvaluationError for bad patches (as evaluate does) and std::invalid_argument for bad
// options.
TessResult tessellate_adaptive(const TessBatch& batch, const TessView& view, const TessOptions& options);

}  // namespace bezcore
