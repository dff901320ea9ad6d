#include "bezcore/render/shadow_map.hpp"

#include <algorithm>
#include <cmath>

#include "bezcore/render/triangle_setup.hpp"
#include "bezcore/render/visibility.hpp"
#include "shading.h"

namespace bezcore::render {

PixelVec<float> build_shadow_map(const RenderJob& job, const ShadowSpec& spec, int threads) {
    SetupOptions opt;
    opt.width = opt.height = spec.size;
    opt.cull_back = false;  // both faces cast: open surfaces and two-sided scenes
    opt.threads = threads;
    const auto tris = setup_triangles(job.vertices, job.nvertices, job.triangles, job.ntriangles, spec.world_to_clip, opt);
    VisibilityBuffer vis;
    rasterize_visibility(tris, spec.size, spec.size, true, threads, vis);
    return std::move(vis.depth);
}

bz_shadow_spec shadow_lookup_spec(const ShadowSpec& spec) {
    bz_shadow_spec s;
    for (int i = 0; i < 16; ++i) s.view_to_clip[i] = spec.view_to_clip.m[i];
    s.size = spec.size;
    s.perspective = spec.perspective ? 1 : 0;
    s.near = spec.near;
    s.tan_half = spec.tan_half;
    s.texel_world = spec.texel_world;
    s.z_per_world = spec.z_per_world;
    return s;
}

}  // namespace bezcore::render
