#include <glm/glm.hpp>

#include "bezcore/mesh_build.hpp"

namespace bezcore {

FlatMesh triangulate_polyhedron(const double* vertices, long nverts, const std::int32_t* offsets,
                                long nfaces, const std::int32_t* indices) {
    (void)nverts;  // indices were range-checked by the loader
    FlatMesh m;
    auto vertex = [&](std::int32_t i) {
        return glm::dvec3(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2]);
    };
    for (long f = 0; f < nfaces; ++f) {
        const std::int32_t b = offsets[f], e = offsets[f + 1];
        // Newell's method: robust for any planar (or nearly planar) polygon.
        glm::dvec3 n(0.0);
        for (std::int32_t k = b; k < e; ++k) {
            glm::dvec3 p = vertex(indices[k]), q = vertex(indices[k + 1 < e ? k + 1 : b]);
            n += glm::dvec3((p.y - q.y) * (p.z + q.z), (p.z - q.z) * (p.x + q.x), (p.x - q.x) * (p.y + q.y));
        }
        double len = glm::length(n);
        n = len > 0 ? n / len : glm::dvec3(0, 0, 1);
        const std::int32_t first = static_cast<std::int32_t>(m.vertices.size() / 3);
        for (std::int32_t k = b; k < e; ++k) {
            glm::dvec3 p = vertex(indices[k]);
            for (int c = 0; c < 3; ++c) {
                m.vertices.push_back(static_cast<float>(p[c]));
                m.normals.push_back(static_cast<float>(n[c]));
            }
        }
        for (std::int32_t k = 1; k + 1 < e - b; ++k) {
            m.triangles.insert(m.triangles.end(), {first, first + k, first + k + 1});
            m.face_of_triangle.push_back(static_cast<std::int32_t>(f));
        }
    }
    return m;
}

}  // namespace bezcore
