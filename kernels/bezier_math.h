/* bezier_math.h -- the one source of bezcore's Bezier math.
 *
 * Written in the common subset of C++17 and OpenCL C, so the C++ core and the OpenCL kernels
 * compute with the same formulas in the same operation order. The includer defines BZ_REAL
 * (float or double) and BZ_NS (a name prefix) first; the file may be included once per precision.
 *
 * Rules that keep CPU and OpenCL (and scalar and SIMD) results identical:
 *  - no fused multiply-add: the C++ units build with -ffp-contract=off, kernels set FP_CONTRACT OFF;
 *  - Bernstein values come from the recurrence B_i^k = r*B_i^(k-1) + s*B_(i-1)^(k-1) with s and
 *    r = 1 - s both passed in, so swapping (s, r) mirrors the basis bit for bit;
 *  - sums over control points pair index i with n-i (bz_sym_dot), so a curve evaluated from its
 *    reversed control points at the mirrored parameter gives the same bits (shared patch edges).
 *
 * OpenCL kernels may include it a second time with BZ_REAL an OpenCL vector type (double8) and
 * BZ_LANES defined: every operation then runs lane by lane with the same bits, and the functions
 * that branch on values (patch_frame, project, pn_normal, unit_normal) are left out. BZ_SQRT
 * names the square root of BZ_REAL (default: sqrt).
 */
#ifndef BZ_REAL
#error "define BZ_REAL (float or double) before including bezier_math.h"
#endif
#ifndef BZ_NS
#error "define BZ_NS(name) (a name prefix per precision) before including bezier_math.h"
#endif

#ifdef __OPENCL_VERSION__
/* static: under OpenCL C's C99 inline rules a plain `inline` may leave an undefined symbol */
#define BZ_FN static inline
/* kernels are built for one degree: fully unrolled loops keep the arrays in registers (PoCL does
 * not unroll them on its own: 1.6x on the "vector" strategy, benchmarks/RESULTS.md) */
#define BZ_UNROLL _Pragma("unroll")
#define BZ_UNROLL_DEVICE _Pragma("unroll")
#else
#define BZ_FN inline
/* fixed-degree callers get the loop unrolled, which lets SIMD loops around the call vectorize */
#define BZ_UNROLL _Pragma("GCC unroll 8")
#define BZ_UNROLL_DEVICE
#endif
#ifndef BZ_SQRT
#define BZ_SQRT sqrt
#endif

/* Bernstein basis of degree n at parameter s (r = 1 - s, given separately), with first and
 * second derivatives when nderiv >= 1 / >= 2. B0, B1, B2 each hold n + 1 values. */
BZ_FN void BZ_NS(bernstein)(int n, BZ_REAL s, BZ_REAL r, int nderiv,
                            BZ_REAL* B0, BZ_REAL* B1, BZ_REAL* B2) {
    B0[0] = (BZ_REAL)1;
    BZ_UNROLL_DEVICE
    for (int k = 0; k <= n; ++k) {
        /* B0 holds the degree-k basis here. Keep degrees n-2 and n-1 for the derivatives. */
        if (nderiv >= 2 && k == n - 2)
            for (int i = 0; i <= k; ++i) B2[i] = B0[i];
        if (nderiv >= 1 && k == n - 1)
            for (int i = 0; i <= k; ++i) B1[i] = B0[i];
        if (k >= n) break;
        B0[k + 1] = s * B0[k];
        for (int i = k; i >= 1; --i) B0[i] = r * B0[i] + s * B0[i - 1];
        B0[0] = r * B0[0];
    }
    if (nderiv >= 1) {
        /* d/ds B_i^n = n (B_(i-1)^(n-1) - B_i^(n-1)) */
        BZ_REAL prev = (BZ_REAL)0;
        BZ_UNROLL_DEVICE
        for (int i = 0; i <= n; ++i) {
            BZ_REAL cur = (i < n) ? B1[i] : (BZ_REAL)0;
            B1[i] = (BZ_REAL)n * (prev - cur);
            prev = cur;
        }
    }
    if (nderiv >= 2) {
        /* d2/ds2 B_i^n = n (n-1) ((B_(i-2) - B_(i-1)) - (B_(i-1) - B_i)), degree n-2 values */
        BZ_REAL pp = (BZ_REAL)0, p = (BZ_REAL)0;
        BZ_UNROLL_DEVICE
        for (int i = 0; i <= n; ++i) {
            BZ_REAL cur = (i <= n - 2) ? B2[i] : (BZ_REAL)0;
            B2[i] = (BZ_REAL)(n * (n - 1)) * ((pp - p) - (p - cur));
            pp = p;
            p = cur;
        }
    }
}

/* The steps of a reversal-invariant dot product: pairs (i, n-i) are added one by one to the
 * accumulator, then the middle term when n is even, then +0 (turns a -0 into +0 so both sides
 * of an edge agree). bz_sym_dot below is the reference; SIMD loops in the C++ core apply the
 * same steps lane by lane. */
BZ_FN BZ_REAL BZ_NS(sym_pair)(BZ_REAL acc, BZ_REAL c0, BZ_REAL b0, BZ_REAL c1, BZ_REAL b1) {
    return acc + (c0 * b0 + c1 * b1);
}
BZ_FN BZ_REAL BZ_NS(sym_middle)(BZ_REAL acc, BZ_REAL c, BZ_REAL b) { return acc + c * b; }
BZ_FN BZ_REAL BZ_NS(sym_finish)(BZ_REAL acc) { return acc + (BZ_REAL)0; }

/* sum_i c[i*cs] * B[i*bs], i = 0..n, pairing i with n-i: reversal-invariant, bit for bit. */
BZ_FN BZ_REAL BZ_NS(sym_dot)(int n, const BZ_REAL* c, int cs, const BZ_REAL* B, int bs) {
    BZ_REAL acc = (BZ_REAL)0;
    const int pairs = (n + 1) / 2;
    BZ_UNROLL
    for (int i = 0; i < pairs; ++i)
        acc = BZ_NS(sym_pair)(acc, c[i * cs], B[i * bs], c[(n - i) * cs], B[(n - i) * bs]);
    if (n % 2 == 0) acc = BZ_NS(sym_middle)(acc, c[pairs * cs], B[pairs * bs]);
    return BZ_NS(sym_finish)(acc);
}

/* One de Casteljau step: the point at s between a and b (r = 1 - s given separately), so that
 * swapping (a, s) with (b, r) gives the same bits. The OpenCL "local" strategy applies it level
 * by level (kernels/evaluate.cl). */
BZ_FN BZ_REAL BZ_NS(lerp)(BZ_REAL a, BZ_REAL b, BZ_REAL s, BZ_REAL r) { return r * a + s * b; }

/* One triangular de Casteljau step: u b_(i+1)jk + v b_i(j+1)k + w b_ij(k+1), in that order. */
BZ_FN BZ_REAL BZ_NS(tri_lerp)(BZ_REAL a, BZ_REAL b, BZ_REAL c, BZ_REAL u, BZ_REAL v, BZ_REAL w) {
    return (u * a + v * b) + w * c;
}

/* Index of control point b_ijk (i + j + k = d) of a triangular patch in BezierView order:
 * rows k = 0..d of length d+1-k, column j inside the row; i = d - j - k goes with corner 0. */
BZ_FN int BZ_NS(tri_index)(int j, int k, int d) {
    return k * (d + 1) - (k * (k - 1)) / 2 + j;
}

/* Triangular Bernstein basis of degree d at barycentric (u, v, w), u + v + w = 1, in
 * BezierView order; T holds (d+1)(d+2)/2 values. Recurrence on total degree. */
BZ_FN void BZ_NS(tri_bernstein)(int d, BZ_REAL u, BZ_REAL v, BZ_REAL w, BZ_REAL* T) {
    T[0] = (BZ_REAL)1;
    for (int m = 1; m <= d; ++m) {
        /* degree m from degree m-1, in place, walking indices from the back so that every
         * read still sees degree m-1 values: b_ijk^m = u b_(i-1)jk + v b_i(j-1)k + w b_ij(k-1) */
        for (int k = m; k >= 0; --k) {
            for (int j = m - k; j >= 0; --j) {
                int i = m - j - k;
                BZ_REAL acc = (BZ_REAL)0;
                if (i > 0) acc = acc + u * T[BZ_NS(tri_index)(j, k, m - 1)];
                if (j > 0) acc = acc + v * T[BZ_NS(tri_index)(j - 1, k, m - 1)];
                if (k > 0) acc = acc + w * T[BZ_NS(tri_index)(j, k - 1, m - 1)];
                T[BZ_NS(tri_index)(j, k, m)] = acc;
            }
        }
    }
}

/* 3-vectors as arrays */
BZ_FN void BZ_NS(cross)(const BZ_REAL* a, const BZ_REAL* b, BZ_REAL* out) {
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

BZ_FN BZ_REAL BZ_NS(dot3)(const BZ_REAL* a, const BZ_REAL* b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Derivatives of S = X / W from those of the homogeneous point H = (X, W) (quotient rule).
 * h, hu, hv, huu, huv, hvv hold 4 values (any not needed may alias h); outputs hold 3.
 * nderiv: 0, 1 or 2. */
BZ_FN void BZ_NS(rational_derivs)(int nderiv, const BZ_REAL* h, const BZ_REAL* hu, const BZ_REAL* hv,
                                  const BZ_REAL* huu, const BZ_REAL* huv, const BZ_REAL* hvv,
                                  BZ_REAL* S, BZ_REAL* Su, BZ_REAL* Sv,
                                  BZ_REAL* Suu, BZ_REAL* Suv, BZ_REAL* Svv) {
    BZ_REAL w = h[3];
    BZ_UNROLL_DEVICE
    for (int c = 0; c < 3; ++c) S[c] = h[c] / w;
    if (nderiv < 1) return;
    BZ_UNROLL_DEVICE
    for (int c = 0; c < 3; ++c) {
        Su[c] = (hu[c] - S[c] * hu[3]) / w;
        Sv[c] = (hv[c] - S[c] * hv[3]) / w;
    }
    if (nderiv < 2) return;
    BZ_UNROLL_DEVICE
    for (int c = 0; c < 3; ++c) {
        Suu[c] = (huu[c] - (BZ_REAL)2 * Su[c] * hu[3] - S[c] * huu[3]) / w;
        Svv[c] = (hvv[c] - (BZ_REAL)2 * Sv[c] * hv[3] - S[c] * hvv[3]) / w;
        Suv[c] = (huv[c] - Su[c] * hv[3] - Sv[c] * hu[3] - S[c] * huv[3]) / w;
    }
}

/* n scaled to unit length, len2 = n.n > 0: the last step of every normal. */
BZ_FN void BZ_NS(normalize)(BZ_REAL* n, BZ_REAL len2) {
    const BZ_REAL inv = (BZ_REAL)1 / BZ_SQRT(len2);
    BZ_UNROLL_DEVICE
    for (int i = 0; i < 3; ++i) n[i] = n[i] * inv;
}

#ifndef BZ_LANES
/* Unit normal from S_u x S_v, with the degenerate-point rule: where |S_u x S_v| <= tiny (a
 * collapsed edge or corner), use the first-order limit of S_u x S_v along the direction
 * (du, dv) that points into the domain:
 *     du (S_uu x S_v + S_u x S_uv) + dv (S_uv x S_v + S_u x S_vv)
 * which on a collapsed edge reduces to S_u x S_uv (or S_uv x S_v). Where S_u and S_v both
 * vanish (a corner whose two legs have zero length) that is zero, and S_u x S_v grows as t^2
 * along (du, dv): the second-order limit (du S_uu + dv S_uv) x (du S_uv + dv S_vv) is next.
 * If that vanishes too, use `fallback` (the caller's control-net normal). Second derivatives
 * may be null when the caller knows the point is regular. Returns 0 for a regular point, 1 for
 * a limit normal, 2 for the fallback. */
BZ_FN int BZ_NS(unit_normal)(const BZ_REAL* Su, const BZ_REAL* Sv, const BZ_REAL* Suu,
                             const BZ_REAL* Suv, const BZ_REAL* Svv, BZ_REAL du, BZ_REAL dv,
                             BZ_REAL tiny, const BZ_REAL* fallback, BZ_REAL* n) {
    BZ_NS(cross)(Su, Sv, n);
    BZ_REAL len2 = BZ_NS(dot3)(n, n);
    int status = 0;
    if (!(len2 > tiny * tiny)) {
        status = 2;
        if (Suu && Suv && Svv) {
            BZ_REAL a[3], b[3], c[3], d[3];
            BZ_NS(cross)(Suu, Sv, a);
            BZ_NS(cross)(Su, Suv, b);
            BZ_NS(cross)(Suv, Sv, c);
            BZ_NS(cross)(Su, Svv, d);
            for (int i = 0; i < 3; ++i) n[i] = du * (a[i] + b[i]) + dv * (c[i] + d[i]);
            len2 = BZ_NS(dot3)(n, n);
            if (len2 > tiny * tiny) {
                status = 1;
            } else {
                for (int i = 0; i < 3; ++i) {
                    a[i] = du * Suu[i] + dv * Suv[i];
                    b[i] = du * Suv[i] + dv * Svv[i];
                }
                BZ_NS(cross)(a, b, n);
                len2 = BZ_NS(dot3)(n, n);
                if (len2 > tiny * tiny) status = 1;
            }
        }
        if (status == 2) {
            for (int i = 0; i < 3; ++i) n[i] = fallback[i];
            len2 = BZ_NS(dot3)(n, n);
            if (!(len2 > (BZ_REAL)0)) {
                n[0] = (BZ_REAL)0; n[1] = (BZ_REAL)0; n[2] = (BZ_REAL)1;
                len2 = (BZ_REAL)1;
            }
        }
    }
    BZ_NS(normalize)(n, len2);
    return status;
}
#endif

/* Point of a Bezier curve of degree n with control points P[i*stride + c], c < dim, at
 * parameter s (r = 1 - s). scratch: n + 1 values; out: dim values. Patch boundaries are
 * evaluated through this (or the identical first stage of bz_tensor_eval), which is what makes
 * neighbouring patches agree bit for bit. */
BZ_FN void BZ_NS(curve_eval)(int n, int dim, const BZ_REAL* P, int stride, BZ_REAL s, BZ_REAL r,
                             BZ_REAL* scratch, BZ_REAL* out) {
    BZ_NS(bernstein)(n, s, r, 0, scratch, scratch, scratch);
    for (int c = 0; c < dim; ++c) out[c] = BZ_NS(sym_dot)(n, P + c, stride, scratch, 1);
}

/* Size of the scratch array bz_tensor_eval needs. */
BZ_FN int BZ_NS(tensor_scratch)(int m, int n, int dim) {
    return 3 * (m + 1) + 3 * (n + 1) + 3 * (m + 1) * dim;
}

/* The two stages of bz_tensor_eval, separately callable so that a grid contracts the rows once
 * per column (and gets the same bits). Stage 1: the rows with the
 * v basis (Bv0..Bv2 from bz_bernstein) into R0..R2, (m+1)*dim each. */
BZ_FN void BZ_NS(bern_tensor_rows)(int m, int n, int dim, const BZ_REAL* P, const BZ_REAL* Bv0,
                                   const BZ_REAL* Bv1, const BZ_REAL* Bv2, int nderiv,
                                   BZ_REAL* R0, BZ_REAL* R1, BZ_REAL* R2) {
    BZ_UNROLL_DEVICE
    for (int a = 0; a <= m; ++a)
        BZ_UNROLL_DEVICE
        for (int c = 0; c < dim; ++c) {
            const BZ_REAL* row = P + a * (n + 1) * dim + c;
            R0[a * dim + c] = BZ_NS(sym_dot)(n, row, dim, Bv0, 1);
            if (nderiv >= 1) R1[a * dim + c] = BZ_NS(sym_dot)(n, row, dim, Bv1, 1);
            if (nderiv >= 2) R2[a * dim + c] = BZ_NS(sym_dot)(n, row, dim, Bv2, 1);
        }
}

/* Stage 2: the rows with the u basis; output blocks as bz_tensor_eval. */
BZ_FN void BZ_NS(bern_tensor_cols)(int m, int dim, const BZ_REAL* R0, const BZ_REAL* R1, const BZ_REAL* R2,
                                   const BZ_REAL* Bu0, const BZ_REAL* Bu1, const BZ_REAL* Bu2, int nderiv,
                                   BZ_REAL* out) {
    BZ_UNROLL_DEVICE
    for (int c = 0; c < dim; ++c) {
        out[c] = BZ_NS(sym_dot)(m, R0 + c, dim, Bu0, 1);
        if (nderiv >= 1) {
            out[dim + c] = BZ_NS(sym_dot)(m, R0 + c, dim, Bu1, 1);
            out[2 * dim + c] = BZ_NS(sym_dot)(m, R1 + c, dim, Bu0, 1);
        }
        if (nderiv >= 2) {
            out[3 * dim + c] = BZ_NS(sym_dot)(m, R0 + c, dim, Bu2, 1);
            out[4 * dim + c] = BZ_NS(sym_dot)(m, R1 + c, dim, Bu1, 1);
            out[5 * dim + c] = BZ_NS(sym_dot)(m, R2 + c, dim, Bu0, 1);
        }
    }
}

/* Point and partial derivatives of a tensor-product patch of degree (m, n) with row-major
 * control points P[(a*(n+1) + b)*dim + c] at (u, v), given as (su, ru) and (sv, rv) with
 * r = 1 - s. Separable: first the rows are contracted with the v basis (R_a), then the R_a with
 * the u basis. `out` receives blocks of dim values: S, then S_u, S_v (nderiv >= 1), then
 * S_uu, S_uv, S_vv (nderiv >= 2). */
BZ_FN void BZ_NS(tensor_eval)(int m, int n, int dim, const BZ_REAL* P, BZ_REAL su, BZ_REAL ru,
                              BZ_REAL sv, BZ_REAL rv, int nderiv, BZ_REAL* scratch, BZ_REAL* out) {
    BZ_REAL* Bu0 = scratch;
    BZ_REAL* Bu1 = Bu0 + (m + 1);
    BZ_REAL* Bu2 = Bu1 + (m + 1);
    BZ_REAL* Bv0 = Bu2 + (m + 1);
    BZ_REAL* Bv1 = Bv0 + (n + 1);
    BZ_REAL* Bv2 = Bv1 + (n + 1);
    BZ_REAL* R0 = Bv2 + (n + 1);
    BZ_REAL* R1 = R0 + (m + 1) * dim;
    BZ_REAL* R2 = R1 + (m + 1) * dim;
    BZ_NS(bernstein)(m, su, ru, nderiv, Bu0, Bu1, Bu2);
    BZ_NS(bernstein)(n, sv, rv, nderiv, Bv0, Bv1, Bv2);
    BZ_NS(bern_tensor_rows)(m, n, dim, P, Bv0, Bv1, Bv2, nderiv, R0, R1, R2);
    BZ_NS(bern_tensor_cols)(m, dim, R0, R1, R2, Bu0, Bu1, Bu2, nderiv, out);
}

/* The three sums of bz_tri_eval, each with its basis given (T from bz_tri_bernstein, of degree
 * d, d - 1 and d - 2 in turn), so that points whose bases are made once for many patches get the
 * same bits. Each adds into `out` (zeroed first by the caller) and scales the derivatives. */
BZ_FN void BZ_NS(tri_sum_points)(int d, int dim, const BZ_REAL* P, const BZ_REAL* T, BZ_REAL* out) {
    for (int k = 0; k <= d; ++k)
        for (int j = 0; j <= d - k; ++j) {
            int idx = BZ_NS(tri_index)(j, k, d);
            for (int c = 0; c < dim; ++c) out[c] = out[c] + T[idx] * P[idx * dim + c];
        }
}

BZ_FN void BZ_NS(tri_sum_first)(int d, int dim, const BZ_REAL* P, const BZ_REAL* T, BZ_REAL* out) {
    int e = d - 1;
    for (int k = 0; k <= e; ++k)
        for (int j = 0; j <= e - k; ++j) {
            BZ_REAL b = T[BZ_NS(tri_index)(j, k, e)];
            const BZ_REAL* pi = P + BZ_NS(tri_index)(j, k, d) * dim;
            const BZ_REAL* pj = P + BZ_NS(tri_index)(j + 1, k, d) * dim;
            const BZ_REAL* pk = P + BZ_NS(tri_index)(j, k + 1, d) * dim;
            for (int c = 0; c < dim; ++c) {
                out[dim + c] = out[dim + c] + b * (pj[c] - pi[c]);
                out[2 * dim + c] = out[2 * dim + c] + b * (pk[c] - pi[c]);
            }
        }
    for (int c = 0; c < 2 * dim; ++c) out[dim + c] = (BZ_REAL)d * out[dim + c];
}

BZ_FN void BZ_NS(tri_sum_second)(int d, int dim, const BZ_REAL* P, const BZ_REAL* T, BZ_REAL* out) {
    int e = d - 2;
    for (int k = 0; k <= e; ++k)
        for (int j = 0; j <= e - k; ++j) {
            BZ_REAL b = T[BZ_NS(tri_index)(j, k, e)];
            const BZ_REAL* pii = P + BZ_NS(tri_index)(j, k, d) * dim;
            const BZ_REAL* pij = P + BZ_NS(tri_index)(j + 1, k, d) * dim;
            const BZ_REAL* pik = P + BZ_NS(tri_index)(j, k + 1, d) * dim;
            const BZ_REAL* pjj = P + BZ_NS(tri_index)(j + 2, k, d) * dim;
            const BZ_REAL* pjk = P + BZ_NS(tri_index)(j + 1, k + 1, d) * dim;
            const BZ_REAL* pkk = P + BZ_NS(tri_index)(j, k + 2, d) * dim;
            for (int c = 0; c < dim; ++c) {
                out[3 * dim + c] = out[3 * dim + c] + b * ((pjj[c] - pij[c]) - (pij[c] - pii[c]));
                out[4 * dim + c] = out[4 * dim + c] + b * ((pjk[c] - pij[c]) - (pik[c] - pii[c]));
                out[5 * dim + c] = out[5 * dim + c] + b * ((pkk[c] - pik[c]) - (pik[c] - pii[c]));
            }
        }
    for (int c = 0; c < 3 * dim; ++c) out[3 * dim + c] = (BZ_REAL)(d * (d - 1)) * out[3 * dim + c];
}

/* Point and partial derivatives of a triangular patch of degree d (BezierView order, dim
 * components) at barycentric (u, v, w). The parameters are s = v and t = w (u = 1 - s - t):
 * `out` receives S, then S_s, S_t (nderiv >= 1), then S_ss, S_st, S_tt (nderiv >= 2), each dim
 * values. T: scratch of (d+1)(d+2)/2 values. */
BZ_FN void BZ_NS(tri_eval)(int d, int dim, const BZ_REAL* P, BZ_REAL u, BZ_REAL v, BZ_REAL w,
                           int nderiv, BZ_REAL* T, BZ_REAL* out) {
    for (int q = 0; q < (nderiv >= 2 ? 6 : (nderiv >= 1 ? 3 : 1)) * dim; ++q) out[q] = (BZ_REAL)0;
    BZ_NS(tri_bernstein)(d, u, v, w, T);
    BZ_NS(tri_sum_points)(d, dim, P, T, out);
    if (nderiv >= 1) {
        BZ_NS(tri_bernstein)(d - 1, u, v, w, T);
        BZ_NS(tri_sum_first)(d, dim, P, T, out);
    }
    if (nderiv >= 2 && d >= 2) {
        BZ_NS(tri_bernstein)(d - 2, u, v, w, T);
        BZ_NS(tri_sum_second)(d, dim, P, T, out);
    }
}

#ifndef BZ_LANES
/* Per-patch constants of the normal rule, from the patch's npts control points C (dim values
 * each, homogeneous when dim == 4): frame[0] = tiny (|S_u x S_v| at or below it is degenerate:
 * 1e-10 ext^2, ext the largest extent of the projected net), frame[1] = wtiny (|w| at or below
 * it is a vanishing weight: 1e-12 max|w|), frame[2..4] = the fallback normal from the corners:
 * corner indices k0..k3 of (0,0), (m,0), (0,n), (m,n) for tensor patches, or (0, d, last, last)
 * for triangles (then (p1 - p0) x (p2 - p0)). */
BZ_FN void BZ_NS(patch_frame)(int npts, int dim, const BZ_REAL* C, int k0, int k1, int k2, int k3,
                              BZ_REAL* frame) {
    BZ_REAL lo[3], hi[3];
    int any = 0;
    BZ_REAL wmax = (BZ_REAL)0;
    for (int i = 0; i < npts; ++i) {
        const BZ_REAL w = dim == 4 ? C[i * dim + 3] : (BZ_REAL)1;
        const BZ_REAL aw = w < (BZ_REAL)0 ? -w : w;
        wmax = wmax < aw ? aw : wmax;
        if (w == (BZ_REAL)0) continue;
        for (int c = 0; c < 3; ++c) {
            const BZ_REAL x = C[i * dim + c] / w;
            lo[c] = (any && lo[c] < x) ? lo[c] : x;
            hi[c] = (any && hi[c] > x) ? hi[c] : x;
        }
        any = 1;
    }
    BZ_REAL ext = (BZ_REAL)0;
    for (int c = 0; c < 3 && any; ++c) ext = ext < hi[c] - lo[c] ? hi[c] - lo[c] : ext;
    frame[0] = (BZ_REAL)1e-10 * ext * ext;
    frame[1] = (BZ_REAL)1e-12 * wmax;
    const int ks[4] = {k0, k1, k2, k3};
    BZ_REAL q[4][3];
    for (int k = 0; k < 4; ++k) {
        BZ_REAL w = dim == 4 ? C[ks[k] * dim + 3] : (BZ_REAL)1;
        if (w == (BZ_REAL)0) w = (BZ_REAL)1;
        for (int c = 0; c < 3; ++c) q[k][c] = C[ks[k] * dim + c] / w;
    }
    BZ_REAL a[3], b[3];
    if (k3 == k2) { /* triangle */
        for (int c = 0; c < 3; ++c) { a[c] = q[1][c] - q[0][c]; b[c] = q[2][c] - q[0][c]; }
        BZ_NS(cross)(a, b, frame + 2);
    } else { /* the diagonals, oriented as S_u x S_v of a planar bilinear patch */
        for (int c = 0; c < 3; ++c) { a[c] = q[3][c] - q[0][c]; b[c] = q[2][c] - q[1][c]; }
        BZ_NS(cross)(b, a, frame + 2);
    }
}
#endif

#ifndef BZ_LANES
/* Homogeneous blocks h (H, H_u, H_v, H_uu, H_uv, H_vv; dim values each, as many as `need`
 * asks: 0 -> 1 block, 1 -> 3, 2 -> 6) to Euclidean blocks e of 3. Returns 0 where the weight
 * vanishes (|w| <= wtiny), 1 otherwise. */
BZ_FN int BZ_NS(project)(int dim, int need, BZ_REAL wtiny, const BZ_REAL* h, BZ_REAL* e) {
    if (dim == 3) {
        const int blocks = need >= 2 ? 6 : (need >= 1 ? 3 : 1);
        for (int q = 0; q < 3 * blocks; ++q) e[q] = h[q];
        return 1;
    }
    const BZ_REAL w = h[3];
    if (!((w < (BZ_REAL)0 ? -w : w) > wtiny)) return 0;
    BZ_NS(rational_derivs)(need, h, h + 4, h + 8, h + 12, h + 16, h + 20, e, e + 3, e + 6, e + 9,
                           e + 12, e + 15);
    return 1;
}
#endif

#ifndef BZ_LANES
/* A PN normal-patch value made unit, in place. Returns 0 for a zero vector: the caller then
 * uses the surface normal. */
BZ_FN int BZ_NS(pn_normal)(BZ_REAL* n) {
    const BZ_REAL len2 = BZ_NS(dot3)(n, n);
    if (!(len2 > (BZ_REAL)0)) return 0;
    BZ_NS(normalize)(n, len2);
    return 1;
}
#endif
