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
    for (int j = 0; j < cols; ++j) {  // the end points stay the same, bit for bit
        out[j] = net[j];
        out[(m + 1) * cols + j] = net[m * cols + j];
    }
    for (int i = 1; i <= m; ++i)
        for (int j = 0; j < cols; ++j)
            for (int k = 0; k < 4; ++k)  // the weights i and m + 1 - i are exact, and a + b == b + a: reversal-symmetric
                out[i * cols + j].h[k] = (i * net[(i - 1) * cols + j].h[k] + (m + 1 - i) * net[i * cols + j].h[k]) / d;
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
// Where raising the degree helps: in v for a zero off the first and last columns (0 < j < n),
// averaged there with the columns beside it; in u for one off the first and last rows on the
// first or last column (a zero off both is cleared by v alone).
void zero_sides(const std::vector<HomogeneousPoint>& net, int m, int n, bool* in_u, bool* in_v) {
    *in_u = *in_v = false;
    for (int i = 0; i <= m; ++i)
        for (int j = 0; j <= n; ++j) {
            if (net[i * (n + 1) + j].h[3] != 0) continue;
            const bool inner_column = j > 0 && j < n;
            *in_v = *in_v || inner_column;
            *in_u = *in_u || (i > 0 && i < m && !inner_column);
        }
}
}  // namespace

bool elevate_past_zero_weights(std::vector<HomogeneousPoint>& net, int& m, int& n) {
    for (int step = 0; step < kMaxZeroWeightElevations && has_zero_weight(net); ++step) {
        // (neither: the zeros are corners, where the weight vanishes on the domain, which
        // evaluation refuses)
        bool in_u, in_v;
        zero_sides(net, m, n, &in_u, &in_v);
        if (!in_u && !in_v) break;
        if (in_u && m + 1 > kMaxEvalDegree) break;
        if (in_v && n + 1 > kMaxEvalDegree) break;
        if (in_u) net = elevate_u(net, m++, n);
        if (in_v) net = elevate_v(net, m, n++);
    }
    return !has_zero_weight(net);
}

}  // namespace bezcore::tess
