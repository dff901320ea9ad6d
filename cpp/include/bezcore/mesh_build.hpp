// Mesh pieces the C++ core builds: triangulated polyhedra and mesh files.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace bezcore {

// Fan-triangulates each face of a polyhedron (faces are assumed convex, as in BezierView) and
// gives every face its own vertices carrying the face's Newell normal (flat shading).
struct FlatMesh {
    std::vector<float> vertices, normals;  // V x 3
    std::vector<std::int32_t> triangles;   // T x 3
    std::vector<std::int32_t> face_of_triangle;
};
FlatMesh triangulate_polyhedron(const double* vertices, long nverts, const std::int32_t* offsets,
                                long nfaces, const std::int32_t* indices);

struct MeshView {
    const float* vertices = nullptr;
    const double* vertices64 = nullptr;  // instead of `vertices`: written as doubles (.obj: 17 digits)
    const float* normals = nullptr;  // optional
    const double* normals64 = nullptr;  // instead of `normals`: written as doubles (with vertices64)
    long nverts = 0;
    const std::int32_t* triangles = nullptr;
    long ntris = 0;
    const std::int32_t* patch_ids = nullptr;  // optional, per triangle
    const float* uv = nullptr;                // optional, V x 2: patch parameters
    // optional (all or none), V each: per-vertex curvature, PLY only (OBJ has no vertex scalars)
    const float* gaussian = nullptr;
    const float* mean = nullptr;
    const float* k1 = nullptr;
    const float* k2 = nullptr;
    const std::uint8_t* degenerate = nullptr;  // 1 where curvature is undefined
};
// .obj (text, "v", "vt", "vn", "f i/i/i") or .ply (binary little-endian, with normals, uv as
// vertex properties u, v, curvature as float gaussian, mean, k1, k2 and uchar degenerate, and
// patch ids). Curvature with an .obj path throws std::invalid_argument.
// Throws FileError (errno and path) when the file cannot be opened or written.
void save_mesh(const std::string& path, const MeshView& mesh);

}  // namespace bezcore
