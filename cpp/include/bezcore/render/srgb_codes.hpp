// The 8-bit sRGB codes of linear light, and back (the math: kernels/shading.h).
#pragma once
#include <cstdint>

namespace bezcore::render {

// Tables built once (srgb_codes()): the 255 linear thresholds where the code steps up (by
// bisection of bz_srgb_encode) and a 4096-bin index into them; each code's linear value.
class SrgbCodes {
public:
    SrgbCodes();
    // The code of a linear value, exactly round(255 * bz_srgb_encode(c)) (0 for NaN and
    // c <= 0, 255 from 1 up).
    std::uint8_t code(double c) const {
        if (!(c > 0)) return 0;  // also NaN
        if (c >= 1) return 255;
        int k = bin_[static_cast<int>(c * kBins)];  // thresholds <= the bin's lower end
        while (k < 255 && step_[k] <= c) ++k;       // at most two more per bin
        return static_cast<std::uint8_t>(k);
    }
    // The linear light a code stands for, bz_srgb_decode(code / 255); code() gives it back.
    double linear(std::uint8_t code) const { return linear_[code]; }

private:
    static constexpr int kBins = 4096;
    double step_[255];
    std::uint8_t bin_[kBins];
    double linear_[256];
};

const SrgbCodes& srgb_codes();

}  // namespace bezcore::render
