// Binning: each triangle's index appended to the tiles its pixel bounds overlap, in order. A
// counting sort: the threads count their contiguous chunk's triangles per tile, the prefix sums
// give every (tile, chunk) its place, and the chunks are written in parallel; each tile's list
// comes out in triangle order whatever the thread count.
#include "bezcore/render/tile_raster.hpp"

#include <algorithm>

namespace bezcore::render {

TileBins bin_triangles(const ScreenTriangles& tris, int width, int height, int threads) {
    TileBins bins;
    bins.tiles_x = (width + kTileSize - 1) / kTileSize;
    bins.tiles_y = (height + kTileSize - 1) / kTileSize;
    const std::size_t ntiles = static_cast<std::size_t>(bins.tiles_x) * bins.tiles_y, n = tris.size();
    const int nchunks = std::max(1, std::min<int>(threads, static_cast<int>(n / 4096) + 1));
    // Pass 1 notes each triangle's tile range (8 bytes, where its record is 160) for pass 2.
    struct TileRange {
        std::uint16_t x0, y0, x1, y1;
    };
    PixelVec<TileRange> range(n);
    std::vector<std::size_t> place(static_cast<std::size_t>(nchunks) * ntiles, 0);  // [chunk][tile]
#pragma omp parallel for schedule(static, 1) num_threads(nchunks) if (nchunks > 1)
    for (int c = 0; c < nchunks; ++c) {
        std::size_t* count = &place[static_cast<std::size_t>(c) * ntiles];
        for (std::size_t i = n * c / nchunks; i < n * (c + 1) / nchunks; ++i) {
            const ScreenTriangle& t = tris[i];
            const TileRange r{static_cast<std::uint16_t>(t.x0 / kTileSize), static_cast<std::uint16_t>(t.y0 / kTileSize),
                              static_cast<std::uint16_t>(t.x1 / kTileSize), static_cast<std::uint16_t>(t.y1 / kTileSize)};
            range[i] = r;
            for (int ty = r.y0; ty <= r.y1; ++ty)
                for (int tx = r.x0; tx <= r.x1; ++tx) ++count[static_cast<std::size_t>(ty) * bins.tiles_x + tx];
        }
    }
    bins.start.assign(ntiles + 1, 0);
    std::size_t total = 0;
    for (std::size_t tile = 0; tile < ntiles; ++tile) {
        bins.start[tile] = total;
        for (int c = 0; c < nchunks; ++c) {
            const std::size_t k = place[static_cast<std::size_t>(c) * ntiles + tile];
            place[static_cast<std::size_t>(c) * ntiles + tile] = total;
            total += k;
        }
    }
    bins.start[ntiles] = total;
    bins.index.resize(total);
#pragma omp parallel for schedule(static, 1) num_threads(nchunks) if (nchunks > 1)
    for (int c = 0; c < nchunks; ++c) {
        std::size_t* next = &place[static_cast<std::size_t>(c) * ntiles];
        std::uint32_t* index = bins.index.data();
        for (std::size_t i = n * c / nchunks; i < n * (c + 1) / nchunks; ++i) {
            const TileRange r = range[i];
            for (int ty = r.y0; ty <= r.y1; ++ty)
                for (int tx = r.x0; tx <= r.x1; ++tx)
                    index[next[static_cast<std::size_t>(ty) * bins.tiles_x + tx]++] = static_cast<std::uint32_t>(i);
        }
    }
    return bins;
}

}  // namespace bezcore::render
