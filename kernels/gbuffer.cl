/* gbuffer.cl -- the G-buffer pass on OpenCL: the twin of cpp/src/render/{triangle_setup,
 * visibility,gbuffer}.cpp, with all math from raster.h and raster_setup.h (shared with the C++
 * core), so coverage, depth and every buffer are the CPU's bits. Needs fp64 and 64-bit atomics.
 *
 * Kernels, in order (python/bezcore/backends/opencl_render.py):
 *   setup_count   per source triangle: how many screen triangles it becomes (clip, map, orient)
 *   setup_write   the same again, written at the exclusive prefix sum of the counts: the screen
 *                 triangles in the CPU's order (source order, then fan order)
 *   raster        per screen triangle and band of its rows (every `bands`-th row), every covered
 *                 pixel: the depth test as a 64-bit atomic max of (ordered depth bits,
 *                 ~triangle index), i.e. the nearer triangle, and on a tie the earlier one --
 *                 the CPU's rule, whatever the schedule
 *   view_vertices per mesh vertex: its view-space position and normal (for resolve)
 *   resolve       per pixel: the winner's perspective-correct weights, view-space position,
 *                 normal, depth, albedo, patch id, (u, v) (NaN on the background)
 *   sizeof_tri    the size of bz_screen_triangle on this device (for the buffer)
 *   raster_depth, decode_depth   the shadow maps' depth-only pass (after setup_* with the
 *                 light's clip matrix)
 */
#pragma OPENCL FP_CONTRACT OFF
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#pragma OPENCL EXTENSION cl_khr_int64_base_atomics : enable
#pragma OPENCL EXTENSION cl_khr_int64_extended_atomics : enable

#include "raster_setup.h"

#define MATERIAL_FLOATS 5 /* albedo r, g, b, specular, shininess (render_job.hpp) */

__kernel void sizeof_tri(__global int* out) { out[0] = (int)sizeof(bz_screen_triangle); }

/* Clip-space vertices of source triangle t under the row-major matrix m. */
void clip_vertices(__global const float* verts, __global const int* tris, int t, const double* m, double* p) {
    for (int k = 0; k < 3; ++k) {
        const long v = tris[3 * t + k];
        bz_mat4_apply(m, (double)verts[3 * v], (double)verts[3 * v + 1], (double)verts[3 * v + 2], p + 4 * k);
    }
}

void load_matrix(__global const double* g, double* m) {
    for (int i = 0; i < 16; ++i) m[i] = g[i];
}

/* Source triangle t's screen triangles under mvp (bz_setup_triangle): their count, in out. */
int setup_of(__global const float* verts, __global const int* tris, int t, __global const double* mvp, int width,
             int height, int cull_back, bz_screen_triangle* out) {
    double m[16], p[12];
    load_matrix(mvp, m);
    clip_vertices(verts, tris, t, m, p);
    return bz_setup_triangle(p, p + 4, p + 8, t, width, height, cull_back, out);
}

__kernel void setup_count(__global const float* verts, __global const int* tris, const int ntris,
                          __global const double* mvp, const int width, const int height, const int cull_back,
                          __global int* counts) {
    const int t = get_global_id(0);
    if (t >= ntris) return;
    bz_screen_triangle out[BZ_SETUP_TRIS];
    counts[t] = setup_of(verts, tris, t, mvp, width, height, cull_back, out);
}

__kernel void setup_write(__global const float* verts, __global const int* tris, const int ntris,
                          __global const double* mvp, const int width, const int height, const int cull_back,
                          __global const int* offsets, __global bz_screen_triangle* screen) {
    const int t = get_global_id(0);
    if (t >= ntris) return;
    bz_screen_triangle out[BZ_SETUP_TRIS];
    const int n = setup_of(verts, tris, t, mvp, width, height, cull_back, out);
    for (int i = 0; i < n; ++i) screen[offsets[t] + i] = out[i];
}

/* Depth bits ordered as unsigned integers (IEEE order), with -0 as +0 (equal depths tie). */
uint depth_bits(float z) {
    const uint u = as_uint(z + 0.0f);
    return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

/* Whether pixel (x, y) is covered by t with a depth above the cleared -inf (the CPU's test, NaN
 * included): then its depth in *z. */
bool covered_depth(const bz_screen_triangle* t, int x, int y, float* z) {
    const bz_i64 e0 = bz_edge_at_pixel(t->edge[0], x, y), e1 = bz_edge_at_pixel(t->edge[1], x, y),
                 e2 = bz_edge_at_pixel(t->edge[2], x, y);
    if ((e0 | e1 | e2) < 0) return false;
    *z = bz_pixel_depth(t, e0, e1, e2);
    return *z > -INFINITY;
}

/* Work-item (i, b) of the raster kernels: screen triangle i's rows y0 + b, y0 + b + bands, ...
 * (a large triangle is shared by `bands` work-items instead of walked by one; the atomic depth
 * test makes the result independent of which item writes first). Returns false when this item
 * has no row of its triangle. */
bool raster_item(__global const bz_screen_triangle* screen, const int nscreen, int* i, int* b) {
    *i = get_global_id(0);
    *b = get_global_id(1);
    return *i < nscreen && screen[*i].y0 + *b <= screen[*i].y1;
}

__kernel void raster(__global const bz_screen_triangle* screen, const int nscreen, const int width, const int bands,
                     __global ulong* keys) {
    int i, b;
    if (!raster_item(screen, nscreen, &i, &b)) return;
    const bz_screen_triangle t = screen[i];
    const ulong order = (ulong)(0xFFFFFFFFu - (uint)i);
    for (int y = t.y0 + b; y <= t.y1; y += bands)
        for (int x = t.x0; x <= t.x1; ++x) {
            float z;
            if (covered_depth(&t, x, y, &z)) atom_max(&keys[(long)y * width + x], ((ulong)depth_bits(z) << 32) | order);
        }
}

/* View-space positions and normals of the mesh vertices, once per vertex (the CPU's resolve does
 * the same), for the resolve. */
__kernel void view_vertices(__global const float* verts, __global const float* norms, const int nverts,
                            __global const double* view, __global double* vpos, __global double* vnrm) {
    const int v = get_global_id(0);
    if (v >= nverts) return;
    double m[16], q[4], d[3];
    load_matrix(view, m);
    bz_mat4_apply(m, (double)verts[3 * (long)v], (double)verts[3 * (long)v + 1], (double)verts[3 * (long)v + 2], q);
    bz_mat4_apply_dir(m, (double)norms[3 * (long)v], (double)norms[3 * (long)v + 1], (double)norms[3 * (long)v + 2], d);
    for (int j = 0; j < 3; ++j) {
        vpos[3 * (long)v + j] = q[j];
        vnrm[3 * (long)v + j] = d[j];
    }
}

__kernel void resolve(__global const ulong* keys, __global const bz_screen_triangle* screen,
                      __global const double* vpos, __global const double* vnrm, __global const int* tris,
                      __global const float* uvs, __global const int* tri_material, __global const int* tri_patch,
                      __global const float* materials, const int width,
                      const int height, __global float* depth, __global float* position, __global float* normal,
                      __global float* albedo, __global int* patch_id, __global float* uv, __global int* material) {
    const int x = get_global_id(0), y = get_global_id(1);
    if (x >= width || y >= height) return;
    const long p = (long)y * width + x;
    const ulong key = keys[p];
    if (key == 0) { /* background, as the CPU clears it */
        depth[p] = INFINITY;
        for (int j = 0; j < 3; ++j) position[3 * p + j] = normal[3 * p + j] = albedo[3 * p + j] = 0.0f;
        patch_id[p] = -1;
        uv[2 * p] = uv[2 * p + 1] = NAN;
        material[p] = -1;
        return;
    }
    const bz_screen_triangle t = screen[0xFFFFFFFFu - (uint)(key & 0xFFFFFFFFul)];
    float b1, b2;
    bz_pixel_bary(&t, bz_edge_at_pixel(t.edge[0], x, y), bz_edge_at_pixel(t.edge[1], x, y),
                  bz_edge_at_pixel(t.edge[2], x, y), &b1, &b2);
    double V[9], Nv[9];
    for (int k = 0; k < 3; ++k) {
        const long v = tris[3 * t.tri + k];
        for (int j = 0; j < 3; ++j) {
            V[3 * k + j] = vpos[3 * v + j];
            Nv[3 * k + j] = vnrm[3 * v + j];
        }
    }
    float P[3], N[3], d;
    bz_gbuffer_point(V, Nv, b1, b2, t.back, P, N, &d);
    for (int j = 0; j < 3; ++j) {
        position[3 * p + j] = P[j];
        normal[3 * p + j] = N[j];
    }
    depth[p] = d;
    const int mat = tri_material[t.tri];
    material[p] = mat;
    patch_id[p] = tri_patch[t.tri];
    for (int j = 0; j < 3; ++j) albedo[3 * p + j] = materials[MATERIAL_FLOATS * mat + j];
    for (int j = 0; j < 2; ++j) {
        float c[3];
        for (int k = 0; k < 3; ++k) c[k] = uvs[2 * (long)tris[3 * t.tri + k] + j];
        uv[2 * p + j] = bz_gbuffer_param(c, b1, b2);
    }
}

/* ---------------------------------------------------------------------------------------------
 * Shadow maps: the same setup (light clip matrix, no culling), depth only. The depth test keeps
 * the largest depth per texel (a 32-bit atomic max of the ordered bits); cleared to -inf. */
__kernel void raster_depth(__global const bz_screen_triangle* screen, const int nscreen, const int width,
                           const int bands, __global uint* map) {
    int i, b;
    if (!raster_item(screen, nscreen, &i, &b)) return;
    const bz_screen_triangle t = screen[i];
    for (int y = t.y0 + b; y <= t.y1; y += bands)
        for (int x = t.x0; x <= t.x1; ++x) {
            float z;
            if (covered_depth(&t, x, y, &z)) atomic_max(&map[(long)y * width + x], depth_bits(z));
        }
}

/* Ordered bits back to depths, in place. */
__kernel void decode_depth(__global uint* map, const int n) {
    const int i = get_global_id(0);
    if (i >= n) return;
    const uint k = map[i];
    map[i] = (k & 0x80000000u) ? (k ^ 0x80000000u) : ~k;
}
