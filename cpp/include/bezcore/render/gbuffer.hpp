// The G-buffer pass's resolve: visibility (triangle + weights) into view-space position and
// normal, albedo, patch id, patch parameters (u, v) and material per pixel.
#pragma once
#include "bezcore/render/render_job.hpp"
#include "bezcore/render/visibility.hpp"

namespace bezcore::render {

void resolve_gbuffer(const RenderJob& job, const VisibilityBuffer& vis, int threads, RenderResult& out);

}  // namespace bezcore::render
