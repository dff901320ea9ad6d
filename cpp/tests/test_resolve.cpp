// The resolve of supersampled images (render/resolve.hpp) and the sRGB code tables it reads,
// against the formulas of IEC 61966-2-1 evaluated here in long double.
#include <cmath>
#include <cstdint>
#include <vector>

#include "bezcore/render/resolve.hpp"
#include "bezcore/render/srgb_codes.hpp"
#include "check.hpp"

using namespace bezcore::render;

namespace {

long double decode(long double s) { return s <= 0.04045L ? s / 12.92L : std::pow((s + 0.055L) / 1.055L, 2.4L); }
long double encode(long double c) { return c <= 0.0031308L ? 12.92L * c : 1.055L * std::pow(c, 1 / 2.4L) - 0.055L; }

// A factor x factor block per pixel: pixel (x, y) of a width x height image made of `codes`.
std::vector<std::uint8_t> blocks(const std::vector<std::uint8_t>& codes, int width, int height, int factor,
                                 bool checker) {
    std::vector<std::uint8_t> s(3 * static_cast<std::size_t>(width * factor) * height * factor);
    for (int y = 0; y < height * factor; ++y)
        for (int x = 0; x < width * factor; ++x)
            for (int j = 0; j < 3; ++j) {
                const int p = (y / factor) * width + x / factor;
                const bool odd = ((x + y) & 1) != 0;
                s[3 * (static_cast<std::size_t>(y) * width * factor + x) + j] =
                    checker && odd ? 255 - codes[3 * p + j] : codes[3 * p + j];
            }
    return s;
}

}  // namespace

int main() {
    const SrgbCodes& t = srgb_codes();
    // Every code's light, and the code back from it.
    for (int k = 0; k < 256; ++k) {
        CHECK(std::fabs(t.linear(static_cast<std::uint8_t>(k)) - static_cast<double>(decode(k / 255.0L))) < 1e-15);
        CHECK(t.code(t.linear(static_cast<std::uint8_t>(k))) == k);
    }
    // Codes of linear values, against round(255 * encode(c)) away from the rounding's ties.
    int compared = 0;
    for (int i = 0; i <= 100000; ++i) {
        const long double c = i / 100000.0L;
        const long double e = 255 * encode(c);
        if (std::fabs(e - std::floor(e) - 0.5L) < 1e-9L) continue;
        CHECK(t.code(static_cast<double>(c)) == static_cast<int>(std::lround(e)));
        ++compared;
    }
    CHECK(compared > 99000);
    CHECK(t.code(-1) == 0 && t.code(NAN) == 0 && t.code(2) == 255);

    const int width = 5, height = 3;
    std::vector<std::uint8_t> codes(3 * width * height);
    for (std::size_t i = 0; i < codes.size(); ++i) codes[i] = static_cast<std::uint8_t>((i * 37 + 11) % 256);
    for (int factor = 1; factor <= 8; ++factor) {
        // Uniform blocks give their code back, either way.
        const auto s = blocks(codes, width, height, factor, false);
        for (const bool light : {true, false}) {
            std::vector<std::uint8_t> out(codes.size());
            resolve_samples(s.data(), width, height, factor, light, out.data(), 1);
            CHECK(out == codes);
        }
        // A checkerboard of k and 255 - k: the code of the mean light of its samples.
        const auto c = blocks(codes, width, height, factor, true);
        std::vector<std::uint8_t> one(codes.size()), two(codes.size()), by_code(codes.size());
        resolve_samples(c.data(), width, height, factor, true, one.data(), 1);
        resolve_samples(c.data(), width, height, factor, true, two.data(), 2);
        CHECK(one == two);  // the same bits for any thread count
        resolve_samples(c.data(), width, height, factor, false, by_code.data(), 2);
        for (std::size_t i = 0; i < codes.size(); ++i) {
            const int px = static_cast<int>(i / 3) % width, py = static_cast<int>(i / 3) / width;
            int odd = 0;  // samples of the block that hold 255 - k
            for (int y = py * factor; y < (py + 1) * factor; ++y)
                for (int x = px * factor; x < (px + 1) * factor; ++x) odd += (x + y) & 1;
            const int n = factor * factor;
            const long double mean = ((n - odd) * decode(codes[i] / 255.0L) + odd * decode((255 - codes[i]) / 255.0L)) / n;
            const long double e = 255 * encode(mean);
            if (std::fabs(e - std::floor(e) - 0.5L) >= 1e-9L) CHECK(one[i] == std::lround(e));
            // as codes: the mean code, a half rounded up
            const int sum = (n - odd) * codes[i] + odd * (255 - codes[i]);
            CHECK(by_code[i] == static_cast<int>(std::floor(static_cast<double>(sum) / n + 0.5)));
        }
    }
    // Black and white half and half: the code of half the light (188), not the mean code (128).
    const std::vector<std::uint8_t> bw = {0, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0};  // 2x2 samples
    std::uint8_t px[3];
    resolve_samples(bw.data(), 1, 1, 2, true, px, 1);
    CHECK(px[0] == 188 && px[1] == 188 && px[2] == 188);
    resolve_samples(bw.data(), 1, 1, 2, false, px, 1);  // as data: half of 255, rounded up
    CHECK(px[0] == 128 && px[1] == 128 && px[2] == 128);
    // With a mask: the covered samples' mean, and their share as alpha (1 of 4: 64 = round(63.75)).
    const std::uint8_t covered[4] = {1, 0, 0, 0}, none[4] = {0, 0, 0, 0};
    std::uint8_t alpha = 0;
    resolve_samples(bw.data(), 1, 1, 2, true, px, 1, covered, &alpha);
    CHECK(px[0] == 0 && alpha == 64);  // sample 0 is black: no white mixed in
    resolve_samples(bw.data(), 1, 1, 2, true, px, 1, none, &alpha);
    CHECK(px[0] == 188 && alpha == 0);  // none covered: the mean of all
    const std::uint8_t two[4] = {1, 1, 0, 0};  // black and white covered: their mean light, not code
    resolve_samples(bw.data(), 1, 1, 2, true, px, 1, two, &alpha);
    CHECK(px[0] == 188 && alpha == 128);
    resolve_samples(bw.data(), 1, 1, 2, false, px, 1, two, &alpha);
    CHECK(px[0] == 128 && alpha == 128);
    for (int k = 0; k <= 64; ++k) {  // alpha of k covered of 8 x 8, against round(255 k / 64)
        std::vector<std::uint8_t> s(3 * 64, 200), m(64, 0);
        for (int i = 0; i < k; ++i) m[(i * 37) % 64] = 1;
        resolve_samples(s.data(), 1, 1, 8, false, px, 1, m.data(), &alpha);
        CHECK(alpha == static_cast<int>(std::floor(255.0 * k / 64 + 0.5)) && px[0] == 200);
    }
    return bztest::finish("test_resolve");
}
