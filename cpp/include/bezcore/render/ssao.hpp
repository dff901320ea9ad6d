// Screen-space ambient occlusion: a normal-oriented hemisphere of samples around each pixel's
// view-space position, tested against the G-buffer depth, then a depth-aware separable blur.
#pragma once
#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

void compute_ssao(const RenderJob& job, int threads, RenderResult& out);
void blur_ssao(const RenderJob& job, int threads, RenderResult& out);

}  // namespace bezcore::render
