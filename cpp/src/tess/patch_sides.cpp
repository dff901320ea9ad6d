// Which control points lie on each side of a patch (patch_sides.hpp).
#include "patch_sides.hpp"

#include "bezcore/bezier_math.hpp"

namespace bezcore::tess {

std::vector<int> side_indices(const TessBatch& b, int side) {
    std::vector<int> idx;
    if (b.triangular) {
        const int d = b.degu;
        for (int k = 0; k <= d; ++k) {
            if (side == 0) idx.push_back(f64::tri_index(k, 0, d));
            else if (side == 1) idx.push_back(f64::tri_index(d - k, k, d));
            else idx.push_back(f64::tri_index(0, k, d));
        }
        return idx;
    }
    const int m = b.degu, n = b.degv;
    if (side == 0 || side == 2)
        for (int a = 0; a <= m; ++a) idx.push_back(a * (n + 1) + (side == 0 ? 0 : n));
    else
        for (int c = 0; c <= n; ++c) idx.push_back((side == 3 ? 0 : m) * (n + 1) + c);
    return idx;
}

}  // namespace bezcore::tess
