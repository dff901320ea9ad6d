// One frame: shadow maps, G-buffer, lighting, SSAO, blur, composite, each timed (steady clock).
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

// Throws std::invalid_argument on bad sizes or indices (checked before any allocation).
RenderResult render_frame(const RenderJob& job);

// Fill-rule probe: how many triangles cover each pixel ((T,3,2) pixel coordinates).
std::vector<std::int32_t> raster_coverage(const double* xy, std::size_t ntriangles, int width, int height, int threads);

}  // namespace bezcore::render
