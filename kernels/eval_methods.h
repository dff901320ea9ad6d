/* eval_methods.h -- the alternative evaluation methods, one source for all of bezcore.
 *
 * Same rules as bezier_math.h (include that first): the common subset of C++17 and OpenCL C,
 * BZ_REAL and BZ_NS defined by the includer, separately rounded operations (no FMA contraction,
 * no fast-math -- the compensated method is wrong without that). Here:
 *   de Casteljau (curve with derivatives, tensor, triangle), error-free transforms (TwoSum,
 *   Dekker's TwoProduct) and compensated de Casteljau (curve, tensor, triangle), binomials,
 *   power-basis conversion + Horner, Volk-Schumaker (with the reflection for s >= 1/2) and
 *   forward differencing (table set-up and step).
 * Control points are read as P[i*stride + c], c < dim; results are dim values per block.
 */
#ifndef BZ_REAL
#error "define BZ_REAL (float or double) before including eval_methods.h"
#endif
#ifndef BZ_NS
#error "define BZ_NS(name) before including eval_methods.h"
#endif
#ifndef BZ_FN
#error "include bezier_math.h before eval_methods.h"
#endif

/* ---- de Casteljau ------------------------------------------------------------------------ */

/* Curve of degree n at s (r = 1 - s): out[0..dim) the point, then (nderiv >= 1) the first
 * derivative n (q1 - q0) from the two level-(n-1) points, then (nderiv >= 2) the second
 * derivative n (n-1) ((q2 - q1) - (q1 - q0)) from the three level-(n-2) points.
 * W: scratch of (n + 1) * dim values. */
BZ_FN void BZ_NS(dc_curve)(int n, int dim, const BZ_REAL* P, int stride, BZ_REAL s, BZ_REAL r,
                           int nderiv, BZ_REAL* W, BZ_REAL* out) {
    for (int i = 0; i <= n; ++i)
        for (int c = 0; c < dim; ++c) W[i * dim + c] = P[i * stride + c];
    if (nderiv >= 2 && n < 2)
        for (int c = 0; c < dim; ++c) out[2 * dim + c] = (BZ_REAL)0;
    for (int k = 0;; ++k) {
        /* W holds the n - k + 1 points of level k */
        if (nderiv >= 2 && k == n - 2)
            for (int c = 0; c < dim; ++c)
                out[2 * dim + c] = (BZ_REAL)(n * (n - 1)) *
                                   ((W[2 * dim + c] - W[dim + c]) - (W[dim + c] - W[c]));
        if (nderiv >= 1 && k == n - 1)
            for (int c = 0; c < dim; ++c) out[dim + c] = (BZ_REAL)n * (W[dim + c] - W[c]);
        if (k == n) break;
        for (int i = 0; i < n - k; ++i)
            for (int c = 0; c < dim; ++c)
                W[i * dim + c] = r * W[i * dim + c] + s * W[(i + 1) * dim + c];
    }
    for (int c = 0; c < dim; ++c) out[c] = W[c];
}

/* Size of the scratch bz_dc_tensor needs. */
BZ_FN int BZ_NS(dc_tensor_scratch)(int m, int n, int dim) {
    return 3 * (m + 1) * dim + ((m > n ? m : n) + 1) * dim + 3 * dim;
}

/* Stage 1 of a tensor patch of degree (m, n), row-major P[(a*(n+1) + b)*dim + c]: every row
 * by de Casteljau in v. R0, R1, R2 (m+1)*dim each: the rows' values, first and second
 * v-derivatives (as far as nderiv asks). W, t: (max(m,n)+1)*dim and 3*dim scratch. */
BZ_FN void BZ_NS(dc_tensor_rows)(int m, int n, int dim, const BZ_REAL* P, BZ_REAL sv, BZ_REAL rv,
                                 int nderiv, BZ_REAL* W, BZ_REAL* t, BZ_REAL* R0, BZ_REAL* R1, BZ_REAL* R2) {
    for (int a = 0; a <= m; ++a) {
        BZ_NS(dc_curve)(n, dim, P + a * (n + 1) * dim, dim, sv, rv, nderiv, W, t);
        for (int c = 0; c < dim; ++c) {
            R0[a * dim + c] = t[c];
            if (nderiv >= 1) R1[a * dim + c] = t[dim + c];
            if (nderiv >= 2) R2[a * dim + c] = t[2 * dim + c];
        }
    }
}

/* Stage 2: the rows in u. Output blocks as bz_tensor_eval: S, then S_u, S_v (nderiv >= 1),
 * then S_uu, S_uv, S_vv (nderiv >= 2). */
BZ_FN void BZ_NS(dc_tensor_cols)(int m, int dim, const BZ_REAL* R0, const BZ_REAL* R1, const BZ_REAL* R2,
                                 BZ_REAL su, BZ_REAL ru, int nderiv, BZ_REAL* W, BZ_REAL* t, BZ_REAL* out) {
    BZ_NS(dc_curve)(m, dim, R0, dim, su, ru, nderiv, W, t); /* S, S_u, S_uu */
    for (int c = 0; c < dim; ++c) {
        out[c] = t[c];
        if (nderiv >= 1) out[dim + c] = t[dim + c];
        if (nderiv >= 2) out[3 * dim + c] = t[2 * dim + c];
    }
    if (nderiv < 1) return;
    BZ_NS(dc_curve)(m, dim, R1, dim, su, ru, nderiv >= 2 ? 1 : 0, W, t); /* S_v, S_uv */
    for (int c = 0; c < dim; ++c) {
        out[2 * dim + c] = t[c];
        if (nderiv >= 2) out[4 * dim + c] = t[dim + c];
    }
    if (nderiv < 2) return;
    BZ_NS(dc_curve)(m, dim, R2, dim, su, ru, 0, W, t); /* S_vv */
    for (int c = 0; c < dim; ++c) out[5 * dim + c] = t[c];
}

/* Tensor patch at (u, v) by de Casteljau: stage 1 then stage 2. */
BZ_FN void BZ_NS(dc_tensor)(int m, int n, int dim, const BZ_REAL* P, BZ_REAL su, BZ_REAL ru,
                            BZ_REAL sv, BZ_REAL rv, int nderiv, BZ_REAL* scratch, BZ_REAL* out) {
    BZ_REAL* R0 = scratch;
    BZ_REAL* R1 = R0 + (m + 1) * dim;
    BZ_REAL* R2 = R1 + (m + 1) * dim;
    BZ_REAL* W = R2 + (m + 1) * dim;
    BZ_REAL* t = W + ((m > n ? m : n) + 1) * dim;
    BZ_NS(dc_tensor_rows)(m, n, dim, P, sv, rv, nderiv, W, t, R0, R1, R2);
    BZ_NS(dc_tensor_cols)(m, dim, R0, R1, R2, su, ru, nderiv, W, t, out);
}

/* Triangular patch of degree d (BezierView order) at barycentric (u, v, w): the point only.
 * b^(e-1)_ijk = u b^e_(i+1)jk + v b^e_i(j+1)k + w b^e_ij(k+1), in place (every write lands at
 * or before the reads still to come). W: scratch of (d+1)(d+2)/2 * dim values. */
BZ_FN void BZ_NS(dc_triangle)(int d, int dim, const BZ_REAL* P, BZ_REAL u, BZ_REAL v, BZ_REAL w,
                              BZ_REAL* W, BZ_REAL* out) {
    const int npts = (d + 1) * (d + 2) / 2;
    for (int q = 0; q < npts * dim; ++q) W[q] = P[q];
    for (int e = d; e >= 1; --e)
        for (int k = 0; k <= e - 1; ++k)
            for (int j = 0; j <= e - 1 - k; ++j) {
                const int o = BZ_NS(tri_index)(j, k, e - 1) * dim;
                const int i0 = BZ_NS(tri_index)(j, k, e) * dim;
                const int i1 = BZ_NS(tri_index)(j + 1, k, e) * dim;
                const int i2 = BZ_NS(tri_index)(j, k + 1, e) * dim;
                for (int c = 0; c < dim; ++c)
                    W[o + c] = (u * W[i0 + c] + v * W[i1 + c]) + w * W[i2 + c];
            }
    for (int c = 0; c < dim; ++c) out[c] = W[c];
}

/* ---- error-free transforms ---------------------------------------------------------------- */

/* a + b = *s + *e exactly (Knuth's TwoSum, no branch). */
BZ_FN void BZ_NS(two_sum)(BZ_REAL a, BZ_REAL b, BZ_REAL* s, BZ_REAL* e) {
    const BZ_REAL x = a + b;
    const BZ_REAL z = x - a;
    *e = (a - (x - z)) + (b - z);
    *s = x;
}

/* a = hi + lo with half the mantissa bits in each (Veltkamp/Dekker; 2^27+1 or 2^12+1). */
BZ_FN void BZ_NS(split)(BZ_REAL a, BZ_REAL* hi, BZ_REAL* lo) {
    const BZ_REAL factor = sizeof(BZ_REAL) == 8 ? (BZ_REAL)134217729 : (BZ_REAL)4097;
    const BZ_REAL c = factor * a;
    const BZ_REAL h = c - (c - a);
    *hi = h;
    *lo = a - h;
}

/* a * b = *p + *e exactly (Dekker's TwoProduct: portable, needs no FMA). */
BZ_FN void BZ_NS(two_prod)(BZ_REAL a, BZ_REAL b, BZ_REAL* p, BZ_REAL* e) {
    BZ_REAL ah, al, bh, bl;
    const BZ_REAL x = a * b;
    BZ_NS(split)(a, &ah, &al);
    BZ_NS(split)(b, &bh, &bl);
    *e = al * bl - (((x - ah * bh) - al * bh) - ah * bl);
    *p = x;
}

/* bz_two_prod with a already split (ah, al): same result, for a factor used many times. */
BZ_FN void BZ_NS(two_prod_pre)(BZ_REAL a, BZ_REAL ah, BZ_REAL al, BZ_REAL b, BZ_REAL* p, BZ_REAL* e) {
    BZ_REAL bh, bl;
    const BZ_REAL x = a * b;
    BZ_NS(split)(b, &bh, &bl);
    *e = al * bl - (((x - ah * bh) - al * bh) - ah * bl);
    *p = x;
}

/* ---- compensated de Casteljau (Graillat, Langlois, Louvet 2009) ---------------------------- */

/* Curve of degree n at s: the de Casteljau values *hi and the running correction *lo (the
 * rounding errors of every step, propagated by a plain de Casteljau recurrence); hi + lo is
 * the result "as if computed in twice the working precision". 1 - s is formed here as r + rho
 * exactly, so the result is that of the given s. PL: null, or corrections of the control points
 * themselves (P + PL is the input, as the rows of a tensor patch give it), which the same
 * recurrence carries along. W, D: (n + 1) * dim values each. */
BZ_FN void BZ_NS(comp_curve)(int n, int dim, const BZ_REAL* P, const BZ_REAL* PL, int stride, BZ_REAL s,
                             BZ_REAL* W, BZ_REAL* D, BZ_REAL* hi, BZ_REAL* lo) {
    BZ_REAL r, rho, rh, rl, sh, sl;
    BZ_NS(two_sum)((BZ_REAL)1, -s, &r, &rho);
    BZ_NS(split)(r, &rh, &rl);
    BZ_NS(split)(s, &sh, &sl);
    for (int i = 0; i <= n; ++i)
        for (int c = 0; c < dim; ++c) {
            W[i * dim + c] = P[i * stride + c];
            D[i * dim + c] = PL ? PL[i * stride + c] : (BZ_REAL)0;
        }
    for (int k = 1; k <= n; ++k)
        for (int i = 0; i <= n - k; ++i)
            for (int c = 0; c < dim; ++c) {
                const BZ_REAL b0 = W[i * dim + c], b1 = W[(i + 1) * dim + c];
                BZ_REAL p1, e1, p2, e2, b, e3;
                BZ_NS(two_prod_pre)(r, rh, rl, b0, &p1, &e1);
                BZ_NS(two_prod_pre)(s, sh, sl, b1, &p2, &e2);
                BZ_NS(two_sum)(p1, p2, &b, &e3);
                const BZ_REAL err = ((e1 + e2) + e3) + rho * b0;
                D[i * dim + c] = (r * D[i * dim + c] + s * D[(i + 1) * dim + c]) + err;
                W[i * dim + c] = b;
            }
    for (int c = 0; c < dim; ++c) {
        hi[c] = W[c];
        lo[c] = D[c];
    }
}

/* Size of the scratch bz_comp_tensor needs. */
BZ_FN int BZ_NS(comp_tensor_scratch)(int m, int n, int dim) {
    return 2 * (m + 1) * dim + 2 * ((m > n ? m : n) + 1) * dim + 4 * dim;
}

/* Stage 1, compensated: every row in v gives (RH_a, RL_a) = (value, correction).
 * W, D: (n+1)*dim scratch each. */
BZ_FN void BZ_NS(comp_tensor_rows)(int m, int n, int dim, const BZ_REAL* P, BZ_REAL sv,
                                   BZ_REAL* W, BZ_REAL* D, BZ_REAL* RH, BZ_REAL* RL) {
    for (int a = 0; a <= m; ++a)
        BZ_NS(comp_curve)(n, dim, P + a * (n + 1) * dim, 0, dim, sv, W, D, RH + a * dim, RL + a * dim);
}

/* Stage 2, compensated: the rows (RH_a + RL_a) in u compensated, their corrections RL_a
 * carried by the correction recurrence; the point is H + L. W, D: (m+1)*dim; t: 2*dim. */
BZ_FN void BZ_NS(comp_tensor_cols)(int m, int dim, const BZ_REAL* RH, const BZ_REAL* RL, BZ_REAL su,
                                   BZ_REAL* W, BZ_REAL* D, BZ_REAL* t, BZ_REAL* out) {
    BZ_REAL* H = t;
    BZ_REAL* L = t + dim;
    BZ_NS(comp_curve)(m, dim, RH, RL, dim, su, W, D, H, L);
    for (int c = 0; c < dim; ++c) out[c] = H[c] + L[c];
}

/* Tensor patch point, compensated: stage 1 then stage 2. */
BZ_FN void BZ_NS(comp_tensor)(int m, int n, int dim, const BZ_REAL* P, BZ_REAL su, BZ_REAL sv,
                              BZ_REAL* scratch, BZ_REAL* out) {
    const int big = (m > n ? m : n) + 1;
    BZ_REAL* RH = scratch;
    BZ_REAL* RL = RH + (m + 1) * dim;
    BZ_REAL* W = RL + (m + 1) * dim;
    BZ_REAL* D = W + big * dim;
    BZ_REAL* t = D + big * dim;
    BZ_NS(comp_tensor_rows)(m, n, dim, P, sv, W, D, RH, RL);
    BZ_NS(comp_tensor_cols)(m, dim, RH, RL, su, W, D, t, out);
}

/* Triangular patch point, compensated: each step's three products and two sums are
 * error-free transforms; the errors run through the same recurrence. W, D: (d+1)(d+2)/2 * dim. */
BZ_FN void BZ_NS(comp_triangle)(int d, int dim, const BZ_REAL* P, BZ_REAL u, BZ_REAL v, BZ_REAL w,
                                BZ_REAL* W, BZ_REAL* D, BZ_REAL* out) {
    const int npts = (d + 1) * (d + 2) / 2;
    BZ_REAL uh, ul, vh, vl, wh, wl;
    BZ_NS(split)(u, &uh, &ul);
    BZ_NS(split)(v, &vh, &vl);
    BZ_NS(split)(w, &wh, &wl);
    for (int q = 0; q < npts * dim; ++q) {
        W[q] = P[q];
        D[q] = (BZ_REAL)0;
    }
    for (int e = d; e >= 1; --e)
        for (int k = 0; k <= e - 1; ++k)
            for (int j = 0; j <= e - 1 - k; ++j) {
                const int o = BZ_NS(tri_index)(j, k, e - 1) * dim;
                const int i0 = BZ_NS(tri_index)(j, k, e) * dim;
                const int i1 = BZ_NS(tri_index)(j + 1, k, e) * dim;
                const int i2 = BZ_NS(tri_index)(j, k + 1, e) * dim;
                for (int c = 0; c < dim; ++c) {
                    BZ_REAL p0, e0, p1, e1, p2, e2, s01, f01, b, f;
                    BZ_NS(two_prod_pre)(u, uh, ul, W[i0 + c], &p0, &e0);
                    BZ_NS(two_prod_pre)(v, vh, vl, W[i1 + c], &p1, &e1);
                    BZ_NS(two_prod_pre)(w, wh, wl, W[i2 + c], &p2, &e2);
                    BZ_NS(two_sum)(p0, p1, &s01, &f01);
                    BZ_NS(two_sum)(s01, p2, &b, &f);
                    const BZ_REAL err = ((e0 + e1) + e2) + (f01 + f);
                    D[o + c] = ((u * D[i0 + c] + v * D[i1 + c]) + w * D[i2 + c]) + err;
                    W[o + c] = b;
                }
            }
    for (int c = 0; c < dim; ++c) out[c] = W[c] + D[c];
}

/* ---- binomials ---------------------------------------------------------------------------- */

/* Row n of Pascal's triangle, C(n, 0..n), by additions: exact while the values are integers
 * the type holds exactly (double: n <= 56; float: n <= 26). row: n + 1 values. */
BZ_FN void BZ_NS(binomial_row)(int n, BZ_REAL* row) {
    row[0] = (BZ_REAL)1;
    for (int k = 1; k <= n; ++k) {
        row[k] = (BZ_REAL)1;
        for (int i = k - 1; i >= 1; --i) row[i] = row[i] + row[i - 1];
    }
}

/* C(n, k) by the multiplicative formula C(n, j) = C(n, j-1) (n-j+1) / j: its intermediate
 * products are the first values that round (float from C(25,9), double from C(55,21)), which
 * is why bezcore uses bz_binomial_row in double instead. Kept to test that limit. */
BZ_FN BZ_REAL BZ_NS(binomial_mult)(int n, int k) {
    BZ_REAL c = (BZ_REAL)1;
    for (int j = 1; j <= k; ++j) c = c * (BZ_REAL)(n - j + 1) / (BZ_REAL)j;
    return c;
}

/* ---- power basis and Horner --------------------------------------------------------------- */

/* Power-basis coefficients A[k*astride + c] of the Bernstein curve P (degree n):
 * a_k = C(n,k) sum_{i<=k} (-1)^(k-i) C(k,i) b_i. binom: (n+1)*(n+1) values with row q holding
 * C(q, 0..q) at binom[q*(n+1) + i]. Done in double by the C++ core (exact binomials). */
BZ_FN void BZ_NS(to_power)(int n, int dim, const BZ_REAL* P, int stride, const BZ_REAL* binom,
                           BZ_REAL* A, int astride) {
    for (int k = 0; k <= n; ++k)
        for (int c = 0; c < dim; ++c) {
            BZ_REAL acc = (BZ_REAL)0;
            for (int i = 0; i <= k; ++i) {
                const BZ_REAL t = binom[k * (n + 1) + i] * P[i * stride + c];
                acc = ((k - i) % 2 == 0) ? acc + t : acc - t;
            }
            A[k * astride + c] = binom[n * (n + 1) + k] * acc;
        }
}

/* Horner: out = sum_k a_k s^k. */
BZ_FN void BZ_NS(horner_curve)(int n, int dim, const BZ_REAL* A, int stride, BZ_REAL s, BZ_REAL* out) {
    for (int c = 0; c < dim; ++c) {
        BZ_REAL acc = A[n * stride + c];
        for (int k = n - 1; k >= 0; --k) acc = acc * s + A[k * stride + c];
        out[c] = acc;
    }
}

/* ---- Volk-Schumaker ----------------------------------------------------------------------- */

/* p(s) = r^n sum_k C(n,k) b_k (s/r)^k by Horner in t = s/r; with `reflect` and s >= 1/2 the
 * mirrored form p(s) = s^n sum_k C(n,k) b_k (r/s)^(n-k), which keeps t <= 1. Unreflected,
 * t = s/r overflows near s = 1 and the result is inf/NaN. binom: C(n, 0..n). */
BZ_FN void BZ_NS(vs_curve)(int n, int dim, const BZ_REAL* P, int stride, const BZ_REAL* binom,
                           BZ_REAL s, BZ_REAL r, int reflect, BZ_REAL* out) {
    const int mirror = reflect && s >= (BZ_REAL)0.5;
    const BZ_REAL t = mirror ? r / s : s / r;
    BZ_REAL scale = (BZ_REAL)1;
    for (int k = 0; k < n; ++k) scale = scale * (mirror ? s : r);
    for (int c = 0; c < dim; ++c) {
        BZ_REAL acc;
        if (mirror) {
            acc = binom[0] * P[c];
            for (int k = 1; k <= n; ++k) acc = acc * t + binom[k] * P[k * stride + c];
        } else {
            acc = binom[n] * P[n * stride + c];
            for (int k = n - 1; k >= 0; --k) acc = acc * t + binom[k] * P[k * stride + c];
        }
        out[c] = acc * scale;
    }
}

/* ---- forward differencing ----------------------------------------------------------------- */

/* The difference table D[k*dim + c] = Delta^k p(0), k = 0..n, from the n + 1 samples
 * F[j*dim + c] = p(j h) (in place: F becomes D). */
BZ_FN void BZ_NS(fd_table)(int n, int dim, BZ_REAL* F) {
    for (int k = 1; k <= n; ++k)
        for (int j = n; j >= k; --j)
            for (int c = 0; c < dim; ++c) F[j * dim + c] = F[j * dim + c] - F[(j - 1) * dim + c];
}

/* bz_fd_table on unevaluated sums F = H + L (H, L: the values and their corrections, as from
 * bz_comp_curve): each difference by TwoSum, so the table is as if in twice the precision --
 * an error in Delta^k grows like C(N, k) over N steps, which a plain table cannot afford. */
BZ_FN void BZ_NS(fd_table2)(int n, int dim, BZ_REAL* H, BZ_REAL* L) {
    for (int k = 1; k <= n; ++k)
        for (int j = n; j >= k; --j)
            for (int c = 0; c < dim; ++c) {
                const int a = j * dim + c, b = (j - 1) * dim + c;
                BZ_REAL d, e;
                BZ_NS(two_sum)(H[a], -H[b], &d, &e);
                H[a] = d;
                L[a] = (L[a] - L[b]) + e;
            }
}

/* The start table of forward differencing for step h = 1/(N-1), as if in twice the precision:
 * samples p(j h), j = 0..n, by compensated de Casteljau at s = fl(j/(N-1)) plus p'(s) times the
 * remainder sl = j/(N-1) - s (exact, from TwoProduct), then bz_fd_table2. The high differences
 * are tiny (h^k p^(k)) and their errors grow like C(N, k) over N steps, so the samples must sit
 * at the exact steps. H, L: (n+1)*dim values (the table, its corrections); W, D: (n+1)*dim
 * scratch; t: 2*dim scratch. */
BZ_FN void BZ_NS(fd_start)(int n, int dim, const BZ_REAL* P, int stride, int N, BZ_REAL* W, BZ_REAL* D,
                           BZ_REAL* t, BZ_REAL* H, BZ_REAL* L) {
    for (int j = 0; j <= n; ++j) {
        const BZ_REAL sh = (BZ_REAL)j / (BZ_REAL)(N - 1);
        BZ_REAL ph, pe;
        BZ_NS(two_prod)(sh, (BZ_REAL)(N - 1), &ph, &pe);
        const BZ_REAL sl = (((BZ_REAL)j - ph) - pe) / (BZ_REAL)(N - 1);
        BZ_NS(dc_curve)(n, dim, P, stride, sh, (BZ_REAL)1 - sh, 1, W, t); /* t + dim: p'(sh) */
        for (int c = 0; c < dim; ++c) L[j * dim + c] = t[dim + c] * sl;
        BZ_NS(comp_curve)(n, dim, P, 0, stride, sh, W, D, H + j * dim, t);
        for (int c = 0; c < dim; ++c) L[j * dim + c] = t[c] + L[j * dim + c];
    }
    BZ_NS(fd_table2)(n, dim, H, L);
}

/* One step p(x) -> p(x + h): Delta^k += Delta^(k+1), k = 0..n-1; D[0..dim) is the new p. */
BZ_FN void BZ_NS(fd_step)(int n, int dim, BZ_REAL* D) {
    for (int k = 0; k < n; ++k)
        for (int c = 0; c < dim; ++c) D[k * dim + c] = D[k * dim + c] + D[(k + 1) * dim + c];
}

/* ---- triangles: Horner, Volk-Schumaker, forward differencing --------------------------------- */

/* The corner (0: u, 1: v, 2: w) of the largest barycentric coordinate (ties to the first):
 * Horner expands about it and Volk-Schumaker divides by it, so no division by a coordinate
 * near 0 and both stay in |x| <= 1. */
BZ_FN int BZ_NS(tri_corner)(BZ_REAL u, BZ_REAL v, BZ_REAL w) {
    return (u >= v && u >= w) ? 0 : (v >= w ? 1 : 2);
}

/* The corner's frame, cyclic: (x0, x1, x2) = (u, v, w), (v, w, u) or (w, u, v), and control
 * point (j, k) of that frame (exponents j of x1, k of x2) is this original index. */
BZ_FN int BZ_NS(tri_frame_index)(int corner, int j, int k, int d) {
    const int i = d - j - k;
    if (corner == 0) return BZ_NS(tri_index)(j, k, d);
    if (corner == 1) return BZ_NS(tri_index)(i, j, d); /* x0 = v: j0 = i, k0 = j */
    return BZ_NS(tri_index)(k, i, d);                  /* x0 = w: j0 = k, k0 = i */
}

/* Power-basis coefficients of a triangle of degree d in the corner's frame:
 * p = sum_{p+q<=d} a_pq x1^p x2^q (x0 = 1 - x1 - x2), with
 * a_pq = C(d, p+q) C(p+q, p) sum_{k<=q} (-1)^(q-k) C(q,k) sum_{j<=p} (-1)^(p-j) C(p,j) b_jk,
 * stored at A[tri_index(p, q, d)*dim + c]. binom: (d+1)^2 values, row r holding C(r, 0..r)
 * at binom[r*(d+1) + i]; the multinomial is exact in double while 3^d < 2^53 (d <= 33).
 * Done in double by the C++ core. */
BZ_FN void BZ_NS(tri_to_power)(int d, int dim, const BZ_REAL* P, int corner, const BZ_REAL* binom, BZ_REAL* A) {
    for (int q = 0; q <= d; ++q)
        for (int p = 0; p + q <= d; ++p)
            for (int c = 0; c < dim; ++c) {
                BZ_REAL outer = (BZ_REAL)0;
                for (int k = 0; k <= q; ++k) {
                    BZ_REAL inner = (BZ_REAL)0;
                    for (int j = 0; j <= p; ++j) {
                        const BZ_REAL t = binom[p * (d + 1) + j] * P[BZ_NS(tri_frame_index)(corner, j, k, d) * dim + c];
                        inner = ((p - j) % 2 == 0) ? inner + t : inner - t;
                    }
                    const BZ_REAL t = binom[q * (d + 1) + k] * inner;
                    outer = ((q - k) % 2 == 0) ? outer + t : outer - t;
                }
                const BZ_REAL mult = binom[d * (d + 1) + p + q] * binom[(p + q) * (d + 1) + p];
                A[BZ_NS(tri_index)(p, q, d) * dim + c] = mult * outer;
            }
}

/* Nested Horner: out = sum_q x2^q (sum_p a_pq x1^p), A as from bz_tri_to_power. */
BZ_FN void BZ_NS(tri_horner)(int d, int dim, const BZ_REAL* A, BZ_REAL x1, BZ_REAL x2, BZ_REAL* out) {
    for (int c = 0; c < dim; ++c) {
        BZ_REAL acc = (BZ_REAL)0;
        for (int q = d; q >= 0; --q) {
            BZ_REAL in = A[BZ_NS(tri_index)(d - q, q, d) * dim + c];
            for (int p = d - q - 1; p >= 0; --p) in = in * x1 + A[BZ_NS(tri_index)(p, q, d) * dim + c];
            acc = (q == d) ? in : acc * x2 + in;
        }
        out[c] = acc;
    }
}

/* Volk-Schumaker on a triangle: with x0 the largest coordinate (the reflection: x0 >= 1/3, so
 * t1 = x1/x0 and t2 = x2/x0 lie in [0, 1]),
 * p = x0^d sum_k C(d,k) t2^k sum_j C(d-k,j) b_jk t1^j, nested Horner over the rows k.
 * binom: as for bz_tri_to_power. */
BZ_FN void BZ_NS(tri_vs)(int d, int dim, const BZ_REAL* P, const BZ_REAL* binom, BZ_REAL u, BZ_REAL v,
                         BZ_REAL w, BZ_REAL* out) {
    const int corner = BZ_NS(tri_corner)(u, v, w);
    const BZ_REAL x0 = corner == 0 ? u : (corner == 1 ? v : w);
    const BZ_REAL x1 = corner == 0 ? v : (corner == 1 ? w : u);
    const BZ_REAL x2 = corner == 0 ? w : (corner == 1 ? u : v);
    const BZ_REAL t1 = x1 / x0, t2 = x2 / x0;
    BZ_REAL scale = (BZ_REAL)1;
    for (int k = 0; k < d; ++k) scale = scale * x0;
    for (int c = 0; c < dim; ++c) {
        BZ_REAL acc = (BZ_REAL)0;
        for (int k = d; k >= 0; --k) {
            const int e = d - k;
            BZ_REAL in = binom[e * (d + 1) + e] * P[BZ_NS(tri_frame_index)(corner, e, k, d) * dim + c];
            for (int j = e - 1; j >= 0; --j)
                in = in * t1 + binom[e * (d + 1) + j] * P[BZ_NS(tri_frame_index)(corner, j, k, d) * dim + c];
            in = binom[d * (d + 1) + k] * in;
            acc = (k == d) ? in : acc * t2 + in;
        }
        out[c] = acc * scale;
    }
}

/* Control point j of the triangle restricted to the segment from barycentric A to B (degree d
 * curve, t = 0 at A): the blossom b[A^(d-j), B^j], by d de Casteljau steps (j with B, d - j
 * with A). Forward differencing uses it for the rows w = const of a triangular grid.
 * W: (d+1)(d+2)/2 * dim scratch. */
BZ_FN void BZ_NS(tri_blossom)(int d, int dim, const BZ_REAL* P, const BZ_REAL* A, const BZ_REAL* B, int j,
                              BZ_REAL* W, BZ_REAL* out) {
    const int npts = (d + 1) * (d + 2) / 2;
    for (int q = 0; q < npts * dim; ++q) W[q] = P[q];
    for (int e = d; e >= 1; --e) {
        const BZ_REAL* X = (d - e) < j ? B : A;
        for (int k = 0; k <= e - 1; ++k)
            for (int jj = 0; jj <= e - 1 - k; ++jj) {
                const int o = BZ_NS(tri_index)(jj, k, e - 1) * dim;
                const int i0 = BZ_NS(tri_index)(jj, k, e) * dim;
                const int i1 = BZ_NS(tri_index)(jj + 1, k, e) * dim;
                const int i2 = BZ_NS(tri_index)(jj, k + 1, e) * dim;
                for (int c = 0; c < dim; ++c)
                    W[o + c] = (X[0] * W[i0 + c] + X[1] * W[i1 + c]) + X[2] * W[i2 + c];
            }
    }
    for (int c = 0; c < dim; ++c) out[c] = W[c];
}
