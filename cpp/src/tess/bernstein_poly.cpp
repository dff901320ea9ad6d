// Bernstein-form products and derivatives (bernstein_poly.hpp).
#include "bernstein_poly.hpp"

#include "bezcore/bezier_math.hpp"
#include "bezcore/eval_methods.hpp"

namespace bezcore::tess {
namespace {

// Pascal rows 0..n (exact in double while n <= 56: the kernels' binomial_row).
std::vector<std::vector<double>> pascal(int n) {
    std::vector<std::vector<double>> rows(n + 1);
    for (int k = 0; k <= n; ++k) {
        rows[k].resize(k + 1);
        f64::binomial_row(k, rows[k].data());
    }
    return rows;
}

const std::vector<double>& row(int n) {
    static const std::vector<std::vector<double>> rows = pascal(56);
    return rows[n];
}

// Multinomial d! / (i! j! k!) with i = d - j - k.
double multinomial(int d, int j, int k) { return row(d)[j] * row(d - j)[k]; }

}  // namespace

Poly zero_tensor(int a, int b) {
    Poly p;
    p.a = a;
    p.b = b;
    p.c.assign(static_cast<std::size_t>(a + 1) * (b + 1), 0.0);
    return p;
}

Poly zero_triangle(int a) {
    Poly p;
    p.a = a;
    p.c.assign(static_cast<std::size_t>(a + 1) * (a + 2) / 2, 0.0);
    return p;
}

void add_product_tensor(Poly& h, const Poly& f, const Poly& g, double sign) {
    const std::vector<double>&fa = row(f.a), &ga = row(g.a), &ha = row(h.a);
    const std::vector<double>&fb = row(f.b), &gb = row(g.b), &hb = row(h.b);
    for (int i = 0; i <= f.a; ++i)
        for (int k = 0; k <= g.a; ++k) {
            const double wu = sign * fa[i] * ga[k] / ha[i + k];
            for (int j = 0; j <= f.b; ++j) {
                const double fij = wu * fb[j] * f.c[i * (f.b + 1) + j];
                double* out = &h.c[(i + k) * (h.b + 1) + j];
                const double* gk = &g.c[k * (g.b + 1)];
                for (int l = 0; l <= g.b; ++l) out[l] += fij * gb[l] / hb[j + l] * gk[l];
            }
        }
}

void add_product_triangle(Poly& h, const Poly& f, const Poly& g, double sign) {
    for (int k1 = 0; k1 <= f.a; ++k1)
        for (int j1 = 0; j1 + k1 <= f.a; ++j1)
            for (int k2 = 0; k2 <= g.a; ++k2)
                for (int j2 = 0; j2 + k2 <= g.a; ++j2) {
                    const double wgt = multinomial(f.a, j1, k1) * multinomial(g.a, j2, k2) /
                                       multinomial(h.a, j1 + j2, k1 + k2);
                    h.c[f64::tri_index(j1 + j2, k1 + k2, h.a)] +=
                        sign * wgt * f.c[f64::tri_index(j1, k1, f.a)] * g.c[f64::tri_index(j2, k2, g.a)];
                }
}

Poly derivative_u(const Poly& f) {
    if (f.a == 0) return zero_tensor(0, f.b);
    Poly d = zero_tensor(f.a - 1, f.b);
    for (int i = 0; i < f.a; ++i)
        for (int j = 0; j <= f.b; ++j)
            d.c[i * (f.b + 1) + j] = f.a * (f.c[(i + 1) * (f.b + 1) + j] - f.c[i * (f.b + 1) + j]);
    return d;
}

Poly derivative_v(const Poly& f) {
    if (f.b == 0) return zero_tensor(f.a, 0);
    Poly d = zero_tensor(f.a, f.b - 1);
    for (int i = 0; i <= f.a; ++i)
        for (int j = 0; j < f.b; ++j) d.c[i * f.b + j] = f.b * (f.c[i * (f.b + 1) + j + 1] - f.c[i * (f.b + 1) + j]);
    return d;
}

namespace {
Poly triangle_difference(const Poly& f, int dj, int dk) {
    if (f.a == 0) return zero_triangle(0);
    Poly d = zero_triangle(f.a - 1);
    for (int k = 0; k <= f.a - 1; ++k)
        for (int j = 0; j + k <= f.a - 1; ++j)
            d.c[f64::tri_index(j, k, f.a - 1)] =
                f.a * (f.c[f64::tri_index(j + dj, k + dk, f.a)] - f.c[f64::tri_index(j, k, f.a)]);
    return d;
}
}  // namespace

Poly derivative_s(const Poly& f) { return triangle_difference(f, 1, 0); }
Poly derivative_t(const Poly& f) { return triangle_difference(f, 0, 1); }

}  // namespace bezcore::tess
