// Triangles wound against their vertex normals, swapped (bezcore/render/normal_winding.hpp).
// In C++ rather than NumPy: over a million triangles the gathers took 160-230 ms a frame.
#include "bezcore/render/normal_winding.hpp"

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bezcore/cpu_features.hpp"

namespace bezcore::render {

std::size_t wind_by_normals(const float* vertices, const float* normals, std::size_t nvertices,
                            std::int32_t* triangles, std::size_t ntriangles, int threads) {
    const std::int64_t nt = static_cast<std::int64_t>(ntriangles);
    for (std::int64_t k = 0; k < 3 * nt; ++k)
        if (triangles[k] < 0 || static_cast<std::size_t>(triangles[k]) >= nvertices)
            throw std::invalid_argument("triangle " + std::to_string(k / 3) + " indexes a missing vertex (the mesh has " +
                                        std::to_string(nvertices) + ")");
    threads = usable_threads(threads);
    std::size_t swapped = 0;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) reduction(+ : swapped)
    for (std::int64_t t = 0; t < nt; ++t) {
        std::int32_t* c = triangles + 3 * t;
        const float* p0 = vertices + 3 * c[0];
        const float* p1 = vertices + 3 * c[1];
        const float* p2 = vertices + 3 * c[2];
        double e1[3], e2[3], s[3];
        for (int j = 0; j < 3; ++j) {
            e1[j] = static_cast<double>(p1[j]) - p0[j];
            e2[j] = static_cast<double>(p2[j]) - p0[j];
            s[j] = (static_cast<double>(normals[3 * c[0] + j]) + normals[3 * c[1] + j]) + normals[3 * c[2] + j];
        }
        const double face[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                                e1[0] * e2[1] - e1[1] * e2[0]};
        if (face[0] * s[0] + face[1] * s[1] + face[2] * s[2] < 0) {
            std::swap(c[1], c[2]);
            ++swapped;
        }
    }
    return swapped;
}

}  // namespace bezcore::render
