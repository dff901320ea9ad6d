// Binning: each triangle's index appended to the tiles its pixel bounds overlap, in order.
#include "bezcore/render/tile_raster.hpp"

namespace bezcore::render {

TileBins bin_triangles(const ScreenTriangles& tris, int width, int height) {
    TileBins bins;
    bins.tiles_x = (width + kTileSize - 1) / kTileSize;
    bins.tiles_y = (height + kTileSize - 1) / kTileSize;
    bins.lists.resize(static_cast<std::size_t>(bins.tiles_x) * bins.tiles_y);
    for (std::size_t i = 0; i < tris.size(); ++i) {
        const ScreenTriangle& t = tris[i];
        for (int ty = t.y0 / kTileSize; ty <= t.y1 / kTileSize; ++ty)
            for (int tx = t.x0 / kTileSize; tx <= t.x1 / kTileSize; ++tx)
                bins.lists[static_cast<std::size_t>(ty) * bins.tiles_x + tx].push_back(static_cast<std::uint32_t>(i));
    }
    return bins;
}

}  // namespace bezcore::render
