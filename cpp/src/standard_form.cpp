// Moebius reparametrisation of rational tensor patches to standard form (see standard_form.hpp).
#include "standard_form.hpp"

#include <algorithm>
#include <cmath>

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
    // t / (1 - t) = c s / r ... solved for the new parameter: t = s / D, 1 - t = c r / D
    // with D = s + c r; endpoints map to themselves exactly.
    MappedParam p;
    const double D = s + c * r;
    p.t = s / D;
    p.rt = c * r / D;
    p.d1 = c / (D * D);
    p.d2 = -2.0 * c * (1.0 - c) / (D * D * D);
    return p;
}

void chain_rule(double* e, int need, const MappedParam& pu, const MappedParam& pv) {
    if (need < 1) return;
    double St[3], Sv[3];
    for (int c = 0; c < 3; ++c) {
        St[c] = e[3 + c];
        Sv[c] = e[6 + c];
        e[3 + c] = St[c] * pu.d1;
        e[6 + c] = Sv[c] * pv.d1;
    }
    if (need < 2) return;
    for (int c = 0; c < 3; ++c) {
        e[9 + c] = e[9 + c] * pu.d1 * pu.d1 + St[c] * pu.d2;
        e[12 + c] = e[12 + c] * pu.d1 * pv.d1;
        e[15 + c] = e[15 + c] * pv.d1 * pv.d1 + Sv[c] * pv.d2;
    }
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
    TriMapped m;
    const double D = u + f.a * v + f.b * w;
    m.u = u / D;
    m.v = f.a * v / D;
    m.w = f.b * w / D;
    // (v', w') = N / D with N = (a v, b w), D = 1 + (a-1) v + (b-1) w:
    // f_x = (N_x D - N D_x) / D^2, f_xy = -(N_x D_y + N_y D_x) / D^2 + 2 N D_x D_y / D^3.
    const double Dg[2] = {f.a - 1, f.b - 1};
    const double Nv[2] = {f.a * v, f.b * w};
    const double Ng[2][2] = {{f.a, 0}, {0, f.b}};
    for (int i = 0; i < 2; ++i) {
        for (int x = 0; x < 2; ++x) m.J[i][x] = (Ng[i][x] * D - Nv[i] * Dg[x]) / (D * D);
        const int xs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
        for (int q = 0; q < 3; ++q) {
            const int x = xs[q][0], y = xs[q][1];
            m.H[i][q] = -(Ng[i][x] * Dg[y] + Ng[i][y] * Dg[x]) / (D * D) + 2 * Nv[i] * Dg[x] * Dg[y] / (D * D * D);
        }
    }
    return m;
}

void tri_chain_rule(double* e, int need, const TriMapped& m) {
    if (need < 1) return;
    double Q1[3], Q2[3], Q11[3], Q12[3], Q22[3];
    for (int c = 0; c < 3; ++c) {
        Q1[c] = e[3 + c];
        Q2[c] = e[6 + c];
        Q11[c] = e[9 + c];
        Q12[c] = e[12 + c];
        Q22[c] = e[15 + c];
        e[3 + c] = Q1[c] * m.J[0][0] + Q2[c] * m.J[1][0];
        e[6 + c] = Q1[c] * m.J[0][1] + Q2[c] * m.J[1][1];
    }
    if (need < 2) return;
    const int xs[3][2] = {{0, 0}, {0, 1}, {1, 1}};
    for (int q = 0; q < 3; ++q) {
        const int x = xs[q][0], y = xs[q][1];
        for (int c = 0; c < 3; ++c)
            e[9 + 3 * q + c] = Q11[c] * m.J[0][x] * m.J[0][y] +
                               Q12[c] * (m.J[0][x] * m.J[1][y] + m.J[1][x] * m.J[0][y]) +
                               Q22[c] * m.J[1][x] * m.J[1][y] + Q1[c] * m.H[0][q] + Q2[c] * m.H[1][q];
    }
}

}  // namespace bezcore
