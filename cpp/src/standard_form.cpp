// Moebius reparametrisation of rational tensor patches to standard form (see standard_form.hpp).
#include "standard_form.hpp"

#include <algorithm>
#include <cmath>

#include "bezcore/standard_form_math.hpp"

namespace bezcore {

StandardForm to_standard_form(double* C, int m, int n) {
    StandardForm f;
    auto w = [&](int a, int b) { return std::fabs(C[(static_cast<long>(a) * (n + 1) + b) * 4 + 3]); };
    const double w00 = w(0, 0), w0n = w(0, n), wm0 = w(m, 0), wmn = w(m, n);
    const double lo = std::min({w00, w0n, wm0, wmn}), hi = std::max({w00, w0n, wm0, wmn});
    if (!(lo > 0) || hi <= kStandardFormRatio * lo) return f;
    // cu^m = (w00 w0n) / (wm0 wmn) balances the u ends; logs keep huge ratios in range.
    const double lu = (std::log(w00) + std::log(w0n) - std::log(wm0) - std::log(wmn)) / (2.0 * m);
    const double lv = (std::log(w00) + std::log(wm0) - std::log(w0n) - std::log(wmn)) / (2.0 * n);
    const double lscale = -(std::log(w00) + std::log(w0n) + std::log(wm0) + std::log(wmn)) / 4.0 -
                          (lu * m + lv * n) / 2.0;
    for (int a = 0; a <= m; ++a)
        for (int b = 0; b <= n; ++b) {
            const double k = std::exp(lu * a + lv * b + lscale);
            double* p = C + (static_cast<long>(a) * (n + 1) + b) * 4;
            for (int c = 0; c < 4; ++c) p[c] *= k;
        }
    f.active = true;
    f.cu = std::exp(lu);
    f.cv = std::exp(lv);
    return f;
}

MappedParam map_param(double s, double r, double c) {
    // kernels/standard_form.h: t = s / (s + c r), shared with the OpenCL kernels.
    double m[BZ_SF_MAP];
    f64::sf_map(s, r, c, m);
    return MappedParam{m[0], m[1], m[2], m[3]};
}

void chain_rule(double* e, int need, const MappedParam& pu, const MappedParam& pv) {
    const double mu[BZ_SF_MAP] = {pu.t, pu.rt, pu.d1, pu.d2}, mv[BZ_SF_MAP] = {pv.t, pv.rt, pv.d1, pv.d2};
    f64::sf_chain(e, need, mu, mv);
}

TriStandardForm tri_to_standard_form(double* C, int d) {
    TriStandardForm f;
    const long npts = static_cast<long>(d + 1) * (d + 2) / 2;
    const double wu = std::fabs(C[3]), wv = std::fabs(C[static_cast<long>(d) * 4 + 3]),
                 ww = std::fabs(C[(npts - 1) * 4 + 3]);
    const double lo = std::min({wu, wv, ww}), hi = std::max({wu, wv, ww});
    if (d < 1 || !(lo > 0) || hi <= kStandardFormRatio * lo) return f;
    const double la = (std::log(wu) - std::log(wv)) / d, lb = (std::log(wu) - std::log(ww)) / d;
    const double ls = -std::log(wu);
    for (int k = 0; k <= d; ++k)
        for (int j = 0; j + k <= d; ++j) {
            const double s = std::exp(la * j + lb * k + ls);
            double* p = C + (static_cast<long>(k) * (d + 1) - static_cast<long>(k) * (k - 1) / 2 + j) * 4;
            for (int c = 0; c < 4; ++c) p[c] *= s;
        }
    f.active = true;
    f.a = std::exp(-la);
    f.b = std::exp(-lb);
    return f;
}

TriMapped tri_map_param(double u, double v, double w, const TriStandardForm& f) {
    // kernels/standard_form.h, shared with the OpenCL kernels.
    double q[BZ_TRI_SF_MAP];
    f64::tri_sf_map(u, v, w, f.a, f.b, q);
    TriMapped m;
    m.u = q[0];
    m.v = q[1];
    m.w = q[2];
    for (int i = 0; i < 2; ++i) {
        for (int x = 0; x < 2; ++x) m.J[i][x] = q[3 + 2 * i + x];
        for (int k = 0; k < 3; ++k) m.H[i][k] = q[7 + 3 * i + k];
    }
    return m;
}

void tri_chain_rule(double* e, int need, const TriMapped& m) {
    double q[BZ_TRI_SF_MAP] = {m.u, m.v, m.w, m.J[0][0], m.J[0][1], m.J[1][0], m.J[1][1]};
    for (int i = 0; i < 2; ++i)
        for (int k = 0; k < 3; ++k) q[7 + 3 * i + k] = m.H[i][k];
    f64::tri_sf_chain(e, need, q);
}

}  // namespace bezcore
