// Supersampled images averaged down (bezcore/render/resolve.hpp). Colour is averaged as light,
// not as codes: its codes are sRGB, and a mean of them darkens every edge between light and dark.
#include "bezcore/render/resolve.hpp"

#include "bezcore/cpu_features.hpp"
#include "bezcore/render/srgb_codes.hpp"

namespace bezcore::render {

void resolve_samples(const std::uint8_t* samples, int width, int height, int factor, bool as_light,
                     std::uint8_t* pixels, int threads, const std::uint8_t* covered, std::uint8_t* alpha) {
    const SrgbCodes& codes = srgb_codes();
    const std::int64_t sample_width = static_cast<std::int64_t>(width) * factor;
    const int n = factor * factor;
    threads = usable_threads(threads);
#pragma omp parallel for schedule(dynamic, 16) num_threads(threads) if (threads > 1)
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const std::int64_t first = static_cast<std::int64_t>(y) * factor * sample_width +
                                       static_cast<std::int64_t>(x) * factor;  // the block's first sample
            int taken = n;  // the samples averaged: the covered ones where a mask says, if any
            if (covered) {
                taken = 0;
                for (int sy = 0; sy < factor; ++sy)
                    for (int sx = 0; sx < factor; ++sx) taken += covered[first + sy * sample_width + sx] != 0;
                alpha[static_cast<std::int64_t>(y) * width + x] = static_cast<std::uint8_t>((510 * taken + n) / (2 * n));
            }
            const bool all = taken == 0 || taken == n;
            const int count = all ? n : taken;
            for (int j = 0; j < 3; ++j) {
                double light = 0;
                int code_sum = 0;
                for (int sy = 0; sy < factor; ++sy)
                    for (int sx = 0; sx < factor; ++sx) {
                        const std::int64_t s = first + sy * sample_width + sx;
                        if (!all && !covered[s]) continue;
                        if (as_light)
                            light += codes.linear(samples[3 * s + j]);
                        else
                            code_sum += samples[3 * s + j];
                    }
                pixels[(static_cast<std::int64_t>(y) * width + x) * 3 + j] =
                    as_light ? codes.code(light / count) : static_cast<std::uint8_t>((code_sum + count / 2) / count);
            }
        }
}

}  // namespace bezcore::render
