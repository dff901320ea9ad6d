"""The OpenCL backend on rational patches whose corner weights differ by more than 1024x: the
standard-form reparametrisation, as on the CPU.

The per-patch half (the new control points, from logarithms and exponentials that no two math
libraries round alike) comes from the C++ core itself (bezcore._core._standard_form); the
per-sample half (the parameter maps and the chain rule of the derivatives, only +, -, *, /) is
kernels/standard_form.h, shared by the core and the kernels and run in double on the device.
float64 Bernstein then takes the CPU's per-point path (eval_methods.cl in double) for the whole
call, as the CPU does. Expected: the CPU's bits (assert_array_equal), and the exact rational
value (Fraction) within float rounding where the unreparametrised weights overflow float32.
Skipped, never failed, where no OpenCL device is present.
"""
from fractions import Fraction
from math import sqrt

import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl
from opencl_compare import (  # noqa: F401 (pytestmark and the opencl fixture act by being here)
    assert_same, DERIVATIVE_METHODS, evaluate_both, FLOAT32_METHODS, opencl, pytestmark)
from test_stability import U, V, assert_strip_points_exact, rational_strip
from test_stability_triangles import exact_rational, huge_ratio_triangle, npts

CASES = [("float64", "bernstein")] + [("float32", m) for m in FLOAT32_METHODS]

@pytest.fixture
def rng():
    return np.random.default_rng(20261215)


def tensor_patches(rng, P, m, n):
    """Rational tensor patches; all but the first with weights scaled by 1e3^a 1e2^b (corner
    ratio 1e3^m 1e2^n: reparametrised), the first with weights in [0.5, 2] (left alone)."""
    C = rng.standard_normal((P, m + 1, n + 1, 4))
    w = rng.uniform(0.5, 2.0, (P, m + 1, n + 1))
    w[1:] *= (1e3 ** np.arange(m + 1)[:, None] * 1e2 ** np.arange(n + 1)[None, :])[None]
    C[..., :3] *= w[..., None]
    C[..., 3] = w
    return C


def triangles(rng, P, d):
    T = np.concatenate([huge_ratio_triangle(rng, d, 1e4, 1e-3) for _ in range(P - 1)], axis=0)
    plain = rng.standard_normal((1, npts(d), 4))
    plain[..., 3] = rng.uniform(0.5, 2.0, (1, npts(d)))
    plain[..., :3] *= plain[..., 3:]
    return np.concatenate([plain, T], axis=0)


def both(f, C, opencl, method, precision, **kw):
    return evaluate_both(f, C, opencl, method, precision, **kw)


def extras(method):
    if method in DERIVATIVE_METHODS:
        return [dict(), dict(derivatives=2), dict(derivatives=1, normals=True), dict(normals=True)]
    return [dict()]


def test_the_patches_are_reparametrised(rng):
    C = tensor_patches(rng, 3, 3, 2)
    _, f = bezcore._core._standard_form(C, False, 3, 2)
    assert list(f[:, 0]) == [0, 1, 1]
    T = triangles(rng, 3, 3)
    _, f = bezcore._core._standard_form(T, True, 3, 3)
    assert list(f[:, 0]) == [0, 1, 1]


@pytest.mark.parametrize("precision,method", CASES)
@pytest.mark.parametrize("sampling", ["grid", "uv"])
def test_tensor_patches_match_cpu(precision, method, sampling, opencl, rng):
    C = tensor_patches(rng, 3, 3, 2)
    kw = dict(grid=9) if sampling == "grid" else dict(uv=rng.random((29, 2)))
    for extra in extras(method):
        a, b = both(bezcore.evaluate, C, opencl, method, precision, dtype=np.float64, **kw, **extra)
        assert_same(a, b)


@pytest.mark.parametrize("precision,method", CASES)
@pytest.mark.parametrize("sampling", ["grid", "bary"])
def test_triangles_match_cpu(precision, method, sampling, opencl, rng):
    T = triangles(rng, 3, 3)
    kw = dict(grid=9) if sampling == "grid" else dict(bary=rng.dirichlet([1, 1, 1], 29))
    for extra in extras(method):
        a, b = both(bezcore.evaluate_triangles, T, opencl, method, precision, dtype=np.float64, **kw, **extra)
        assert_same(a, b)


def _fast_path(opencl, C, grid):
    """evaluate.cl on the nets as given: what the OpenCL backend did before on such patches."""
    outs = {n: np.empty((C.shape[0], grid, grid, 3)) for n in ("points", "du", "dv")}
    with opencl._state.lock:
        opencl._evaluate(np.asarray(C), False, (C.shape[1] - 1, C.shape[2] - 1), grid, None, 1, False, outs, None)
    return outs


def test_float64_bernstein_without_the_standard_form_differs(opencl, rng):
    """Why it matters. Corner ratios of a few thousand: evaluate.cl on the nets as given is
    accurate but not the CPU's result (hundreds of ulps apart at some points); ratios of 1e13:
    it even takes the small weights for vanishing ones (its threshold is relative to max |w|).
    With the standard form, the CPU's bits in both cases."""
    C = rng.standard_normal((3, 4, 3, 4))
    w = rng.uniform(0.5, 2.0, (3, 4, 3)) * (6.0 ** np.arange(4)[:, None] * 5.0 ** np.arange(3)[None, :])[None]
    C[..., :3] *= w[..., None]
    C[..., 3] = w
    assert np.all(bezcore._core._standard_form(C, False, 3, 2)[1][:, 0] == 1)
    a = bezcore.evaluate(C, grid=9, derivatives=1, dtype=np.float64, backend="cpu")
    old = _fast_path(opencl, C, 9)
    assert not np.array_equal(old["points"], a.points)
    np.testing.assert_allclose(old["points"], a.points, rtol=1e-12, atol=1e-12)
    assert_same(a, bezcore.evaluate(C, grid=9, derivatives=1, dtype=np.float64, backend=opencl))

    C = tensor_patches(rng, 3, 3, 2)
    with pytest.raises(bezcore.EvaluationError, match="vanishes"):
        _fast_path(opencl, C, 9)
    a = bezcore.evaluate(C, grid=9, derivatives=1, dtype=np.float64, backend="cpu")
    assert_same(a, bezcore.evaluate(C, grid=9, derivatives=1, dtype=np.float64, backend=opencl))


@pytest.mark.parametrize("precision,method", CASES)
def test_quarter_circle_with_weights_beyond_float32(precision, method, opencl):
    """Weights (1, c sqrt(2)/2, c^2), c = 1e20 (c^2 overflows float32): on OpenCL, as on the CPU,
    the quarter circle at the caller's parameters, against the exact rational value."""
    c = 1e20
    P = rational_strip([(1, 0), (1, 1), (0, 1)], [1.0, c * sqrt(2) / 2, c * c])
    s = np.array([0.0, 1e-30, 1e-21, 1e-20, 3e-20, 1e-15, 0.5, 1.0])
    uv = np.column_stack([s, np.full(len(s), V)])
    tol = 8 * U["float32"] if precision == "float32" else 64 * U["float64"]
    pts = bezcore.evaluate(P, uv=uv, method=method, precision=precision, dtype=np.float64, backend=opencl).points[0]
    assert_strip_points_exact(P, s, pts, tol, precision)


@pytest.mark.parametrize("method", FLOAT32_METHODS)
def test_triangle_with_weights_beyond_float32(method, opencl, rng):
    """Corner weights 1 : 1e40 : 1e-30: float32 on OpenCL meets float rounding of the exact value."""
    d = 2
    T = huge_ratio_triangle(rng, d, 1e20, 1e-15)
    vw = rng.integers(1, 1024, (20, 2)) / 1024.0
    vw = vw[vw.sum(axis=1) < 1][:8]
    bary = np.vstack([np.eye(3), np.column_stack([1 - vw[:, 0] - vw[:, 1], vw])])
    pts = bezcore.evaluate_triangles(T, bary=bary, method=method, precision="float32", dtype=np.float64,
                                     backend=opencl).points
    assert np.isfinite(pts).all()
    for k, row in enumerate(bary):
        ref = exact_rational(T[0], d, *(Fraction(float(x)) for x in row))
        for comp in range(3):
            assert abs(Fraction(float(pts[0, k, comp])) - ref[comp]) <= 1e3 * U["float32"], k


def test_forward_differencing_skips_the_standard_form_as_on_the_cpu(opencl, rng):
    """Corner ratios of a few thousand (forward differencing's uniform grid would not survive
    the reparametrisation, and the CPU evaluates the nets as given)."""
    C = rng.standard_normal((2, 3, 3, 4))
    w = rng.uniform(0.5, 2.0, (2, 3, 3)) * (40.0 ** np.arange(3)[:, None] * np.ones(3)[None, :])[None]
    C[..., :3] *= w[..., None]
    C[..., 3] = w
    assert np.all(bezcore._core._standard_form(C, False, 2, 2)[1][:, 0] == 1)
    a, b = both(bezcore.evaluate, C, opencl, "forward", "float32", grid=9, dtype=np.float64)
    assert_same(a, b)
    T = huge_ratio_triangle(rng, 2, 60.0, 1 / 60.0)
    assert bezcore._core._standard_form(T, True, 2, 2)[1][0, 0] == 1
    a, b = both(bezcore.evaluate_triangles, T, opencl, "forward", "float32", grid=9, dtype=np.float64)
    assert_same(a, b)


def test_limits(opencl, rng, monkeypatch):
    """normal_patches= on such patches, and devices without fp64 (simulated), name backend='cpu'."""
    C = tensor_patches(rng, 2, 3, 3)
    NP = rng.standard_normal((2, 3, 3, 3))
    with pytest.raises(ValueError, match="backend='cpu'"):
        bezcore.evaluate(C, grid=4, normals=True, normal_patches=NP, backend=opencl)
    monkeypatch.setattr(ocl, "_has_fp64", lambda device: False)
    be = ocl.OpenCL(device=opencl.device)
    for precision, method in CASES:
        with pytest.raises(ValueError, match="backend='cpu'"):
            bezcore.evaluate(C, grid=4, method=method, precision=precision, backend=be)
    # patches that need no standard form still run there
    bezcore.evaluate(C[:1], grid=4, method="vs", precision="float32", backend=be)
