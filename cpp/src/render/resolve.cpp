// Supersampled images averaged down (bezcore/render/resolve.hpp). Colour is averaged as light,
// not as codes: its codes are sRGB, and a mean of them darkens every edge between light and dark.
#include "bezcore/render/resolve.hpp"

#include "bezcore/cpu_features.hpp"
#include "bezcore/render/srgb_codes.hpp"

namespace bezcore::render {

void resolve_samples(const std::uint8_t* samples, int width, int height, int factor, bool as_light,
                     std::uint8_t* pixels, int threads) {
    const SrgbCodes& codes = srgb_codes();
    const std::int64_t row = 3 * static_cast<std::int64_t>(width) * factor;  // codes per sample row
    const int count = factor * factor;
    threads = usable_threads(threads);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads) if (threads > 1)
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            for (int j = 0; j < 3; ++j) {
                double light = 0;
                int code_sum = 0;
                for (int sy = 0; sy < factor; ++sy) {
                    const std::uint8_t* s = samples + (static_cast<std::int64_t>(y) * factor + sy) * row +
                                            3 * static_cast<std::int64_t>(x) * factor + j;
                    for (int sx = 0; sx < factor; ++sx) {
                        light += codes.linear(s[3 * sx]);
                        code_sum += s[3 * sx];
                    }
                }
                pixels[(static_cast<std::int64_t>(y) * width + x) * 3 + j] =
                    as_light ? codes.code(light / count) : static_cast<std::uint8_t>((code_sum + count / 2) / count);
            }
}

}  // namespace bezcore::render
