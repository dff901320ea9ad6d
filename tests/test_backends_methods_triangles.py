"""The OpenCL backend's float32 methods on triangular patches (kernels/eval_methods.cl, TRI=1)
against the CPU core.

Both backends run the same functions of kernels/eval_methods.h and bezier_math.h in float32,
with the same parameter rounding (u, v, w and the normal rule's offsets 1/3 - v, 1/3 - w rounded
once from double), the same per-patch set-up (frame, Horner's corner power bases in double,
forward differencing's blossomed row curves and start tables in double) and operation order: the
results are expected to be the CPU's bit for bit (assert_array_equal). Independent references:
exact Fractions (corners, the ill-conditioned (v-1)(v-3/4)^7 triangle within the methods'
bounds). Skipped, never failed, where no OpenCL device is present.
"""
from fractions import Fraction

import numpy as np
import pytest

import bezcore
from bezcore import methods as _methods
from bezcore.backends import opencl as ocl
from opencl_compare import (  # noqa: F401 (pytestmark and the opencl fixture act by being here)
    assert_same, DERIVATIVE_METHODS, evaluate_both, FLOAT32_METHODS as METHODS, opencl, pytestmark, random_net)
from test_stability_triangles import grid_bary, ill_conditioned_triangle, max_error, npts


@pytest.fixture
def rng():
    return np.random.default_rng(20261214)


def random_triangles(rng, P, d, dim):
    return random_net(rng, (P, npts(d)), dim)


def both(T, opencl, method, **kw):
    return evaluate_both(bezcore.evaluate_triangles, T, opencl, method, "float32", **kw)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d,dim", [(3, 3), (5, 4), (1, 3), (8, 3)])
@pytest.mark.parametrize("sampling", ["grid", "bary"])
def test_points_match_cpu_bit_for_bit(method, d, dim, sampling, opencl, rng):
    T = random_triangles(rng, 6, d, dim)
    kw = dict(grid=11) if sampling == "grid" else dict(bary=rng.dirichlet([1, 1, 1], 47))
    for dtype in (np.float32, np.float64):
        a, b = both(T, opencl, method, dtype=dtype, **kw)
        assert_same(a, b)


@pytest.mark.parametrize("method", DERIVATIVE_METHODS)
@pytest.mark.parametrize("dim", [3, 4])
@pytest.mark.parametrize("derivatives,normals", [(1, False), (2, True), (0, True), (1, True)])
def test_derivatives_and_normals_match_cpu(method, dim, derivatives, normals, opencl, rng):
    T = random_triangles(rng, 4, 4, dim)
    for kw in (dict(grid=9), dict(bary=rng.dirichlet([1, 1, 1], 30))):
        a, b = both(T, opencl, method, derivatives=derivatives, normals=normals, dtype=np.float32, **kw)
        assert_same(a, b)


@pytest.mark.parametrize("method", DERIVATIVE_METHODS)
def test_degenerate_corner_limit_normal_matches_cpu(method, opencl, rng):
    """A collapsed edge (the row next to the u corner folded onto it, so S_v x S_w = 0 there):
    the limit normal from second derivatives, on both backends alike, never zero or NaN."""
    d = 3
    T = random_triangles(rng, 3, d, 3)
    T[:, 1] = T[:, 0]            # b_{d-1,1,0} = b_{d,0,0}
    T[:, d + 1] = T[:, 0]        # b_{d-1,0,1} = b_{d,0,0}
    a, b = both(T, opencl, method, grid=8, normals=True)
    assert_same(a, b)
    assert np.all(np.isfinite(b.normals))
    np.testing.assert_allclose(np.linalg.norm(b.normals, axis=-1), 1, atol=1e-5)


@pytest.mark.parametrize("d,dim", [(3, 3), (2, 4), (1, 3), (6, 3)])
@pytest.mark.parametrize("N", [1, 2, 3, 17, 300])
def test_forward_differencing_matches_cpu(d, dim, N, opencl, rng):
    """Forward differencing on triangles: grid row a is the blossomed degree-d curve (in double),
    stepped in float32 from both ends -- as on the CPU."""
    T = random_triangles(rng, 3, d, dim)
    for dtype in (np.float32, np.float64):
        a, b = both(T, opencl, "forward", grid=N, dtype=dtype)
        assert_same(a, b)


def test_many_patches_in_batches(opencl, rng):
    small = ocl.OpenCL(device=opencl.device, max_chunk_bytes=4096)
    T = random_triangles(rng, 40, 3, 3)
    a, b = both(T, small, "compensated", grid=6, normals=True)
    assert small.last_profile["batches"] > 1
    assert_same(a, b)


def test_corners_and_exact_reference(opencl, rng):
    """Every method reproduces the corner control points exactly, and stays within its a-priori
    bound of the exact (Fraction) value on a grid."""
    d = 4
    T = rng.uniform(-2, 2, (2, npts(d), 3)).astype(np.float32).astype(np.float64)
    for method in METHODS + ("forward",):
        ev = bezcore.evaluate_triangles(T, grid=5, method=method, precision="float32", dtype=np.float64,
                                        backend=opencl)
        np.testing.assert_array_equal(ev.points[:, [0, 4, -1]], T[:, [0, d, -1]])
        bound = _methods.error_bound(T, True, (d, d), 5, method, "float32", "float64")
        assert max_error(T, d, ev.points, grid_bary(5)) <= bound, method


def test_ill_conditioned_triangle_matches_cpu_and_bounds(opencl):
    """(v-1)(v-3/4)^7 lifted to a triangle: the same bits as the CPU, each method within its
    bound of the exact value, and compensated far more accurate than de Casteljau."""
    d, T = ill_conditioned_triangle()
    # b_jk = c_j: the value at (1 - v, v, 0) is f(v); v = 3/4 + 2^-k approaches the 7-fold root
    bary = [(1 - v, v, Fraction(0)) for v in (Fraction(3, 4) + Fraction(1, 2**k) for k in range(3, 14))]
    B = np.array([[float(x) for x in row] for row in bary])
    errs = {}
    for method in METHODS:
        a, b = both(T, opencl, method, bary=B, dtype=np.float64)
        assert_same(a, b)
        bound = _methods.error_bound(T, True, (d, d), 0, method, "float32", "float64")
        errs[method] = max_error(T, d, b.points, bary)
        assert errs[method] <= bound, method
    assert errs["compensated"] * 100 <= errs["decasteljau"]


def test_auto_with_tol_on_triangles_chooses_an_opencl_method(opencl, rng):
    T = rng.standard_normal((2, npts(3), 3))
    ref = bezcore.evaluate_triangles(T, grid=7, method="compensated", precision="float64")
    for tol in (1e-3, 1e-5):
        ev = bezcore.evaluate_triangles(T, grid=7, tol=tol, precision="float32", backend=opencl)
        assert (ev.method, ev.precision) in opencl.available_methods(True)
        assert ev.precision == "float32"
        assert np.max(np.abs(ev.points - ref.points)) <= tol


def test_limits_as_on_the_cpu(opencl, rng):
    T = rng.standard_normal((1, npts(3), 3))
    with pytest.raises(ValueError, match="points only"):
        bezcore.evaluate_triangles(T, grid=4, method="vs", precision="float32", normals=True, backend=opencl)
    with pytest.raises(ValueError, match="grids only"):
        bezcore.evaluate_triangles(T, bary=np.eye(3), method="forward", precision="float32", backend=opencl)
    big = rng.standard_normal((1, npts(34), 3))
    with pytest.raises(bezcore.EvaluationError, match="multinomials"):
        bezcore.evaluate_triangles(big, grid=3, method="horner", precision="float32", backend=opencl)
    with pytest.raises(ValueError, match="backend='cpu'"):
        bezcore.evaluate_triangles(T, grid=4, method="vs", precision="float64", backend=opencl)


def test_device_without_fp64_sets_up_in_float32(opencl, rng, monkeypatch):
    """A device without fp64 (simulated): the per-patch set-up in float32. Only Horner's corner
    power bases (converted in double on the CPU) move, within the conversion bound's order
    (gamma_{d+4} 5^d max|b| in float32, plus the parameters); forward differencing is refused."""
    from test_stability import U, gamma

    monkeypatch.setattr(ocl, "_has_fp64", lambda device: False)
    be = ocl.OpenCL(device=opencl.device)
    d = 4
    T = random_triangles(rng, 3, d, 3)
    for method in METHODS:
        kw = dict(normals=True) if method in DERIVATIVE_METHODS else {}
        a, b = both(T, be, method, grid=9, **kw)
        if method == "horner":
            u, mb = U["float32"], np.max(np.abs(T))
            assert np.max(np.abs(a.points - b.points)) <= gamma(d + 4, u) * 5.0**d * mb + 4 * d * u * mb
        else:
            assert_same(a, b)
    with pytest.raises(ValueError, match="fp64"):
        bezcore.evaluate_triangles(T, grid=9, method="forward", precision="float32", backend=be)
