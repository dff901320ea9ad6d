// Internal: the Moebius reparametrisation of a rational tensor patch to standard form.
//
// Weights w_ab -> w_ab cu^a cv^b (then one common scale) describe the same surface, reached at
// t = u / (u + cu (1 - u)) (and likewise in v); cu, cv are chosen so the four corner weights
// become equal (exactly for weights of product form). Huge weight ratios then no longer
// overflow or lose bits in the working precision (float32 above all).
#pragma once

namespace bezcore {

struct StandardForm {
    bool active = false;
    double cu = 1, cv = 1;
};

// In place on homogeneous control points C ((m+1)(n+1) x 4, row-major, double), when the
// corner weights differ by more than kStandardFormRatio; otherwise leaves C alone.
StandardForm to_standard_form(double* C, int m, int n);
constexpr double kStandardFormRatio = 1024.0;

// The reparametrised parameter of (s, r = 1 - s) for factor c: t, 1 - t, dt/ds, d2t/ds2.
struct MappedParam {
    double t, rt, d1, d2;
};
MappedParam map_param(double s, double r, double c);

// Euclidean blocks e (S, S_t, S_tau, S_tt, S_ttau, S_tautau; 3 each) of the reparametrised
// patch -> the blocks in the caller's (u, v), by the chain rule. need: 0, 1 or 2.
void chain_rule(double* e, int need, const MappedParam& pu, const MappedParam& pv);

}  // namespace bezcore
