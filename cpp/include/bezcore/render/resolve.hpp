// Supersampling's resolve: an image rendered at `factor` times the size each way, averaged
// down to one pixel per factor x factor block: as light (sRGB codes decoded, averaged, encoded)
// for images of colour, or as the codes themselves for images of data whose codes are linear
// in the value they show (a visibility, a depth, a normal's components).
#pragma once
#include <cstdint>

namespace bezcore::render {

// samples: (factor * height, factor * width, 3) codes, rows top first; pixels: (height, width,
// 3). as_light: each pixel is the sRGB code of the mean linear light of its block, summed in a
// fixed order (the same bits for any thread count); otherwise the mean code, rounded half up
// (exact integers). Either way a block of one code gives that code.
//
// With a `covered` mask (one byte a sample, nonzero on the surface) the mean is of the covered
// samples only (all of them where none is), and `alpha` (height, width) gets each pixel's
// covered share as a code, round(255 k / factor^2): a transparent image's colour and opacity.
void resolve_samples(const std::uint8_t* samples, int width, int height, int factor, bool as_light,
                     std::uint8_t* pixels, int threads, const std::uint8_t* covered = nullptr,
                     std::uint8_t* alpha = nullptr);

}  // namespace bezcore::render
