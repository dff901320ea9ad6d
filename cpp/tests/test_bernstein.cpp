// Bernstein basis from bezier_math.h against the binomial formula in long double; partition
// of unity; bit-exact mirror symmetry; derivatives against central differences; products of
// Bernstein polynomials (tess/bernstein_poly) against the product of their values.
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "../src/tess/bernstein_poly.hpp"
#include "bezcore/bezier_math.hpp"
#include "check.hpp"

using namespace bezcore;

static long double binom(int n, int k) {
    long double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
}

static long double power(long double x, int e) {
    long double r = 1;
    for (int i = 0; i < e; ++i) r *= x;
    return r;
}

// A tensor Bernstein polynomial at (u, v), summed in long double from the binomial formula.
static long double tensor_value(const tess::Poly& p, long double u, long double v) {
    long double sum = 0;
    for (int i = 0; i <= p.a; ++i)
        for (int j = 0; j <= p.b; ++j)
            sum += p.c[i * (p.b + 1) + j] * binom(p.a, i) * power(u, i) * power(1 - u, p.a - i) * binom(p.b, j) *
                   power(v, j) * power(1 - v, p.b - j);
    return sum;
}

// A triangular one at (s, t) (u = 1 - s - t goes with i), in tri_index order.
static long double triangle_value(const tess::Poly& p, long double s, long double t) {
    long double sum = 0;
    for (int k = 0; k <= p.a; ++k)
        for (int j = 0; j + k <= p.a; ++j) {
            const int i = p.a - j - k;
            sum += p.c[f64::tri_index(j, k, p.a)] * binom(p.a, i) * binom(j + k, j) * power(1 - s - t, i) *
                   power(s, j) * power(t, k);
        }
    return sum;
}

// h = 0.5 h0 + f g - f g' for random f, g, g': the coefficients of h at random points equal that
// combination of values (sign and accumulation included).
static void check_products(std::mt19937& rng) {
    std::uniform_real_distribution<double> coef(-2, 2), at(0, 1);
    auto fill = [&](tess::Poly p) {
        for (double& c : p.c) c = coef(rng);
        return p;
    };
    for (auto [fa, fb, ga, gb] : {std::array<int, 4>{1, 0, 2, 0}, {3, 3, 2, 3}, {0, 2, 4, 1}, {5, 4, 3, 6}, {9, 9, 8, 9}}) {
        const tess::Poly f = fill(tess::zero_tensor(fa, fb)), g = fill(tess::zero_tensor(ga, gb)),
                         g2 = fill(tess::zero_tensor(ga, gb)), h0 = fill(tess::zero_tensor(fa + ga, fb + gb));
        tess::Poly h = h0;
        for (double& c : h.c) c *= 0.5;
        tess::add_product_tensor(h, f, g, 1.0);
        tess::add_product_tensor(h, f, g2, -1.0);
        for (int n = 0; n < 20; ++n) {
            const long double u = at(rng), v = at(rng);
            const long double want = 0.5L * tensor_value(h0, u, v) +
                                     tensor_value(f, u, v) * (tensor_value(g, u, v) - tensor_value(g2, u, v));
            CHECK(std::fabs(tensor_value(h, u, v) - want) < 1e-12L * (1 + std::fabs(want)) * (fa + ga + fb + gb));
        }
    }
    for (auto [fa, ga] : {std::array<int, 2>{0, 3}, {1, 1}, {3, 2}, {2, 5}, {9, 18}}) {
        const tess::Poly f = fill(tess::zero_triangle(fa)), g = fill(tess::zero_triangle(ga)),
                         g2 = fill(tess::zero_triangle(ga)), h0 = fill(tess::zero_triangle(fa + ga));
        tess::Poly h = h0;
        for (double& c : h.c) c *= 0.5;
        tess::add_product_triangle(h, f, g, 1.0);
        tess::add_product_triangle(h, f, g2, -1.0);
        for (int n = 0; n < 20; ++n) {
            long double s = at(rng), t = at(rng);
            if (s + t > 1) s = 1 - s, t = 1 - t;
            const long double want = 0.5L * triangle_value(h0, s, t) +
                                     triangle_value(f, s, t) * (triangle_value(g, s, t) - triangle_value(g2, s, t));
            CHECK(std::fabs(triangle_value(h, s, t) - want) < 1e-12L * (1 + std::fabs(want)) * (fa + ga));
        }
    }
}

int main() {
    for (int n : {1, 2, 3, 5, 10, 20, 40, 64}) {
        std::vector<double> B0(n + 1), B1(n + 1), B2(n + 1), M0(n + 1), M1(n + 1), M2(n + 1);
        const int N = 33;
        for (int j = 0; j < N; ++j) {
            double s = double(j) / (N - 1), r = double(N - 1 - j) / (N - 1);
            f64::bernstein(n, s, r, 2, B0.data(), B1.data(), B2.data());
            f64::bernstein(n, r, s, 2, M0.data(), M1.data(), M2.data());
            long double sum = 0;
            for (int i = 0; i <= n; ++i) {
                long double ref = binom(n, i) * std::pow((long double)s, i) * std::pow((long double)r, n - i);
                CHECK(std::fabs((long double)B0[i] - ref) <= 4 * n * 1.2e-16L * (ref + 1e-300L) + 1e-300L || std::fabs((long double)B0[i] - ref) < 1e-17L);
                sum += B0[i];
                CHECK(B0[i] == M0[n - i]);  // mirror, bit for bit
                CHECK(B1[i] == -M1[n - i]);
            }
            CHECK(std::fabs(sum - 1.0L) < 4 * n * 1.2e-16L);
        }
        // derivatives against central differences at an interior point
        double s = 0.37, h = 1e-5;
        std::vector<double> P(n + 1), Q(n + 1), tmp(n + 1);
        f64::bernstein(n, s, 1 - s, 2, B0.data(), B1.data(), B2.data());
        f64::bernstein(n, s + h, 1 - s - h, 0, P.data(), tmp.data(), tmp.data());
        f64::bernstein(n, s - h, 1 - s + h, 0, Q.data(), tmp.data(), tmp.data());
        for (int i = 0; i <= n && n <= 20; ++i) {
            double fd = (P[i] - Q[i]) / (2 * h);
            double fd2 = (P[i] - 2 * B0[i] + Q[i]) / (h * h);
            CHECK(std::fabs(B1[i] - fd) < 1e-6 * n * n);
            CHECK(std::fabs(B2[i] - fd2) < 1e-2 * n * n * n);
        }
    }
    // sym_dot is reversal invariant and exact on the endpoints
    double c[5] = {0.1, -2.5, 3.75, 1e-3, 7.0}, rc[5];
    for (int i = 0; i < 5; ++i) rc[i] = c[4 - i];
    double B[5], RB[5], t1[5], t2[5];
    f64::bernstein(4, 0.3, 0.7, 0, B, t1, t2);
    f64::bernstein(4, 0.7, 0.3, 0, RB, t1, t2);
    CHECK(f64::sym_dot(4, c, 1, B, 1) == f64::sym_dot(4, rc, 1, RB, 1));
    f64::bernstein(4, 0.0, 1.0, 0, B, t1, t2);
    CHECK(f64::sym_dot(4, c, 1, B, 1) == c[0]);
    std::mt19937 rng(20261213);
    check_products(rng);
    return bztest::finish("test_bernstein");
}
