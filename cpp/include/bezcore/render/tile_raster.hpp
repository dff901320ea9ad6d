// Tiled rasterization: screen triangles binned into square tiles, each tile rasterized by one
// thread, triangles in submission order. A tile's pixels are written only by its owner, so the
// image is the same bit for bit whatever the thread count or schedule.
#pragma once
#include <cstdint>
#include <vector>

#include "bezcore/render/triangle_setup.hpp"

namespace bezcore::render {

constexpr int kTileSize = 64;

// Tile t's triangles: index[start[t]] .. index[start[t + 1] - 1], indices into the triangle
// array, in triangle order.
struct TileBins {
    int tiles_x = 0, tiles_y = 0;
    std::vector<std::size_t> start;
    PixelVec<std::uint32_t> index;
};

// `threads` bin in parallel; the bins are the same for any count.
TileBins bin_triangles(const ScreenTriangles& tris, int width, int height, int threads);

// Calls fn(tri, x, y, e0, e1, e2) for every covered pixel of `t` inside [rx0, rx1] x [ry0, ry1]
// (edge values e_k >= 0; e_k / area2 is vertex k's screen-space weight).
template <class Fn>
inline void raster_triangle(const ScreenTriangle& t, int rx0, int ry0, int rx1, int ry1, Fn& fn) {
    const int x0 = t.x0 > rx0 ? t.x0 : rx0, x1 = t.x1 < rx1 ? t.x1 : rx1;
    const int y0 = t.y0 > ry0 ? t.y0 : ry0, y1 = t.y1 < ry1 ? t.y1 : ry1;
    if (x0 > x1 || y0 > y1) return;
    bz_i64 row[3], sx[3], sy[3];
    for (int k = 0; k < 3; ++k) {
        row[k] = bz_edge_at_pixel(t.edge[k], x0, y0);
        sx[k] = bz_edge_step_x(t.edge[k]);
        sy[k] = bz_edge_step_y(t.edge[k]);
    }
    for (int y = y0; y <= y1; ++y) {
        bz_i64 e0 = row[0], e1 = row[1], e2 = row[2];
        for (int x = x0; x <= x1; ++x) {
            if ((e0 | e1 | e2) >= 0) fn(t, x, y, e0, e1, e2);
            e0 += sx[0];
            e1 += sx[1];
            e2 += sx[2];
        }
        row[0] += sy[0];
        row[1] += sy[1];
        row[2] += sy[2];
    }
}

// Every tile, in parallel (dynamic schedule, one owner per tile), its triangles in order.
// init(rx0, ry0, rx1, ry1) runs first on each tile's pixels (inclusive bounds) by its owner:
// the clear of the tile's buffers, so the pages are first touched by the thread that draws them.
template <class Fn, class Init>
inline void raster_tiles(const ScreenTriangles& tris, const TileBins& bins, int width, int height,
                         int threads, Fn fn, Init init) {
    const int ntiles = bins.tiles_x * bins.tiles_y;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1)
    for (int tile = 0; tile < ntiles; ++tile) {
        const int tx = tile % bins.tiles_x, ty = tile / bins.tiles_x;
        const int rx0 = tx * kTileSize, ry0 = ty * kTileSize;
        const int rx1 = (rx0 + kTileSize < width ? rx0 + kTileSize : width) - 1;
        const int ry1 = (ry0 + kTileSize < height ? ry0 + kTileSize : height) - 1;
        init(rx0, ry0, rx1, ry1);
        Fn local = fn;  // per-thread copy of the (small) functor
        for (std::size_t k = bins.start[tile]; k < bins.start[tile + 1]; ++k)
            raster_triangle(tris[bins.index[k]], rx0, ry0, rx1, ry1, local);
    }
}

template <class Fn>
inline void raster_tiles(const ScreenTriangles& tris, const TileBins& bins, int width, int height,
                         int threads, Fn fn) {
    raster_tiles(tris, bins, width, height, threads, fn, [](int, int, int, int) {});
}

}  // namespace bezcore::render
