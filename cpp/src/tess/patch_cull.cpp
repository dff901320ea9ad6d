// Frustum and back-face culling of patches from their control nets (patch_cull.hpp).
#include "patch_cull.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bernstein_poly.hpp"
#include "bezcore/bezier_math.hpp"

namespace bezcore::tess {
namespace {

bool positive_weights(const NetPoint* P, int count) {
    for (int i = 0; i < count; ++i)
        if (!(P[i].w > 0)) return false;
    return true;
}

}  // namespace

unsigned outside_planes(const NetPoint* P, int count, const double* M) {
    if (count < 1 || !positive_weights(P, count)) return 0;
    // planes in clip space: w + x, w - x, w + y, w - y, w - z (all >= 0 inside)
    unsigned out = 0x1f;
    for (int i = 0; i < count; ++i) {
        double c[4];
        for (int r = 0; r < 4; ++r)
            c[r] = M[4 * r] * P[i].x[0] + M[4 * r + 1] * P[i].x[1] + M[4 * r + 2] * P[i].x[2] + M[4 * r + 3];
        const double L[5] = {c[3] + c[0], c[3] - c[0], c[3] + c[1], c[3] - c[1], c[3] - c[2]};
        for (int p = 0; p < 5; ++p)
            if (!(L[p] < 0)) out &= ~(1u << p);
    }
    return out;
}

unsigned outside_screen(const NetPoint* P, int count, double half_w, double half_h) {
    if (count < 1 || !positive_weights(P, count)) return 0;
    unsigned out = 0xf;
    for (int i = 0; i < count; ++i) {
        const double L[4] = {half_w + P[i].x[0], half_w - P[i].x[0], half_h + P[i].x[1], half_h - P[i].x[1]};
        for (int p = 0; p < 4; ++p)
            if (!(L[p] < 0)) out &= ~(1u << p);
    }
    return out;
}

bool outside_frustum(const NetPoint* P, int count, const double* M) { return outside_planes(P, count, M) != 0; }

namespace {

// D = G . (G_u x G_v) in Bernstein form (faces_away); false where no verdict is drawn from it.
bool facing_form(const NetPoint* P, int m, int n, bool triangular, const double* eye, Poly& D) {
    if (m > 10 || (!triangular && n > 10) || m < 1 || (!triangular && n < 1)) return false;
    const int count = triangular ? (m + 1) * (m + 2) / 2 : (m + 1) * (n + 1);
    if (!positive_weights(P, count)) return false;
    // G and its two first-difference nets (positive degree factors dropped: they keep the sign)
    Poly G[3], Gu[3], Gv[3];
    for (int c = 0; c < 3; ++c) {
        G[c].a = m;
        G[c].b = triangular ? 0 : n;
        G[c].c.resize(count);
        for (int i = 0; i < count; ++i) G[c].c[i] = P[i].w * (P[i].x[c] - eye[c]);
        if (triangular) {
            Gu[c].a = Gv[c].a = m - 1;
            Gu[c].c.resize(m * (m + 1) / 2);
            Gv[c].c.resize(m * (m + 1) / 2);
            for (int k = 0; k + 1 <= m; ++k)
                for (int j = 0; j + k + 1 <= m; ++j) {
                    const double g0 = G[c].c[f64::tri_index(j, k, m)];
                    Gu[c].c[f64::tri_index(j, k, m - 1)] = G[c].c[f64::tri_index(j + 1, k, m)] - g0;
                    Gv[c].c[f64::tri_index(j, k, m - 1)] = G[c].c[f64::tri_index(j, k + 1, m)] - g0;
                }
        } else {
            Gu[c].a = m - 1;
            Gu[c].b = n;
            Gv[c].a = m;
            Gv[c].b = n - 1;
            Gu[c].c.resize(m * (n + 1));
            Gv[c].c.resize((m + 1) * n);
            for (int i = 0; i <= m; ++i)
                for (int j = 0; j <= n; ++j) {
                    if (i < m) Gu[c].c[i * (n + 1) + j] = G[c].c[(i + 1) * (n + 1) + j] - G[c].c[i * (n + 1) + j];
                    if (j < n) Gv[c].c[i * n + j] = G[c].c[i * (n + 1) + j + 1] - G[c].c[i * (n + 1) + j];
                }
        }
    }
    auto zero = [&](int a, int b) { return triangular ? zero_triangle(a) : zero_tensor(a, b); };
    auto add = [&](Poly& h, const Poly& f, const Poly& g, double sign) {
        if (triangular) add_product_triangle(h, f, g, sign);
        else add_product_tensor(h, f, g, sign);
    };
    // N = Gu x Gv, then D = G . N
    Poly N[3];
    for (int c = 0; c < 3; ++c) {
        const int c1 = (c + 1) % 3, c2 = (c + 2) % 3;
        N[c] = triangular ? zero(2 * m - 2, 0) : zero(2 * m - 1, 2 * n - 1);
        add(N[c], Gu[c1], Gv[c2], 1.0);
        add(N[c], Gu[c2], Gv[c1], -1.0);
    }
    D = triangular ? zero(3 * m - 2, 0) : zero(3 * m - 1, 3 * n - 1);
    for (int c = 0; c < 3; ++c) add(D, G[c], N[c], 1.0);
    return true;
}

// The largest |coefficient| of D: the scale of the margin (0 where it is not finite).
double facing_scale(const Poly& D) {
    double scale = 0;
    for (double v : D.c) scale = std::max(scale, std::fabs(v));
    return std::isfinite(scale) ? scale : 0;
}

// Every coefficient of c[0..count) above margin (> 0): positive, with room for rounding.
bool above(const double* c, int count, double margin) {
    for (int i = 0; i < count; ++i)
        if (!(c[i] > margin)) return false;
    return margin > 0;
}

// A Bernstein polynomial of degree d (coefficients c[0], c[stride], ...) on [0, 1/2] and on
// [1/2, 1] (de Casteljau at 1/2): `lo` takes the first, c keeps the second.
void halves(double* c, double* lo, int d, int stride) {
    for (int r = 0; r <= d; ++r) {
        lo[r * stride] = c[0];
        for (int i = 0; i + r < d; ++i) c[i * stride] = 0.5 * (c[i * stride] + c[(i + 1) * stride]);
    }
}

}  // namespace

bool faces_away(const NetPoint* P, int m, int n, bool triangular, const double* eye) {
    Poly D;
    if (!facing_form(P, m, n, triangular, eye, D)) return false;
    // Positive with a relative margin, so rounding in the products cannot flip a verdict.
    return above(D.c.data(), static_cast<int>(D.c.size()), 1e-9 * facing_scale(D));
}

bool back_facing_pieces(const NetPoint* P, int m, int n, const double* eye, bool back[kPieces * kPieces]) {
    static_assert(kPieces == 4, "pieces by halving twice each way");
    std::fill(back, back + kPieces * kPieces, false);
    Poly D;
    if (!facing_form(P, m, n, false, eye, D)) return false;
    const int a = D.a, b = D.b, count = (a + 1) * (b + 1);
    // the whole patch's margin: a piece's coefficients are means of the patch's
    const double margin = 1e-9 * facing_scale(D);
    if (!(*std::max_element(D.c.begin(), D.c.end()) > margin)) return false;  // no piece can pass
    // quarters in u (rows of the row-major a x b net), then each cut into quarters in v
    std::vector<double> u[kPieces], v[kPieces];
    auto split = [&](std::vector<double>& c, std::vector<double>& lo, std::vector<double>& hi, bool along_u) {
        hi = c;
        lo.resize(count);
        if (along_u)
            for (int j = 0; j <= b; ++j) halves(hi.data() + j, lo.data() + j, a, b + 1);
        else
            for (int i = 0; i <= a; ++i) halves(hi.data() + i * (b + 1), lo.data() + i * (b + 1), b, 1);
    };
    std::vector<double> left, right;
    split(D.c, left, right, true);
    split(left, u[0], u[1], true);
    split(right, u[2], u[3], true);
    bool any = false;
    for (int pu = 0; pu < kPieces; ++pu) {
        split(u[pu], left, right, false);
        split(left, v[0], v[1], false);
        split(right, v[2], v[3], false);
        for (int pv = 0; pv < kPieces; ++pv) {
            back[pu * kPieces + pv] = above(v[pv].data(), count, margin);
            any = any || back[pu * kPieces + pv];
        }
    }
    return any;
}

}  // namespace bezcore::tess
