// Shadow maps: depth from a directional light (orthographic), and the biased PCF lookup.
#pragma once
#include <vector>

#include "bezcore/render/render_job.hpp"
#include "shading.h"

namespace bezcore::render {

PixelVec<float> build_shadow_map(const RenderJob& job, const ShadowSpec& spec, int threads);

// The lookup parameters of kernels/shading.h for one map: made once per light and frame.
bz_shadow_spec shadow_lookup_spec(const ShadowSpec& spec);

// Fraction of the k x k texels around view-space point p that see it lit (1: fully lit).
// `cos_nl` (normal . light) sets the slope-scaled bias.
inline float shadow_visibility(const RenderJob& job, const bz_shadow_spec& spec, const float* map, const float* p,
                               double cos_nl) {
    // kernels/shading.h, shared with the OpenCL lighting pass
    return bz_shadow_visibility(&spec, map, job.pcf, job.bias_constant, job.bias_slope, p, cos_nl);
}

}  // namespace bezcore::render
