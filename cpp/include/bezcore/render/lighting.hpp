// Deferred lighting: Blinn-Phong per light (ambient, diffuse, specular, shininess), shadows.
#pragma once
#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

// Fills out.lit and out.shadow from the G-buffer in `out` and the shadow maps.
void light_pixels(const RenderJob& job, int threads, RenderResult& out);

}  // namespace bezcore::render
