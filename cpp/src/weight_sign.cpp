// The weight of a rational patch is a polynomial in Bernstein form; it is zero-free on the
// domain when all its coefficients share a strict sign (convex hull property). Otherwise
// subdivide (de Casteljau at 1/2) until every piece is one-signed, or a corner coefficient --
// an actual value of the weight -- shows a zero or a sign change.
#include "weight_sign.hpp"

#include <vector>

#include "bezcore/bezier_math.hpp"

namespace bezcore {
namespace {

enum class Sign { Positive, Negative, Mixed };

Sign sign_of(const std::vector<double>& w) {
    bool pos = true, neg = true;
    for (double x : w) {
        pos = pos && x > 0;
        neg = neg && x < 0;
    }
    return pos ? Sign::Positive : (neg ? Sign::Negative : Sign::Mixed);
}

// Splits the rows (stride 1 within a row of length n+1) of an (m+1)x(n+1) net at v = 1/2.
void split_v(const std::vector<double>& w, int m, int n, std::vector<double>& lo, std::vector<double>& hi) {
    lo.assign(w.size(), 0);
    hi.assign(w.size(), 0);
    std::vector<double> t(n + 1);
    for (int a = 0; a <= m; ++a) {
        for (int b = 0; b <= n; ++b) t[b] = w[a * (n + 1) + b];
        for (int k = 0; k <= n; ++k) {
            lo[a * (n + 1) + k] = t[0];
            hi[a * (n + 1) + (n - k)] = t[n - k];
            for (int b = 0; b < n - k; ++b) t[b] = 0.5 * (t[b] + t[b + 1]);
        }
    }
}

std::vector<double> transpose(const std::vector<double>& w, int m, int n) {
    std::vector<double> t(w.size());
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) t[b * (m + 1) + a] = w[a * (n + 1) + b];
    return t;
}

bool tensor_may_vanish(const std::vector<double>& w, int m, int n, int depth, Sign whole) {
    Sign s = sign_of(w);
    if (s != Sign::Mixed) return whole != Sign::Mixed && s != whole;
    double corners[4] = {w[0], w[n], w[m * (n + 1)], w[m * (n + 1) + n]};
    for (double c : corners)
        if (c == 0 || (c > 0) != (corners[0] > 0)) return true;
    Sign want = corners[0] > 0 ? Sign::Positive : Sign::Negative;
    if (whole != Sign::Mixed && want != whole) return true;
    if (depth == 0) return true;
    std::vector<double> lo, hi, llo, lhi, hlo, hhi;
    split_v(w, m, n, lo, hi);
    split_v(transpose(lo, m, n), n, m, llo, lhi);
    split_v(transpose(hi, m, n), n, m, hlo, hhi);
    for (auto* piece : {&llo, &lhi, &hlo, &hhi})
        if (tensor_may_vanish(*piece, n, m, depth - 1, want)) return true;
    return false;
}

}  // namespace

bool tensor_weight_may_vanish(const double* w, int m, int n, int depth) {
    std::vector<double> net(w, w + static_cast<long>(m + 1) * (n + 1));
    return tensor_may_vanish(net, m, n, depth, Sign::Mixed);
}

bool triangle_weight_may_vanish(const double* w, int d) {
    const long count = static_cast<long>(d + 1) * (d + 2) / 2;
    std::vector<double> net(w, w + count);
    if (sign_of(net) != Sign::Mixed) return false;
    // Mixed-sign triangular weights are refused (a documented limit): no subdivision proof here.
    return true;
}

}  // namespace bezcore
