// Derivative bounds of Bezier nets and the levels they imply (net_bounds.hpp).
#include "net_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "bernstein_poly.hpp"
#include "bezcore/bezier_math.hpp"
#include "bezcore/limits.hpp"
#include "net_split.hpp"
#include "stitch.hpp"
#include "triangle_split.hpp"

namespace bezcore::tess {
namespace {

double norm3(const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// The bounds of a net that has none (a weight not positive): infinite sups besides `ok`, so
// that no caller can take such a net for a flat one.
SurfaceBounds no_bounds() {
    SurfaceBounds b;
    b.ok = false;
    b.uu = b.uv = b.vv = b.dd = INFINITY;
    return b;
}

// Q_i = w_i (X_i - c) with c the centre of the net's box; R = max |X_i - c|; w_min.
struct Centred {
    std::vector<NetPoint> q;  // Q in x, w in w
    double R = 0, wmin = 0;
    bool ok = true;
};

Centred centre(const NetPoint* P, int count) {
    Centred out;
    double lo[3], hi[3];
    for (int c = 0; c < 3; ++c) lo[c] = hi[c] = P[0].x[c];
    out.wmin = P[0].w;
    for (int i = 0; i < count; ++i) {
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], P[i].x[c]);
            hi[c] = std::max(hi[c], P[i].x[c]);
        }
        out.wmin = std::min(out.wmin, P[i].w);
    }
    out.ok = out.wmin > 0 && std::isfinite(out.wmin);
    double mid[3];
    for (int c = 0; c < 3; ++c) mid[c] = (lo[c] + hi[c]) / 2;
    out.q.resize(count);
    for (int i = 0; i < count; ++i) {
        double d[3];
        for (int c = 0; c < 3; ++c) d[c] = P[i].x[c] - mid[c];
        out.R = std::max(out.R, norm3(d));
        for (int c = 0; c < 3; ++c) out.q[i].x[c] = P[i].w * d[c];
        out.q[i].w = P[i].w;
    }
    return out;
}

// Largest first difference a - b of Q and of w over the index pairs given by `pairs`.
struct Diff {
    double q = 0, w = 0;
};
void first(Diff& d, const NetPoint& a, const NetPoint& b) {
    double v[3];
    for (int c = 0; c < 3; ++c) v[c] = a.x[c] - b.x[c];
    d.q = std::max(d.q, norm3(v));
    d.w = std::max(d.w, std::fabs(a.w - b.w));
}
// Second difference (a + c) - 2 b, written symmetrically in a and c.
void second(Diff& d, const NetPoint& a, const NetPoint& b, const NetPoint& c) {
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = (a.x[k] + c.x[k]) - 2 * b.x[k];
    d.q = std::max(d.q, norm3(v));
    d.w = std::max(d.w, std::fabs((a.w + c.w) - 2 * b.w));
}
// Mixed difference (a11 + a00) - (a10 + a01).
void mixed(Diff& d, const NetPoint& a00, const NetPoint& a10, const NetPoint& a01, const NetPoint& a11) {
    double v[3];
    for (int k = 0; k < 3; ++k) v[k] = (a11.x[k] + a00.x[k]) - (a10.x[k] + a01.x[k]);
    d.q = std::max(d.q, norm3(v));
    d.w = std::max(d.w, std::fabs((a11.w + a00.w) - (a10.w + a01.w)));
}

// From the difference maxima (already times their degree factors) to derivative bounds of f.
struct Combined {
    double fu, fv, uu, uv, vv;
};
Combined combine(const Centred& n, const Diff& du, const Diff& dv, const Diff& duu, const Diff& duv,
                 const Diff& dvv) {
    Combined r;
    r.fu = (du.q + du.w * n.R) / n.wmin;
    r.fv = (dv.q + dv.w * n.R) / n.wmin;
    r.uu = (duu.q + 2 * du.w * r.fu + duu.w * n.R) / n.wmin;
    r.vv = (dvv.q + 2 * dv.w * r.fv + dvv.w * n.R) / n.wmin;
    r.uv = (duv.q + du.w * r.fv + dv.w * r.fu + duv.w * n.R) / n.wmin;
    return r;
}

void scale(Diff& d, double f) {
    d.q *= f;
    d.w *= f;
}

// Homogeneous point (w x, w): what subdivision averages.
struct H {
    double h[4];
};
H homogeneous(const NetPoint& q) { return {{q.w * q.x[0], q.w * q.x[1], q.w * q.x[2], q.w}}; }
NetPoint euclidean(const H& a) { return {{a.h[0] / a.h[3], a.h[1] / a.h[3], a.h[2] / a.h[3]}, a.h[3]}; }

// De Casteljau at 1/2 of the curve c[0..n] (stride s) into left and right halves: the one
// midpoint split (net_split.hpp), so a reversed curve gives the mirrored halves bit for bit.
static_assert(sizeof(H) == 4 * sizeof(double), "H is four doubles");
void halve(const H* c, int n, int s, H* left, H* right) {
    halve_curve(reinterpret_cast<const double*>(c), n, 4L * s, 4, reinterpret_cast<double*>(left),
                reinterpret_cast<double*>(right));
}

double* doubles(H* h) { return reinterpret_cast<double*>(h); }

}  // namespace

CurveBounds curve_bounds_net(const NetPoint* P, int n) {
    CurveBounds out;
    Centred c = centre(P, n + 1);
    if (!c.ok) {
        out.ok = false;
        out.second = INFINITY;
        return out;
    }
    Diff d1, d2, none;
    for (int i = 0; i < n; ++i) first(d1, c.q[i + 1], c.q[i]);
    for (int i = 0; i + 2 <= n; ++i) second(d2, c.q[i], c.q[i + 1], c.q[i + 2]);
    scale(d1, n);
    scale(d2, static_cast<double>(n) * (n - 1));
    out.second = combine(c, d1, none, d2, none, none).uu;
    return out;
}

namespace {
// A tensor net about its box centre (Q = w (X - c)) and the largest differences of Q and w,
// times their degree factors: what the quotient bounds are made of.
struct TensorDiffs {
    Centred c;
    Diff du, dv, duu, duv, dvv;
};
TensorDiffs tensor_diffs(const NetPoint* P, int m, int n) {
    TensorDiffs d{centre(P, (m + 1) * (n + 1)), {}, {}, {}, {}, {}};
    if (!d.c.ok) return d;
    auto at = [&](int a, int b) -> const NetPoint& { return d.c.q[a * (n + 1) + b]; };
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) {
            if (a < m) first(d.du, at(a + 1, b), at(a, b));
            if (b < n) first(d.dv, at(a, b + 1), at(a, b));
            if (a + 2 <= m) second(d.duu, at(a, b), at(a + 1, b), at(a + 2, b));
            if (b + 2 <= n) second(d.dvv, at(a, b), at(a, b + 1), at(a, b + 2));
            if (a < m && b < n) mixed(d.duv, at(a, b), at(a + 1, b), at(a, b + 1), at(a + 1, b + 1));
        }
    scale(d.du, m);
    scale(d.dv, n);
    scale(d.duu, static_cast<double>(m) * (m - 1));
    scale(d.dvv, static_cast<double>(n) * (n - 1));
    scale(d.duv, static_cast<double>(m) * n);
    return d;
}

// The quotient bounds of a tensor net's second derivatives from its differences.
SurfaceBounds diff_bounds(const TensorDiffs& d) {
    SurfaceBounds out;
    if (!d.c.ok) return no_bounds();
    Combined r = combine(d.c, d.du, d.dv, d.duu, d.duv, d.dvv);
    out.uu = r.uu;
    out.uv = r.uv;
    out.vv = r.vv;
    return out;
}

// The diagonal bound of one tensor piece from its net (its own parameters), the quotient rule's
// part: Q's three second-derivative nets raised to degree (m, n). Raising a net of degree p by
// r takes coefficient i to sum_j c_j C(p, j) C(r, i - j) / C(p + r, i) (r is 1 or 2 here).
// `d`: the piece's differences (tensor_diffs), which its other bounds take too.
DiagonalSecond diagonal_second(const TensorDiffs& d, int m, int n) {
    DiagonalSecond out;
    const Combined r = combine(d.c, d.du, d.dv, d.duu, d.duv, d.dvv);
    out.wu = d.du.w;
    out.wv = d.dv.w;
    out.wuu = d.duu.w;
    out.wuv = d.duv.w;
    out.wvv = d.dvv.w;
    out.fu = r.fu;
    out.fv = r.fv;
    out.R = d.c.R;
    out.wmin = d.c.wmin;
    auto Q = [&](int a, int b) { return d.c.q[a * (n + 1) + b].x; };
    // the weight of source index j (degree p) in raised index i (degree p + rise, rise 1 or 2):
    // C(p, j) C(rise, i - j) / C(p + rise, i) in closed form
    auto raised = [](int p, int rise, int j, int i) {
        const double a = i, P = p;
        if (rise == 1) return i == j ? (P + 1 - a) / (P + 1) : i == j + 1 ? a / (P + 1) : 0.0;
        const double den = (P + 2) * (P + 1);
        return i == j ? (P + 2 - a) * (P + 1 - a) / den
               : i == j + 1 ? 2 * a * (P + 2 - a) / den
               : i == j + 2 ? a * (a - 1) / den
                            : 0.0;
    };
    out.q.assign(static_cast<std::size_t>((m + 1) * (n + 1) * 9), 0.0);
    const double fuu = static_cast<double>(m) * (m - 1), fuv = static_cast<double>(m) * n,
                 fvv = static_cast<double>(n) * (n - 1);
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) {
            double* c = &out.q[(a * (n + 1) + b) * 9];
            for (int i = std::max(0, a - 2); m >= 2 && i <= std::min(a, m - 2); ++i) {  // Q_uu, raised by 2 in u
                const double w = fuu * raised(m - 2, 2, i, a);
                const double *q0 = Q(i, b), *q1 = Q(i + 1, b), *q2 = Q(i + 2, b);
                for (int k = 0; k < 3; ++k) c[k] += w * ((q2[k] + q0[k]) - 2 * q1[k]);
            }
            for (int i = std::max(0, a - 1); i <= std::min(a, m - 1); ++i)  // Q_uv, by 1 in u and v
                for (int j = std::max(0, b - 1); j <= std::min(b, n - 1); ++j) {
                    const double w = fuv * raised(m - 1, 1, i, a) * raised(n - 1, 1, j, b);
                    const double *q00 = Q(i, j), *q10 = Q(i + 1, j), *q01 = Q(i, j + 1), *q11 = Q(i + 1, j + 1);
                    for (int k = 0; k < 3; ++k) c[3 + k] += w * ((q11[k] + q00[k]) - (q10[k] + q01[k]));
                }
            for (int j = std::max(0, b - 2); n >= 2 && j <= std::min(b, n - 2); ++j) {  // Q_vv, by 2 in v
                const double w = fvv * raised(n - 2, 2, j, b);
                const double *q0 = Q(a, j), *q1 = Q(a, j + 1), *q2 = Q(a, j + 2);
                for (int k = 0; k < 3; ++k) c[6 + k] += w * ((q2[k] + q0[k]) - 2 * q1[k]);
            }
        }
    return out;
}
}  // namespace

// The quotient bound of a triangular net, on the whole net.
SurfaceBounds triangle_quotient_bounds(const NetPoint* P, int d) {
    SurfaceBounds out;
    Centred c = centre(P, (d + 1) * (d + 2) / 2);
    if (!c.ok) return no_bounds();
    auto at = [&](int j, int k) -> const NetPoint& { return c.q[f64::tri_index(j, k, d)]; };
    // dd1, ddd: along s - t (v up, w down, u fixed): differences b(j+1, k) - b(j, k+1) and
    // b(j+2, k) - 2 b(j+1, k+1) + b(j, k+2)
    Diff ds, dt, dss, dst, dtt, dd1, ddd, none;
    for (int k = 0; k <= d; ++k)
        for (int j = 0; j + k <= d; ++j) {
            if (j + k + 1 <= d) {
                first(ds, at(j + 1, k), at(j, k));
                first(dt, at(j, k + 1), at(j, k));
                first(dd1, at(j + 1, k), at(j, k + 1));
            }
            if (j + k + 2 <= d) {
                second(dss, at(j, k), at(j + 1, k), at(j + 2, k));
                second(dtt, at(j, k), at(j, k + 1), at(j, k + 2));
                mixed(dst, at(j, k), at(j + 1, k), at(j, k + 1), at(j + 1, k + 1));
                second(ddd, at(j + 2, k), at(j + 1, k + 1), at(j, k + 2));
            }
        }
    scale(ds, d);
    scale(dt, d);
    scale(dd1, d);
    const double dd = static_cast<double>(d) * (d - 1);
    scale(dss, dd);
    scale(dst, dd);
    scale(dtt, dd);
    scale(ddd, dd);
    Combined r = combine(c, ds, dt, dss, dst, dtt);
    out.uu = r.uu;
    out.uv = r.uv;
    out.vv = r.vv;
    out.dd = combine(c, dd1, none, ddd, none, none).uu;
    return out;
}


namespace {

// The curve (degree n, stride s) cut at 1/4, 1/2, 3/4 into kPieces ordered pieces: piece p is
// out[p * (n + 1) .. p * (n + 1) + n].
void split_curve(const H* c, int n, int s, H* out) {
    H whole[kMaxEvalDegree + 1], l[kMaxEvalDegree + 1], r[kMaxEvalDegree + 1];
    for (int i = 0; i <= n; ++i) whole[i] = c[i * s];
    halve(whole, n, 1, l, r);
    halve(l, n, 1, out, out + (n + 1));
    halve(r, n, 1, out + 2 * (n + 1), out + 3 * (n + 1));
}

std::vector<NetPoint> to_points(const H* c, int count) {
    std::vector<NetPoint> e(count);
    for (int i = 0; i < count; ++i) e[i] = euclidean(c[i]);
    return e;
}

void check_degree(int n) {
    if (n < 1 || n > kMaxEvalDegree)
        throw std::invalid_argument("net degrees must be between 1 and " + std::to_string(kMaxEvalDegree));
}

// The net with every weight scaled by the power of two that brings the largest |w| into
// [0.5, 1): the same surface, and, scaling by 2^k being exact, the same bits in every bound for
// weights in the normal range; but no overflow or underflow where the weights are far from 1
// (the numerator bounds take w^3: with all weights 1e-100 they came out 0, a level too low).
// Each net is scaled by its own weights only, so a shared side still gets the same arithmetic
// from both of its patches.
std::vector<NetPoint> unit_weights(const NetPoint* P, int count) {
    double top = 0;
    for (int i = 0; i < count; ++i) top = std::max(top, std::fabs(P[i].w));
    int e = 0;
    if (top > 0 && std::isfinite(top)) std::frexp(top, &e);
    std::vector<NetPoint> out(P, P + count);
    for (NetPoint& q : out) q.w = std::ldexp(q.w, -e);
    return out;
}

// A bound that came out NaN (overflow inside its arithmetic, inf - inf) bounds nothing: +inf,
// which the level search caps at max_level, where the max() over pieces would drop a NaN.
double or_infinite(double b) { return std::isnan(b) ? INFINITY : b; }

// Whether a net (homogeneous) can be bounded: every weight positive, every coordinate finite (a
// zero weight makes its point's coordinates 0/0 upstream). A net with some weight < 0 can still
// be positive on its domain; its pieces, nearer the weight function's values, often are, so
// this is asked of the pieces rather than of the whole net.
bool boundable(const H* c, int count) {
    for (int i = 0; i < count; ++i)
        if (!(c[i].h[3] > 0) || !std::isfinite(c[i].h[3]) || !std::isfinite(c[i].h[0]) || !std::isfinite(c[i].h[1]) ||
            !std::isfinite(c[i].h[2]))
            return false;
    return true;
}

}  // namespace

namespace {

bool constant_weights(const NetPoint* pts, int count) {
    for (int i = 0; i < count; ++i)
        if (pts[i].w != pts[0].w) return false;
    return true;
}

// The exact numerators of a rational net's second derivatives (degree (m, n); n = 0: a curve),
// S = P / w:
//   S_uu = (w^2 P_uu - 2 w w_u P_u + (2 w_u^2 - w w_uu) P) / w^3 (S_vv likewise),
//   S_uv = (w^2 P_uv - w w_v P_u - w w_u P_v + (2 w_u w_v - w w_uv) P) / w^3,
// each raised to the degree (3m, 3n) of w^3 and packed with it as homogeneous points
// (N_j, (w^3)_j). With every (w^3)_j > 0, N / w^3 = sum_j (B_j (w^3)_j / w^3) (N_j / (w^3)_j) is
// a convex combination of the N_j / (w^3)_j (the rational convex hull), so |S''| is at most
// their largest norm (hull_ratio). Restricted to a piece by de Casteljau, the nets bound that
// piece, in the whole net's parameters. Unlike the quotient bound this counts nothing twice,
// and it tends to the true sup as the pieces shrink. P is taken about the box centre (the
// numerators do not change: for P = w c they vanish).
struct NumeratorNets {
    bool ok = false;  // false when w^3 has a coefficient <= 0, or the degree is too high
    int a = 0, b = 0;            // (3m, 3n)
    std::vector<H> uu, uv, vv;   // (a + 1) (b + 1) points each, row-major; uv, vv empty for a curve
};

NumeratorNets numerator_nets(const NetPoint* pts, int m, int n) {
    NumeratorNets out;
    if (3 * m > 56 || 3 * n > 56) return out;  // the products' binomials are exact up to degree 56
    const int count = (m + 1) * (n + 1);
    const Centred q = centre(pts, count);
    Poly W = zero_tensor(m, n), P[3] = {zero_tensor(m, n), zero_tensor(m, n), zero_tensor(m, n)};
    for (int i = 0; i < count; ++i) {
        W.c[i] = q.q[i].w;
        for (int c = 0; c < 3; ++c) P[c].c[i] = q.q[i].x[c];
    }
    // A coordinate that is zero at every control point (the third, on screen) has a zero
    // numerator: its products are skipped (the same zeros).
    bool used[3];
    for (int c = 0; c < 3; ++c) used[c] = std::any_of(P[c].c.begin(), P[c].c.end(), [](double v) { return v != 0; });
    Poly W2 = zero_tensor(2 * m, 2 * n), W3 = zero_tensor(3 * m, 3 * n);
    add_product_tensor(W2, W, W, 1);
    add_product_tensor(W3, W2, W, 1);
    if (!(*std::min_element(W3.c.begin(), W3.c.end()) > 0)) return out;
    // N (3 components) raised to w^3's degree (the product with 1) and packed with w^3
    auto pack = [&](const Poly (&N)[3]) {
        Poly ones = zero_tensor(3 * m - N[0].a, 3 * n - N[0].b);
        for (double& c : ones.c) c = 1;
        std::vector<H> net(W3.c.size());
        for (int c = 0; c < 3; ++c) {
            Poly E = zero_tensor(3 * m, 3 * n);
            if (used[c]) add_product_tensor(E, N[c], ones, 1);
            for (std::size_t j = 0; j < net.size(); ++j) net[j].h[c] = E.c[j];
        }
        for (std::size_t j = 0; j < net.size(); ++j) net[j].h[3] = W3.c[j];
        return net;
    };
    out.a = 3 * m;
    out.b = 3 * n;
    const Poly Wu = derivative_u(W), Wv = derivative_v(W);
    Poly WWu = zero_tensor(2 * m - 1, 2 * n), Au = zero_tensor(2 * m - 2, 2 * n);
    add_product_tensor(WWu, W, Wu, 1);
    add_product_tensor(Au, Wu, Wu, 2);
    if (m >= 2) add_product_tensor(Au, W, derivative_u(Wu), -1);
    Poly Nuu[3];
    for (int c = 0; c < 3; ++c) {
        Nuu[c] = zero_tensor(3 * m - 2, 3 * n);
        if (!used[c]) continue;
        const Poly Pu = derivative_u(P[c]);
        if (m >= 2) add_product_tensor(Nuu[c], W2, derivative_u(Pu), 1);
        add_product_tensor(Nuu[c], WWu, Pu, -2);
        add_product_tensor(Nuu[c], Au, P[c], 1);
    }
    out.uu = pack(Nuu);
    out.ok = true;
    if (n == 0) return out;
    Poly WWv = zero_tensor(2 * m, 2 * n - 1), Av = zero_tensor(2 * m, 2 * n - 2), Auv = zero_tensor(2 * m - 1, 2 * n - 1);
    add_product_tensor(WWv, W, Wv, 1);
    add_product_tensor(Av, Wv, Wv, 2);
    if (n >= 2) add_product_tensor(Av, W, derivative_v(Wv), -1);
    add_product_tensor(Auv, Wu, Wv, 2);
    add_product_tensor(Auv, W, derivative_v(Wu), -1);
    Poly Nvv[3], Nuv[3];
    for (int c = 0; c < 3; ++c) {
        Nvv[c] = zero_tensor(3 * m, 3 * n - 2);
        Nuv[c] = zero_tensor(3 * m - 1, 3 * n - 1);
        if (!used[c]) continue;
        const Poly Pu = derivative_u(P[c]), Pv = derivative_v(P[c]);
        if (n >= 2) add_product_tensor(Nvv[c], W2, derivative_v(Pv), 1);
        add_product_tensor(Nvv[c], WWv, Pv, -2);
        add_product_tensor(Nvv[c], Av, P[c], 1);
        add_product_tensor(Nuv[c], W2, derivative_v(Pu), 1);
        add_product_tensor(Nuv[c], WWv, Pu, -1);
        add_product_tensor(Nuv[c], WWu, Pv, -1);
        add_product_tensor(Nuv[c], Auv, P[c], 1);
    }
    out.vv = pack(Nvv);
    out.uv = pack(Nuv);
    return out;
}

// max_j |N_j| / (w^3)_j of a packed numerator net (infinite if some (w^3)_j is not positive).
double hull_ratio(const H* net, int count) {
    double m = 0;
    for (int j = 0; j < count; ++j) {
        if (!(net[j].h[3] > 0)) return INFINITY;
        const double* q = net[j].h;
        m = std::max(m, std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / q[3]);
    }
    return m;
}

// hull_ratio of one of the three numerators packed 10 doubles a coefficient (TensorNetBounds:
// N_uu, N_uv, N_vv at `offset` 0, 3, 6, and (w^3)_j), the same arithmetic.
double packed_hull_ratio(const double* num, int count, int offset) {
    double m = 0;
    for (int j = 0; j < count; ++j) {
        const double* q = num + j * 10;
        if (!(q[9] > 0)) return INFINITY;
        const double* x = q + offset;
        m = std::max(m, std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]) / q[9]);
    }
    return m;
}

// max_j |N_j| / D_j for a triangular vector numerator N raised to the degree of D (the rational
// convex hull, as numerator_nets; every D_j > 0).
double triangle_hull_ratio(const Poly (&N)[3], const Poly& D) {
    Poly ones = zero_triangle(D.a - N[0].a);
    for (double& c : ones.c) c = 1;
    Poly E[3];
    for (int c = 0; c < 3; ++c) {
        E[c] = zero_triangle(D.a);
        add_product_triangle(E[c], N[c], ones, 1);
    }
    double m = 0;
    for (std::size_t j = 0; j < D.c.size(); ++j)
        m = std::max(m, std::sqrt(E[0].c[j] * E[0].c[j] + E[1].c[j] * E[1].c[j] + E[2].c[j] * E[2].c[j]) / D.c[j]);
    return m;
}

// The same for a triangular net of degree d (derivatives along s and t).
SurfaceBounds triangle_numerator_bounds(const NetPoint* pts, int d) {
    SurfaceBounds out;
    if (3 * d > 56) {
        out.ok = false;
        return out;
    }
    const int count = (d + 1) * (d + 2) / 2;
    const Centred q = centre(pts, count);
    Poly W = zero_triangle(d), P[3] = {zero_triangle(d), zero_triangle(d), zero_triangle(d)};
    for (int i = 0; i < count; ++i) {
        W.c[i] = q.q[i].w;
        for (int c = 0; c < 3; ++c) P[c].c[i] = q.q[i].x[c];
    }
    Poly W2 = zero_triangle(2 * d), W3 = zero_triangle(3 * d);
    add_product_triangle(W2, W, W, 1);
    add_product_triangle(W3, W2, W, 1);
    const double w3min = *std::min_element(W3.c.begin(), W3.c.end());
    if (!(w3min > 0) || d < 1) {
        out.ok = false;
        return out;
    }
    const Poly Ws = derivative_s(W), Wt = derivative_t(W);
    Poly WWs = zero_triangle(2 * d - 1), WWt = zero_triangle(2 * d - 1);
    add_product_triangle(WWs, W, Ws, 1);
    add_product_triangle(WWt, W, Wt, 1);
    Poly As = zero_triangle(2 * d - 2), At = zero_triangle(2 * d - 2), Ast = zero_triangle(2 * d - 2);
    add_product_triangle(As, Ws, Ws, 2);
    add_product_triangle(At, Wt, Wt, 2);
    add_product_triangle(Ast, Ws, Wt, 2);
    if (d >= 2) {
        add_product_triangle(As, W, derivative_s(Ws), -1);
        add_product_triangle(At, W, derivative_t(Wt), -1);
        add_product_triangle(Ast, W, derivative_t(Ws), -1);
    }
    Poly Nss[3], Ntt[3], Nst[3];
    for (int c = 0; c < 3; ++c) {
        const Poly Ps = derivative_s(P[c]), Pt = derivative_t(P[c]);
        Nss[c] = zero_triangle(3 * d - 2);
        Ntt[c] = zero_triangle(3 * d - 2);
        Nst[c] = zero_triangle(3 * d - 2);
        if (d >= 2) {
            add_product_triangle(Nss[c], W2, derivative_s(Ps), 1);
            add_product_triangle(Ntt[c], W2, derivative_t(Pt), 1);
            add_product_triangle(Nst[c], W2, derivative_t(Ps), 1);
        }
        add_product_triangle(Nss[c], WWs, Ps, -2);
        add_product_triangle(Ntt[c], WWt, Pt, -2);
        add_product_triangle(Nst[c], WWt, Ps, -1);
        add_product_triangle(Nst[c], WWs, Pt, -1);
        add_product_triangle(Nss[c], As, P[c], 1);
        add_product_triangle(Ntt[c], At, P[c], 1);
        add_product_triangle(Nst[c], Ast, P[c], 1);
    }
    out.uu = triangle_hull_ratio(Nss, W3);
    out.vv = triangle_hull_ratio(Ntt, W3);
    out.uv = triangle_hull_ratio(Nst, W3);
    // along s - t: S_ss - 2 S_st + S_tt, whose numerator is the same combination of the three
    Poly Ndd[3];
    for (int c = 0; c < 3; ++c) {
        Ndd[c] = Nss[c];
        for (std::size_t i = 0; i < Ndd[c].c.size(); ++i) Ndd[c].c[i] += Ntt[c].c[i] - 2 * Nst[c].c[i];
    }
    out.dd = triangle_hull_ratio(Ndd, W3);
    return out;
}

}  // namespace

std::vector<CurvePiece> curve_pieces(const NetPoint* P, int n, bool numerators) {
    const std::vector<NetPoint> scaled = unit_weights(P, n + 1);
    P = scaled.data();
    std::vector<CurvePiece> out;
    check_degree(n);
    std::vector<H> h(n + 1), parts(kPieces * (n + 1));
    for (int i = 0; i <= n; ++i) h[i] = homogeneous(P[i]);
    split_curve(h.data(), n, 1, parts.data());
    if (!boundable(parts.data(), kPieces * (n + 1))) {
        out.push_back({false, INFINITY, std::vector<NetPoint>(P, P + n + 1), {}});
        return out;
    }
    NumeratorNets num;
    if (numerators && !constant_weights(P, n + 1)) num = numerator_nets(P, n, 0);
    std::vector<H> num_parts;
    if (num.ok) {
        num_parts.resize(kPieces * (num.a + 1));
        split_curve(num.uu.data(), num.a, 1, num_parts.data());
    }
    const double k2 = static_cast<double>(kPieces) * kPieces;
    for (int p = 0; p < kPieces; ++p) {
        CurvePiece piece;
        piece.pts = to_points(parts.data() + p * (n + 1), n + 1);
        CurveBounds b = curve_bounds_net(piece.pts.data(), n);
        piece.ok = b.ok;
        // the numerator nets bound C'' in the whole curve's parameter: over k2 in the piece's
        if (b.ok && num.ok) b.second = std::min(b.second, hull_ratio(num_parts.data() + p * (num.a + 1), num.a + 1) / k2);
        piece.second = or_infinite(k2 * b.second);
        out.push_back(std::move(piece));
    }
    return out;
}

CurveBounds curve_bounds(const NetPoint* P, int n) {
    CurveBounds out;
    for (const CurvePiece& c : curve_pieces(P, n, true)) {
        out.ok = out.ok && c.ok;
        out.second = std::max(out.second, c.second);
    }
    return out;
}

namespace {
// A net with a piece that is not boundable has no bound: one whole piece, !ok.
std::vector<SurfacePiece> unbounded_piece(const NetPoint* P, int count) {
    SurfacePiece whole;
    whole.b = no_bounds();
    whole.pts.assign(P, P + count);
    return {whole};
}
}  // namespace

std::vector<SurfacePiece> tensor_pieces(const NetPoint* P, int m, int n, bool numerators) {
    return TensorNetBounds(P, m, n, numerators).pieces();
}

SurfaceBounds tensor_bounds(const NetPoint* P, int m, int n) {
    SurfaceBounds out;
    for (const SurfacePiece& c : tensor_pieces(P, m, n, true)) {
        out.ok = out.ok && c.b.ok;
        out.uu = std::max(out.uu, c.b.uu);
        out.uv = std::max(out.uv, c.b.uv);
        out.vv = std::max(out.vv, c.b.vv);
    }
    return out;
}

namespace {

// De Casteljau at t of n + 1 rows of `width` doubles (each column a curve), in place: their
// part on [0, t] (`low`) or on [t, 1]. Each step is (1 - t) a + t b on every double of a row.
void cut_rows(double* c, int n, long width, double t, bool low) {
    // The part on [t, 1] is the work array itself (after step r its row n - r is final); the
    // part on [0, t] takes each step's first row.
    std::vector<double> part(low ? (n + 1) * width : 0);
    for (int r = 0; r <= n; ++r) {
        if (low) std::copy(c, c + width, part.begin() + r * width);
        for (int i = 0; i + r < n; ++i) {
            double* __restrict a = c + i * width;
            const double* __restrict b = c + (i + 1) * width;
            for (long e = 0; e < width; ++e) a[e] = (1 - t) * a[e] + t * b[e];
        }
    }
    if (low) std::copy(part.begin(), part.end(), c);
}

void pack(const std::vector<H>& h, std::vector<double>& flat) {
    flat.clear();
    for (const H& q : h) flat.insert(flat.end(), q.h, q.h + 4);
}

// The region of the net (degree (m, n), points of `dim` doubles) within `depth` of side `side`,
// cut into kPieces along the side: piece k at out + k * count * dim.
void strip_net(const std::vector<double>& net, int m, int n, int dim, int side, double depth, double* out) {
    static_assert(kPieces == 4, "quarter_rows cuts into four");
    const long size = static_cast<long>(m + 1) * (n + 1) * dim;
    const bool low = side == 0 || side == 3, along_u = side % 2 == 0;
    const double t = low ? depth : 1 - depth;
    std::vector<double> h = net, across(size);
    if (along_u) {  // cut across v (the columns laid out as rows), then along u (the rows)
        transpose_points(h.data(), m + 1, n + 1, dim, across.data());
        cut_rows(across.data(), n, static_cast<long>(m + 1) * dim, t, low);
        transpose_points(across.data(), n + 1, m + 1, dim, h.data());
        quarter_rows(h.data(), m, static_cast<long>(n + 1) * dim, out);
    } else {  // across u (the rows), then along v (the columns laid out as rows)
        cut_rows(h.data(), m, static_cast<long>(n + 1) * dim, t, low);
        std::vector<double> parts(kPieces * size);
        transpose_points(h.data(), m + 1, n + 1, dim, across.data());
        quarter_rows(across.data(), n, static_cast<long>(m + 1) * dim, parts.data());
        for (int p = 0; p < kPieces; ++p)
            transpose_points(parts.data() + p * size, n + 1, m + 1, dim, out + p * size);
    }
}

}  // namespace

namespace {
// A piece's diagonal bound: the quotient rule's from its net (a patch's (a, c) is the piece's
// (su a, sv c)) and, with the piece's packed numerator nets `num` (all three over one w^3), theirs;
// a piece where some (w^3)_j is not positive keeps the quotient rule alone.
std::shared_ptr<const DiagonalSecond> diagonal_piece(const TensorDiffs& diffs, int m, int n, double su, double sv,
                                                    const std::shared_ptr<const std::vector<double>>& cells,
                                                    std::size_t at, int num_count) {
    auto d = std::make_shared<DiagonalSecond>(diagonal_second(diffs, m, n));
    d->su = su;
    d->sv = sv;
    if (!cells) return d;
    const double* num = cells->data() + at;
    for (int j = 0; j < num_count; ++j)
        if (!(num[j * 10 + 9] > 0)) return d;
    d->num_owner = cells;
    d->num = num;
    d->num_size = static_cast<std::size_t>(num_count) * 10;
    return d;
}
}  // namespace

TensorNetBounds::TensorNetBounds(const NetPoint* P, int m, int n, bool numerators) : m_(m), n_(n) {
    check_degree(m);
    check_degree(n);
    const int count = (m + 1) * (n + 1);
    scaled_ = unit_weights(P, count);
    std::vector<H> h(count);
    for (int i = 0; i < count; ++i) h[i] = homogeneous(scaled_[i]);
    pack(h, net_);
    if (!numerators || constant_weights(scaled_.data(), count)) return;
    const NumeratorNets num = numerator_nets(scaled_.data(), m, n);
    if (!num.ok) return;
    a_ = num.a;
    b_ = num.b;
    // one net of 10 doubles a coefficient, cut once: the three share w^3 (numerator_nets)
    num_.resize(num.uu.size() * 10);
    for (std::size_t j = 0; j < num.uu.size(); ++j) {
        for (int e = 0; e < 3; ++e) {
            num_[j * 10 + e] = num.uu[j].h[e];
            num_[j * 10 + 3 + e] = num.uv[j].h[e];
            num_[j * 10 + 6 + e] = num.vv[j].h[e];
        }
        num_[j * 10 + 9] = num.uu[j].h[3];
    }
}

std::vector<SurfacePiece> TensorNetBounds::pieces() const {
    static_assert(kPieces == 4, "quarter_net cuts into four");
    const int m = m_, n = n_, count = (m + 1) * (n + 1);
    std::vector<H> cells(kPieces * kPieces * count);
    quarter_net(net_.data(), m, n, 4, doubles(cells.data()));
    if (!boundable(cells.data(), static_cast<int>(cells.size()))) return unbounded_piece(scaled_.data(), count);
    const bool num = a_ > 0;
    const int num_count = (a_ + 1) * (b_ + 1);
    std::shared_ptr<std::vector<double>> num_cells;
    if (num) {
        num_cells = std::make_shared<std::vector<double>>(kPieces * kPieces * num_count * 10);
        quarter_net(num_.data(), a_, b_, 10, num_cells->data());
    }
    const double k2 = static_cast<double>(kPieces) * kPieces;
    std::vector<SurfacePiece> out(kPieces * kPieces);
    for (int k = 0; k < kPieces * kPieces; ++k) {
        SurfacePiece& piece = out[k];
        piece.pts = to_points(cells.data() + k * count, count);
        const TensorDiffs diffs = tensor_diffs(piece.pts.data(), m, n);
        SurfaceBounds b = diff_bounds(diffs);
        const std::size_t at = static_cast<std::size_t>(k) * num_count * 10;
        const double* piece_num = num ? num_cells->data() + at : nullptr;
        if (b.ok && num) {  // in the whole patch's parameters: over k2 in the piece's
            b.uu = std::min(b.uu, packed_hull_ratio(piece_num, num_count, 0) / k2);
            b.uv = std::min(b.uv, packed_hull_ratio(piece_num, num_count, 3) / k2);
            b.vv = std::min(b.vv, packed_hull_ratio(piece_num, num_count, 6) / k2);
        }
        piece.b.ok = b.ok;
        piece.b.uu = or_infinite(k2 * b.uu);
        piece.b.uv = or_infinite(k2 * b.uv);
        piece.b.vv = or_infinite(k2 * b.vv);
        if (b.ok) piece.diagonal = diagonal_piece(diffs, m, n, kPieces, kPieces, num_cells, at, num_count);
    }
    return out;
}

double DiagonalSecond::along(double a, double c) const {
    // in the piece's parameters for the quotient rule's part
    const double pa = su * a, pc = sv * c, xa = pa * pa, xm = 2 * pa * pc, xc = pc * pc;
    double top = 0;  // the largest |Q_dd| coefficient, squared
    for (std::size_t j = 0; j < q.size(); j += 9) {
        double s2 = 0;
        for (int k = 0; k < 3; ++k) {
            const double v = xa * q[j + k] + xm * q[j + 3 + k] + xc * q[j + 6 + k];
            s2 += v * v;
        }
        top = std::max(top, s2);
    }
    const double ra = std::fabs(pa), rc = std::fabs(pc);
    const double fd = ra * fu + rc * fv, wd = ra * wu + rc * wv, wdd = xa * wuu + 2 * ra * rc * wuv + xc * wvv;
    double bound = (std::sqrt(top) + 2 * wd * fd + wdd * R) / wmin;
    if (num) {
        const double na = a * a, nm = 2 * a * c, nc = c * c;
        double ratio = 0;  // the numerators' largest |N_dd,j| / (w^3)_j, squared
        for (std::size_t j = 0; j < num_size; j += 10) {
            double s2 = 0;
            for (int k = 0; k < 3; ++k) {
                const double v = na * num[j + k] + nm * num[j + 3 + k] + nc * num[j + 6 + k];
                s2 += v * v;
            }
            ratio = std::max(ratio, s2 / (num[j + 9] * num[j + 9]));
        }
        bound = std::min(bound, std::sqrt(ratio));
    }
    return or_infinite(bound);
}

double tensor_direction_bound(const SurfacePiece& p, double a, double c) {
    const double sum = a * a * p.b.uu + 2 * std::fabs(a * c) * p.b.uv + c * c * p.b.vv;
    return p.diagonal ? std::min(sum, p.diagonal->along(a, c)) : sum;
}

std::vector<SurfacePiece> TensorNetBounds::strip(int side, double depth) const {
    if (side < 0 || side > 3 || !(depth > 0 && depth <= 1))
        throw std::invalid_argument("a strip needs a side 0..3 and a depth in (0, 1]");
    const int count = (m_ + 1) * (n_ + 1);
    std::vector<H> cells(kPieces * count);
    strip_net(net_, m_, n_, 4, side, depth, doubles(cells.data()));
    if (!boundable(cells.data(), static_cast<int>(cells.size()))) return {};
    const bool num = a_ > 0;
    const int num_count = (a_ + 1) * (b_ + 1);
    std::shared_ptr<std::vector<double>> num_cells;
    if (num) {
        num_cells = std::make_shared<std::vector<double>>(kPieces * num_count * 10);
        strip_net(num_, a_, b_, 10, side, depth, num_cells->data());
    }
    // from a piece's parameters to the patch's: kPieces along the side, 1 / depth across
    const double along = kPieces, across = 1 / depth;
    const double fu = side % 2 == 0 ? along : across, fv = side % 2 == 0 ? across : along;
    std::vector<SurfacePiece> out(kPieces);
    for (int k = 0; k < kPieces; ++k) {
        SurfacePiece& piece = out[k];
        piece.pts = to_points(cells.data() + k * count, count);
        const TensorDiffs diffs = tensor_diffs(piece.pts.data(), m_, n_);
        const SurfaceBounds b = diff_bounds(diffs);
        double uu = fu * fu * b.uu, uv = fu * fv * b.uv, vv = fv * fv * b.vv;
        const std::size_t at = static_cast<std::size_t>(k) * num_count * 10;
        const double* piece_num = num ? num_cells->data() + at : nullptr;
        if (b.ok && num) {  // the numerator nets are in the patch's parameters already
            uu = std::min(uu, packed_hull_ratio(piece_num, num_count, 0));
            uv = std::min(uv, packed_hull_ratio(piece_num, num_count, 3));
            vv = std::min(vv, packed_hull_ratio(piece_num, num_count, 6));
        }
        piece.b.ok = b.ok;
        piece.b.uu = or_infinite(uu);
        piece.b.uv = or_infinite(uv);
        piece.b.vv = or_infinite(vv);
        if (b.ok) piece.diagonal = diagonal_piece(diffs, m_, n_, fu, fv, num_cells, at, num_count);
    }
    return out;
}

namespace {
// The bounds of a net's own pieces, the largest of them, scaled by fu and fv from the net's
// parameters to a patch's of which it is a piece.
SurfaceBounds scaled_piece_bounds(const NetPoint* P, int m, int n, bool numerators, double fu, double fv) {
    SurfaceBounds out;
    for (const SurfacePiece& c : TensorNetBounds(P, m, n, numerators).pieces()) {
        out.ok = out.ok && c.b.ok;
        out.uu = std::max(out.uu, c.b.uu);
        out.uv = std::max(out.uv, c.b.uv);
        out.vv = std::max(out.vv, c.b.vv);
    }
    out.uu = or_infinite(fu * fu * out.uu);
    out.uv = or_infinite(fu * fv * out.uv);
    out.vv = or_infinite(fv * fv * out.vv);
    return out;
}
}  // namespace

SurfaceBounds strip_piece_bounds(const NetPoint* P, int m, int n, bool numerators, int side, double depth) {
    const double along = kPieces, across = 1 / depth;  // as TensorNetBounds::strip
    return scaled_piece_bounds(P, m, n, numerators, side % 2 == 0 ? along : across, side % 2 == 0 ? across : along);
}

SurfaceBounds tensor_piece_bounds(const NetPoint* P, int m, int n, bool numerators) {
    return scaled_piece_bounds(P, m, n, numerators, kPieces, kPieces);
}

SurfaceBounds triangle_bounds(const NetPoint* P, int d) {
    const std::vector<NetPoint> scaled = unit_weights(P, (d + 1) * (d + 2) / 2);
    P = scaled.data();
    SurfaceBounds q = triangle_quotient_bounds(P, d);
    const int count = (d + 1) * (d + 2) / 2;
    bool varying = false;
    for (int i = 1; i < count; ++i) varying = varying || P[i].w != P[0].w;
    if (q.ok && varying) {
        const SurfaceBounds e = triangle_numerator_bounds(P, d);
        if (e.ok) {
            q.uu = std::min(q.uu, e.uu);
            q.uv = std::min(q.uv, e.uv);
            q.vv = std::min(q.vv, e.vv);
            q.dd = std::min(q.dd, e.dd);
        }
    }
    return q;
}

namespace {

// The sub-triangle with barycentric corners (a, b, c) of a homogeneous triangular net
// (triangle_split.hpp's sub_triangle_net: the blossom at a^i b^j c^k, steps shared).
std::vector<H> sub_triangle(const std::vector<H>& net, int d, const double* a, const double* b, const double* c) {
    std::vector<H> out(net.size());
    sub_triangle_net(reinterpret_cast<const double*>(net.data()), d, a, b, c, reinterpret_cast<double*>(out.data()));
    return out;
}

// The corners of the four midpoint sub-triangles, in the parent's barycentric coordinates.
const double kSplitCorners[4][3][3] = {{{1, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}},
                                       {{0.5, 0.5, 0}, {0, 1, 0}, {0, 0.5, 0.5}},
                                       {{0.5, 0, 0.5}, {0, 0.5, 0.5}, {0, 0, 1}},
                                       {{0, 0.5, 0.5}, {0.5, 0, 0.5}, {0.5, 0.5, 0}}};

// The four midpoint sub-triangles, each with its local (s, t) along +-(global s, t) / 2, so
// their second derivatives are the global ones over 4 (the centre one is turned by half a turn).
std::vector<std::vector<H>> split_triangle(const std::vector<H>& net, int d) {
    std::vector<std::vector<H>> out;
    for (const auto& c : kSplitCorners) out.push_back(sub_triangle(net, d, c[0], c[1], c[2]));
    return out;
}

// Where a piece lies: the least v, w and v + w over its corners (barycentric (u, v, w), the
// exponents of tri_index's (i, j, k)) on the lattice of step 1 / kPieces.
struct PieceCorners {
    double c[3][3];
};
PieceCorners sub_corners(const PieceCorners& parent, int which) {
    PieceCorners out{};
    for (int k = 0; k < 3; ++k)
        for (int e = 0; e < 3; ++e)
            for (int q = 0; q < 3; ++q) out.c[k][e] += kSplitCorners[which][k][q] * parent.c[q][e];
    return out;
}
void set_lattice_cell(const PieceCorners& pc, int cell[3]) {
    for (int a = 0; a < 3; ++a) cell[a] = kPieces;
    for (const auto& corner : pc.c) {
        const double coord[3] = {corner[1], corner[2], corner[1] + corner[2]};
        for (int a = 0; a < 3; ++a) cell[a] = std::min(cell[a], static_cast<int>(std::lround(coord[a] * kPieces)));
    }
}

}  // namespace

std::vector<SurfacePiece> triangle_pieces(const NetPoint* P, int d) {
    const int count = (d + 1) * (d + 2) / 2;
    const std::vector<NetPoint> scaled = unit_weights(P, count);
    P = scaled.data();
    std::vector<SurfacePiece> out;
    std::vector<std::vector<H>> nets(1);
    std::vector<PieceCorners> corners{{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}};
    for (int i = 0; i < count; ++i) nets[0].push_back(homogeneous(P[i]));
    for (int level = 0; level < 2; ++level) {  // 16 pieces
        std::vector<std::vector<H>> next;
        std::vector<PieceCorners> next_corners;
        for (std::size_t k = 0; k < nets.size(); ++k) {
            for (auto& q : split_triangle(nets[k], d)) next.push_back(q);
            for (int which = 0; which < 4; ++which) next_corners.push_back(sub_corners(corners[k], which));
        }
        nets.swap(next);
        corners.swap(next_corners);
    }
    for (const auto& n : nets)
        if (!boundable(n.data(), count)) return unbounded_piece(P, count);
    for (std::size_t k = 0; k < nets.size(); ++k) {
        const std::vector<H>& n = nets[k];
        SurfacePiece piece;
        set_lattice_cell(corners[k], piece.cell);
        piece.pts = to_points(n.data(), static_cast<int>(n.size()));
        piece.b = triangle_piece_bounds(piece.pts.data(), d);
        out.push_back(std::move(piece));
    }
    return out;
}

SurfaceBounds triangle_piece_bounds(const NetPoint* P, int d) {
    const double k2 = 16;  // two halvings: derivatives over 4 each time
    const SurfaceBounds b = triangle_bounds(P, d);
    SurfaceBounds out;
    out.ok = b.ok;
    out.uu = or_infinite(k2 * b.uu);
    out.uv = or_infinite(k2 * b.uv);
    out.vv = or_infinite(k2 * b.vv);
    out.dd = or_infinite(k2 * b.dd);
    return out;
}

std::vector<TriangleStripPiece> triangle_strip(const NetPoint* P, int d, int side, double depth) {
    const int count = (d + 1) * (d + 2) / 2;
    const std::vector<NetPoint> scaled = unit_weights(P, count);
    std::vector<H> net;
    for (int i = 0; i < count; ++i) net.push_back(homogeneous(scaled[i]));
    const int A = kTriangleSide[side][0], B = kTriangleSide[side][1], D = kTriangleSide[side][2];
    // the point at position t along the side and distance z from it, barycentric
    auto at = [&](double t, double z, double* bary) {
        bary[A] = (1 - z) * (1 - t);
        bary[B] = (1 - z) * t;
        bary[D] = z;
    };
    std::vector<TriangleStripPiece> out;
    for (int k = 0; k < kPieces; ++k) {
        const double t0 = static_cast<double>(k) / kPieces, t1 = static_cast<double>(k + 1) / kPieces;
        double p0[3], p1[3], q0[3], q1[3];
        at(t0, 0, p0);
        at(t1, 0, p1);
        at(t0, depth, q0);
        at(t1, depth, q1);
        // each with one edge along the side (its s) and one on a ray (its t): a vector along the
        // side or across it keeps its size in the piece's parameters (a piece whose axes were
        // a side and a diagonal of the trapezoid bounded a short vector across the thin strip
        // by the sup along the diagonal, and fans never converged to the side's own bound)
        const double* corners[2][3] = {{p0, p1, q0}, {q1, q0, p1}};
        for (const auto& c : corners) {
            const std::vector<H> sub = sub_triangle(net, d, c[0], c[1], c[2]);
            if (!boundable(sub.data(), count)) return {};
            TriangleStripPiece piece;
            piece.piece.pts = to_points(sub.data(), count);
            piece.piece.b = triangle_bounds(piece.piece.pts.data(), d);
            // (s, t) = (v, w): the local axes are the edges a -> b and a -> c
            const double J[2][2] = {{c[1][1] - c[0][1], c[2][1] - c[0][1]}, {c[1][2] - c[0][2], c[2][2] - c[0][2]}};
            const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
            piece.piece.b.ok = piece.piece.b.ok && det != 0;
            piece.to_local[0][0] = J[1][1] / det;
            piece.to_local[0][1] = -J[0][1] / det;
            piece.to_local[1][0] = -J[1][0] / det;
            piece.to_local[1][1] = J[0][0] / det;
            piece.lo = t0;
            piece.hi = t1;
            out.push_back(std::move(piece));
        }
    }
    return out;
}

namespace {
// How many consecutive pieces (of kPieces) one of N equal segments can overlap.
int window(long N) {
    if (N >= kPieces) return 2;
    return static_cast<int>(std::min<long>(kPieces, (kPieces + N - 1) / N + 1));
}
}  // namespace

namespace {
// views: each piece's (null: none off the view, none clamped).
long curve_level_windows(const std::vector<double>& second, const std::vector<double>& eps,
                         const std::vector<PieceView>* views, long max_level, bool* clamped) {
    const int P = static_cast<int>(second.size());
    // fits(N), and with `clamped` whether a window it must meet holds a clamped piece (then
    // every window is looked at)
    auto fits = [&](long N, bool* clamped_window) {
        const int w = P == 1 ? 1 : window(N);
        bool all = true;
        for (int i = 0; i + w <= P; ++i) {
            double M = 0;
            WindowTolerance tol;
            for (int j = i; j < i + w; ++j) {
                M = std::max(M, second[j]);
                tol.add(views ? (*views)[j] : PieceView(), eps[j]);
            }
            if (clamped_window && tol.clamped_in_use()) *clamped_window = true;
            if (!(M / (8.0 * static_cast<double>(N) * N) <= tol.eps())) {
                if (!clamped_window) return false;
                all = false;
            }
        }
        return all;
    };
    if (clamped) *clamped = false;
    if (!fits(max_level, nullptr)) {
        if (clamped) fits(max_level, clamped);  // every window is in use at the cap
        return 0;
    }
    long lo = 1, hi = max_level;  // fits is monotone in N (the bound and the windows shrink)
    while (lo < hi) {
        const long mid = (lo + hi) / 2;
        if (fits(mid, nullptr)) hi = mid;
        else lo = mid + 1;
    }
    if (clamped) fits(lo, clamped);
    return lo;
}
}  // namespace

long curve_level_pieces(const std::vector<double>& second, const std::vector<double>& eps, long max_level) {
    return curve_level_windows(second, eps, nullptr, max_level, nullptr);
}

long curve_level_pieces(const std::vector<CurvePiece>& pieces, const std::vector<double>& eps, long max_level,
                        bool* clamped) {
    std::vector<double> second;
    std::vector<PieceView> views;
    for (const CurvePiece& p : pieces) {
        second.push_back(p.second);
        views.push_back(p.view);
    }
    return curve_level_windows(second, eps, &views, max_level, clamped);
}

double tensor_cell_bound(double Mu, double Mv, double Md, double Muv, bool thin) {
    const double M[3] = {Mu, Mv, thin ? Md + (Mu + Mv) / 4 : Md};
    return std::min((Mu + 2 * Muv + Mv) / 8, edge_interp_bound(M));
}

void tensor_levels_pieces(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps, long max_level,
                          long* nu, long* nv, long* square, bool* clamped, bool* clamped_square, const long* edges) {
    const int side = pieces.size() == 1 ? 1 : kPieces;
    // Each window's largest sups and least tolerance, per window shape (wu x wv pieces): the
    // shape depends on the levels only through window(), so these are made once.
    struct Window {
        double uu, uv, vv, e;
        bool clamped;  // a clamped piece's tolerance in use (WindowTolerance)
    };
    Window windows[kPieces + 1][kPieces + 1][kPieces * kPieces];
    int count[kPieces + 1][kPieces + 1] = {};
    for (int wu = 1; wu <= side; ++wu)
        for (int wv = 1; wv <= side; ++wv)
            for (int i = 0; i + wu <= side; ++i)
                for (int j = 0; j + wv <= side; ++j) {
                    Window w{0, 0, 0, INFINITY, false};
                    WindowTolerance tol;
                    for (int a = i; a < i + wu; ++a)
                        for (int b = j; b < j + wv; ++b) {
                            const SurfacePiece& p = pieces[a * side + b];
                            w.uu = std::max(w.uu, p.b.uu);
                            w.uv = std::max(w.uv, p.b.uv);
                            w.vv = std::max(w.vv, p.b.vv);
                            tol.add(p.view, eps[a * side + b]);
                        }
                    w.e = tol.eps();
                    w.clamped = tol.clamped_in_use();
                    windows[wu][wv][count[wu][wv]++] = w;
                }
    // u = 0: the v terms alone, one piece wide in u, which every grid (u, v) that fits also
    // meets (each such window lies in one of its windows): a floor for the least v.
    auto fits = [&](long u, long v) {
        const int wu = side == 1 || u == 0 ? 1 : window(u), wv = side == 1 ? 1 : window(v);
        const double du = static_cast<double>(u), dv = static_cast<double>(v);
        for (int k = 0; k < count[wu][wv]; ++k) {
            const Window& w = windows[wu][wv][k];
            const double bound = u == 0 ? w.vv / (dv * dv) : w.uu / (du * du) + 2 * w.uv / (du * dv) + w.vv / (dv * dv);
            if (!(bound / 8 <= w.e)) return false;
        }
        return true;
    };
    // The least v in [lo, hi] with fits(u, v), given fits(u, hi) (fits is monotone in v).
    auto least_v = [&](long u, long lo, long hi) {
        while (lo < hi) {
            const long mid = (lo + hi) / 2;
            if (fits(u, mid)) hi = mid;
            else lo = mid + 1;
        }
        return lo;
    };
    // whether the windows that levels (u, v) must meet hold a clamped piece's tolerance
    auto clamped_windows = [&](long u, long v) {
        const int wu = side == 1 ? 1 : window(u), wv = side == 1 ? 1 : window(v);
        for (int k = 0; k < count[wu][wv]; ++k)
            if (windows[wu][wv][k].clamped) return true;
        return false;
    };
    *nu = *nv = 0;
    if (square) *square = 0;
    if (clamped) *clamped = false;
    if (clamped_square) *clamped_square = false;
    if (!fits(max_level, max_level)) {  // every window is in use at the cap
        if (clamped) *clamped = clamped_windows(max_level, max_level);
        if (clamped_square) *clamped_square = clamped_windows(max_level, max_level);
        return;
    }
    if (square) {  // fits(n, n) is monotone in n too
        long lo = 1, hi = max_level;
        while (lo < hi) {
            const long mid = (lo + hi) / 2;
            if (fits(mid, mid)) hi = mid;
            else lo = mid + 1;
        }
        *square = lo;
    }
    // fits is monotone in both levels (the bound and the windows shrink as a level rises), so
    // the least nv for each nu never grows with nu, nor falls below the floor: one walk down
    // it. Keep the pair with the fewest cells.
    const long v_floor = least_v(0, 1, max_level);
    long best_u = max_level, best_v = max_level, v = 0;
    for (long u = 1; u <= max_level && u * v_floor <= best_u * best_v; ++u) {
        if (v == 0) {  // no nu has fitted yet
            if (!fits(u, max_level)) continue;
            v = least_v(u, v_floor, max_level);
        } else {
            while (v > v_floor && fits(u, v - 1)) --v;
        }
        if (u * v < best_u * best_v || (u * v == best_u * best_v && std::max(u, v) < std::max(best_u, best_v))) {
            best_u = u;
            best_v = v;
        }
    }
    if (edges) {
        // The grid stitch_tensor makes, and grids of at least 2 x 2 with fewer cells that the
        // edge-direction bound certifies (tensor_levels_pieces in net_bounds.hpp). That bound is
        // not monotone in the levels (the diagonal turns with nu / nv), so each candidate is
        // checked as it is; the sups along u and v alone are a monotone floor under both
        // bounds (each is at least max(M_u, M_v) / 8), which sets where each nv search starts.
        const long eu = std::max({edges[0], edges[2], 1L}), ev = std::max({edges[1], edges[3], 1L});
        best_u = std::max(best_u, eu);
        best_v = std::max(best_v, ev);
        const bool diagonals = side == kPieces && std::all_of(pieces.begin(), pieces.end(), [](const SurfacePiece& p) {
            return p.diagonal != nullptr;
        });
        auto floor_fits = [&](long u, long v) {
            const int wu = window(u), wv = window(v);
            const double du = static_cast<double>(u), dv = static_cast<double>(v);
            for (int k = 0; k < count[wu][wv]; ++k) {
                const Window& w = windows[wu][wv][k];
                if (!(std::max(w.uu / (du * du), w.vv / (dv * dv)) / 8 <= w.e)) return false;
            }
            return true;
        };
        std::vector<double> g(pieces.size());
        auto diagonal_fits = [&](long u, long v) {
            const double du = static_cast<double>(u), dv = static_cast<double>(v);
            std::fill(g.begin(), g.end(), -1.0);  // each piece's sup along the diagonal, when asked
            auto within = [&](int wu, int wv, int i, int j, bool thin) {
                const Window& w = windows[wu][wv][i * (side - wv + 1) + j];
                const double Mu = w.uu / (du * du), Mv = w.vv / (dv * dv), Muv = w.uv / (du * dv);
                if ((Mu + 2 * Muv + Mv) / 8 <= w.e) return true;  // the sum bound serves
                double G = 0;
                for (int a = i; a < i + wu; ++a)
                    for (int b = j; b < j + wv; ++b) {
                        double& gk = g[a * side + b];
                        if (gk < 0) gk = pieces[a * side + b].diagonal->along(1 / du, 1 / dv);
                        G = std::max(G, gk);
                    }
                return tensor_cell_bound(Mu, Mv, G, Muv, thin) <= w.e;
            };
            const int wu = window(u), wv = window(v);
            for (int i = 0; i + wu <= side; ++i)
                for (int j = 0; j + wv <= side; ++j)
                    if (!within(wu, wv, i, j, false)) return false;
            // the cells beside the sides (thinner beside a thin line) lie within 1 / nu of u = 0
            // or 1: in the first or last ceil(kPieces / nu) pieces. Checked beside every side:
            // stitch_certified may add a thin line anywhere after the levels are chosen.
            const int bu = static_cast<int>((kPieces + u - 1) / u), bv = static_cast<int>((kPieces + v - 1) / v);
            for (int j = 0; j + wv <= side; ++j)
                if (!within(bu, wv, 0, j, true) || !within(bu, wv, side - bu, j, true)) return false;
            for (int i = 0; i + wu <= side; ++i)
                if (!within(wu, bv, i, 0, true) || !within(wu, bv, i, side - bv, true)) return false;
            return true;
        };
        // The candidates: nu from a quarter to four times the sum bound's (in steps of at most
        // 1/16 of it, so levels in the hundreds cost a few dozen), and for each the least nv
        // that fits found by bisection between the floor's least nv and the most that would
        // still save cells. Every grid taken is checked; only its being the fewest cells
        // relies on the bound being close to monotone there.
        long cells = best_u * best_v;
        const long u0 = std::max(eu, 2L), v0 = std::max(ev, 2L);
        const long u_last = std::min(max_level, 4 * best_u);
        long lo = 0;  // the floor's least v for u: it never grows with u (a walk down, as above)
        for (long u = std::max(u0, best_u / 4); diagonals && u <= u_last && u * v0 < cells; u += std::max(1L, u / 16)) {
            if (lo == 0) {
                if (!floor_fits(u, max_level)) continue;
                long hi = max_level;
                lo = v0;
                while (lo < hi) {
                    const long mid = (lo + hi) / 2;
                    if (floor_fits(u, mid)) hi = mid;
                    else lo = mid + 1;
                }
            } else {
                while (lo > v0 && floor_fits(u, lo - 1)) --lo;
            }
            long top = std::min(max_level, (cells - 1) / u);  // the most v with fewer cells
            if (lo > top || !diagonal_fits(u, top)) continue;
            long a = lo;
            while (a < top) {
                const long mid = (a + top) / 2;
                if (diagonal_fits(u, mid)) top = mid;
                else a = mid + 1;
            }
            best_u = u;
            best_v = top;
            cells = u * top;
        }
    }
    *nu = best_u;
    *nv = best_v;
    if (clamped) *clamped = clamped_windows(best_u, best_v);
    if (clamped_square && square) *clamped_square = clamped_windows(*square, *square);
}

namespace {
// ceil(sqrt(M / (k eps))), at least 1; 0 when not finite.
long level_for(double M, double k, double eps) {
    if (!(M >= 0) || !(eps > 0)) return 0;
    if (M == 0) return 1;
    const double n = std::ceil(std::sqrt(M / (k * eps)));
    if (!std::isfinite(n) || n > 1e9) return 0;
    return std::max(1L, static_cast<long>(n));
}
}  // namespace

long curve_level(double second, double eps) { return level_for(second, 8, eps); }

// The edge-direction bound. For x = l1 p1 + l2 p2 + l3 p3 in a triangle, write it on the segment
// from q = (l1 p1 + l2 p2) / (1 - l3) on edge p1 p2 to p3: x = (1 - l3) q + l3 p3, and
//   S(x) - L(x) = [S(x) - (1 - l3) S(q) - l3 S(p3)] + (1 - l3) [S(q) - (m1 S(p1) + m2 S(p2))],
// m_i = l_i / (1 - l3). Each bracket is the error of a linear interpolant along a segment, at
// most (1/2) a (1 - a) sup |D^2 S[d, d]| for the segment's vector d at fraction a. The first has
// d = p3 - q = m1 e13 + m2 e23 (e_i3 = p3 - p_i), and since e13 - e23 = e12, pointwise
// D^2 S[d, d] = m1 D^2 S[e13, e13] + m2 D^2 S[e23, e23] - m1 m2 D^2 S[e12, e12] (polarisation).
// So, with M_ij the sup along e_ij over the triangle:
//   |S - L| <= (1/2) [l1 l3 M13 + l2 l3 M23 + l1 l2 M12 (1 + l3) / (1 - l3)].
// With r = 1 - l3: l1 l3 M13 + l2 l3 M23 <= r (1 - r) A, A = max(M13, M23), and
// l1 l2 (1 + l3) / (1 - l3) <= r (2 - r) / 4; the largest of r (1 - r) A + r (2 - r) B over r,
// B = M12 / 4, is (A + 2B)^2 / (4 (A + B)). Any vertex may play p3: the least of the three.
// Exact for one edge (A = 0: M12 / 8, the chord bound), and for a lattice cell with equal sups
// 0.225 M where the circumradius bound with the mixed derivative gives (1/4)(M + M_st).
double triangle_direction_bound(const SurfaceBounds& b, double a, double c) {
    // D^2 S[e, e] = a^2 S_ss + 2 a c S_st + c^2 S_tt = a (a + c) S_ss + c (a + c) S_tt - a c S_dd
    const double by_dd = std::fabs(a * (a + c)) * b.uu + std::fabs(c * (a + c)) * b.vv + std::fabs(a * c) * b.dd;
    const double by_st = a * a * b.uu + 2 * std::fabs(a * c) * b.uv + c * c * b.vv;
    return std::min(by_dd, by_st);
}

double edge_interp_bound(const double M[3]) {
    double best = INFINITY;
    for (int k = 0; k < 3; ++k) {  // the vertex opposite edge k plays p3
        const double A = std::max(M[(k + 1) % 3], M[(k + 2) % 3]), B = M[k] / 4;
        best = std::min(best, A + B > 0 ? (A + 2 * B) * (A + 2 * B) / (8 * (A + B)) : 0.0);
    }
    return best;
}

double triangle_interp_bound(const SurfaceBounds& b, const double e[3][2]) {
    double M[3];
    for (int k = 0; k < 3; ++k) M[k] = triangle_direction_bound(b, e[k][0], e[k][1]);
    return edge_interp_bound(M);
}

double triangle_cell_bound(const SurfaceBounds& b) {
    // circumradius: (1/2) r^2 sup_|d|=1 |D^2 S[d, d]|, r^2 = 1/2, sup <= max(M_ss, M_tt) + M_st
    const double circ = (std::max(b.uu, b.vv) + b.uv) / 4;
    const double cell[3][2] = {{1, 0}, {0, 1}, {1, -1}};
    return std::min(circ, triangle_interp_bound(b, cell));
}

double triangle_strip_bound(const SurfaceBounds& b) {
    // stitch_triangle's quads between a thin side's row and the ring, per side (in cells): the
    // step along the side, the 3/4-cell move to the row, and the diagonal
    const double shapes[3][3][2] = {{{1, 0}, {0, -0.75}, {-1, 0.75}},
                                    {{-1, 1}, {0.75, 0}, {0.25, -1}},
                                    {{0, -1}, {-0.75, 0.75}, {0.75, 0.25}}};
    double worst = 0;
    for (const auto& e : shapes) worst = std::max(worst, triangle_interp_bound(b, e));
    return worst;
}

void TriangleWindow::add(const SurfacePiece& p, double e) {
    b.ok = b.ok && p.b.ok;
    b.uu = std::max(b.uu, p.b.uu);
    b.uv = std::max(b.uv, p.b.uv);
    b.vv = std::max(b.vv, p.b.vv);
    b.dd = std::max(b.dd, p.b.dd);
    tol.add(p.view, e);
}

// A triangle of extent at most one lattice unit (1 / kPieces) in v, w and v + w has v in
// [a, a + 2] for a = min(floor(v_min), kPieces - 2), and the same for w and v + w: it lies in
// the window (a, b, c). That region is bounded by lattice lines, so it is the union of the
// pieces inside it, those whose least v, w and v + w are in [a, a + 1], [b, b + 1], [c, c + 1].
std::vector<TriangleWindow> triangle_windows(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps) {
    std::vector<TriangleWindow> out(1);
    for (std::size_t k = 0; k < pieces.size(); ++k) out[0].add(pieces[k], eps[k]);
    if (pieces.size() == 1) return out;
    for (int a = 0; a <= kPieces - 2; ++a)
        for (int b = 0; b <= kPieces - 2; ++b)
            for (int c = 0; c <= kPieces - 2; ++c) {
                TriangleWindow w;
                bool any = false;
                for (std::size_t k = 0; k < pieces.size(); ++k) {
                    const int* cell = pieces[k].cell;
                    if (cell[0] >= a && cell[0] < a + 2 && cell[1] >= b && cell[1] < b + 2 && cell[2] >= c && cell[2] < c + 2) {
                        w.add(pieces[k], eps[k]);
                        any = true;
                    }
                }
                if (any) out.push_back(w);
            }
    return out;
}

namespace {

// The least level n whose triangles of extent at most 1 / n (cells, and with `strip` the thin
// strips' inner triangles) are within eps: every window's own level, the windows of one piece
// width serving from n = kPieces on. 0: none (also when a piece has no bound).
// `clamped`: set when a window the level must meet holds a clamped piece's tolerance.
long windowed_level(const std::vector<TriangleWindow>& windows, bool strip, bool* clamped) {
    if (!windows[0].b.ok) return 0;
    auto level = [&](const TriangleWindow& w) {
        const double cell = triangle_cell_bound(w.b);
        return level_for(strip ? std::max(cell, triangle_strip_bound(w.b)) : cell, 1, w.tol.eps());
    };
    const long coarse = level(windows[0]);
    if (coarse == 0 || coarse < kPieces || windows.size() == 1) {
        if (clamped && windows[0].tol.clamped_in_use()) *clamped = true;
        return coarse;
    }
    long n = kPieces;
    for (std::size_t k = 1; k < windows.size(); ++k)
        if (clamped && windows[k].tol.clamped_in_use()) *clamped = true;
    for (std::size_t k = 1; k < windows.size(); ++k) {
        const long l = level(windows[k]);
        if (l == 0) return 0;
        n = std::max(n, l);
    }
    return n;
}

}  // namespace

long triangle_uniform_level(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps, bool* clamped) {
    if (clamped) *clamped = false;
    return windowed_level(triangle_windows(pieces, eps), false, clamped);
}

long triangle_level(const std::vector<SurfacePiece>& pieces, const std::vector<double>& eps, const long edges[3],
                    bool* clamped) {
    if (clamped) *clamped = false;
    const std::vector<TriangleWindow> windows = triangle_windows(pieces, eps);
    const long n = windowed_level(windows, false, clamped);
    if (n == 0) return 0;
    // the level stitch_triangle will use (at least; only the thin rule depends on it), and
    // thinness only grows with n, so the raised level keeps every thin side thin
    const long grid = std::max({n, edges[0], edges[1], edges[2], 3L});
    return thin_strips_triangle(edges, grid) ? windowed_level(windows, true, clamped) : n;
}

}  // namespace bezcore::tess
