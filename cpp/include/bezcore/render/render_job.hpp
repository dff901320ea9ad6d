// Plain data in and out of one frame: the mesh, the cameras' matrices, lights, materials and
// quality settings (RenderJob); every buffer and the per-pass timings (RenderResult).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "bezcore/render/mat4.hpp"
#include "bezcore/render/pixel_buffer.hpp"

namespace bezcore::render {

// A directional (type 0: `vec` is the unit direction towards the light) or point light (type 1:
// `vec` is its position), in view space; `color` already scaled by the intensity. Point lights
// have no distance falloff.
struct Light {
    int type = 0;
    double vec[3] = {0, 0, 1};
    double color[3] = {1, 1, 1};
    int shadow = -1;  // index into RenderJob::shadows, -1: unshadowed
};

// A shadow map: world -> light clip (reversed z), the same from view space, its size in texels.
// Orthographic (directional lights): one texel's width in world units and clip-z units per
// world unit. Perspective (point lights, a frustum around the scene): clip z = near / distance,
// and a texel is 2 tan_half distance / size wide.
struct ShadowSpec {
    int size = 2048;
    Mat4 world_to_clip;
    Mat4 view_to_clip;
    double texel_world = 0;
    double z_per_world = 0;
    bool perspective = false;
    double near = 0;
    double tan_half = 0;
};

// Material row: albedo r, g, b (linear), specular strength, shininess.
constexpr int kMaterialFloats = 5;

struct RenderJob {
    const float* vertices = nullptr;  // (V, 3) world
    const float* normals = nullptr;   // (V, 3) world, unit
    const float* uv = nullptr;        // (V, 2) patch parameters; null: (0, 0) everywhere
    std::size_t nvertices = 0;
    const std::int32_t* triangles = nullptr;  // (T, 3)
    const std::int32_t* tri_material = nullptr;  // (T,)
    const std::int32_t* tri_patch = nullptr;     // (T,)
    std::size_t ntriangles = 0;
    const float* materials = nullptr;  // (M, kMaterialFloats)
    std::size_t nmaterials = 0;

    int width = 0, height = 0;
    Mat4 view, proj;  // world -> view (camera looks down -z), view -> clip (reversed z)
    bool two_sided = true;

    std::vector<Light> lights;
    std::vector<ShadowSpec> shadows;
    double ambient[3] = {0.1, 0.1, 0.1};
    int pcf = 3;                 // k x k filter, k odd, 1..7
    double bias_constant = 1.5;  // texels
    double bias_slope = 1.0;     // times (pcf half-width + 1) texels x tan(angle to the light)

    bool ssao = true;
    int ssao_samples = 16;
    double ssao_radius = 0.1;  // world units
    double ssao_bias = 0.0;    // world units; 0: 2.5% of the radius
    bool ssao_half = true;     // sample at half resolution, fill in depth-aware
    int blur_radius = 4;       // pixels, 0: no blur

    double background[3] = {1, 1, 1};  // sRGB, 0..1
    int threads = 0;
};

// Every buffer is written in full by its pass (pixel_buffer.hpp: allocated unfilled).
struct RenderResult {
    int width = 0, height = 0;
    PixelVec<float> depth;     // view distance along the axis, +inf on the background
    PixelVec<float> position;  // view space, 3 per pixel
    PixelVec<float> normal;    // view space, facing the camera, 3 per pixel
    PixelVec<float> albedo;    // linear, 3 per pixel
    PixelVec<std::int32_t> patch_id;
    PixelVec<float> uv;        // patch parameters (u, v), perspective-correct, 2 per pixel; NaN on the background
    PixelVec<std::int32_t> material;
    PixelVec<float> ao;        // 1 unoccluded
    PixelVec<float> shadow;    // visibility of the first shadowed light: 1 lit, 0 in shadow
    PixelVec<float> lit;       // linear radiance before AO, 3 per pixel
    PixelVec<std::uint8_t> rgb;
    std::vector<PixelVec<float>> shadow_maps;
    std::vector<std::pair<std::string, double>> timings_ms;  // in pass order
    std::size_t raster_triangles = 0;  // screen triangles after clipping, G-buffer pass
    std::size_t covered_pixels = 0;
};

}  // namespace bezcore::render
