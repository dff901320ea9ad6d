// Supersampling's resolve: an image rendered at `factor` times the size each way, averaged
// down to one pixel per factor x factor block, as light (sRGB codes decoded, averaged, encoded).
#pragma once
#include <cstdint>

namespace bezcore::render {

// samples: (factor * height, factor * width, 3) sRGB codes, rows top first; pixels:
// (height, width, 3). Each pixel is the code of the mean linear light of its block, summed in
// a fixed order (the same bits for any thread count); a block of one code gives that code.
void resolve_samples(const std::uint8_t* samples, int width, int height, int factor, std::uint8_t* pixels,
                     int threads);

}  // namespace bezcore::render
