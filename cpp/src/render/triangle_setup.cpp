// Near-plane and guard-band clipping (Sutherland-Hodgman in clip space), viewport mapping to
// fixed point, orientation and edge setup: the math is kernels/raster_setup.h (shared with
// kernels/gbuffer.cl); here the threads and the order.
#include "bezcore/render/triangle_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "bezcore/cpu_features.hpp"

namespace bezcore::render {
namespace {

// One source triangle (kernels/raster_setup.h: clip, map, orient, set up), appended in fan order.
void setup_one(const double* p0, const double* p1, const double* p2, int tri, const SetupOptions& opt,
               ScreenTriangles& out) {
    ScreenTriangle t[BZ_SETUP_TRIS];
    const int n = bz_setup_triangle(p0, p1, p2, tri, opt.width, opt.height, opt.cull_back ? 1 : 0, t);
    out.insert(out.end(), t, t + n);
}

}  // namespace

ScreenTriangles setup_triangles(const float* vertices, std::size_t nvertices, const std::int32_t* triangles,
                                            std::size_t ntriangles, const Mat4& mvp, const SetupOptions& opt) {
    const int threads = opt.threads > 0 ? opt.threads : default_threads();
    std::vector<double> clip(nvertices * 4);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(nvertices); ++i)
        mvp.apply(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2], &clip[4 * i]);

    // Contiguous chunks per thread, joined in chunk order: the input order survives.
    const int nchunks = std::max(1, threads);
    std::vector<ScreenTriangles> parts(nchunks);
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (int c = 0; c < nchunks; ++c) {
        const std::size_t lo = ntriangles * c / nchunks, hi = ntriangles * (c + 1) / nchunks;
        parts[c].reserve(hi - lo);
        for (std::size_t t = lo; t < hi; ++t) {
            const std::int32_t* ix = triangles + 3 * t;
            bool ok = true;
            for (int k = 0; k < 3; ++k) ok = ok && ix[k] >= 0 && static_cast<std::size_t>(ix[k]) < nvertices;
            if (!ok) continue;  // checked by the caller; never read out of bounds
            setup_one(&clip[4 * ix[0]], &clip[4 * ix[1]], &clip[4 * ix[2]], static_cast<int>(t), opt, parts[c]);
        }
    }
    if (nchunks == 1) return std::move(parts[0]);
    // Joined in parallel, each chunk copied to its offset (out is allocated unfilled).
    std::vector<std::size_t> offset(nchunks + 1, 0);
    for (int c = 0; c < nchunks; ++c) offset[c + 1] = offset[c] + parts[c].size();
    ScreenTriangles out(offset[nchunks]);
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (int c = 0; c < nchunks; ++c) {
        if (!parts[c].empty()) std::memcpy(out.data() + offset[c], parts[c].data(), parts[c].size() * sizeof(ScreenTriangle));
        ScreenTriangles().swap(parts[c]);  // back to the pool now
    }
    return out;
}

ScreenTriangles setup_screen_triangles(const double* xy, std::size_t ntriangles, int width, int height) {
    ScreenTriangles out;
    SetupOptions opt;
    opt.width = width;
    opt.height = height;
    for (std::size_t t = 0; t < ntriangles; ++t) {
        bz_screen_vertex s[3];
        for (int k = 0; k < 3; ++k) {
            s[k].x = bz_to_fixed(xy[6 * t + 2 * k]);
            s[k].y = bz_to_fixed(xy[6 * t + 2 * k + 1]);
            s[k].z = 0.0f;
            s[k].inv_w = 1.0f;
            for (int j = 0; j < 3; ++j) s[k].bw[j] = (j == k) ? 1.0f : 0.0f;
        }
        ScreenTriangle tri;
        if (bz_make_triangle(&s[0], &s[1], &s[2], static_cast<int>(t), width, height, 0, &tri)) out.push_back(tri);
    }
    return out;
}

}  // namespace bezcore::render
