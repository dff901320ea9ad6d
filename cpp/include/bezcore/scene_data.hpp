// Backend-free scene data as the loaders produce it: patches bucketed by (kind, degree) in
// structure-of-arrays form, polyhedra, and groups. Plain data; nothing here computes.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace bezcore {

// BezierView's kind codes.
enum class PatchKind : int {
    Polyhedron = 1,
    Triangle = 3,
    Tensor = 4,         // tensor-product, equal degree in u and v
    TensorGeneral = 5,  // tensor-product, degrees (degu, degv)
    Rational = 8,       // rational tensor-product, homogeneous points (x*w, y*w, z*w, w)
    PNTriangle = 9,     // triangle + triangular normal patch
    PNQuad = 10,        // tensor-product + tensor-product normal patch
};

bool is_triangular(PatchKind kind);

struct Group {
    std::string name;
    int color = 0;         // BezierView colour index, as written in the file
    int subdivision = -1;  // the "#N" hint, -1 when absent
    long line = 0;         // where the group was declared
};

// All patches of one (kind, degree). Points are float64, row-major per patch:
// tensor: (degu+1) rows x (degv+1) columns x dim; triangles: BezierView order x dim.
struct PatchBucket {
    PatchKind kind = PatchKind::Tensor;
    int degu = 0, degv = 0;    // triangles: degu = degv = total degree
    int ndegu = 0, ndegv = 0;  // PN kinds: degree of the normal patch
    int dim = 3;               // 4 for rational (homogeneous)
    std::vector<double> points;
    std::vector<double> normals;          // PN kinds only, dim 3
    std::vector<std::int32_t> patch_index;  // ordinal of each patch in the file
    std::vector<std::int32_t> group;        // index into SceneData::groups, -1 for none
    long count() const { return static_cast<long>(patch_index.size()); }
    long points_per_patch() const;
    long normals_per_patch() const;
};

struct Polyhedron {
    std::vector<double> vertices;            // V x 3
    std::vector<std::int32_t> face_offsets;  // F + 1 offsets into face_indices
    std::vector<std::int32_t> face_indices;
    std::int32_t patch_index = 0;
    std::int32_t group = -1;
};

struct SceneData {
    std::string source;
    std::vector<Group> groups;
    std::vector<PatchBucket> buckets;
    std::vector<Polyhedron> polyhedra;
    long patch_count = 0;  // surface patches + polyhedra, in file order
};

}  // namespace bezcore
