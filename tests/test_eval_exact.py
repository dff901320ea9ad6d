"""Evaluation against exact rational arithmetic (fractions.Fraction) on random patches."""
from fractions import Fraction

import numpy as np
import pytest

import bezcore
from exact import tensor_point, triangle_point

DERIVS = [("points", 0, 0), ("du", 1, 0), ("dv", 0, 1), ("duu", 2, 0), ("duv", 1, 1), ("dvv", 0, 2)]


def ulp_of(scale, dtype):
    return float(np.spacing(np.array(scale, dtype=dtype)))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
@pytest.mark.parametrize("m, n", [(1, 1), (3, 3), (2, 5), (7, 4), (12, 9)])
def test_tensor_grid_against_fractions(rng, dtype, m, n):
    ctrl = (rng.standard_normal((2, m + 1, n + 1, 3)) * 10).astype(dtype)
    N = 5
    ev = bezcore.evaluate(ctrl, grid=N, derivatives=2, dtype=dtype)
    scale = float(np.abs(ctrl).max())
    for p in range(2):
        P = ctrl[p].tolist()
        for i in range(N):
            for j in range(N):
                u, v = Fraction(i, N - 1), Fraction(j, N - 1)
                for name, du, dv in DERIVS:
                    exact = np.array([float(x) for x in tensor_point(P, u, v, du, dv)])
                    got = getattr(ev, name)[p, i, j].astype(np.float64)
                    # derivatives scale with the degree: compare against their own scale
                    dscale = scale * (max(m, 1) ** du) * (max(n, 1) ** dv) * 4 ** (du + dv)
                    err = np.abs(got - exact).max()
                    if dtype == np.float32:
                        # computed in float64 and rounded once: within one ulp of the scale
                        assert err <= ulp_of(dscale, np.float32), (name, err)
                    else:
                        assert err <= 8 * (m + n) * 2.0**-53 * dscale, (name, err / dscale)


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_tensor_uv_against_fractions(rng, dtype):
    m, n = 4, 3
    ctrl = rng.standard_normal((3, m + 1, n + 1, 3)).astype(dtype)
    uv = rng.random((7, 2))
    ev = bezcore.evaluate(ctrl, uv=uv, derivatives=1, dtype=dtype)
    scale = float(np.abs(ctrl).max())
    for p in range(3):
        for k in range(7):
            u, v = Fraction(uv[k, 0]), Fraction(uv[k, 1])
            exact = np.array([float(x) for x in tensor_point(ctrl[p].tolist(), u, v)])
            err = np.abs(ev.points[p, k] - exact).max()
            tol = ulp_of(scale, np.float32) if dtype == np.float32 else 32 * 2.0**-53 * scale
            assert err <= tol


def test_float64_relative_error_near_1e15(rng):
    ctrl = rng.standard_normal((20, 4, 4, 3))
    ev = bezcore.evaluate(ctrl, grid=7)
    worst = 0.0
    for p in range(20):
        for i in range(7):
            for j in range(7):
                ex = tensor_point(ctrl[p].tolist(), Fraction(i, 6), Fraction(j, 6))
                worst = max(worst, max(abs(float(Fraction(g) - e)) for g, e in zip(ev.points[p, i, j], ex)))
    assert worst / np.abs(ctrl).max() < 1.5e-15


@pytest.mark.parametrize("d", [1, 2, 3, 6])
def test_triangles_against_fractions(rng, d):
    K = (d + 1) * (d + 2) // 2
    ctrl = rng.standard_normal((2, K, 3))
    N = 5
    ev = bezcore.evaluate_triangles(ctrl, grid=N)
    assert ev.points.shape == (2, N * (N + 1) // 2, 3)
    k = 0
    for a in range(N):
        for b in range(N - a):
            u, v, w = Fraction(N - 1 - a - b, N - 1), Fraction(b, N - 1), Fraction(a, N - 1)
            for p in range(2):
                ex = np.array([float(x) for x in triangle_point(ctrl[p].tolist(), d, u, v, w)])
                assert np.abs(ev.points[p, k] - ex).max() <= 16 * d * 2.0**-53 * np.abs(ctrl).max()
            k += 1
    # corners reproduce the corner control points exactly
    assert np.array_equal(ev.points[:, 0], ctrl[:, 0])
    assert np.array_equal(ev.points[:, N - 1], ctrl[:, d])
    assert np.array_equal(ev.points[:, -1], ctrl[:, -1])


def test_triangle_derivatives_match_differences(rng):
    d = 4
    ctrl = rng.standard_normal((1, 15, 3))
    bary = np.array([[0.2, 0.5, 0.3]])
    h = 1e-6
    ev = bezcore.evaluate_triangles(ctrl, bary=bary, derivatives=2, dtype=np.float64)
    def at(v, w):
        return bezcore.evaluate_triangles(ctrl, bary=[[1 - v - w, v, w]], dtype=np.float64).points[0, 0]
    v, w = 0.5, 0.3
    ds = (at(v + h, w) - at(v - h, w)) / (2 * h)
    dt = (at(v, w + h) - at(v, w - h)) / (2 * h)
    assert np.allclose(ev.du[0, 0], ds, atol=1e-7) and np.allclose(ev.dv[0, 0], dt, atol=1e-7)
    dst = (at(v + h, w + h) - at(v + h, w - h) - at(v - h, w + h) + at(v - h, w - h)) / (4 * h * h)
    assert np.allclose(ev.duv[0, 0], dst, atol=1e-3)


def test_rational_against_fractions(rng):
    m, n = 2, 3
    xyz = rng.standard_normal((1, m + 1, n + 1, 3))
    w = rng.uniform(0.5, 2.0, (1, m + 1, n + 1, 1))
    ctrl = np.concatenate([xyz * w, w], axis=-1)
    ev = bezcore.evaluate(ctrl, grid=4, derivatives=1, dtype=np.float64)
    h = 1e-6
    for i in range(4):
        for j in range(4):
            u, v = Fraction(i, 3), Fraction(j, 3)
            H = tensor_point(ctrl[0].tolist(), u, v)
            ex = np.array([float(H[c] / H[3]) for c in range(3)])
            assert np.abs(ev.points[0, i, j] - ex).max() < 1e-14 * 4
            Hu = tensor_point(ctrl[0].tolist(), u, v, 1, 0)
            exu = np.array([float((Hu[c] * H[3] - H[c] * Hu[3]) / H[3] ** 2) for c in range(3)])
            assert np.abs(ev.du[0, i, j] - exu).max() < 1e-12
