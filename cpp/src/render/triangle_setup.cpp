// Near-plane and guard-band clipping (Sutherland-Hodgman in clip space), viewport mapping to
// fixed point, orientation and edge setup.
#include "bezcore/render/triangle_setup.hpp"

#include <algorithm>
#include <cmath>

#include "bezcore/cpu_features.hpp"

namespace bezcore::render {
namespace {

// A clip-space vertex carrying its barycentric weights in the source triangle.
struct ClipVertex {
    double p[4];
    double b[3];
};

// Plane k: dot(plane, p) >= 0 is kept. Near (z <= w), then the guard band.
double plane_distance(int k, const double* p) {
    switch (k) {
        case 0: return p[3] - p[2];
        case 1: return kGuardBand * p[3] - p[0];
        case 2: return kGuardBand * p[3] + p[0];
        case 3: return kGuardBand * p[3] - p[1];
        default: return kGuardBand * p[3] + p[1];
    }
}

// Clips the polygon in[0..n) against plane k into out; returns the new count (<= n + 1).
int clip_polygon(int k, const ClipVertex* in, int n, ClipVertex* out) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const ClipVertex& a = in[i];
        const ClipVertex& b = in[(i + 1) % n];
        const double da = plane_distance(k, a.p), db = plane_distance(k, b.p);
        if (da >= 0) out[m++] = a;
        if ((da >= 0) != (db >= 0)) {
            const double t = da / (da - db);
            ClipVertex& c = out[m++];
            for (int j = 0; j < 4; ++j) c.p[j] = a.p[j] + t * (b.p[j] - a.p[j]);
            for (int j = 0; j < 3; ++j) c.b[j] = a.b[j] + t * (b.b[j] - a.b[j]);
        }
    }
    return m;
}

struct ScreenVertex {
    bz_i64 x, y;
    float z, inv_w;
    float bw[3];
};

ScreenVertex to_screen(const ClipVertex& c, int width, int height) {
    ScreenVertex s;
    const double iw = 1.0 / c.p[3];
    s.x = bz_to_fixed((c.p[0] * iw * 0.5 + 0.5) * width);
    s.y = bz_to_fixed((0.5 - c.p[1] * iw * 0.5) * height);
    s.z = static_cast<float>(c.p[2] * iw);
    s.inv_w = static_cast<float>(iw);
    for (int j = 0; j < 3; ++j) s.bw[j] = static_cast<float>(c.b[j] * iw);
    return s;
}

// Orientation, bounds and edges of one screen triangle; false when it covers no pixel centre
// in the image or has zero area.
bool make_triangle(const ScreenVertex& a, const ScreenVertex& b0, const ScreenVertex& c0, int tri, int width,
                   int height, bool cull_back, ScreenTriangle& t) {
    bz_i64 area = bz_area2(a.x, a.y, b0.x, b0.y, c0.x, c0.y);
    if (area == 0) return false;
    // Counter-clockwise in the y-up view (the front) is negative with y down: flip those to
    // positive area for the edge functions.
    const bool back = area > 0;
    if (back && cull_back) return false;
    const ScreenVertex* v[3] = {&a, back ? &b0 : &c0, back ? &c0 : &b0};
    if (!back) area = -area;
    bz_i64 xmin = v[0]->x, xmax = v[0]->x, ymin = v[0]->y, ymax = v[0]->y;
    for (int k = 1; k < 3; ++k) {
        xmin = std::min(xmin, v[k]->x);
        xmax = std::max(xmax, v[k]->x);
        ymin = std::min(ymin, v[k]->y);
        ymax = std::max(ymax, v[k]->y);
    }
    t.x0 = std::max(bz_first_pixel(xmin), 0);
    t.x1 = std::min(bz_last_pixel(xmax), width - 1);
    t.y0 = std::max(bz_first_pixel(ymin), 0);
    t.y1 = std::min(bz_last_pixel(ymax), height - 1);
    if (t.x0 > t.x1 || t.y0 > t.y1) return false;
    for (int k = 0; k < 3; ++k) {
        const ScreenVertex& p = *v[(k + 1) % 3];
        const ScreenVertex& q = *v[(k + 2) % 3];
        t.edge[k] = bz_edge_setup(p.x, p.y, q.x, q.y);
        t.z[k] = v[k]->z;
        t.inv_w[k] = v[k]->inv_w;
        for (int j = 0; j < 3; ++j) t.bary_w[k][j] = v[k]->bw[j];
    }
    t.area2 = area;
    t.tri = tri;
    t.back = back;
    return true;
}

// One source triangle: clip only when some vertex is outside a plane (the common case is not).
void setup_one(const double* p0, const double* p1, const double* p2, int tri, const SetupOptions& opt,
               std::vector<ScreenTriangle>& out) {
    ClipVertex poly[2][12];
    const double* src[3] = {p0, p1, p2};
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j) poly[0][i].p[j] = src[i][j];
        for (int j = 0; j < 3; ++j) poly[0][i].b[j] = (i == j) ? 1.0 : 0.0;
    }
    int n = 3, cur = 0;
    for (int k = 0; k < 5 && n >= 3; ++k) {
        bool all_in = true;
        for (int i = 0; i < n; ++i) all_in = all_in && plane_distance(k, poly[cur][i].p) >= 0;
        if (all_in) continue;
        n = clip_polygon(k, poly[cur], n, poly[1 - cur]);
        cur = 1 - cur;
    }
    if (n < 3) return;
    ScreenVertex s[12];
    for (int i = 0; i < n; ++i) s[i] = to_screen(poly[cur][i], opt.width, opt.height);
    for (int i = 1; i + 1 < n; ++i) {
        ScreenTriangle t;
        if (make_triangle(s[0], s[i], s[i + 1], tri, opt.width, opt.height, opt.cull_back, t)) out.push_back(t);
    }
}

}  // namespace

std::vector<ScreenTriangle> setup_triangles(const float* vertices, std::size_t nvertices, const std::int32_t* triangles,
                                            std::size_t ntriangles, const Mat4& mvp, const SetupOptions& opt) {
    const int threads = opt.threads > 0 ? opt.threads : default_threads();
    std::vector<double> clip(nvertices * 4);
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
    for (std::int64_t i = 0; i < static_cast<std::int64_t>(nvertices); ++i)
        mvp.apply(vertices[3 * i], vertices[3 * i + 1], vertices[3 * i + 2], &clip[4 * i]);

    // Contiguous chunks per thread, joined in chunk order: the input order survives.
    const int nchunks = std::max(1, threads);
    std::vector<std::vector<ScreenTriangle>> parts(nchunks);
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
    std::size_t total = 0;
    for (auto& p : parts) total += p.size();
    std::vector<ScreenTriangle> out;
    out.reserve(total);
    for (auto& p : parts) out.insert(out.end(), p.begin(), p.end());
    return out;
}

std::vector<ScreenTriangle> setup_screen_triangles(const double* xy, std::size_t ntriangles, int width, int height) {
    std::vector<ScreenTriangle> out;
    SetupOptions opt;
    opt.width = width;
    opt.height = height;
    for (std::size_t t = 0; t < ntriangles; ++t) {
        ScreenVertex s[3];
        for (int k = 0; k < 3; ++k) {
            s[k].x = bz_to_fixed(xy[6 * t + 2 * k]);
            s[k].y = bz_to_fixed(xy[6 * t + 2 * k + 1]);
            s[k].z = 0.0f;
            s[k].inv_w = 1.0f;
            for (int j = 0; j < 3; ++j) s[k].bw[j] = (j == k) ? 1.0f : 0.0f;
        }
        ScreenTriangle tri;
        if (make_triangle(s[0], s[1], s[2], static_cast<int>(t), width, height, false, tri)) out.push_back(tri);
    }
    return out;
}

}  // namespace bezcore::render
