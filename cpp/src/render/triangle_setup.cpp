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
    const int threads = usable_threads(opt.threads);
    // Per vertex, once: clip space, whether it is inside the clip volume and, if so, its screen
    // position (kernels/raster_setup.h: bz_vertex_screen), for the unclipped fast path below.
    // Unfilled and pooled: the loop writes clip and inside everywhere, screen where it is read.
    PixelVec<double> clip(nvertices * 4);
    PixelVec<bz_screen_vertex> screen(nvertices);
    PixelVec<std::uint8_t> inside(nvertices);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(nvertices); ++i) {
        mvp.apply(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2], &clip[4 * i]);
        inside[i] = static_cast<std::uint8_t>(bz_vertex_screen(&clip[4 * i], opt.width, opt.height, &screen[i]));
    }

    // Contiguous chunks per thread, in chunk order: the input order survives. The first chunk
    // writes straight into the result (sized for one screen triangle per source triangle, which
    // clipping rarely exceeds); the others into their own arrays, appended after.
    const int nchunks = std::max(1, threads);
    ScreenTriangles out;
    out.reserve(ntriangles);
    std::vector<ScreenTriangles> parts(nchunks);
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (int c = 0; c < nchunks; ++c) {
        const std::size_t lo = ntriangles * c / nchunks, hi = ntriangles * (c + 1) / nchunks;
        // A thread-local array (moved into parts at the end) for c > 0: the vector headers in
        // parts share a cache line, and push_backs into them would bounce it between the
        // threads (measured: no speed-up from the second thread).
        ScreenTriangles local;
        ScreenTriangles& part = c == 0 ? out : local;
        if (c > 0) part.reserve(hi - lo);
        for (std::size_t t = lo; t < hi; ++t) {
            const std::int32_t* ix = triangles + 3 * t;
            bool ok = true;
            for (int k = 0; k < 3; ++k) ok = ok && ix[k] >= 0 && static_cast<std::size_t>(ix[k]) < nvertices;
            if (!ok) continue;  // checked by the caller; never read out of bounds
            if (inside[ix[0]] && inside[ix[1]] && inside[ix[2]]) {  // the same bits as setup_one
                ScreenTriangle tri;
                if (bz_setup_unclipped(&screen[ix[0]], &screen[ix[1]], &screen[ix[2]], static_cast<int>(t), opt.width,
                                       opt.height, opt.cull_back ? 1 : 0, &tri))
                    part.push_back(tri);
                continue;
            }
            setup_one(&clip[4 * ix[0]], &clip[4 * ix[1]], &clip[4 * ix[2]], static_cast<int>(t), opt, part);
        }
        if (c > 0) parts[c] = std::move(local);
    }
    if (nchunks == 1) return out;
    // The other chunks appended, each copied in `threads` pieces in parallel (out grows unfilled).
    std::vector<std::size_t> offset(nchunks + 1, 0);
    offset[1] = out.size();
    for (int c = 1; c < nchunks; ++c) offset[c + 1] = offset[c] + parts[c].size();
    out.resize(offset[nchunks]);
    const int pieces = (nchunks - 1) * threads;
#pragma omp parallel for schedule(static, 1) num_threads(threads) if (threads > 1)
    for (int q = 0; q < pieces; ++q) {
        const int c = 1 + q / threads, k = q % threads;
        const std::size_t n = parts[c].size(), a = n * k / threads, b = n * (k + 1) / threads;
        if (b > a) std::memcpy(out.data() + offset[c] + a, parts[c].data() + a, (b - a) * sizeof(ScreenTriangle));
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
