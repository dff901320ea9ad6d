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

// Triangles (degree d, BezierView order, homogeneous x 4, double): the projective
// reparametrisation that keeps the degree, b_ijk -> b_ijk alpha^j beta^k / w_u (all four
// components), alpha^d = w_u / w_v, beta^d = w_u / w_w, makes the three corner weights 1. The
// caller's barycentrics (u, v, w) are evaluated at (u, v/alpha, w/beta) / D,
// D = u + v/alpha + w/beta (corners map to themselves exactly); derivatives in (v, w) follow by
// the chain rule.
struct TriStandardForm {
    bool active = false;
    double a = 1, b = 1;  // 1/alpha, 1/beta
};
TriStandardForm tri_to_standard_form(double* C, int d);

// The mapped barycentrics and the first (J[i][x]) and second (H[i][xx, xy, yy]) derivatives of
// (v', w') with respect to (v, w), u = 1 - v - w.
struct TriMapped {
    double u, v, w;
    double J[2][2], H[2][3];
};
TriMapped tri_map_param(double u, double v, double w, const TriStandardForm& f);

// Euclidean blocks e (S, S_v, S_w, S_vv, S_vw, S_ww; 3 each) of the reparametrised triangle ->
// the blocks in the caller's (v, w). need: 0, 1 or 2.
void tri_chain_rule(double* e, int need, const TriMapped& m);

}  // namespace bezcore
