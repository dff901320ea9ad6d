// Composite: lighting x AO, sRGB encoding, background colour, into 8-bit RGB.
#pragma once
#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

void composite(const RenderJob& job, int threads, RenderResult& out);

// Linear [0, 1] -> sRGB [0, 1] (IEC 61966-2-1).
double srgb_encode(double linear);

}  // namespace bezcore::render
