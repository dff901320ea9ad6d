/* raster.h -- the rasterizer's edge functions, shared by the C++ core and the OpenCL kernels.
 *
 * Written in the common subset of C++17 and OpenCL C. Screen positions are fixed point with
 * BZ_SUBPIXEL_BITS fractional bits; edge functions are exact 64-bit integers, so a pixel on an
 * edge shared by two triangles is decided the same way from both sides, and the top-left rule
 * gives it to exactly one of them.
 *
 * Coordinates: pixels, x to the right, y down, pixel (x, y) sampled at its centre (x+1/2, y+1/2).
 * Callers keep |coordinate| <= 2^19 pixels (a guard band), so |E| < 2^58: no overflow.
 */
#ifndef BZ_RASTER_H
#define BZ_RASTER_H

#ifdef __OPENCL_VERSION__
#define BZ_RFN static inline
typedef long bz_i64;
#else
#include <cstdint>
#define BZ_RFN inline
typedef std::int64_t bz_i64;
#endif

#define BZ_SUBPIXEL_BITS 8
#define BZ_SUBPIXEL_ONE ((bz_i64)1 << BZ_SUBPIXEL_BITS)
#define BZ_SUBPIXEL_HALF ((bz_i64)1 << (BZ_SUBPIXEL_BITS - 1))

/* E(p) = a*px + b*py + c: >= 0 inside, for a triangle of positive area2 (see bz_area2). */
typedef struct {
    int a, b; /* -dy and dx: below 2^28 in magnitude in the guard band, so 32 bits (smaller records) */
    bz_i64 c;
} bz_edge;

/* Nearest fixed-point value of a pixel coordinate (round half away from zero). */
BZ_RFN bz_i64 bz_to_fixed(double v) {
    double s = v * (double)BZ_SUBPIXEL_ONE;
    return (bz_i64)(s < 0.0 ? s - 0.5 : s + 0.5);
}

/* Twice the signed area of (v0, v1, v2) in pixel coordinates (y down): positive when the
 * triangle runs clockwise as seen on screen (counter-clockwise in a y-up view is negative). */
BZ_RFN bz_i64 bz_area2(bz_i64 x0, bz_i64 y0, bz_i64 x1, bz_i64 y1, bz_i64 x2, bz_i64 y2) {
    return (x1 - x0) * (y2 - y0) - (y1 - y0) * (x2 - x0);
}

/* Top-left rule for an edge a -> b of a positive-area triangle: the inside's direction from the
 * edge is (-(dy), dx). A top edge is horizontal with the inside below (dx > 0); a left edge has
 * the inside to its right (dy < 0). Pixels exactly on such an edge are covered, on others not. */
BZ_RFN int bz_is_top_left(bz_i64 dx, bz_i64 dy) { return dy < 0 || (dy == 0 && dx > 0); }

/* The edge function of a -> b with the fill-rule bias folded into c, so "covered" is E >= 0. */
BZ_RFN bz_edge bz_edge_setup(bz_i64 ax, bz_i64 ay, bz_i64 bx, bz_i64 by) {
    bz_edge e;
    bz_i64 dx = bx - ax, dy = by - ay;
    e.a = (int)-dy;
    e.b = (int)dx;
    e.c = dy * ax - dx * ay - (bz_is_top_left(dx, dy) ? 0 : 1);
    return e;
}

/* E at the centre of pixel (x, y). */
BZ_RFN bz_i64 bz_edge_at_pixel(bz_edge e, int x, int y) {
    bz_i64 px = (bz_i64)x * BZ_SUBPIXEL_ONE + BZ_SUBPIXEL_HALF;
    bz_i64 py = (bz_i64)y * BZ_SUBPIXEL_ONE + BZ_SUBPIXEL_HALF;
    return (bz_i64)e.a * px + (bz_i64)e.b * py + e.c;
}

/* Change of E from one pixel to the next along x and along y. */
BZ_RFN bz_i64 bz_edge_step_x(bz_edge e) { return (bz_i64)e.a * BZ_SUBPIXEL_ONE; }
BZ_RFN bz_i64 bz_edge_step_y(bz_edge e) { return (bz_i64)e.b * BZ_SUBPIXEL_ONE; }

/* Pixel range whose centres lie in [lo, hi] (fixed point): bounding boxes. The shifts floor
 * (arithmetic shift of two's complement), so ceil(t) is -floor(-t). */
BZ_RFN int bz_first_pixel(bz_i64 lo) { return (int)(-((BZ_SUBPIXEL_HALF - lo) >> BZ_SUBPIXEL_BITS)); }
BZ_RFN int bz_last_pixel(bz_i64 hi) { return (int)((hi - BZ_SUBPIXEL_HALF) >> BZ_SUBPIXEL_BITS); }

#endif
