// Internal: scalar polynomials in Bernstein form and their exact products, for the bounds and
// tests that need a product's coefficients (back-face culling's det form, the rational
// second-derivative numerators).
#pragma once
#include <vector>

namespace bezcore::tess {

// Tensor (a+1) x (b+1) coefficients (row-major, a along u; b = 0 for a curve), or triangular of
// degree a ((a+1)(a+2)/2 coefficients in tri_index order).
struct Poly {
    int a = 0, b = 0;
    std::vector<double> c;
};

Poly zero_tensor(int a, int b);
Poly zero_triangle(int a);
// h += sign * f * g; h must have degree (f.a + g.a, f.b + g.b) (triangles: f.a + g.a).
void add_product_tensor(Poly& h, const Poly& f, const Poly& g, double sign);
void add_product_triangle(Poly& h, const Poly& f, const Poly& g, double sign);
// d/du and d/dv of a tensor polynomial (with the degree factor); a degree-0 direction gives 0.
Poly derivative_u(const Poly& f);
Poly derivative_v(const Poly& f);
// d/ds and d/dt of a triangular polynomial (s = v, t = w, u = 1 - s - t; tri_eval's S_s, S_t);
// degree 0 gives 0 (of degree 0).
Poly derivative_s(const Poly& f);
Poly derivative_t(const Poly& f);

}  // namespace bezcore::tess
