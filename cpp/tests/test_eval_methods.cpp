// kernels/eval_methods.h in float, checked in double (where float products and sums are exact):
// the error-free transforms are exact, compensated de Casteljau beats plain de Casteljau on an
// ill-conditioned product, every method agrees with de Casteljau on a random curve, and forward
// differencing reproduces a cubic on a grid.
#include <cmath>
#include <random>
#include <vector>

#include "bezcore/eval_methods.hpp"
#include "check.hpp"

using namespace bezcore;

int main() {
    std::mt19937_64 gen(11);
    std::uniform_real_distribution<float> U(-1, 1);
    // TwoSum and TwoProduct are exact (a float product and sum fit a double exactly).
    for (int k = 0; k < 10000; ++k) {
        const float a = U(gen) * std::ldexp(1.0f, k % 20 - 10), b = U(gen);
        float s, e, p, f;
        f32::two_sum(a, b, &s, &e);
        f32::two_prod(a, b, &p, &f);
        CHECK(static_cast<double>(s) + e == static_cast<double>(a) + b);
        CHECK(static_cast<double>(p) + f == static_cast<double>(a) * b);
    }
    // prod_{j=1..8} (s - j/8) in Bernstein form at s = 0.3 + 2^-10: compensated in float is far
    // closer to the double de Casteljau value than plain float de Casteljau.
    {
        const int n = 8;
        std::vector<double> a(n + 1, 0.0), b(n + 1), W(n + 1), Wd(n + 1);
        a[0] = 1;
        for (int j = 1; j <= n; ++j)  // multiply by (s - j/8)
            for (int k = j; k >= 0; --k) a[k] = (k ? a[k - 1] : 0.0) - (j / 8.0) * a[k];
        for (int i = 0; i <= n; ++i) {
            double acc = 0;
            for (int k = 0; k <= i; ++k) acc += std::tgamma(i + 1.0) / (std::tgamma(k + 1.0) * std::tgamma(i - k + 1.0)) /
                                                (std::tgamma(n + 1.0) / (std::tgamma(k + 1.0) * std::tgamma(n - k + 1.0))) * a[k];
            b[i] = acc;
        }
        std::vector<float> bf(b.begin(), b.end()), Wf(n + 1), Df(n + 1);
        std::vector<double> bd(bf.begin(), bf.end());
        const float s = 0.3f + std::ldexp(1.0f, -10);
        double ref, tmp[3];
        f64::comp_curve(n, 1, bd.data(), nullptr, 1, s, W.data(), Wd.data(), &ref, tmp);
        ref += tmp[0];
        float plain[3], hi, lo;
        f32::dc_curve(n, 1, bf.data(), 1, s, 1.0f - s, 0, Wf.data(), plain);
        f32::comp_curve(n, 1, bf.data(), nullptr, 1, s, Wf.data(), Df.data(), &hi, &lo);
        const double ep = std::fabs(plain[0] - ref), ec = std::fabs(static_cast<double>(hi + lo) - ref);
        CHECK(ec * 100 < ep);
    }
    // Every method against double de Casteljau on random curves.
    for (int n : {1, 3, 7, 12}) {
        std::vector<double> P(n + 1), W(n + 1), bin(n + 1), A(n + 1), tab(static_cast<std::size_t>(n + 1) * (n + 1), 0.0);
        for (double& x : P) x = U(gen);
        f64::binomial_row(n, bin.data());
        for (int q = 0; q <= n; ++q) f64::binomial_row(q, tab.data() + q * (n + 1));
        f64::to_power(n, 1, P.data(), 1, tab.data(), A.data(), 1);
        for (double s : {0.0, 0.1, 0.5, 0.77, 1.0}) {
            double ref[3], h, v, w[3];
            f64::dc_curve(n, 1, P.data(), 1, s, 1 - s, 0, W.data(), ref);
            f64::horner_curve(n, 1, A.data(), 1, s, &h);
            f64::vs_curve(n, 1, P.data(), 1, bin.data(), s, 1 - s, 1, &v);
            std::vector<double> T(P), L(n + 1);
            double hi, lo;
            f64::comp_curve(n, 1, P.data(), nullptr, 1, s, T.data(), L.data(), &hi, &lo);
            std::vector<double> sc(static_cast<std::size_t>(f64::tensor_scratch(0, n, 1)));
            f64::tensor_eval(0, n, 1, P.data(), 0.0, 1.0, s, 1 - s, 0, sc.data(), w);  // Bernstein
            CHECK(std::fabs(w[0] - ref[0]) < 1e-14);
            CHECK(std::fabs(h - ref[0]) < 1e-12);
            CHECK(std::fabs(v - ref[0]) < 1e-14);
            CHECK(std::fabs(hi + lo - ref[0]) < 1e-15);
            if (s == 0.0) CHECK(v == P[0] && hi + lo == P[0] && ref[0] == P[0]);
            if (s == 1.0) CHECK(v == P[n] && hi + lo == P[n] && ref[0] == P[n]);
        }
    }
    // Forward differencing of a cubic on 101 points from bz_fd_start's table.
    {
        const int n = 3, N = 101;
        std::vector<double> P = {0.5, -1, 2, 0.25}, F(n + 1), L(n + 1), W(n + 1), Wd(n + 1), t(2);
        f64::fd_start(n, 1, P.data(), 1, N, W.data(), Wd.data(), t.data(), F.data(), L.data());
        for (int k = 0; k <= n; ++k) F[k] += L[k];
        CHECK(F[0] == P[0]);
        double worst = 0;
        for (int j = 1; j < N; ++j) {
            f64::fd_step(n, 1, F.data());
            double v[1];
            f64::dc_curve(n, 1, P.data(), 1, j / (N - 1.0), 1 - j / (N - 1.0), 0, W.data(), v);
            worst = std::max(worst, std::fabs(F[0] - v[0]));
        }
        CHECK(worst < 1e-13);
    }
    return bztest::finish("test_eval_methods");
}
