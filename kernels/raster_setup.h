/* raster_setup.h -- the G-buffer pass's math, shared by the C++ core (cpp/src/render/) and the
 * OpenCL G-buffer kernels (kernels/gbuffer.cl), so both give the same bits:
 *   - 4x4 double matrices applied to points and directions;
 *   - near-plane + guard-band clipping in clip space (Sutherland-Hodgman, carrying the source
 *     triangle's barycentrics), the mapping to fixed-point pixels, orientation (back faces) and
 *     edge setup (raster.h);
 *   - per covered pixel: depth and the perspective-correct weights of the visibility pass;
 *   - the G-buffer resolve: view-space position, normal (face normal where the vertex normals
 *     cancel, turned for back faces) and the clamped (u, v).
 *
 * Common subset of C++17 and OpenCL C (OpenCL: needs fp64). All arithmetic in double, rounded
 * to float where the buffers are float, in the operation order the CPU passes always had.
 */
#ifndef BZ_RASTER_SETUP_H
#define BZ_RASTER_SETUP_H

#include "raster.h"
#ifndef __OPENCL_VERSION__
#include <math.h> /* sqrt */
#endif

/* Clip-space |x|, |y| <= BZ_GUARD_BAND * w: with images up to 16384 pixels a side, fixed-point
 * coordinates stay below 2^27 and edge functions below 2^58 (no overflow). */
#define BZ_GUARD_BAND 32.0
#define BZ_CLIP_VERTS 12 /* room of a clipped polygon (3 + one per plane is enough) */
#define BZ_SETUP_TRIS 10 /* screen triangles one source triangle can become: BZ_CLIP_VERTS - 2 */

typedef struct {
    double p[4]; /* clip space */
    double b[3]; /* barycentric weights in the source triangle */
} bz_clip_vertex;

typedef struct {
    bz_i64 x, y;
    float z, inv_w;
    float bw[3];
} bz_screen_vertex;

/* One screen triangle, ready to rasterize. Depth is z_clip / w_clip, larger is nearer
 * (reversed z), kept where z_clip <= w_clip (near plane). */
typedef struct {
    /* what the rasterizer reads for every triangle first, in the first 64 bytes */
    int x0, y0, x1, y1; /* pixel bounds, inclusive, inside the image */
    bz_edge edge[3];    /* edge[k] is opposite vertex k: E_k / area2 is vertex k's screen weight */
    /* what covered pixels read */
    bz_i64 area2;       /* > 0 after orientation */
    float z[3];         /* depth per vertex */
    float inv_w[3];     /* 1 / w_clip per vertex */
    float bary_w[3][2]; /* per vertex: its barycentric weights 1 and 2 in the source triangle, over w */
    int tri;            /* source triangle */
    int back;           /* 1: back-facing (clockwise in the y-up view) */
} bz_screen_triangle;

/* m (row-major 4x4) * (x, y, z, 1) into out[4]; the upper 3x3 times a direction into out[3]. */
BZ_RFN void bz_mat4_apply(const double* m, double x, double y, double z, double* out) {
    for (int r = 0; r < 4; ++r) out[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
}
BZ_RFN void bz_mat4_apply_dir(const double* m, double x, double y, double z, double* out) {
    for (int r = 0; r < 3; ++r) out[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z;
}

/* Plane k: >= 0 is kept. Near (z <= w), then the guard band. */
BZ_RFN double bz_plane_distance(int k, const double* p) {
    switch (k) {
        case 0: return p[3] - p[2];
        case 1: return BZ_GUARD_BAND * p[3] - p[0];
        case 2: return BZ_GUARD_BAND * p[3] + p[0];
        case 3: return BZ_GUARD_BAND * p[3] - p[1];
        default: return BZ_GUARD_BAND * p[3] + p[1];
    }
}

/* Clips the polygon in[0..n) against plane k into out; returns the new count (<= n + 1). */
BZ_RFN int bz_clip_polygon(int k, const bz_clip_vertex* in, int n, bz_clip_vertex* out) {
    int m = 0;
    for (int i = 0; i < n; ++i) {
        const bz_clip_vertex* a = &in[i];
        const bz_clip_vertex* b = &in[(i + 1) % n];
        const double da = bz_plane_distance(k, a->p), db = bz_plane_distance(k, b->p);
        if (da >= 0) out[m++] = *a;
        if ((da >= 0) != (db >= 0)) {
            const double t = da / (da - db);
            bz_clip_vertex* c = &out[m++];
            for (int j = 0; j < 4; ++j) c->p[j] = a->p[j] + t * (b->p[j] - a->p[j]);
            for (int j = 0; j < 3; ++j) c->b[j] = a->b[j] + t * (b->b[j] - a->b[j]);
        }
    }
    return m;
}

BZ_RFN bz_screen_vertex bz_to_screen(const bz_clip_vertex* c, int width, int height) {
    bz_screen_vertex s;
    const double iw = 1.0 / c->p[3];
    s.x = bz_to_fixed((c->p[0] * iw * 0.5 + 0.5) * width);
    s.y = bz_to_fixed((0.5 - c->p[1] * iw * 0.5) * height);
    s.z = (float)(c->p[2] * iw);
    s.inv_w = (float)iw;
    for (int j = 0; j < 3; ++j) s.bw[j] = (float)(c->b[j] * iw);
    return s;
}

/* Whether a set-up triangle covers any pixel centre, decided exactly where its bounds are at
 * most 2 x 2 pixels (larger ones: yes). A dense mesh far away has many triangles smaller than a
 * pixel whose bounds hold a centre they miss; dropping them at setup spares storing, binning and
 * rasterizing triangles that draw nothing, and changes no pixel. Branch-free over the (up to)
 * four centres: the edge values step exactly as the rasterizer's. */
BZ_RFN int bz_covers_a_pixel(const bz_screen_triangle* t) {
    const int wide = t->x1 > t->x0, tall = t->y1 > t->y0;
    if (t->x1 - t->x0 > 1 || t->y1 - t->y0 > 1) return 1;
    bz_i64 e[3], sx[3], sy[3];
    for (int k = 0; k < 3; ++k) {
        e[k] = bz_edge_at_pixel(t->edge[k], t->x0, t->y0);
        sx[k] = wide ? bz_edge_step_x(t->edge[k]) : 0; /* past the bounds: the same centre again */
        sy[k] = tall ? bz_edge_step_y(t->edge[k]) : 0;
    }
    const bz_i64 c00 = e[0] | e[1] | e[2];
    const bz_i64 c10 = (e[0] + sx[0]) | (e[1] + sx[1]) | (e[2] + sx[2]);
    const bz_i64 c01 = (e[0] + sy[0]) | (e[1] + sy[1]) | (e[2] + sy[2]);
    const bz_i64 c11 = (e[0] + sx[0] + sy[0]) | (e[1] + sx[1] + sy[1]) | (e[2] + sx[2] + sy[2]);
    return (c00 & c10 & c01 & c11) >= 0; /* the sign bit of the and: set only if every centre is out */
}

/* Orientation, bounds and edges of one screen triangle; 0 when it covers no pixel centre in
 * the image or has zero area. */
BZ_RFN int bz_make_triangle(const bz_screen_vertex* a, const bz_screen_vertex* b0, const bz_screen_vertex* c0,
                            int tri, int width, int height, int cull_back, bz_screen_triangle* t) {
    bz_i64 area = bz_area2(a->x, a->y, b0->x, b0->y, c0->x, c0->y);
    if (area == 0) return 0;
    /* Counter-clockwise in the y-up view (the front) is negative with y down: flip those to
     * positive area for the edge functions. */
    const int back = area > 0;
    if (back && cull_back) return 0;
    const bz_screen_vertex* v[3];
    v[0] = a;
    v[1] = back ? b0 : c0;
    v[2] = back ? c0 : b0;
    if (!back) area = -area;
    bz_i64 xmin = v[0]->x, xmax = v[0]->x, ymin = v[0]->y, ymax = v[0]->y;
    for (int k = 1; k < 3; ++k) {
        xmin = v[k]->x < xmin ? v[k]->x : xmin;
        xmax = v[k]->x > xmax ? v[k]->x : xmax;
        ymin = v[k]->y < ymin ? v[k]->y : ymin;
        ymax = v[k]->y > ymax ? v[k]->y : ymax;
    }
    const int fx = bz_first_pixel(xmin), lx = bz_last_pixel(xmax);
    const int fy = bz_first_pixel(ymin), ly = bz_last_pixel(ymax);
    t->x0 = fx > 0 ? fx : 0;
    t->x1 = lx < width - 1 ? lx : width - 1;
    t->y0 = fy > 0 ? fy : 0;
    t->y1 = ly < height - 1 ? ly : height - 1;
    if (t->x0 > t->x1 || t->y0 > t->y1) return 0;
    for (int k = 0; k < 3; ++k) {
        const bz_screen_vertex* p = v[(k + 1) % 3];
        const bz_screen_vertex* q = v[(k + 2) % 3];
        t->edge[k] = bz_edge_setup(p->x, p->y, q->x, q->y);
    }
    if (!bz_covers_a_pixel(t)) return 0; /* before the attributes: most dropped triangles end here */
    for (int k = 0; k < 3; ++k) {
        t->z[k] = v[k]->z;
        t->inv_w[k] = v[k]->inv_w;
        for (int j = 0; j < 2; ++j) t->bary_w[k][j] = v[k]->bw[j + 1]; /* weight 0 is 1 - the others */
    }
    t->area2 = area;
    t->tri = tri;
    t->back = back;
    return 1;
}

/* One source triangle (clip-space vertices p0, p1, p2) to at most BZ_SETUP_TRIS screen
 * triangles in out, in fan order; returns how many. Clips only against the planes some vertex
 * is outside of (the common case is none). */
BZ_RFN int bz_setup_triangle(const double* p0, const double* p1, const double* p2, int tri, int width, int height,
                             int cull_back, bz_screen_triangle* out) {
    bz_clip_vertex poly[2][BZ_CLIP_VERTS];
    for (int j = 0; j < 4; ++j) {
        poly[0][0].p[j] = p0[j];
        poly[0][1].p[j] = p1[j];
        poly[0][2].p[j] = p2[j];
    }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) poly[0][i].b[j] = (i == j) ? 1.0 : 0.0;
    int n = 3, cur = 0;
    for (int k = 0; k < 5 && n >= 3; ++k) {
        int all_in = 1;
        for (int i = 0; i < n; ++i) all_in = all_in && bz_plane_distance(k, poly[cur][i].p) >= 0;
        if (all_in) continue;
        n = bz_clip_polygon(k, poly[cur], n, poly[1 - cur]);
        cur = 1 - cur;
    }
    if (n < 3) return 0;
    bz_screen_vertex s[BZ_CLIP_VERTS];
    for (int i = 0; i < n; ++i) s[i] = bz_to_screen(&poly[cur][i], width, height);
    int count = 0;
    for (int i = 1; i + 1 < n; ++i)
        count += bz_make_triangle(&s[0], &s[i], &s[i + 1], tri, width, height, cull_back, &out[count]);
    return count;
}

/* 1 / area2: what the per-pixel weights below divide by (a caller may compute it once per
 * triangle and use the _inv forms: the same bits). */
/* The fast path of bz_setup_triangle, for meshes: most triangles need no clipping, and their
 * vertices are shared by about six triangles each, so each vertex is tested and mapped to the
 * screen once. bz_vertex_screen tells whether p is inside every clipping plane and, if so, gives
 * its screen vertex as bz_setup_triangle's first corner (weights (1, 0, 0)). For a triangle of
 * three inside vertices, bz_setup_unclipped gives bz_setup_triangle's result, bit for bit: that
 * path copies the three corners unclipped and maps each with bz_to_screen, whose weights are
 * (float)(1 * iw) and (float)(0 * iw). */
BZ_RFN int bz_vertex_screen(const double* p, int width, int height, bz_screen_vertex* s) {
    int inside = 1;
    for (int k = 0; k < 5; ++k) inside = inside && bz_plane_distance(k, p) >= 0;
    if (!inside) return 0; /* *s unset: such a vertex's triangles take bz_setup_triangle (and an
                            * outside vertex may map out of the fixed-point range) */
    bz_clip_vertex c;
    for (int j = 0; j < 4; ++j) c.p[j] = p[j];
    c.b[0] = 1.0;
    c.b[1] = c.b[2] = 0.0;
    *s = bz_to_screen(&c, width, height);
    return 1;
}

BZ_RFN int bz_setup_unclipped(const bz_screen_vertex* s0, const bz_screen_vertex* s1, const bz_screen_vertex* s2,
                              int tri, int width, int height, int cull_back, bz_screen_triangle* out) {
    bz_screen_vertex s[3];
    s[0] = *s0;
    s[1] = *s1;
    s[2] = *s2;
    for (int k = 0; k < 3; ++k) {
        const float one = s[k].bw[0], zero = s[k].bw[1];
        for (int j = 0; j < 3; ++j) s[k].bw[j] = j == k ? one : zero;
    }
    return bz_make_triangle(&s[0], &s[1], &s[2], tri, width, height, cull_back, out);
}

BZ_RFN double bz_inv_area(const bz_screen_triangle* t) { return 1.0 / (double)t->area2; }

/* Depth at a covered pixel with edge values e0, e1, e2; inv = bz_inv_area(t). */
BZ_RFN float bz_pixel_depth_inv(const bz_screen_triangle* t, double inv, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
    return (float)((e0 * inv) * t->z[0] + (e1 * inv) * t->z[1] + (e2 * inv) * t->z[2]);
}
BZ_RFN float bz_pixel_depth(const bz_screen_triangle* t, bz_i64 e0, bz_i64 e1, bz_i64 e2) {
    return bz_pixel_depth_inv(t, bz_inv_area(t), e0, e1, e2);
}

/* Perspective-correct weights of source vertices 1 and 2 at that pixel: the weights over w
 * interpolate linearly on screen; divide by the interpolated 1/w. inv = bz_inv_area(t). */
BZ_RFN void bz_pixel_bary_inv(const bz_screen_triangle* t, double inv, bz_i64 e0, bz_i64 e1, bz_i64 e2, float* b1,
                              float* b2) {
    double l[3];
    l[0] = e0 * inv;
    l[1] = e1 * inv;
    l[2] = e2 * inv;
    double s = 0, q1 = 0, q2 = 0;
    for (int k = 0; k < 3; ++k) {
        s += l[k] * t->inv_w[k];
        q1 += l[k] * t->bary_w[k][0];
        q2 += l[k] * t->bary_w[k][1];
    }
    *b1 = (float)(q1 / s);
    *b2 = (float)(q2 / s);
}
BZ_RFN void bz_pixel_bary(const bz_screen_triangle* t, bz_i64 e0, bz_i64 e1, bz_i64 e2, float* b1, float* b2) {
    bz_pixel_bary_inv(t, bz_inv_area(t), e0, e1, e2, b1, b2);
}

/* G-buffer point of a pixel: V, Nv the source triangle's view-space vertices and normals
 * (3 x 3 each), b1, b2 the visibility weights, back: seen from behind (two-sided: the normal
 * turns). Writes position[3], normal[3] and the depth (view distance along the axis). */
BZ_RFN void bz_gbuffer_point(const double* V, const double* Nv, float b1f, float b2f, int back, float* position,
                             float* normal, float* depth) {
    const double b1 = b1f, b2 = b2f;
    double b[3];
    b[0] = 1.0 - b1 - b2;
    b[1] = b1;
    b[2] = b2;
    double P[3] = {0, 0, 0}, N[3] = {0, 0, 0};
    for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
            P[j] += b[k] * V[3 * k + j];
            N[j] += b[k] * Nv[3 * k + j];
        }
    double len = sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
    if (!(len > 1e-12) || !(len - len == 0.0)) {
        /* No usable vertex normal: the face normal (counter-clockwise order). */
        double e1[3], e2[3];
        for (int j = 0; j < 3; ++j) {
            e1[j] = V[3 + j] - V[j];
            e2[j] = V[6 + j] - V[j];
        }
        N[0] = e1[1] * e2[2] - e1[2] * e2[1];
        N[1] = e1[2] * e2[0] - e1[0] * e2[2];
        N[2] = e1[0] * e2[1] - e1[1] * e2[0];
        len = sqrt(N[0] * N[0] + N[1] * N[1] + N[2] * N[2]);
        if (!(len > 0)) N[2] = len = 1; /* a zero-area triangle seen edge-on: face the camera */
    }
    const double sgn = back ? -1.0 : 1.0;
    for (int j = 0; j < 3; ++j) {
        position[j] = (float)P[j];
        normal[j] = (float)(sgn * N[j] / len);
    }
    *depth = (float)(-P[2]);
}

/* One (u, v) component at a pixel: the weights b (b0 = 1 - b1 - b2, as bz_gbuffer_point) on
 * the vertices' values c[3], clamped to their range (removes only rounding excursions). */
BZ_RFN float bz_gbuffer_param(const float* c, float b1f, float b2f) {
    const double b1 = b1f, b2 = b2f;
    double b[3];
    b[0] = 1.0 - b1 - b2;
    b[1] = b1;
    b[2] = b2;
    double a = 0, lo = 0, hi = 0;
    for (int k = 0; k < 3; ++k) {
        const double v = c[k];
        a += b[k] * v;
        lo = k ? (v < lo ? v : lo) : v;
        hi = k ? (hi < v ? v : hi) : v;
    }
    const double clamped = a < lo ? lo : a;
    return (float)(hi < clamped ? hi : clamped);
}

#endif
