// Bernstein-form products and derivatives (bernstein_poly.hpp).
#include "bernstein_poly.hpp"

#include <stdexcept>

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

// multinomial(d, j, k) for every point of a degree-d net, in tri_index order: made once per
// degree (the products' loops took a fifth of a triangle's bounds looking them up).
const double* multinomials(int d) {
    static const std::vector<std::vector<double>> tables = [] {
        std::vector<std::vector<double>> t(57);
        for (int n = 0; n <= 56; ++n) {
            t[n].resize(static_cast<std::size_t>(n + 1) * (n + 2) / 2);
            for (int k = 0; k <= n; ++k)
                for (int j = 0; j + k <= n; ++j) t[n][f64::tri_index(j, k, n)] = multinomial(n, j, k);
        }
        return t;
    }();
    return tables[d].data();
}

// Scaled Bernstein coefficients: each coefficient times its basis function's constant (C(a, i)
// C(b, j), or a! / (i! j! k!) on a triangle). In that basis a product is a plain convolution, so
// the constants are applied once per coefficient instead of once per term.
struct ProductScratch {
    std::vector<double> f, g, h;
};

ProductScratch& scratch() {
    thread_local ProductScratch s;
    return s;
}

// The convolutions below write h's coefficients by the sum of indices: a product of another
// degree would write past them.
void check_product_degree(const Poly& h, const Poly& f, const Poly& g) {
    if (h.a != f.a + g.a || h.b != f.b + g.b) throw std::logic_error("Bernstein product of the wrong degree");
}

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
    check_product_degree(h, f, g);
    ProductScratch& s = scratch();
    const int fw = f.b + 1, gw = g.b + 1, hw = h.b + 1;
    auto scaled = [](const Poly& p, std::vector<double>& out) {
        const std::vector<double>&ra = row(p.a), &rb = row(p.b);
        out.resize(p.c.size());
        for (int i = 0; i <= p.a; ++i)
            for (int j = 0; j <= p.b; ++j) out[i * (p.b + 1) + j] = p.c[i * (p.b + 1) + j] * ra[i] * rb[j];
    };
    scaled(f, s.f);
    scaled(g, s.g);
    s.h.assign(h.c.size(), 0.0);
    for (int i = 0; i <= f.a; ++i)
        for (int j = 0; j <= f.b; ++j) {
            const double fij = s.f[i * fw + j];
            for (int k = 0; k <= g.a; ++k) {
                double* out = &s.h[(i + k) * hw + j];
                const double* gk = &s.g[k * gw];
                for (int l = 0; l <= g.b; ++l) out[l] += fij * gk[l];
            }
        }
    const std::vector<double>&ha = row(h.a), &hb = row(h.b);
    for (int p = 0; p <= h.a; ++p)
        for (int q = 0; q <= h.b; ++q) h.c[p * hw + q] += sign * s.h[p * hw + q] / (ha[p] * hb[q]);
}

void add_product_triangle(Poly& h, const Poly& f, const Poly& g, double sign) {
    check_product_degree(h, f, g);
    ProductScratch& s = scratch();
    auto scaled = [](const Poly& p, std::vector<double>& out) {
        const double* m = multinomials(p.a);
        out.resize(p.c.size());
        for (std::size_t i = 0; i < p.c.size(); ++i) out[i] = p.c[i] * m[i];
    };
    scaled(f, s.f);
    scaled(g, s.g);
    s.h.assign(h.c.size(), 0.0);
    // rows k of a net are contiguous in j, so each row of g adds to a run of one row of h
    for (int k1 = 0; k1 <= f.a; ++k1)
        for (int j1 = 0; j1 + k1 <= f.a; ++j1) {
            const double fv = s.f[f64::tri_index(j1, k1, f.a)];
            for (int k2 = 0; k2 <= g.a; ++k2) {
                double* out = &s.h[f64::tri_index(j1, k1 + k2, h.a)];
                const double* gk = &s.g[f64::tri_index(0, k2, g.a)];
                for (int j2 = 0; j2 + k2 <= g.a; ++j2) out[j2] += fv * gk[j2];
            }
        }
    const double* m = multinomials(h.a);
    for (std::size_t i = 0; i < h.c.size(); ++i) h.c[i] += sign * s.h[i] / m[i];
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
