#include "bezcore/render/composite.hpp"

#include "bezcore/render/srgb_codes.hpp"
#include "shading.h"  // bz_background_code, shared with kernels/shading.cl

#include <algorithm>
#include <cmath>

namespace bezcore::render {

void composite(const RenderJob& job, int threads, RenderResult& out) {
    const std::int64_t n = static_cast<std::int64_t>(out.width) * out.height;
    out.rgb.resize(3 * n);  // unfilled: every byte is written below
    const bool ao = !out.ao.empty();
    const SrgbCodes& codes = srgb_codes();
    std::uint8_t bg[3];
    for (int j = 0; j < 3; ++j)
        bg[j] = static_cast<std::uint8_t>(bz_background_code(job.background[j]));
#pragma omp parallel for schedule(dynamic, 8192) num_threads(threads) if (threads > 1)
    for (std::int64_t p = 0; p < n; ++p)
        for (int j = 0; j < 3; ++j) {
            if (out.material[p] < 0)
                out.rgb[3 * p + j] = bg[j];
            else
                out.rgb[3 * p + j] = codes.code(static_cast<double>(out.lit[3 * p + j]) * (ao ? out.ao[p] : 1.0f));
        }
}

}  // namespace bezcore::render
