// Composite: lighting x AO, sRGB encoding, background colour, into 8-bit RGB.
#pragma once
#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

void composite(const RenderJob& job, int threads, RenderResult& out);

}  // namespace bezcore::render
