// Degree elevation of nets with zero weights (cpp/src/tess/zero_weights.cpp): the elevated net
// describes the same surface (against a long-double Bernstein sum written here), its weights
// are positive where the weight function is, it is reversal-symmetric bit for bit, and a net
// elevation cannot help is reported.
#include <cmath>
#include <random>
#include <vector>

#include "../src/tess/zero_weights.hpp"
#include "check.hpp"

using bezcore::tess::HomogeneousPoint;
using namespace bezcore::tess;

static long double bernstein(int n, int i, long double t) {
    long double c = 1;
    for (int k = 1; k <= i; ++k) c = c * (n - i + k) / k;
    return c * std::pow(t, i) * std::pow(1 - t, n - i);
}

// The Euclidean point of a rational tensor net of degree (m, n) at (u, v).
static void point(const std::vector<HomogeneousPoint>& net, int m, int n, double u, double v, long double out[3]) {
    long double h[4] = {0, 0, 0, 0};
    for (int i = 0; i <= m; ++i)
        for (int j = 0; j <= n; ++j) {
            const long double b = bernstein(m, i, u) * (n > 0 ? bernstein(n, j, v) : 1.0L);
            for (int k = 0; k < 4; ++k) h[k] += b * net[i * (n + 1) + j].h[k];
        }
    for (int k = 0; k < 3; ++k) out[k] = h[k] / h[3];
}

static bool same_surface(const std::vector<HomogeneousPoint>& a, int ma, int na, const std::vector<HomogeneousPoint>& b,
                         int mb, int nb, std::mt19937& rng) {
    std::uniform_real_distribution<double> t(0, 1);
    for (int s = 0; s < 50; ++s) {
        const double u = t(rng), v = t(rng);
        long double p[3], q[3];
        point(a, ma, na, u, v, p);
        point(b, mb, nb, u, v, q);
        for (int k = 0; k < 3; ++k)
            if (std::fabs(static_cast<double>(p[k] - q[k])) > 1e-12 * (1 + std::fabs(static_cast<double>(p[k])))) return false;
    }
    return true;
}

static bool all_positive(const std::vector<HomogeneousPoint>& net) {
    for (const HomogeneousPoint& q : net)
        if (!(q.h[3] > 0)) return false;
    return true;
}

int main() {
    std::mt19937 rng(5);
    // The semicircle (1, 0) -> (-1, 0) through (0, 1), its middle point at infinity: one
    // elevation gives weights 1, 1/3, 1/3, 1, and the curve stays on the unit circle.
    {
        std::vector<HomogeneousPoint> c = {{{1, 0, 0, 1}}, {{0, 1, 0, 0}}, {{-1, 0, 0, 1}}};
        const std::vector<HomogeneousPoint> file = c;
        int m = 2, n = 0;
        CHECK(has_zero_weight(c));
        CHECK(elevate_past_zero_weights(c, m, n) && m == 3 && n == 0 && c.size() == 4 && all_positive(c));
        CHECK(std::fabs(c[1].h[3] - 1.0 / 3) < 1e-16 && std::fabs(c[2].h[3] - 1.0 / 3) < 1e-16);
        CHECK(same_surface(file, 2, 0, c, 3, 0, rng));
        for (double t = 0; t <= 1; t += 1.0 / 16) {
            long double p[3];
            point(c, 3, 0, t, 0, p);
            CHECK(std::fabs(static_cast<double>(p[0] * p[0] + p[1] * p[1]) - 1) < 1e-14);
        }
    }
    // Reversal: the elevated reverse is the reversed elevation, bit for bit.
    {
        std::uniform_real_distribution<double> x(-2, 2), w(0.1, 3);
        for (int trial = 0; trial < 20; ++trial) {
            const int deg = 2 + trial % 5;
            std::vector<HomogeneousPoint> c(deg + 1);
            for (HomogeneousPoint& q : c) q = {{x(rng), x(rng), x(rng), w(rng)}};
            c[1 + trial % (deg - 1)].h[3] = 0;
            std::vector<HomogeneousPoint> r(c.rbegin(), c.rend());
            const std::vector<HomogeneousPoint> file = c;
            int m = deg, n = 0, mr = deg, nr = 0;
            CHECK(elevate_past_zero_weights(c, m, n) && elevate_past_zero_weights(r, mr, nr) && m == mr);
            bool mirrored = c.size() == r.size();
            for (std::size_t i = 0; mirrored && i < c.size(); ++i)
                for (int k = 0; k < 4; ++k) mirrored = mirrored && c[i].h[k] == r[c.size() - 1 - i].h[k];
            CHECK(mirrored && all_positive(c));
            CHECK(same_surface(file, deg, 0, c, m, 0, rng));
        }
    }
    // Tensor nets: a zero inside the columns is raised in v, one inside the rows on the first
    // or last column in u; both give the same surface with positive weights.
    {
        std::uniform_real_distribution<double> x(-2, 2), w(0.5, 2);
        for (int trial = 0; trial < 12; ++trial) {
            const int m0 = 2 + trial % 3, n0 = 2 + (trial / 3) % 3;
            std::vector<HomogeneousPoint> net((m0 + 1) * (n0 + 1));
            for (HomogeneousPoint& q : net) q = {{x(rng), x(rng), x(rng), w(rng)}};
            const bool inside = trial % 2 == 0;
            if (inside) net[1 * (n0 + 1) + trial % (n0 + 1)].h[3] = 0;
            else net[0 * (n0 + 1) + 1].h[3] = 0;
            const std::vector<HomogeneousPoint> file = net;
            int m = m0, n = n0;
            CHECK(elevate_past_zero_weights(net, m, n) && all_positive(net));
            const int j = trial % (n0 + 1);  // where the inner-row zero is: inside the columns, v alone
            const bool inner_column = j > 0 && j < n0;
            CHECK(inside && !inner_column ? (m == m0 + 1 && n == n0) : (m == m0 && n == n0 + 1));
            CHECK(static_cast<int>(net.size()) == (m + 1) * (n + 1));
            CHECK(same_surface(file, m0, n0, net, m, n, rng));
        }
    }
    // Zeros inside the columns on every row (a semicircle in v swept along a quadratic in u)
    // and the product of two semicircles: raising in u cannot clear them, in v (and both) does.
    {
        const double arc[3] = {1, 0, 1};
        for (int product = 0; product < 2; ++product) {
            std::vector<HomogeneousPoint> net(9);
            std::uniform_real_distribution<double> x(-2, 2);
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j) {
                    const double w = arc[j] * (product ? arc[i] : 1.0);
                    net[i * 3 + j] = {{x(rng), x(rng), x(rng), w}};
                    if (w != 0)
                        for (int k = 0; k < 3; ++k) net[i * 3 + j].h[k] *= w;
                }
            const std::vector<HomogeneousPoint> file = net;
            int m = 2, n = 2;
            CHECK(elevate_past_zero_weights(net, m, n) && all_positive(net));
            CHECK(product ? (m == 3 && n == 3) : (m == 2 && n == 3));
            CHECK(same_surface(file, 2, 2, net, m, n, rng));
            // the corners are the file's, bit for bit
            bool corners = true;
            const int fc[4] = {0, 2, 6, 8}, ec[4] = {0, n, m * (n + 1), m * (n + 1) + n};
            for (int c = 0; c < 4; ++c)
                for (int k = 0; k < 4; ++k) corners = corners && net[ec[c]].h[k] == file[fc[c]].h[k];
            CHECK(corners);
        }
    }
    // A zero corner (the weight vanishes on the domain) stays zero: reported, not hidden.
    {
        std::vector<HomogeneousPoint> c = {{{0, 0, 0, 0}}, {{1, 1, 0, 1}}, {{2, 0, 0, 1}}};
        int m = 2, n = 0;
        CHECK(!elevate_past_zero_weights(c, m, n) && has_zero_weight(c));
    }
    // A net without zero weights is left as it is.
    {
        std::vector<HomogeneousPoint> c = {{{0, 0, 0, 1}}, {{1, 1, 0, -1}}, {{2, 0, 0, 1}}};
        int m = 2, n = 0;
        CHECK(elevate_past_zero_weights(c, m, n) && m == 2 && c.size() == 3 && c[1].h[3] == -1);
    }
    return bztest::finish("test_zero_weights");
}
