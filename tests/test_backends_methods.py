"""The OpenCL backend's float32 methods (kernels/eval_methods.cl) against the CPU core.

Both backends run the same functions of kernels/eval_methods.h and bezier_math.h in float32,
with the same parameter rounding and operation order, separately rounded operations (no
contraction, no fast-math) and correctly rounded float32 division and square root: the results
are expected to be the CPU's bit for bit, and are compared with assert_array_equal. Skipped,
never failed, where no OpenCL device is present.
"""
from fractions import Fraction

import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl
from opencl_compare import (  # noqa: F401 (pytestmark and the opencl fixture act by being here)
    assert_same, DERIVATIVE_METHODS, evaluate_both, FLOAT32_METHODS as METHODS, opencl, pytestmark, random_net)
from test_stability import CASES, U, V, case, errors, gamma, lift


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def random_patches(rng, P, m, n, dim):
    return random_net(rng, (P, m + 1, n + 1), dim)


def both(C, opencl, method, **kw):
    """(cpu, opencl) Evaluations of the same float32 method."""
    return evaluate_both(bezcore.evaluate, C, opencl, method, "float32", **kw)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("degrees,dim", [((3, 3), 3), ((2, 5), 3), ((6, 4), 4), ((1, 1), 3)])
@pytest.mark.parametrize("sampling", ["grid", "uv"])
@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_points_match_cpu_bit_for_bit(method, degrees, dim, sampling, dtype, opencl, rng):
    C = random_patches(rng, 7, *degrees, dim)
    kw = dict(grid=11) if sampling == "grid" else dict(uv=rng.random((53, 2)))
    a, b = both(C, opencl, method, dtype=dtype, **kw)
    assert_same(a, b)


@pytest.mark.parametrize("method", DERIVATIVE_METHODS)
@pytest.mark.parametrize("dim", [3, 4])
@pytest.mark.parametrize("sampling", ["grid", "uv"])
@pytest.mark.parametrize("derivatives,normals", [(1, False), (2, True), (0, True), (1, True)])
def test_derivatives_and_normals_match_cpu(method, dim, sampling, derivatives, normals, opencl, rng):
    C = random_patches(rng, 5, 3, 4, dim)
    kw = dict(grid=9) if sampling == "grid" else dict(uv=rng.random((40, 2)))
    a, b = both(C, opencl, method, derivatives=derivatives, normals=normals, dtype=np.float32, **kw)
    assert_same(a, b)


@pytest.mark.parametrize("method", DERIVATIVE_METHODS)
def test_degenerate_corner_limit_normal_matches_cpu(method, opencl, rng):
    """A collapsed edge (u = 0 row all one point, as the teapot lid): the limit normal from
    second derivatives, on both backends alike, never zero or NaN."""
    C = random_patches(rng, 3, 3, 3, 3)
    C[:, 0, :, :] = C[:, 0, :1, :]
    a, b = both(C, opencl, method, grid=8, normals=True)
    assert_same(a, b)
    assert np.all(np.isfinite(b.normals))
    np.testing.assert_allclose(np.linalg.norm(b.normals, axis=-1), 1, atol=1e-5)


@pytest.mark.parametrize("degrees,dim", [((3, 3), 3), ((2, 5), 3), ((6, 4), 4), ((1, 1), 3)])
@pytest.mark.parametrize("N", [1, 2, 3, 17, 400])
def test_forward_differencing_matches_cpu(degrees, dim, N, opencl, rng):
    """Forward differencing: start tables in double (bz_fd_start), steps in float32, from both
    ends; the columns in u, then the rows in v from those float32 values -- as on the CPU."""
    C = random_patches(rng, 3, *degrees, dim)
    for dtype in (np.float32, np.float64):
        a, b = both(C, opencl, "forward", grid=N, dtype=dtype)
        assert_same(a, b)


def test_forward_differencing_long_runs_match_cpu(opencl, rng):
    """Long float32 runs (2000 steps per direction, where the drift shows): still the CPU's bits."""
    C = random_patches(rng, 1, 5, 2, 3)
    a, b = both(C, opencl, "forward", grid=2001, dtype=np.float32)
    assert_same(a, b)


def test_many_patches_in_batches(opencl, rng):
    """Chunking over patches (a small max_chunk_bytes) changes nothing."""
    small = ocl.OpenCL(device=opencl.device, max_chunk_bytes=4096)
    C = random_patches(rng, 40, 3, 3, 3)
    a, b = both(C, small, "compensated", grid=6, normals=True)
    assert small.last_profile["batches"] > 1
    assert_same(a, b)


@pytest.mark.parametrize("name", sorted(CASES))
@pytest.mark.parametrize("method", METHODS)
def test_stability_polynomials_match_cpu(name, method, opencl):
    """The stability suite's ill-conditioned polynomials (lifted to patches): the same bits."""
    b, s, p, cond, ref = case(name, "float32")
    uv = np.column_stack([s, np.full(len(s), V)])
    a, o = both(lift(b, np.float32), opencl, method, uv=uv, dtype=np.float64)
    assert_same(a, o)
    if method == "decasteljau":
        assert np.all(errors(o.points[0], ref) <= gamma(3 * len(b), U["float32"]) * cond)
    if method == "compensated":
        u = U["float32"]
        assert np.all(errors(o.points[0], ref) <= u * np.abs(p) + 2 * gamma(3 * len(b), u) ** 2 * cond)


def test_compensated_kernel_compensates(opencl):
    """float32 compensated de Casteljau on OpenCL beats float32 de Casteljau by orders of
    magnitude on the Wilkinson-like product (relative condition up to ~1e9), against exact
    Fractions: the error-free transforms were not contracted or optimised away."""
    b, s, p, cond, ref = case("wilkinson20", "float32")
    uv = np.column_stack([s, np.full(len(s), V)])
    P = lift(b, np.float32)
    run = lambda m: bezcore.evaluate(P, uv=uv, method=m, precision="float32", dtype=np.float64,
                                     backend=opencl).points[0]
    rel_dc = errors(run("decasteljau"), ref) / np.abs(p)
    rel_comp = errors(run("compensated"), ref) / np.abs(p)
    assert np.max(rel_dc) > 1e-2          # plain float32 loses every digit somewhere
    assert np.max(rel_comp) <= 1e-5
    assert np.max(rel_dc) >= 1e4 * np.max(rel_comp)
    assert np.median(rel_dc) >= 1e3 * np.median(rel_comp)
    # and exactly: a point where float32 de Casteljau is off by > 1 % is right to ~1e-6
    worst = int(np.argmax(rel_dc))
    exact_value = ref[worst][0]
    got = Fraction(float(run("compensated")[worst, 0]))  # D[0] = 1: the x component is p(s)
    assert abs(got - exact_value) <= Fraction(1, 10**5) * abs(exact_value)


def test_endpoints_reproduce_corners(opencl, rng):
    C = random_patches(rng, 4, 4, 3, 3).astype(np.float32)
    for method in METHODS + ("forward",):
        ev = bezcore.evaluate(C, grid=5, method=method, precision="float32", backend=opencl)
        np.testing.assert_array_equal(ev.points[:, [0, 0, -1, -1], [0, -1, 0, -1]], C[:, [0, 0, -1, -1], [0, -1, 0, -1], :3])


def test_programs_built_once_and_kept(opencl, rng):
    C = random_patches(rng, 2, 3, 3, 3)
    bezcore.evaluate(C, grid=4, method="vs", precision="float32", backend=opencl)
    programs = dict(opencl._state.programs)
    bezcore.evaluate(C, grid=6, method="vs", precision="float32", backend=opencl)
    bezcore.evaluate(C, uv=rng.random((5, 2)), method="vs", precision="float32", backend=opencl)
    assert opencl._state.programs.keys() == programs.keys()
    assert all(opencl._state.programs[k] is v for k, v in programs.items())


def test_unsupported_requests_name_the_cpu_backend(opencl, rng):
    C = random_patches(rng, 2, 3, 3, 3)
    with pytest.raises(ValueError, match="backend='cpu'"):
        bezcore.evaluate(C, grid=4, method="decasteljau", precision="float64", backend=opencl)
    with pytest.raises(ValueError, match="grids only"):
        bezcore.evaluate(C, uv=rng.random((3, 2)), method="forward", precision="float32", backend=opencl)
    with pytest.raises(ValueError, match="points only"):
        bezcore.evaluate(C, grid=4, method="forward", precision="float32", derivatives=1, backend=opencl)
    T = rng.standard_normal((2, 10, 3))
    with pytest.raises(ValueError, match="backend='cpu'"):
        bezcore.evaluate_triangles(T, grid=4, method="decasteljau", precision="float64", backend=opencl)
    with pytest.raises(ValueError, match="points only"):
        bezcore.evaluate(C, grid=4, method="horner", precision="float32", normals=True, backend=opencl)
    # triangles and the standard form run on OpenCL now: tests/test_backends_methods_triangles.py,
    # tests/test_backends_standard_form.py


def test_auto_with_tol_chooses_among_the_opencl_methods(opencl, rng):
    """auto + tol on OpenCL picks a (method, precision) the backend has, meeting tol."""
    C = random_patches(rng, 3, 3, 3, 3)
    ref = bezcore.evaluate(C, grid=9, method="compensated", precision="float64")
    for tol in (1e-3, 1e-5):
        ev = bezcore.evaluate(C, grid=9, tol=tol, precision="float32", backend=opencl)
        assert (ev.method, ev.precision) in opencl.available_methods(False)
        assert np.max(np.abs(ev.points - ref.points)) <= tol
    T = rng.standard_normal((2, 10, 3))
    ev = bezcore.evaluate_triangles(T, grid=5, tol=1e-6, backend=opencl)
    assert (ev.method, ev.precision) == ("bernstein", "float64")
    ev = bezcore.evaluate_triangles(T, grid=5, tol=1e-3, precision="float32", backend=opencl)
    assert ev.precision == "float32" and (ev.method, ev.precision) in opencl.available_methods(True)


def test_device_without_fp64_sets_up_in_float32(opencl, rng, monkeypatch):
    """A device without fp64 (simulated): the per-patch set-up runs in float32. The normal
    rule's frame still rounds to the CPU's values here, so only Horner (its power-basis
    conversion, done in double on the CPU) moves, within the conversion bound's order
    (gamma_{n+4} 3^n max|b| in float32); forward differencing is refused."""
    monkeypatch.setattr(ocl, "_has_fp64", lambda device: False)
    be = ocl.OpenCL(device=opencl.device)
    C = random_patches(rng, 4, 3, 4, 3)
    for method in METHODS:
        kw = dict(normals=True) if method in DERIVATIVE_METHODS else {}
        a, b = both(C, be, method, grid=9, **kw)
        if method == "horner":
            n = 3 + 4
            bound = gamma(n + 4, U["float32"]) * 3.0**n * np.max(np.abs(C)) + 4 * U["float32"] * np.max(np.abs(C))
            assert np.max(np.abs(a.points - b.points)) <= bound
        else:
            assert_same(a, b)
    with pytest.raises(ValueError, match="fp64"):
        bezcore.evaluate(C, grid=9, method="forward", precision="float32", backend=be)
