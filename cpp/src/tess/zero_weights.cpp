// Degree elevation of homogeneous nets with zero weights (zero_weights.hpp).
#include "zero_weights.hpp"

#include "bezcore/limits.hpp"

namespace bezcore::tess {

bool has_zero_weight(const std::vector<HomogeneousPoint>& net) {
    for (const HomogeneousPoint& q : net)
        if (q.h[3] == 0) return true;
    return false;
}

std::vector<HomogeneousPoint> elevate_u(const std::vector<HomogeneousPoint>& net, int m, int n) {
    const int cols = n + 1;
    std::vector<HomogeneousPoint> out(static_cast<std::size_t>(m + 2) * cols);
    const double d = m + 1;
    for (int i = 0; i <= m + 1; ++i)
        for (int j = 0; j < cols; ++j)
            for (int k = 0; k < 4; ++k) {
                // the weights i and m + 1 - i are exact, and a + b == b + a: reversal-symmetric
                const double before = i > 0 ? i * net[(i - 1) * cols + j].h[k] : 0.0;
                const double here = i <= m ? (m + 1 - i) * net[i * cols + j].h[k] : 0.0;
                out[i * cols + j].h[k] = (before + here) / d;
            }
    return out;
}

std::vector<HomogeneousPoint> elevate_v(const std::vector<HomogeneousPoint>& net, int m, int n) {
    // the transpose's u elevation, transposed back
    std::vector<HomogeneousPoint> t(net.size());
    for (int i = 0; i <= m; ++i)
        for (int j = 0; j <= n; ++j) t[j * (m + 1) + i] = net[i * (n + 1) + j];
    const std::vector<HomogeneousPoint> e = elevate_u(t, n, m);
    std::vector<HomogeneousPoint> out(e.size());
    for (int j = 0; j <= n + 1; ++j)
        for (int i = 0; i <= m; ++i) out[i * (n + 2) + j] = e[j * (m + 1) + i];
    return out;
}

namespace {
// Whether some zero weight lies off the first and last rows (0 < i < m), where raising the
// degree in u averages it with the rows beside it.
bool zero_inside_rows(const std::vector<HomogeneousPoint>& net, int m, int n) {
    for (int i = 1; i < m; ++i)
        for (int j = 0; j <= n; ++j)
            if (net[i * (n + 1) + j].h[3] == 0) return true;
    return false;
}
}  // namespace

bool elevate_past_zero_weights(std::vector<HomogeneousPoint>& net, int& m, int& n) {
    for (int step = 0; step < kMaxZeroWeightElevations && has_zero_weight(net); ++step) {
        // u where that can help (always for a curve), else v: the zeros are in the first or
        // last row, so inside the columns (a zero corner makes the weight vanish on the domain,
        // which evaluation refuses)
        if (n == 0 || zero_inside_rows(net, m, n)) {
            if (m + 1 > kMaxEvalDegree) break;
            net = elevate_u(net, m, n);
            ++m;
        } else {
            if (n + 1 > kMaxEvalDegree) break;
            net = elevate_v(net, m, n);
            ++n;
        }
    }
    return !has_zero_weight(net);
}

}  // namespace bezcore::tess
