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

}  // namespace bezcore
