// sRGB codes (bezcore/render/srgb_codes.hpp), shared by the composite and the resolve of
// supersampled images.
#include "bezcore/render/srgb_codes.hpp"

#include "shading.h"  // bz_srgb_step / bz_srgb_decode, shared with the kernels

namespace bezcore::render {

SrgbCodes::SrgbCodes() {
    for (int k = 1; k < 256; ++k) step_[k - 1] = bz_srgb_step(k);
    int code = 0;
    for (int b = 0; b < kBins; ++b) {
        while (code < 255 && step_[code] <= static_cast<double>(b) / kBins) ++code;
        bin_[b] = static_cast<std::uint8_t>(code);
    }
    for (int k = 0; k < 256; ++k) linear_[k] = bz_srgb_decode(k / 255.0);
}

const SrgbCodes& srgb_codes() {
    static const SrgbCodes codes;  // (built on first use, thread-safe)
    return codes;
}

}  // namespace bezcore::render
