// Lit two-sided, which side of a triangle is its front: the rasterizer turns a pixel's normal
// to the camera by the triangle's winding on screen, which reads winding and normals as one
// convention (counter-clockwise about the normal). A triangle wound the other way about its
// own vertex normals (inward normals, a clockwise OBJ) would be lit from behind; it is drawn
// with two corners swapped instead (python/bezcore/winding.py).
#pragma once
#include <cstddef>
#include <cstdint>

namespace bezcore::render {

// Swaps corners 1 and 2 of every triangle (T, 3) whose vertex normals' sum points against its
// face normal (corners counter-clockwise; in double from the float vertices); rows whose sum
// is perpendicular to the face, or that have no area, stay. Returns how many were swapped.
// Indices must lie in 0..nvertices-1 (std::invalid_argument otherwise, before any change).
std::size_t wind_by_normals(const float* vertices, const float* normals, std::size_t nvertices,
                            std::int32_t* triangles, std::size_t ntriangles, int threads);

}  // namespace bezcore::render
