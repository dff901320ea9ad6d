#include "bezcore/render/render_frame.hpp"

#include <chrono>
#include <stdexcept>
#include <string>

#include "bezcore/cpu_features.hpp"
#include "bezcore/render/composite.hpp"
#include "bezcore/render/gbuffer.hpp"
#include "bezcore/render/lighting.hpp"
#include "bezcore/render/shadow_map.hpp"
#include "bezcore/render/ssao.hpp"
#include "bezcore/render/tile_raster.hpp"
#include "bezcore/render/triangle_setup.hpp"
#include "bezcore/render/visibility.hpp"

namespace bezcore::render {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

void check_job(const RenderJob& job) {
    if (job.width < 1 || job.height < 1 || job.width > kMaxImageSide || job.height > kMaxImageSide)
        throw std::invalid_argument("image size must be between 1 and " + std::to_string(kMaxImageSide) + " a side");
    for (const ShadowSpec& s : job.shadows)
        if (s.size < 1 || s.size > kMaxImageSide)
            throw std::invalid_argument("shadow map size must be between 1 and " + std::to_string(kMaxImageSide));
    if (job.pcf < 1 || job.pcf > 7 || job.pcf % 2 == 0) throw std::invalid_argument("pcf must be 1, 3, 5 or 7");
    for (std::size_t t = 0; t < 3 * job.ntriangles; ++t)
        if (job.triangles[t] < 0 || static_cast<std::size_t>(job.triangles[t]) >= job.nvertices)
            throw std::invalid_argument("triangle " + std::to_string(t / 3) + " indexes a missing vertex");
    for (std::size_t t = 0; t < job.ntriangles; ++t)
        if (job.tri_material[t] < 0 || static_cast<std::size_t>(job.tri_material[t]) >= job.nmaterials)
            throw std::invalid_argument("triangle " + std::to_string(t) + " names a missing material");
    for (const Light& l : job.lights)
        if (l.shadow >= static_cast<int>(job.shadows.size())) throw std::invalid_argument("light names a missing shadow map");
}

}  // namespace

RenderResult render_frame(const RenderJob& job) {
    check_job(job);
    const int threads = usable_threads(job.threads);
    RenderResult out;
    out.width = job.width;
    out.height = job.height;

    auto t0 = Clock::now();
    for (const ShadowSpec& s : job.shadows) out.shadow_maps.push_back(build_shadow_map(job, s, threads));
    out.timings_ms.emplace_back("shadow", ms_since(t0));

    t0 = Clock::now();
    SetupOptions opt;
    opt.width = job.width;
    opt.height = job.height;
    opt.cull_back = !job.two_sided;
    opt.threads = threads;
    {
        const Mat4 mvp = [&] {
            Mat4 r;
            for (int i = 0; i < 4; ++i)
                for (int j = 0; j < 4; ++j) {
                    double s = 0;
                    for (int k = 0; k < 4; ++k) s += job.proj.m[4 * i + k] * job.view.m[4 * k + j];
                    r.m[4 * i + j] = s;
                }
            return r;
        }();
        const auto tris = setup_triangles(job.vertices, job.nvertices, job.triangles, job.ntriangles, mvp, opt);
        out.raster_triangles = tris.size();
        VisibilityBuffer vis;
        rasterize_visibility(tris, job.width, job.height, false, threads, vis);
        resolve_gbuffer(job, vis, threads, out);
    }
    out.timings_ms.emplace_back("gbuffer", ms_since(t0));

    t0 = Clock::now();
    light_pixels(job, threads, out);
    out.timings_ms.emplace_back("lighting", ms_since(t0));

    if (job.ssao) {
        t0 = Clock::now();
        compute_ssao(job, threads, out);
        out.timings_ms.emplace_back("ssao", ms_since(t0));
        t0 = Clock::now();
        blur_ssao(job, threads, out);
        out.timings_ms.emplace_back("blur", ms_since(t0));
    }

    t0 = Clock::now();
    composite(job, threads, out);
    out.timings_ms.emplace_back("composite", ms_since(t0));
    return out;
}

std::vector<std::int32_t> raster_coverage(const double* xy, std::size_t ntriangles, int width, int height, int threads) {
    if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
        throw std::invalid_argument("image size must be between 1 and " + std::to_string(kMaxImageSide) + " a side");
    const auto tris = setup_screen_triangles(xy, ntriangles, width, height);
    std::vector<std::int32_t> count(static_cast<std::size_t>(width) * height, 0);
    threads = usable_threads(threads);
    const TileBins bins = bin_triangles(tris, width, height, threads);
    std::int32_t* c = count.data();
    auto add = [c, width](const ScreenTriangle&, int x, int y, bz_i64, bz_i64, bz_i64) {
        ++c[static_cast<std::size_t>(y) * width + x];
    };
    raster_tiles(tris, bins, width, height, threads, add);
    return count;
}

}  // namespace bezcore::render
