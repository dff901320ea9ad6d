// Bernstein basis from bezier_math.h against the binomial formula in long double; partition
// of unity; bit-exact mirror symmetry; derivatives against central differences.
#include <cmath>
#include <vector>

#include "bezcore/bezier_math.hpp"
#include "check.hpp"

using namespace bezcore;

static long double binom(int n, int k) {
    long double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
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
    return bztest::finish("test_bernstein");
}
