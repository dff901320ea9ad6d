// Derivative bounds of Bezier nets and the levels they imply (net_bounds.hpp).
#include "net_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "bezcore/bezier_math.hpp"

namespace bezcore::tess {
namespace {

double norm3(const double* a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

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

// De Casteljau at 1/2 of the curve c[0..n] (stride s) into left and right halves. Each step is
// (a + b) / 2, symmetric in a and b, so a reversed curve gives the mirrored halves bit for bit.
void halve(const H* c, int n, int s, H* left, H* right) {
    std::vector<H> t;
    t.reserve(n + 1);
    for (int i = 0; i <= n; ++i) t.push_back(c[i * s]);
    for (int r = 0; r <= n; ++r) {
        left[r * s] = t[0];
        right[(n - r) * s] = t[n - r];
        for (int i = 0; i + r < n; ++i)
            for (int k = 0; k < 4; ++k) t[i].h[k] = (t[i].h[k] + t[i + 1].h[k]) * 0.5;
    }
}

}  // namespace

CurveBounds curve_bounds_net(const NetPoint* P, int n) {
    CurveBounds out;
    Centred c = centre(P, n + 1);
    if (!c.ok) {
        out.ok = false;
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

SurfaceBounds tensor_bounds_net(const NetPoint* P, int m, int n) {
    SurfaceBounds out;
    Centred c = centre(P, (m + 1) * (n + 1));
    if (!c.ok) {
        out.ok = false;
        return out;
    }
    auto at = [&](int a, int b) -> const NetPoint& { return c.q[a * (n + 1) + b]; };
    Diff du, dv, duu, duv, dvv;
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) {
            if (a < m) first(du, at(a + 1, b), at(a, b));
            if (b < n) first(dv, at(a, b + 1), at(a, b));
            if (a + 2 <= m) second(duu, at(a, b), at(a + 1, b), at(a + 2, b));
            if (b + 2 <= n) second(dvv, at(a, b), at(a, b + 1), at(a, b + 2));
            if (a < m && b < n) mixed(duv, at(a, b), at(a + 1, b), at(a, b + 1), at(a + 1, b + 1));
        }
    scale(du, m);
    scale(dv, n);
    scale(duu, static_cast<double>(m) * (m - 1));
    scale(dvv, static_cast<double>(n) * (n - 1));
    scale(duv, static_cast<double>(m) * n);
    Combined r = combine(c, du, dv, duu, duv, dvv);
    out.uu = r.uu;
    out.uv = r.uv;
    out.vv = r.vv;
    return out;
}

SurfaceBounds triangle_bounds(const NetPoint* P, int d) {
    SurfaceBounds out;
    Centred c = centre(P, (d + 1) * (d + 2) / 2);
    if (!c.ok) {
        out.ok = false;
        return out;
    }
    auto at = [&](int j, int k) -> const NetPoint& { return c.q[f64::tri_index(j, k, d)]; };
    Diff ds, dt, dss, dst, dtt;
    for (int k = 0; k <= d; ++k)
        for (int j = 0; j + k <= d; ++j) {
            if (j + k + 1 <= d) {
                first(ds, at(j + 1, k), at(j, k));
                first(dt, at(j, k + 1), at(j, k));
            }
            if (j + k + 2 <= d) {
                second(dss, at(j, k), at(j + 1, k), at(j + 2, k));
                second(dtt, at(j, k), at(j, k + 1), at(j, k + 2));
                mixed(dst, at(j, k), at(j + 1, k), at(j, k + 1), at(j + 1, k + 1));
            }
        }
    scale(ds, d);
    scale(dt, d);
    const double dd = static_cast<double>(d) * (d - 1);
    scale(dss, dd);
    scale(dst, dd);
    scale(dtt, dd);
    Combined r = combine(c, ds, dt, dss, dst, dtt);
    out.uu = r.uu;
    out.uv = r.uv;
    out.vv = r.vv;
    return out;
}


namespace {
// Pieces per direction: the bounds of the pieces (each of a quarter of the domain, scaled back
// by 4^2) converge to the true sups of the derivatives; on a whole bicubic net the mixed term
// is about twice its sup, and a rational net's weights and hull shrink piece by piece.
constexpr int kHalvings = 2;
}  // namespace

CurveBounds curve_bounds(const NetPoint* P, int n) {
    for (int i = 0; i <= n; ++i)
        if (!(P[i].w > 0)) return curve_bounds_net(P, n);  // reports !ok
    std::vector<std::vector<H>> pieces(1);
    for (int i = 0; i <= n; ++i) pieces[0].push_back(homogeneous(P[i]));
    for (int h = 0; h < kHalvings; ++h) {
        std::vector<std::vector<H>> next;
        for (auto& c : pieces) {
            std::vector<H> l(n + 1), r(n + 1);
            halve(c.data(), n, 1, l.data(), r.data());
            next.push_back(l);
            next.push_back(r);
        }
        pieces.swap(next);
    }
    CurveBounds out;
    const double k = static_cast<double>(1 << kHalvings);
    for (auto& c : pieces) {
        std::vector<NetPoint> e;
        for (const H& a : c) e.push_back(euclidean(a));
        CurveBounds b = curve_bounds_net(e.data(), n);
        out.ok = out.ok && b.ok;
        out.second = std::max(out.second, k * k * b.second);
    }
    return out;
}

SurfaceBounds tensor_bounds(const NetPoint* P, int m, int n) {
    const int count = (m + 1) * (n + 1);
    for (int i = 0; i < count; ++i)
        if (!(P[i].w > 0)) return tensor_bounds_net(P, m, n);
    std::vector<std::vector<H>> pieces(1);
    for (int i = 0; i < count; ++i) pieces[0].push_back(homogeneous(P[i]));
    for (int h = 0; h < kHalvings; ++h)
        for (int dir = 0; dir < 2; ++dir) {
            std::vector<std::vector<H>> next;
            for (auto& c : pieces) {
                std::vector<H> l(count), r(count);
                if (dir == 0)  // along u: each column b
                    for (int b = 0; b <= n; ++b) halve(c.data() + b, m, n + 1, l.data() + b, r.data() + b);
                else
                    for (int a = 0; a <= m; ++a)
                        halve(c.data() + a * (n + 1), n, 1, l.data() + a * (n + 1), r.data() + a * (n + 1));
                next.push_back(l);
                next.push_back(r);
            }
            pieces.swap(next);
        }
    SurfaceBounds out;
    const double k = static_cast<double>(1 << kHalvings);
    for (auto& c : pieces) {
        std::vector<NetPoint> e;
        for (const H& a : c) e.push_back(euclidean(a));
        SurfaceBounds b = tensor_bounds_net(e.data(), m, n);
        out.ok = out.ok && b.ok;
        out.uu = std::max(out.uu, k * k * b.uu);
        out.uv = std::max(out.uv, k * k * b.uv);
        out.vv = std::max(out.vv, k * k * b.vv);
    }
    return out;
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

void tensor_levels(const SurfaceBounds& b, double eps, long max_level, long* nu, long* nv) {
    // The split bound gives a feasible pair; then, for each nu up to it, the least nv that meets
    // the cell bound itself (a quadratic in 1/nv), keeping the pair with the fewest cells.
    long bu = level_for(b.uu + b.uv, 4, eps), bv = level_for(b.vv + b.uv, 4, eps);
    if (bu == 0 || bv == 0) {
        *nu = bu;
        *nv = bv;
        return;
    }
    auto fits = [&](double u, double v) {
        return (b.uu / (u * u) + 2 * b.uv / (u * v) + b.vv / (v * v)) / 8 <= eps;
    };
    long best_u = bu, best_v = bv;
    for (long u = 1; u <= std::min(bu, max_level); ++u) {
        // solve for the smallest x = 1/v with M_vv x^2 + 2 M_uv x / u + M_uu / u^2 <= 8 eps
        const double c = b.uu / (static_cast<double>(u) * u) - 8 * eps;
        if (c > 0) continue;
        long v;
        if (b.vv > 0) {
            const double p = b.uv / u;
            const double x = (-p + std::sqrt(p * p - b.vv * c)) / b.vv;
            v = static_cast<long>(std::ceil(1 / x));
        } else if (b.uv > 0) {
            v = static_cast<long>(std::ceil(2 * b.uv / (u * -c)));
        } else {
            v = 1;
        }
        v = std::max(v, 1L);
        while (!fits(static_cast<double>(u), static_cast<double>(v))) ++v;  // guard the rounding
        if (u * v < best_u * best_v || (u * v == best_u * best_v && std::max(u, v) < std::max(best_u, best_v))) {
            best_u = u;
            best_v = v;
        }
    }
    *nu = best_u;
    *nv = best_v;
}

long triangle_level(const SurfaceBounds& b, double eps) { return level_for(std::max(b.uu, b.vv) + b.uv, 4, eps); }

}  // namespace bezcore::tess
