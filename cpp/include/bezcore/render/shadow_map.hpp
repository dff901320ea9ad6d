// Shadow maps: depth from a directional light (orthographic), and the biased PCF lookup.
#pragma once
#include <vector>

#include "bezcore/render/render_job.hpp"

namespace bezcore::render {

std::vector<float> build_shadow_map(const RenderJob& job, const ShadowSpec& spec, int threads);

// Fraction of the k x k texels around view-space point p that see it lit (1: fully lit).
// `cos_nl` (normal . light) sets the slope-scaled bias.
float shadow_visibility(const RenderJob& job, const ShadowSpec& spec, const std::vector<float>& map, const float* p,
                        double cos_nl);

}  // namespace bezcore::render
