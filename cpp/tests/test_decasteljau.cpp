// The shared evaluators (curve_eval, tensor_eval, tri_eval) against de Casteljau's algorithm
// written here independently in long double.
#include <cmath>
#include <random>
#include <vector>

#include "bezcore/bezier_math.hpp"
#include "check.hpp"

using namespace bezcore;

static long double decasteljau(std::vector<long double> c, long double t) {
    for (std::size_t k = c.size() - 1; k > 0; --k)
        for (std::size_t i = 0; i < k; ++i) c[i] = (1 - t) * c[i] + t * c[i + 1];
    return c[0];
}

int main() {
    std::mt19937_64 gen(7);
    std::uniform_real_distribution<double> U(-1, 1);
    // curves
    for (int n : {1, 3, 7, 15}) {
        std::vector<double> P(n + 1), scratch(n + 1);
        std::vector<long double> L(n + 1);
        for (int i = 0; i <= n; ++i) L[i] = P[i] = U(gen);
        for (double t : {0.0, 0.1, 0.5, 0.77, 1.0}) {
            double out;
            f64::curve_eval(n, 1, P.data(), 1, t, 1 - t, scratch.data(), &out);
            CHECK(std::fabs(out - decasteljau(L, t)) < 4 * n * 2.3e-16);
        }
    }
    // tensor patches: rows with u, columns with v
    for (int m : {1, 2, 3, 6}) {
        for (int n : {1, 3, 5}) {
            std::vector<double> P((m + 1) * (n + 1)), sc(f64::tensor_scratch(m, n, 1)), out(6);
            for (double& x : P) x = U(gen);
            for (double u : {0.0, 0.3, 1.0}) {
                for (double v : {0.0, 0.6, 1.0}) {
                    f64::tensor_eval(m, n, 1, P.data(), u, 1 - u, v, 1 - v, 2, sc.data(), out.data());
                    std::vector<long double> col(m + 1);
                    for (int a = 0; a <= m; ++a) {
                        std::vector<long double> row(P.begin() + a * (n + 1), P.begin() + (a + 1) * (n + 1));
                        col[a] = decasteljau(row, v);
                    }
                    CHECK(std::fabs(out[0] - decasteljau(col, u)) < 8 * (m + n) * 2.3e-16);
                }
            }
        }
    }
    // triangles: de Casteljau on the triangular net (BezierView order)
    for (int d : {1, 2, 3, 5}) {
        const int K = (d + 1) * (d + 2) / 2;
        std::vector<double> P(K), T(K), out(6);
        for (double& x : P) x = U(gen);
        const double bary[3][3] = {{1, 0, 0}, {0.2, 0.3, 0.5}, {0, 0.5, 0.5}};
        for (auto& b : bary) {
            f64::tri_eval(d, 1, P.data(), b[0], b[1], b[2], 0, T.data(), out.data());
            std::vector<long double> net(P.begin(), P.end());
            for (int level = d; level > 0; --level) {
                std::vector<long double> next((level) * (level + 1) / 2);
                for (int k = 0; k < level; ++k)
                    for (int j = 0; j < level - k; ++j)
                        next[f64::tri_index(j, k, level - 1)] = b[0] * net[f64::tri_index(j, k, level)] +
                                                                 b[1] * net[f64::tri_index(j + 1, k, level)] +
                                                                 b[2] * net[f64::tri_index(j, k + 1, level)];
                net = next;
            }
            CHECK(std::fabs(out[0] - net[0]) < 8 * d * 2.3e-16);
        }
    }
    return bztest::finish("test_decasteljau");
}
