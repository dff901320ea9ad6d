"""Triangular patches with Horner, Volk-Schumaker and forward differencing (issue 5).

Each method against exact Fraction references on random triangles of degrees 1..8 and on an
ill-conditioned triangle, within its documented a-priori bound (docs/METHODS.md, computed by the
core: bezcore.methods.error_bound); corners reproduced exactly; auto never picks a method whose
bound exceeds tol. Grids use N - 1 a power of two, so the grid parameters are exact.
"""
from fractions import Fraction

import numpy as np
import pytest

import bezcore
from bezcore import methods as _methods
from exact import triangle_point

U = {"float32": 2.0**-24, "float64": 2.0**-53}
NEW = ("horner", "vs", "forward")


def gamma(k, u):
    return k * u / (1 - k * u)


def npts(d):
    return (d + 1) * (d + 2) // 2


def grid_bary(N):
    """Exact barycentrics of the BezierView-ordered grid: row a (w = a/(N-1)) has N - a points."""
    out = []
    for a in range(N):
        for b in range(N - a):
            out.append((Fraction(N - 1 - a - b, N - 1), Fraction(b, N - 1), Fraction(a, N - 1)))
    return out


def bound(T, d, grid, method, precision):
    return _methods.error_bound(T, True, (d, d), grid, method, precision, "float64")


def max_error(T, d, pts, bary):
    worst = 0.0
    for p in range(T.shape[0]):
        P = T[p].tolist()
        for k, (a, b, c) in enumerate(bary):
            ref = triangle_point(P, d, a, b, c)
            for comp in range(T.shape[2]):
                worst = max(worst, float(abs(Fraction(float(pts[p, k, comp])) - ref[comp])))
    return worst


@pytest.mark.parametrize("method", NEW)
@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("d", range(1, 9))
def test_random_triangles_within_bound_on_grids(method, precision, d, rng):
    T = rng.uniform(-2, 2, (2, npts(d), 3)).astype(np.float32).astype(np.float64)
    N = 5 if d > 4 else 9
    ev = bezcore.evaluate_triangles(T, grid=N, method=method, precision=precision, dtype=np.float64)
    assert ev.method == method and ev.precision == precision
    err = max_error(T, d, ev.points, grid_bary(N))
    b = bound(T, d, N, method, precision)
    assert err <= b, (err, b)
    # corners of the BezierView grid: first, end of the first row, last
    np.testing.assert_array_equal(ev.points[:, [0, N - 1, -1]], T[:, [0, d, -1]])


@pytest.mark.parametrize("method", ["horner", "vs"])
@pytest.mark.parametrize("precision", ["float32", "float64"])
@pytest.mark.parametrize("d", [1, 3, 5, 8])
def test_random_triangles_within_bound_at_points(method, precision, d, rng):
    T = rng.uniform(-2, 2, (2, npts(d), 3)).astype(np.float32).astype(np.float64)
    # dyadic v, w (exact in float32) with u = 1 - v - w exact: all three regions of the corner choice
    vw = rng.integers(0, 1025, (40, 2)) / 1024.0
    vw = vw[vw.sum(axis=1) <= 1][:12]
    bary = np.column_stack([1 - vw[:, 0] - vw[:, 1], vw])
    ev = bezcore.evaluate_triangles(T, bary=bary, method=method, precision=precision, dtype=np.float64)
    fb = [tuple(Fraction(float(x)) for x in row) for row in bary]
    err = max_error(T, d, ev.points, fb)
    assert err <= bound(T, d, 0, method, precision)
    if method == "vs":  # pointwise: gamma_{4d+4} cond (+ the float32 parameters' rounding)
        u = U[precision]
        for p in range(2):
            for k, (a, b, c) in enumerate(fb):
                ref = triangle_point(T[p].tolist(), d, a, b, c)
                cond = triangle_point(np.abs(T[p]).tolist(), d, a, b, c)
                for comp in range(3):
                    e = float(abs(Fraction(float(ev.points[p, k, comp])) - ref[comp]))
                    assert e <= gamma(4 * d + 4, u) * float(cond[comp]) + 2.0**-53 * float(abs(ref[comp]))
    corners = np.eye(3)
    ev = bezcore.evaluate_triangles(T, bary=corners, method=method, precision=precision, dtype=np.float64)
    np.testing.assert_array_equal(ev.points, T[:, [0, d, -1]])


def ill_conditioned_triangle():
    """f(v) = (v - 1)(v - 3/4)^7 as a triangle: b_jk = c_j (the Bernstein coefficients of f),
    since (1 - v)^(d-j) = (u + w)^(d-j). Lifted along a direction exact in binary."""
    from math import comb

    a = [Fraction(1)]
    for r in [Fraction(1)] + [Fraction(3, 4)] * 7:
        a = [(a[i - 1] if i > 0 else 0) - r * (a[i] if i < len(a) else 0) for i in range(len(a) + 1)]
    d = 8
    c = [sum(Fraction(comb(j, i), comb(d, i)) * a[i] for i in range(j + 1)) for j in range(d + 1)]
    T = np.zeros((1, npts(d), 3))
    D = np.array([1.0, -2.0, 0.5])
    for k in range(d + 1):
        for j in range(d + 1 - k):
            T[0, k * (d + 1) - k * (k - 1) // 2 + j] = float(c[j]) * D
    return d, T


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_ill_conditioned_triangle(precision):
    d, T = ill_conditioned_triangle()
    s = np.array([0.75 - 1.3**-j for j in range(5, 60, 6)])
    if precision == "float32":
        s = s.astype(np.float32).astype(np.float64)
    half = (1 - s) / 2  # exact
    bary = np.concatenate([np.column_stack([1 - s, s, 0 * s]), np.column_stack([half, s, half])])
    fb = [tuple(Fraction(float(x)) for x in row) for row in bary]
    u = U[precision]
    errs = {}
    for method in ("horner", "vs", "decasteljau"):
        pts = bezcore.evaluate_triangles(T, bary=bary, method=method, precision=precision, dtype=np.float64).points
        assert max_error(T, d, pts, fb) <= bound(T, d, 0, method, precision)
        worst = 0.0
        for k, (a, b, c) in enumerate(fb):
            ref = triangle_point(T[0].tolist(), d, a, b, c)
            cond = triangle_point(np.abs(T[0]).tolist(), d, a, b, c)
            e = float(abs(Fraction(float(pts[0, k, 0])) - ref[0]))
            worst = max(worst, e / float(cond[0]))
            if method == "vs":
                assert e <= gamma(4 * d + 4, u) * float(cond[0])
        errs[method] = worst
    # Horner's power basis is worse conditioned than the Bernstein forms (documented, measured)
    assert errs["horner"] >= errs["vs"]
    # forward differencing on a grid of the same triangle, within its (heuristic) bound
    ev = bezcore.evaluate_triangles(T, grid=9, method="forward", precision=precision, dtype=np.float64)
    assert max_error(T, d, ev.points, grid_bary(9)) <= bound(T, d, 9, "forward", precision)


def test_auto_never_picks_a_method_beyond_tol(rng):
    for d in (2, 3, 5):
        T = rng.uniform(-1, 1, (2, npts(d), 3))
        ref = bezcore.evaluate_triangles(T, grid=17, method="compensated", dtype=np.float64).points
        picked = set()
        for tol in (1e-2, 1e-4, 1e-6, 1e-9, 1e-13):
            for precision in (None, "float32", "float64"):
                try:
                    ev = bezcore.evaluate_triangles(T, grid=17, tol=tol, precision=precision, dtype=np.float64)
                except ValueError:
                    assert precision == "float32" and tol <= 1e-6
                    continue
                picked.add(ev.method)
                assert bound(T, d, 17, ev.method, ev.precision) <= tol
                assert np.abs(ev.points - ref).max() <= tol
        assert picked & set(NEW)  # the new methods are on auto's list for triangles
    # a fine grid of low degree: forward differencing first after float64 Bernstein
    T = rng.uniform(-1, 1, (1, npts(2), 3))
    ev = bezcore.evaluate_triangles(T, grid=64, tol=1e-3, precision="float32", dtype=np.float64)
    assert ev.method == "forward"


def test_limits():
    T = np.zeros((1, npts(3), 3))
    for method in NEW:
        with pytest.raises(ValueError, match="points only"):
            bezcore.evaluate_triangles(T, grid=3, normals=True, method=method)
    with pytest.raises(ValueError, match="grid"):
        bezcore.evaluate_triangles(T, bary=[[1, 0, 0]], method="forward")
    with pytest.raises(bezcore.BezcoreError, match="multinomials"):
        bezcore.evaluate_triangles(np.zeros((1, npts(34), 3)), grid=2, method="horner")


def test_rational_triangles(rng):
    d = 3
    T = rng.uniform(-1, 1, (2, npts(d), 4))
    T[..., 3] = rng.uniform(0.5, 2.0, (2, npts(d)))
    T[..., :3] *= T[..., 3:]
    ref = bezcore.evaluate_triangles(T, grid=9, method="compensated", dtype=np.float64).points
    for method in NEW:
        for precision in ("float32", "float64"):
            ev = bezcore.evaluate_triangles(T, grid=9, method=method, precision=precision, dtype=np.float64)
            assert np.abs(ev.points - ref).max() <= bound(T, d, 9, method, precision)


# ---- rational triangles with huge corner-weight ratios: standard form ---------------------------

def huge_ratio_triangle(rng, d, alpha, beta):
    """Random geometry, weights alpha^j beta^k times factors in [0.5, 2] (homogeneous x*w, w)."""
    P = rng.uniform(-1, 1, (1, npts(d), 3))
    W = np.empty((1, npts(d)))
    for k in range(d + 1):
        for j in range(d + 1 - k):
            W[0, k * (d + 1) - k * (k - 1) // 2 + j] = alpha**j * beta**k * rng.uniform(0.5, 2)
    return np.concatenate([P * W[..., None], W[..., None]], axis=-1)


def exact_rational(T, d, a, b, c):
    r = triangle_point(T.tolist(), d, a, b, c)
    return [r[i] / r[3] for i in range(3)]


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_huge_weight_ratios_reparametrised_to_standard_form(precision, rng):
    """Corner weights 1 : 1e40 : 1e-30 overflow float32 and lose everything without the
    reparametrisation; in standard form every method meets float rounding."""
    d = 2
    T = huge_ratio_triangle(rng, d, 1e20, 1e-15)
    vw = rng.integers(1, 1024, (20, 2)) / 1024.0
    vw = vw[vw.sum(axis=1) < 1][:8]
    bary = np.vstack([np.eye(3), np.column_stack([1 - vw[:, 0] - vw[:, 1], vw])])
    fb = [tuple(Fraction(float(x)) for x in row) for row in bary]
    u = U[precision]
    for method in ("bernstein", "decasteljau", "compensated", "horner", "vs"):
        pts = bezcore.evaluate_triangles(T, bary=bary, method=method, precision=precision, dtype=np.float64).points
        assert np.isfinite(pts).all(), method
        # the corners: the corner points (x w / w rounds once or twice after the scaling)
        np.testing.assert_allclose(pts[0, :3], T[0, [0, d, -1], :3] / T[0, [0, d, -1], 3:], rtol=4 * u, atol=0)
        for k, (a, b, c) in enumerate(fb):
            ref = exact_rational(T[0], d, a, b, c)
            for comp in range(3):
                # the parameters' own rounding in T moves the point by up to ~ 2d u |S'| (a
                # projective map keeps |S'| of the unit-range geometry)
                assert abs(Fraction(float(pts[0, k, comp])) - ref[comp]) <= 1e3 * u, (method, k)


def test_standard_form_triangle_derivatives_follow_the_chain_rule(rng):
    """du = dS/dv, dv = dS/dw (u = 1 - v - w) and the second derivatives at the caller's
    barycentrics, against exact central differences (Fraction, h = 1e-12: truncation ~1e-24)."""
    d = 3
    T = huge_ratio_triangle(rng, d, 30.0, 0.05)  # corner ratios 2.7e4 and 8e3: reparametrised
    bary = np.array([[0.5, 0.25, 0.25], [0.125, 0.75, 0.125], [0.25, 0.125, 0.625]])
    h = Fraction(1, 10**12)
    for method in ("bernstein", "decasteljau", "compensated"):
        ev = bezcore.evaluate_triangles(T, bary=bary, method=method, derivatives=2, dtype=np.float64)
        for k, (a, b, c) in enumerate(bary):
            a, b, c = Fraction(a), Fraction(b), Fraction(c)
            S = lambda dv, dw: exact_rational(T[0], d, a - dv - dw, b + dv, c + dw)
            S0 = S(0, 0)
            Sp, Sm = S(h, 0), S(-h, 0)
            Tp, Tm = S(0, h), S(0, -h)
            Spp, Spm, Smp, Smm = S(h, h), S(h, -h), S(-h, h), S(-h, -h)
            for comp in range(3):
                ref = {"du": (Sp[comp] - Sm[comp]) / (2 * h), "dv": (Tp[comp] - Tm[comp]) / (2 * h),
                       "duu": (Sp[comp] - 2 * S0[comp] + Sm[comp]) / h**2,
                       "dvv": (Tp[comp] - 2 * S0[comp] + Tm[comp]) / h**2,
                       "duv": (Spp[comp] - Spm[comp] - Smp[comp] + Smm[comp]) / (4 * h * h)}
                scale = max(float(abs(ref[n])) for n in ref) + 1.0
                for name, r in ref.items():
                    got = getattr(ev, name)[0, k, comp]
                    assert abs(got - float(r)) <= 1e-9 * scale, (method, k, name, got, float(r))


def test_standard_form_triangle_error_bound_is_met(rng):
    d = 3
    T = huge_ratio_triangle(rng, d, 1e6, 1e-4)
    ref = bezcore.evaluate_triangles(T, grid=5, method="compensated", dtype=np.float64).points
    exact = [exact_rational(T[0], d, *b) for b in grid_bary(5)]
    for k, e in enumerate(exact):
        assert np.abs(ref[0, k] - [float(x) for x in e]).max() <= 1e-13
    for method in ("horner", "vs", "decasteljau", "bernstein"):
        for precision in ("float32", "float64"):
            ev = bezcore.evaluate_triangles(T, grid=5, method=method, precision=precision, dtype=np.float64)
            assert np.abs(ev.points - ref).max() <= bound(T, d, 5, method, precision) + 1e-13


@pytest.mark.parametrize("method", NEW)
def test_triangle_methods_deterministic_across_threads_and_float32_out(method, rng):
    T = rng.uniform(-1, 1, (7, npts(4), 3))
    runs = [bezcore.evaluate_triangles(T, grid=11, method=method, threads=t, dtype=np.float32).points for t in (1, 3)]
    np.testing.assert_array_equal(runs[0], runs[1])
    assert runs[0].dtype == np.float32
    ref = bezcore.evaluate_triangles(T, grid=11, method="compensated", dtype=np.float64).points
    assert np.abs(runs[0] - ref).max() <= bound(T, 4, 11, method, "float64") + 2.0**-24 * np.abs(T).max()
