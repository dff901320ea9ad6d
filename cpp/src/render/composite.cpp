#include "bezcore/render/composite.hpp"

#include "shading.h"  // sRGB codes, shared with kernels/shading.cl

#include <algorithm>
#include <cmath>

namespace bezcore::render {

double srgb_encode(double c) { return bz_srgb_encode(c); }

// The 8-bit code of a linear value, exactly round(255 * srgb_encode(c)): the 255 linear
// thresholds where the code steps up are found once (bisection of srgb_encode), then a value's
// code is looked up from a 4096-bin table and stepped up past the thresholds in its bin.
class SrgbCodes {
public:
    SrgbCodes() {
        for (int k = 1; k < 256; ++k) step_[k - 1] = bz_srgb_step(k);
        int code = 0;
        for (int b = 0; b < kBins; ++b) {
            while (code < 255 && step_[code] <= static_cast<double>(b) / kBins) ++code;
            bin_[b] = static_cast<std::uint8_t>(code);
        }
    }
    std::uint8_t operator()(double c) const {
        if (!(c > 0)) return 0;  // also NaN
        if (c >= 1) return 255;
        int code = bin_[static_cast<int>(c * kBins)];  // thresholds <= the bin's lower end
        while (code < 255 && step_[code] <= c) ++code;  // at most two more per bin
        return static_cast<std::uint8_t>(code);
    }

private:
    static constexpr int kBins = 4096;
    double step_[255];
    std::uint8_t bin_[kBins];
};

void composite(const RenderJob& job, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(out.width) * out.height;
    out.rgb.resize(3 * n);  // unfilled: every byte is written below
    const bool ao = !out.ao.empty();
    static const SrgbCodes codes;
    std::uint8_t bg[3];
    for (int j = 0; j < 3; ++j)
        bg[j] = static_cast<std::uint8_t>(bz_background_code(job.background[j]));
#pragma omp parallel for schedule(dynamic, 8192) num_threads(threads) if (threads > 1)
    for (std::int64_t p = 0; p < n; ++p)
        for (int j = 0; j < 3; ++j) {
            if (out.material[p] < 0)
                out.rgb[3 * p + j] = bg[j];
            else
                out.rgb[3 * p + j] = codes(static_cast<double>(out.lit[3 * p + j]) * (ao ? out.ao[p] : 1.0f));
        }
}

}  // namespace bezcore::render
