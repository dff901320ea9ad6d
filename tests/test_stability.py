"""Stability suite (issue 5): every evaluation method where it holds and where it fails.

Polynomials are converted to Bernstein form with exact Fractions, rounded to floats, lifted to
patches (control points b_i * d, v of degree 1 with identical rows), and evaluated; the
reference is exact Fraction evaluation of the same float coefficients at the same float s.
"""
from fractions import Fraction
from math import comb, sqrt

import numpy as np
import pytest

import bezcore
from bezcore import _core
from bezcore import methods as _methods

D = np.array([1.0, -2.0, 0.5])  # lift direction: b * d is exact in binary floating point
V = 0.25                        # the v parameter: 1 - v is exact
U = {"float32": 2.0**-24, "float64": 2.0**-53}
METHODS = ("bernstein", "decasteljau", "horner", "vs", "forward", "compensated")
DTYPE = {"float32": np.float32, "float64": np.float64}


def gamma(k, u):
    return k * u / (1 - k * u)


def power_from_roots(roots):
    """Coefficients (low to high) of prod (s - r), exactly."""
    a = [Fraction(1)]
    for r in roots:
        nxt = [Fraction(0)] * (len(a) + 1)
        for k, c in enumerate(a):
            nxt[k + 1] += c
            nxt[k] -= r * c
        a = nxt
    return a


def bernstein_from_power(a):
    n = len(a) - 1
    return [sum(Fraction(comb(i, k), comb(n, k)) * a[k] for k in range(i + 1)) for i in range(n + 1)]


def exact(b, s):
    """Exact p(s) and sum |b_i| B_i(s) of the float coefficients b at the float s."""
    n = len(b) - 1
    s = Fraction(float(s))
    terms = [Fraction(float(bi)) * comb(n, i) * s**i * (1 - s) ** (n - i) for i, bi in enumerate(b)]
    return sum(terms), sum(abs(t) for t in terms)


CASES = {
    # (s-1)(s-3/4)^7 approaching its 7-fold root at 3/4
    "root7": ([Fraction(1)] + [Fraction(3, 4)] * 7, [0.75 - 1.3**-j for j in range(5, 91)]),
    # Wilkinson-like product at points between the roots
    "wilkinson20": ([Fraction(j, 20) for j in range(1, 21)], [(2 * j - 1) / 72 for j in range(1, 37)]),
    # roots 2/2^j clustering at 0
    "geometric20": ([Fraction(2, 2**j) for j in range(1, 21)], [j / 39 for j in range(0, 40)]),
}


def case(name, precision):
    roots, s = CASES[name]
    b = np.array([float(x) for x in bernstein_from_power(power_from_roots(roots))])
    b = b.astype(DTYPE[precision]).astype(np.float64)  # the working precision's coefficients
    s = np.array(s).astype(DTYPE[precision]).astype(np.float64)
    ref = [exact(b, x) for x in s]
    return b, s, np.array([float(p) for p, _ in ref]), np.array([float(c) for _, c in ref]), ref


def lift(b, dtype=np.float64):
    P = np.empty((1, len(b), 2, 3))
    P[0, :, 0, :] = b[:, None] * D
    P[0, :, 1, :] = b[:, None] * D
    return P.astype(dtype)


def run(b, s, method, precision, **kw):
    uv = np.column_stack([s, np.full(len(s), V)])
    ev = bezcore.evaluate(lift(b, DTYPE[precision]), uv=uv, method=method, precision=precision,
                          dtype=np.float64, **kw)
    return ev.points[0]


def errors(pts, ref):
    """Absolute error per point (worst component, scaled back by |d_c|), against Fractions."""
    out = []
    for k, (p, _) in enumerate(ref):
        out.append(max(abs(Fraction(float(pts[k, c])) / Fraction(D[c]) - p) for c in range(3)))
    return np.array([float(e) for e in out])


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_decasteljau_within_gamma_3n_cond(name, precision):
    b, s, p, cond, ref = case(name, precision)
    N = (len(b) - 1) + 1  # total degree of the lifted patch
    err = errors(run(b, s, "decasteljau", precision), ref)
    assert np.all(err <= gamma(3 * N, U[precision]) * cond)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("method,factor,extra", [("bernstein", 3, 2), ("vs", 4, 2)])
def test_bernstein_and_vs_within_their_bounds(name, precision, method, factor, extra):
    """The bounds docs/METHODS.md states (and auto relies on): gamma_{3n+2} and gamma_{4n+2}."""
    b, s, p, cond, ref = case(name, precision)
    N = len(b)
    err = errors(run(b, s, method, precision), ref)
    assert np.all(err <= gamma(factor * N + extra, U[precision]) * cond)


def _bernstein_rows(n, s):
    return np.array([comb(n, k) * s**k * (1 - s) ** (n - k) for k in range(n + 1)])


@pytest.mark.parametrize("m,n", [(3, 3), (6, 6), (10, 10), (20, 20)])
def test_vs_tensor_bound_counts_every_rounding(m, n, rng):
    """Volk-Schumaker on a tensor patch: the strict count of roundings per term (docs/METHODS.md)
    is 3j + k + 2 <= 4k + 1 per direction of degree k, so 4(m + n) + 2 in all -- more than the
    gamma_{3N+6} bezcore stated before for N = m + n > 4. The a-priori bound is the count; the
    measured worst case over 20000 float32 points (parameters in [1/4, 3/4], so r = 1 - s is
    exact and only the method rounds) of a single-term patch b_mn = 1 (p = u^m v^n, the term
    with the most roundings) and of a positive patch stays within it (measured: about 1.1 N u
    cond, docs/METHODS.md). The reference is float64 (its own error ~N 1e-16, far below)."""
    u = U["float32"]
    N = m + n
    uv = rng.uniform(0.25, 0.75, (20000, 2)).astype(np.float32).astype(np.float64)
    Bu, Bv = _bernstein_rows(m, uv[:, 0]), _bernstein_rows(n, uv[:, 1])
    for C in (np.zeros((1, m + 1, n + 1, 3)), rng.uniform(0.5, 2, (1, m + 1, n + 1, 3)).astype(np.float32)):
        if not C.any():
            C[0, m, n] = 1.0
        ev = bezcore.evaluate(C, uv=uv, method="vs", precision="float32", dtype=np.float64)
        ref = np.einsum("ak,bk,abc->kc", Bu, Bv, C[0])
        cond = np.einsum("ak,bk,abc->kc", Bu, Bv, np.abs(C[0]))
        assert np.all(np.abs(ev.points[0] - ref) <= gamma(4 * N + 2, u) * cond)
    # the bound auto uses: gamma_{4N+2} max|b| (+ the float32 parameters' 4 N u max|b|)
    C = np.ones((1, m + 1, n + 1, 3))
    for precision in ("float32", "float64"):
        b = _methods.error_bound(C, False, (m, n), 0, "vs", precision, "float64")
        expect = gamma(4 * N + 2, U[precision]) + (4 * N * u if precision == "float32" else 0) + U["float64"]
        assert b == pytest.approx(expect, rel=1e-12)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_compensated_as_if_twice_the_precision(name, precision):
    b, s, p, cond, ref = case(name, precision)
    u, N = U[precision], len(b)
    err = errors(run(b, s, "compensated", precision), ref)
    assert np.all(err <= u * np.abs(p) + 2 * gamma(3 * N, u) ** 2 * cond)


def test_compensation_is_not_optimised_away():
    """Compensated float64 beats plain de Casteljau by orders of magnitude on the Wilkinson-like
    product: with contraction or fast-math the error-free transforms would cancel to zero."""
    b, s, p, cond, ref = case("wilkinson20", "float64")
    rel_dc = errors(run(b, s, "decasteljau", "float64"), ref) / np.abs(p)
    rel_comp = errors(run(b, s, "compensated", "float64"), ref) / np.abs(p)
    assert np.max(rel_comp) <= 1e-15
    assert np.max(rel_dc) >= 1e3 * np.max(rel_comp)
    assert np.median(rel_dc) >= 1e2 * max(np.median(rel_comp), 1e-18)


def test_compensated_float64_relative_error_target():
    """Relative error <= 1e-15 wherever cond <= 1e13 (root7 reaches cond 1e70; beyond ~1/u^2
    the compensated result degrades like plain de Casteljau in twice the precision)."""
    b, s, p, cond, ref = case("root7", "float64")
    rel = errors(run(b, s, "compensated", "float64"), ref) / np.abs(p)
    kappa = cond / np.abs(p)
    assert np.all(rel[kappa <= 1e13] <= 1e-15)
    assert np.any(kappa > 1e16)  # the sweep does reach the ill-conditioned end


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_horner_loses_orders_of_magnitude_at_degree_20(precision):
    b, s, p, cond, ref = case("wilkinson20", precision)
    e_dc = errors(run(b, s, "decasteljau", precision), ref)
    e_h = errors(run(b, s, "horner", precision), ref)
    # measured: about 4e5 (float32) and 2e6 (float64) times de Casteljau's worst error
    assert np.max(e_h) >= 1e4 * np.max(e_dc)


def test_a_method_that_leaves_its_working_range_is_an_error(rng):
    """horner's power-basis coefficients pass float32's range from degree 44: the points were
    NaN, without a word. Float64 stays finite there (and inaccurate, as its bound says)."""
    c = rng.standard_normal((1, 45, 45, 3))
    with pytest.raises(bezcore.EvaluationError, match="method 'horner' in float32 gave NaN at degree"):
        bezcore.evaluate(c, grid=9, method="horner", precision="float32")
    assert np.isfinite(bezcore.evaluate(c, grid=9, method="horner", precision="float64").points).all()


def _core_points(P, uv, method, precision, reflect):
    out = np.empty((P.shape[0], len(uv), 3))
    _core.evaluate(P, False, P.shape[1] - 1, P.shape[2] - 1, 0, np.ascontiguousarray(uv), 0, False,
                   {"points": out}, None, 0, 0, 1, method, precision, reflect)
    return out[0]


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_vs_needs_the_reflection(precision):
    # the constant 1 in degree 40: unreflected, t = s/(1-s) and t^40 overflow near s = 1
    b = np.ones(41)
    P = lift(b, DTYPE[precision])
    ks = (6, 12, 20) if precision == "float32" else (30, 52, 53)
    near1 = np.array([1 - 2.0**-k for k in ks] + [1.0]).astype(DTYPE[precision]).astype(np.float64)
    uv = np.column_stack([near1, np.full(len(near1), V)])
    raw = _core_points(P, uv, "vs", precision, False)
    assert not np.any(np.all(np.isfinite(raw), axis=1)), "unreflected VS should overflow near s = 1"
    # with the reflection: within its bound, here and on the Wilkinson-like product
    good = run(b, near1, "vs", precision)
    assert np.all(np.abs(good / D - 1) <= gamma(3 * 42 + 6, U[precision]))
    b, _, _, _, _ = case("wilkinson20", precision)
    s = np.concatenate([near1, np.linspace(0, 1, 41)])
    ref = [exact(b, x) for x in s]
    err = errors(run(b, s, "vs", precision), ref)
    cond = np.array([float(c) for _, c in ref])
    assert np.all(err <= gamma(3 * len(b) + 6, U[precision]) * cond)


def test_forward_differencing_drifts_about_N_u():
    """10^4 steps in float32 on a cubic: the drift is measured, about N*u of the span."""
    b = np.array([0.0, 1.0, -0.5, 0.25])
    N = 10001
    out = _core._forward_curve(b[:, None], N, "float32")[:, 0].astype(np.float64)
    idx = np.arange(0, N, 100)
    err = np.array([abs(float(Fraction(float(out[j])) - exact(b, j / (N - 1))[0])) for j in idx])
    span = np.max(np.abs(b))
    drift = err.max() / span
    Nu = (N - 1) * U["float32"]
    assert 0.05 * Nu <= drift <= 20 * Nu, drift / Nu
    # the same curve in float64 drifts by N*u of float64
    out64 = _core._forward_curve(b[:, None], N, "float64")[:, 0]
    err64 = max(abs(float(Fraction(float(out64[j])) - exact(b, j / (N - 1))[0])) for j in idx)
    assert err64 / span <= 20 * (N - 1) * U["float64"]


def test_auto_never_picks_forward_beyond_tol(rng):
    P = rng.uniform(-1, 1, (2, 4, 4, 3)).astype(np.float32).astype(np.float64)
    grid = 1001
    fwd = bezcore.evaluate(P, grid=grid, method="forward", precision="float32", dtype=np.float64).points
    ref = bezcore.evaluate(P, grid=grid, method="compensated", dtype=np.float64).points
    measured = np.abs(fwd - ref).max()
    assert measured > 0
    loose = bezcore.evaluate(P, grid=grid, precision="float32", tol=0.5, dtype=np.float64)
    assert loose.method == "forward"  # fastest on a fine grid and, at this tol, certainly good enough
    coarse = bezcore.evaluate(P, grid=32, precision="float32", tol=0.5, dtype=np.float64)
    assert coarse.method == "vs"  # on a coarse grid forward differencing is not the fastest
    picked = set()
    for tol in np.logspace(-7, 0, 15):
        try:
            ev = bezcore.evaluate(P, grid=grid, precision="float32", tol=tol, dtype=np.float64)
        except ValueError:
            assert tol < 1e-5  # float32 cannot promise less than its own rounding
            continue
        picked.add(ev.method)
        assert np.abs(ev.points - ref).max() <= tol
        if tol < measured:
            assert ev.method != "forward"
    assert "forward" in picked and len(picked) > 1
    # any precision: the fastest certain method
    for tol in (measured / 2, 1e-9, 1e-13):
        ev = bezcore.evaluate(P, grid=grid, tol=tol, dtype=np.float64)
        assert ev.method != "forward"
        assert np.abs(ev.points - ref).max() <= tol
    with pytest.raises(ValueError, match="forward"):
        bezcore.evaluate(P, uv=np.full((3, 2), 0.5), method="forward")
    with pytest.raises(ValueError, match="no method can guarantee"):
        bezcore.evaluate(P, grid=4, tol=1e-30)


# ---- rational patches -------------------------------------------------------------------------

def rational_strip(points2d, weights):
    """A rational curve (homogeneous x*w, y*w, 0, w) lifted to a (n, 1) patch of identical rows."""
    n = len(weights) - 1
    P = np.zeros((1, n + 1, 2, 4))
    for i, ((x, y), w) in enumerate(zip(points2d, weights)):
        P[0, i, :, :] = [x * w, y * w, 0.0, w]
    return P


def assert_strip_points_exact(P, s, pts, tol, label):
    """pts (K, 3), rational_strip P's points at u = s[k], within tol of the exact rational
    value in x and y (exact Bernstein sums and quotient in rationals)."""
    assert np.all(np.isfinite(pts))
    for k, sk in enumerate(s):
        t = Fraction(float(sk))
        B = [comb(2, i) * t**i * (1 - t) ** (2 - i) for i in range(3)]
        W = sum(B[i] * Fraction(P[0, i, 0, 3]) for i in range(3))
        for comp in range(2):
            X = sum(B[i] * Fraction(P[0, i, 0, comp]) for i in range(3))
            assert abs(float(Fraction(float(pts[k, comp])) - X / W)) <= tol, (label, sk, comp)


@pytest.mark.parametrize("method", METHODS)
def test_vanishing_weight_is_an_error(method):
    P = rational_strip([(0, 0), (1, 1), (2, 0)], [1.0, -1.0, 1.0])
    with pytest.raises(bezcore.EvaluationError):
        bezcore.evaluate(P, grid=5, method=method)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_quarter_circle_stays_on_the_unit_circle(method, precision):
    P = rational_strip([(1, 0), (1, 1), (0, 1)], [1.0, sqrt(2) / 2, 1.0]).astype(DTYPE[precision])
    ev = bezcore.evaluate(P, grid=33, method=method, precision=precision, dtype=np.float64)
    r = np.linalg.norm(ev.points[0, :, :, :2], axis=-1)
    assert np.max(np.abs(r - 1)) <= (64 if method == "forward" else 8) * U[precision]


@pytest.mark.parametrize("method", ["bernstein", "decasteljau", "horner", "vs", "compensated"])
def test_huge_weight_ratios_reparametrised_to_standard_form(method):
    """Weights (1, c sqrt(2)/2, c^2) with c = 1e20: the same quarter circle, but c^2 overflows
    float32. The Moebius reparametrisation to standard form (w0 = wn = 1) makes it evaluable,
    at the caller's parameters, against the exact rational value."""
    c = 1e20
    w = [1.0, c * sqrt(2) / 2, c * c]
    P = rational_strip([(1, 0), (1, 1), (0, 1)], w)
    s = np.array([0.0, 1e-30, 1e-21, 1e-20, 3e-20, 1e-15, 0.5, 1.0])
    uv = np.column_stack([s, np.full(len(s), V)])
    for precision, tol in (("float32", 8 * U["float32"]), ("float64", 64 * U["float64"])):
        ev = bezcore.evaluate(P, uv=uv, method=method, precision=precision, dtype=np.float64)
        assert_strip_points_exact(P, s, ev.points[0], tol, precision)


# ---- high degree and binomials ----------------------------------------------------------------

@pytest.mark.parametrize("degree", [20, 40])
@pytest.mark.parametrize("method", ["decasteljau", "compensated"])
def test_high_degree_tensor_within_bound(degree, method, rng):
    from exact import tensor_point

    P = rng.uniform(-1, 1, (1, degree + 1, degree + 1, 3))
    uv = rng.uniform(0, 1, (4, 2))
    u = U["float64"]
    pts = bezcore.evaluate(P, uv=uv, method=method, dtype=np.float64).points[0]
    N = 2 * degree
    for k, (a, b) in enumerate(uv):
        fa, fb = Fraction(float(a)), Fraction(float(b))
        ref = tensor_point(P[0].tolist(), fa, fb)
        absP = np.abs(P[0]).tolist()
        cond = tensor_point(absP, fa, fb)
        for c in range(3):
            e = abs(Fraction(float(pts[k, c])) - ref[c])
            bound = gamma(3 * N, u) * cond[c] if method == "decasteljau" else u * abs(ref[c]) + 2 * gamma(3 * N, u) ** 2 * cond[c]
            assert float(e) <= float(bound)


def test_binomial_limits():
    # The multiplicative formula C(n,j) = C(n,j-1)(n-j+1)/j rounds first at C(25, 9) in float32;
    # in double its intermediate products round from C(55, 21) (measured: the quotient happens
    # to come out exact until C(55, 26)).
    for n in range(25):
        assert all(_core._binomial_mult(n, k, "float32") == comb(n, k) for k in range(n + 1))
    assert all(_core._binomial_mult(25, k, "float32") == comb(25, k) for k in range(9))
    assert _core._binomial_mult(25, 9, "float32") != comb(25, 9)
    for n in range(55):
        assert all(_core._binomial_mult(n, k, "float64") == comb(n, k) for k in range(n + 1))
    assert all(_core._binomial_mult(55, k, "float64") == comb(55, k) for k in range(21))
    assert comb(55, 20) * 35 > 2**53 and comb(55, 20) * 35 % 4 != 0  # C(55,21)'s product rounds
    assert any(_core._binomial_mult(55, k, "float64") != comb(55, k) for k in range(21, 28))
    # bezcore's binomials: Pascal's rule in double, exact through degree 56, used by VS and Horner
    for n in range(57):
        assert _core._binomials(n) == [comb(n, k) for k in range(n + 1)]
    P = np.zeros((1, 58, 2, 3))
    for method in ("vs", "horner"):
        with pytest.raises(bezcore.EvaluationError, match="exact binomials"):
            bezcore.evaluate(P, grid=3, method=method)


def test_vs_float32_past_the_float_binomial_limit(rng):
    """Degree 30 in float32: the binomials come from double (rounded once), VS stays in bound."""
    b = rng.uniform(-1, 1, 31).astype(np.float32).astype(np.float64)
    s = np.linspace(0, 1, 23).astype(np.float32).astype(np.float64)
    ref = [exact(b, x) for x in s]
    err = errors(run(b, s, "vs", "float32"), ref)
    cond = np.array([float(c) for _, c in ref])
    assert np.all(err <= gamma(3 * 32 + 6, U["float32"]) * cond + U["float32"] * cond)


# ---- endpoints ----------------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_endpoints_reproduce_corner_control_points(method, precision, rng):
    P = rng.uniform(-3, 3, (3, 5, 4, 3)).astype(np.float32).astype(np.float64)
    corners = P[:, [0, -1]][:, :, [0, -1]]
    for grid in (2, 7):
        ev = bezcore.evaluate(P, grid=grid, method=method, precision=precision, dtype=np.float64)
        np.testing.assert_array_equal(ev.points[:, [0, -1]][:, :, [0, -1]], corners)
    if method != "forward":
        uv = np.array([[0, 0], [0, 1], [1, 0], [1, 1]], dtype=np.float64)
        ev = bezcore.evaluate(P, uv=uv, method=method, precision=precision, dtype=np.float64)
        np.testing.assert_array_equal(ev.points, corners.reshape(3, 4, 3))


@pytest.mark.parametrize("method", ["bernstein", "decasteljau", "compensated"])
@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_triangle_corners_and_exact_reference(method, precision, rng):
    from exact import triangle_point

    d = 5
    T = rng.uniform(-2, 2, (2, (d + 1) * (d + 2) // 2, 3)).astype(np.float32).astype(np.float64)
    ev = bezcore.evaluate_triangles(T, grid=4, method=method, precision=precision, dtype=np.float64)
    cnt = ev.points.shape[1]
    # corners of the BezierView grid: first, end of the first row, last
    np.testing.assert_array_equal(ev.points[:, [0, 3, cnt - 1]], T[:, [0, d, -1]])
    bary = rng.dirichlet([1, 1, 1], 6).astype(DTYPE[precision]).astype(np.float64)
    pts = bezcore.evaluate_triangles(T, bary=bary, method=method, precision=precision, dtype=np.float64).points
    u = U[precision]
    for p in range(2):
        for k, (a, b, c) in enumerate(bary):
            fa, fb, fc = (Fraction(float(x)) for x in (a, b, c))
            ref = triangle_point(T[p].tolist(), d, fa, fb, fc)
            cond = triangle_point(np.abs(T[p]).tolist(), d, fa, fb, fc)
            for comp in range(3):
                err = abs(Fraction(float(pts[p, k, comp])) - ref[comp])
                bound = (u * abs(ref[comp]) + 2 * gamma(3 * d, u) ** 2 * cond[comp]) if method == "compensated" \
                    else gamma(3 * d + 2, u) * cond[comp]
                assert float(err) <= float(bound) + 4 * u * float(cond[comp])


# ---- API -----------------------------------------------------------------------------------------

def test_normals_and_derivatives_per_method(rng):
    P = rng.uniform(-1, 1, (2, 4, 5, 3))
    ref = bezcore.evaluate(P, grid=6, derivatives=2, normals=True, dtype=np.float64)
    for method in ("decasteljau", "bernstein", "compensated"):
        for precision, tol in (("float32", 1e-4), ("float64", 1e-12)):
            ev = bezcore.evaluate(P, grid=6, derivatives=2, normals=True, method=method, precision=precision,
                                  dtype=np.float64)
            for name in ("points", "normals", "du", "dv", "duu", "duv", "dvv"):
                np.testing.assert_allclose(getattr(ev, name), getattr(ref, name), atol=tol * 20)
    for method in ("horner", "vs", "forward"):
        with pytest.raises(ValueError, match="points only"):
            bezcore.evaluate(P, grid=4, normals=True, method=method)
    with pytest.raises(ValueError, match="points only"):
        bezcore.evaluate_triangles(np.zeros((1, 10, 3)), grid=3, normals=True, method="horner")
    with pytest.raises(ValueError, match="unknown method"):
        bezcore.evaluate(P, grid=3, method="magic")
    with pytest.raises(ValueError, match="precision"):
        bezcore.evaluate(P, grid=3, precision="float16")


def test_methods_are_deterministic_across_threads(rng):
    P = rng.uniform(-1, 1, (37, 6, 6, 3))
    for method in ("decasteljau", "compensated", "horner", "vs", "forward"):
        a = bezcore.evaluate(P, grid=9, method=method, precision="float32", threads=1).points
        b = bezcore.evaluate(P, grid=9, method=method, precision="float32", threads=4).points
        np.testing.assert_array_equal(a, b)


def test_scene_evaluate_takes_method():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    ref = scene.evaluate(8, normals=True, dtype=np.float64)
    got = scene.evaluate(8, normals=True, dtype=np.float64, method="compensated")
    for r, g in zip(ref, got):
        assert g.method == "compensated"
        np.testing.assert_allclose(g.points, r.points, atol=1e-12)
        assert np.all(np.isfinite(g.normals))
        np.testing.assert_allclose(np.linalg.norm(g.normals, axis=-1), 1, atol=1e-12)


def test_bench_accuracy_cli_writes_charts_and_json(tmp_path):
    pytest.importorskip("matplotlib")
    import json

    from bezcore.cli import main

    chart, js = tmp_path / "acc.png", tmp_path / "acc.json"
    assert main(["bench", "accuracy", "--degrees", "3", "--precision", "float64", "-o", str(chart), "--json", str(js),
                 "--repeat", "1", "--points", "4096", "--quiet"]) == 0
    assert chart.stat().st_size > 0 and (tmp_path / "acc_condition.png").stat().st_size > 0
    res = json.loads(js.read_text())
    assert {r["method"] for r in res["throughput"]} == set(METHODS)
    assert all(r["points_per_s"] > 0 for r in res["throughput"])
    assert max(r["cond"] for r in res["condition"]) > 1e30
    assert res["reference_checks"][0]["reference_max_rel_error_vs_fraction"] <= 1e-15
    assert main(["bench", "accuracy", "--precision", "float16", "-o", str(chart)]) == 2
    assert res["charts"] == [str(chart), str(tmp_path / "acc_condition.png")]


@pytest.mark.parametrize("args, message", [
    (["--repeat", "0"], "--repeat must be at least 1"),  # was a ZeroDivisionError after the work
    (["--precision", ","], "--precision takes"),  # failed at the chart, after the work
    (["-o", "chart.xyz"], "cannot write a chart as"),  # found after minutes of measuring
    (["-o", "no/such/folder/a.png"], "no folder"),
    (["--json", "no/such/folder/a.json"], "no folder"),
    (["-o", "-"], "-o needs a file name, not - (standard output)"),  # (wrote -.png and -_condition.png)
    (["--json", "-"], "--json needs a file name for the measurements, not -"),  # (wrote a file named -)
])
def test_bench_accuracy_refuses_bad_arguments_before_measuring(tmp_path, monkeypatch, capsys, args, message):
    pytest.importorskip("matplotlib")
    from bezcore.bench import accuracy
    from bezcore.cli import main

    monkeypatch.chdir(tmp_path)

    def no_measuring(*a, **k):
        raise AssertionError("measured before the arguments were checked")

    monkeypatch.setattr(accuracy, "throughput_rows", no_measuring)
    assert main(["bench", "accuracy", "--quiet", *args]) == 2
    assert message in capsys.readouterr().err


def test_bench_accuracy_chart_names_without_a_suffix_are_png(tmp_path):
    """-o acc wrote acc.png before the charts were written beside their targets; the temporary
    name then made matplotlib look for a format "tmp"."""
    pytest.importorskip("matplotlib")
    from bezcore.bench import accuracy

    res = accuracy.run((3,), ("float64",), str(tmp_path / "acc"), None, repeat=np.int64(1), points=4096,
                       default_row=False)
    assert res["charts"] == [str(tmp_path / "acc.png"), str(tmp_path / "acc_condition.png")]
    assert all((tmp_path / n).stat().st_size > 0 for n in ("acc.png", "acc_condition.png"))
    with pytest.raises(ValueError, match="no folder"):  # the API checks the JSON's folder first too
        accuracy.run((3,), ("float64",), None, str(tmp_path / "no" / "a.json"), repeat=1)


def test_bench_accuracy_writes_its_json_before_the_charts(tmp_path, monkeypatch):
    """A chart that fails (here matplotlib itself) leaves the measurements on disk."""
    pytest.importorskip("matplotlib")
    import json

    from bezcore.bench import accuracy

    def broken(results, chart):
        raise RuntimeError("the chart failed")

    monkeypatch.setattr(accuracy, "plot", broken)
    js = tmp_path / "acc.json"
    with pytest.raises(RuntimeError, match="the chart failed"):
        accuracy.run((3,), ("float64",), str(tmp_path / "acc.png"), str(js), repeat=1, points=4096,
                     default_row=False)
    assert json.loads(js.read_text())["throughput"]


def test_methods_do_not_depend_on_the_simd_kernels(rng):
    P = rng.uniform(-1, 1, (5, 4, 6, 3))
    T = rng.uniform(-1, 1, (3, 15, 3))
    supported = bezcore.info()["simd_supported"]
    runs = []
    for isa in supported:
        bezcore.set_simd(isa)
        try:
            runs.append([bezcore.evaluate(P, grid=7, method=m, precision=p, normals=m in ("decasteljau", "compensated")).arrays()
                         for m in ("decasteljau", "compensated", "vs") for p in ("float32", "float64")]
                        + [bezcore.evaluate_triangles(T, grid=5, method="compensated", normals=True).arrays()])
        finally:
            bezcore.set_simd("auto")
    for other in runs[1:]:
        for a, b in zip(runs[0], other):
            for k in a:
                np.testing.assert_array_equal(a[k], b[k])


@pytest.mark.parametrize("method", ["bernstein", "decasteljau", "compensated"])
def test_triangle_normals_per_method(method, rng):
    T = rng.uniform(-1, 1, (2, 21, 3))
    ref = bezcore.evaluate_triangles(T, grid=6, normals=True, derivatives=1, dtype=np.float64)
    ev = bezcore.evaluate_triangles(T, grid=6, normals=True, derivatives=1, method=method, dtype=np.float64)
    np.testing.assert_allclose(ev.points, ref.points, atol=1e-14)
    np.testing.assert_allclose(ev.normals, ref.normals, atol=1e-12)
    np.testing.assert_allclose(ev.du, ref.du, atol=1e-12)


def test_auto_meets_tol_on_rational_patches_and_triangles(rng):
    P = rng.uniform(-2, 2, (3, 4, 3, 4))
    P[..., 3] = rng.uniform(0.5, 2.0, (3, 4, 3))
    P[..., :3] *= P[..., 3:]
    uv = rng.uniform(0, 1, (50, 2))
    ref = bezcore.evaluate(P, uv=uv, method="compensated", dtype=np.float64).points
    T = rng.uniform(-1, 1, (2, 21, 3))
    tref = bezcore.evaluate_triangles(T, grid=9, method="compensated", dtype=np.float64).points
    for tol in (1e-2, 1e-5, 1e-8, 1e-12, 1e-14):
        for precision in (None, "float32"):
            try:
                ev = bezcore.evaluate(P, uv=uv, tol=tol, precision=precision, dtype=np.float64)
                assert np.abs(ev.points - ref).max() <= tol
                tv = bezcore.evaluate_triangles(T, grid=9, tol=tol, precision=precision, dtype=np.float64)
                assert np.abs(tv.points - tref).max() <= tol
            except ValueError as exc:
                assert precision == "float32" and tol <= 1e-5, exc  # float32 cannot promise that


@pytest.mark.parametrize("method", ["bernstein", "decasteljau", "compensated"])
def test_standard_form_derivatives_follow_the_chain_rule(method):
    """Huge weight ratios: du (and duu) at the caller's parameters, against exact quotient-rule
    derivatives of the original rational curve."""
    c = 1e12
    P = rational_strip([(1, 0), (1, 1), (0, 1)], [1.0, c * sqrt(2) / 2, c * c])
    s = np.array([1e-13, 1e-12, 3e-12, 0.25, 0.5])
    uv = np.column_stack([s, np.full(len(s), V)])
    ev = bezcore.evaluate(P, uv=uv, method=method, derivatives=2, normals=True, dtype=np.float64)
    for k, sk in enumerate(s):
        t = Fraction(float(sk))
        B = [comb(2, i) * t**i * (1 - t) ** (2 - i) for i in range(3)]
        dB = [-2 * (1 - t), 2 - 4 * t, 2 * t]
        ddB = [Fraction(2), Fraction(-4), Fraction(2)]
        W = sum(B[i] * Fraction(P[0, i, 0, 3]) for i in range(3))
        dW = sum(dB[i] * Fraction(P[0, i, 0, 3]) for i in range(3))
        ddW = sum(ddB[i] * Fraction(P[0, i, 0, 3]) for i in range(3))
        for comp in range(2):
            X = sum(B[i] * Fraction(P[0, i, 0, comp]) for i in range(3))
            dX = sum(dB[i] * Fraction(P[0, i, 0, comp]) for i in range(3))
            ddX = sum(ddB[i] * Fraction(P[0, i, 0, comp]) for i in range(3))
            S = X / W
            Su = (dX - S * dW) / W
            Suu = (ddX - 2 * Su * dW - S * ddW) / W
            assert abs(float(Fraction(float(ev.du[0, k, comp])) - Su)) <= 1e-12 * max(1.0, abs(float(Su)))
            assert abs(float(Fraction(float(ev.duu[0, k, comp])) - Suu)) <= 1e-11 * max(1.0, abs(float(Suu)))
    assert np.all(np.isfinite(ev.normals)) and np.allclose(np.linalg.norm(ev.normals, axis=-1), 1)
