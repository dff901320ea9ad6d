// Thin lines for the stitch tests: the default lines of a tensor stitch, with a thin line added
// beside each side with probability p_thin and every width shrunk by a random power of two
// down to 2^-5, so the tests reach lines nearer their sides than the default quarter cell.
#pragma once
#include <cmath>
#include <random>

#include "../src/tess/stitch.hpp"

inline bezcore::tess::StripLines random_strip_lines(const long edges[4], long nu, long nv, std::mt19937& rng,
                                                    double p_thin) {
    std::uniform_real_distribution<double> unit(0, 1);
    bezcore::tess::StripLines lines = bezcore::tess::default_strip_lines(edges, nu, nv);
    for (int s = 0; s < 4; ++s) {
        lines.thin[s] = lines.thin[s] || unit(rng) < p_thin;
        lines.width[s] *= std::pow(2.0, -static_cast<int>(unit(rng) * 6));
    }
    return lines;
}
