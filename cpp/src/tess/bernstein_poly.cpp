// Bernstein-form products and derivatives (bernstein_poly.hpp).
#include "bernstein_poly.hpp"

#include "bezcore/bezier_math.hpp"

namespace bezcore::tess {
namespace {

double binomial(int n, int k) {
    double r = 1;
    for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
    return r;
}

// Multinomial d! / (i! j! k!) with i = d - j - k.
double multinomial(int d, int j, int k) { return binomial(d, j) * binomial(d - j, k); }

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
    for (int i = 0; i <= f.a; ++i)
        for (int k = 0; k <= g.a; ++k) {
            const double wu = binomial(f.a, i) * binomial(g.a, k) / binomial(h.a, i + k);
            for (int j = 0; j <= f.b; ++j)
                for (int l = 0; l <= g.b; ++l) {
                    const double wv = binomial(f.b, j) * binomial(g.b, l) / binomial(h.b, j + l);
                    h.c[(i + k) * (h.b + 1) + (j + l)] += sign * wu * wv * f.c[i * (f.b + 1) + j] * g.c[k * (g.b + 1) + l];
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

}  // namespace bezcore::tess
