"""The evaluation backends agree: every backend against the CPU core, on the shared BezierView
scenes and on random patches (polynomial, rational, triangular, PN), on grids and at parameters.

OpenCL cases are skipped, never failed, where no OpenCL device is present. On a device that
computes in float64 (PoCL does) the OpenCL results are expected to be the CPU's, bit for bit.
"""
import sys
from pathlib import Path

import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
SCENES = sorted(DATA.glob("*.bv"))
HAVE_OPENCL = bool(ocl.opencl_devices())
needs_opencl = pytest.mark.skipif(not HAVE_OPENCL, reason=f"no OpenCL device ({ocl.INSTALL_HINT})")

_backends = {}


def make_backend(name):
    """One backend object per name for the whole session (programs are built once)."""
    if name not in _backends:
        if name == "cpu":
            _backends[name] = "cpu"
        else:
            kind, _, option = name.partition("-")
            _backends[name] = ocl.OpenCL(strategy=option) if option != "fp32" else ocl.OpenCL(fp64=False)
    return _backends[name]


BACKENDS = ["cpu"] + [pytest.param(f"opencl-{s}", marks=needs_opencl) for s in ocl.STRATEGIES]


@pytest.fixture(params=BACKENDS)
def backend(request):
    return make_backend(request.param)


@pytest.fixture
def opencl():
    if not HAVE_OPENCL:
        pytest.skip(f"no OpenCL device ({ocl.INSTALL_HINT})")
    return make_backend("opencl-row")


@pytest.fixture
def rng():
    return np.random.default_rng(20240611)


# --------------------------------------------------------------------------------------------
# Comparison helpers

def ulps(dtype, scale):
    return np.spacing(np.dtype(dtype).type(max(scale, np.finfo(np.float32).tiny)))


def assert_matches(ref, got, dtype, point_scale, ulp_count=4, normal_tol=1e-5, deriv_ulp_count=None):
    """Within `ulp_count` ulps of the scale (points: the geometry's; derivatives: their own
    largest magnitude) in the output precision; unit normals within `normal_tol`. With
    `deriv_ulp_count` (a different algorithm, see `tolerance`), derivatives within that many
    ulps of the larger of their own magnitude and the geometry's scale."""
    ref_arrays, got_arrays = ref.arrays(), got.arrays()
    assert ref_arrays.keys() == got_arrays.keys()
    for name, a in ref_arrays.items():
        b = got_arrays[name]
        assert b.dtype == a.dtype and b.shape == a.shape, name
        assert np.all(np.isfinite(b)), name
        if name == "normals":
            tol = normal_tol
        elif deriv_ulp_count is not None and name != "points":
            tol = deriv_ulp_count * ulps(dtype, max(float(np.abs(a).max(initial=0.0)), point_scale))
        else:
            scale = point_scale if name == "points" else float(np.abs(a).max(initial=0.0))
            tol = ulp_count * ulps(dtype, scale)
        err = float(np.abs(a.astype(np.float64) - b).max(initial=0.0))
        assert err <= tol, f"{name}: max |CPU - backend| = {err:.3g} > {tol:.3g}"


def tolerance(backend):
    """Extra keywords of assert_matches for `backend`. The "local" strategy evaluates by de
    Casteljau, not the CPU's Bernstein sums, so it rounds differently: points within 16 ulps of
    the geometry's scale (de Casteljau's a priori bound is gamma_3n of the hull's scale, and
    rational points are divided by the weight; measured: at most 5 ulps); derivatives are
    k-th differences of de Casteljau levels times deg^k, whose rounding is a few ulps of the
    geometry's scale times up to deg^k (measured: at most 76 ulps for the degree-7 second
    derivatives here, 11 for first derivatives)."""
    if getattr(backend, "strategy", None) == "local":
        return dict(ulp_count=16, deriv_ulp_count=128)
    return {}


def geometry_scale(ctrl):
    pts = ctrl[..., :3] / ctrl[..., 3:] if ctrl.shape[-1] == 4 else ctrl
    return float(np.abs(pts).max())


def random_tensor(rng, P, m, n, rational=False):
    pts = rng.uniform(-2.0, 2.0, size=(P, m + 1, n + 1, 3))
    if not rational:
        return pts
    w = rng.uniform(0.5, 2.0, size=(P, m + 1, n + 1, 1))
    return np.concatenate([pts * w, w], axis=-1)


def random_triangles(rng, P, d, rational=False):
    pts = rng.uniform(-2.0, 2.0, size=(P, (d + 1) * (d + 2) // 2, 3))
    if not rational:
        return pts
    w = rng.uniform(0.5, 2.0, size=pts.shape[:2] + (1,))
    return np.concatenate([pts * w, w], axis=-1)


def random_uv(rng, K):
    corners = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [0.5, 0], [0, 0.5], [0.25, 1]])
    return np.concatenate([corners, rng.uniform(0, 1, size=(K, 2))])


def random_bary(rng, K):
    corners = np.array([[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0], [0, 0.5, 0.5], [0.5, 0, 0.5]])
    b = rng.uniform(0, 1, size=(K, 3))
    return np.concatenate([corners, b / b.sum(axis=1, keepdims=True)])


# --------------------------------------------------------------------------------------------
# The shared BezierView scenes

@pytest.mark.skipif(not SCENES, reason=f"no .bv files in {DATA}")
@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_scene_grid_matches_cpu(backend, path, dtype):
    scene = bezcore.load(path)
    if not scene.buckets:
        pytest.skip("no patches (polyhedra only)")
    lo, hi = scene.bounds()
    scale = float(max(np.abs(lo).max(), np.abs(hi).max()))
    ref = scene.evaluate(grid=9, normals=True, derivatives=2, dtype=dtype)
    got = scene.evaluate(grid=9, normals=True, derivatives=2, dtype=dtype, backend=backend)
    for r, g in zip(ref, got):
        assert_matches(r, g, dtype, scale, **tolerance(backend))


@pytest.mark.skipif(not SCENES, reason=f"no .bv files in {DATA}")
@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_scene_params_match_cpu(backend, path, rng):
    scene = bezcore.load(path)
    for b in scene.buckets:
        ctrl = b.control_points(np.float64)
        kw = dict(derivatives=2, normals=True, normal_patches=b.normals)
        if b.triangular:
            bary = random_bary(rng, 40)
            ref = bezcore.evaluate_triangles(ctrl, bary=bary, **kw)
            got = bezcore.evaluate_triangles(ctrl, bary=bary, backend=backend, **kw)
        else:
            uv = random_uv(rng, 40)
            ref = bezcore.evaluate(ctrl, uv=uv, **kw)
            got = bezcore.evaluate(ctrl, uv=uv, backend=backend, **kw)
        assert_matches(ref, got, np.float64, geometry_scale(ctrl), **tolerance(backend))


# --------------------------------------------------------------------------------------------
# Random patches

# (degu, degv, rational, derivatives, normals): every output combination with polynomial and
# rational patches, without building a program for each product of them
TENSOR_CASES = [(1, 1, False, 0, False), (2, 3, False, 1, False), (3, 3, False, 0, True), (3, 3, False, 2, True),
                (5, 2, False, 1, True), (7, 7, False, 2, True), (2, 2, True, 0, True), (3, 2, True, 2, True),
                (4, 4, True, 1, False)]
TRIANGLE_CASES = [(1, False, 0, False), (2, False, 1, True), (3, False, 2, True), (5, False, 0, True),
                  (2, True, 2, True), (3, True, 1, False)]


def case_id(case):
    return "-".join(str(int(v)) if isinstance(v, bool) else str(v) for v in case)


@pytest.mark.parametrize("m,n,rational,derivatives,normals", TENSOR_CASES, ids=[case_id(c) for c in TENSOR_CASES])
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_random_tensor_matches_cpu(backend, rng, m, n, rational, dtype, derivatives, normals):
    ctrl = random_tensor(rng, 7, m, n, rational)
    scale = geometry_scale(ctrl)
    for sampling in (dict(grid=1), dict(grid=2), dict(grid=7), dict(uv=random_uv(rng, 30))):
        kw = dict(derivatives=derivatives, normals=normals, dtype=dtype, **sampling)
        ref = bezcore.evaluate(ctrl, **kw)
        got = bezcore.evaluate(ctrl, backend=backend, **kw)
        assert_matches(ref, got, dtype, scale, **tolerance(backend))


@pytest.mark.parametrize("d,rational,derivatives,normals", TRIANGLE_CASES, ids=[case_id(c) for c in TRIANGLE_CASES])
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_random_triangles_match_cpu(backend, rng, d, rational, dtype, derivatives, normals):
    ctrl = random_triangles(rng, 6, d, rational)
    scale = geometry_scale(ctrl)
    for sampling in (dict(grid=1), dict(grid=2), dict(grid=8), dict(bary=random_bary(rng, 30))):
        kw = dict(derivatives=derivatives, normals=normals, dtype=dtype, **sampling)
        ref = bezcore.evaluate_triangles(ctrl, **kw)
        got = bezcore.evaluate_triangles(ctrl, backend=backend, **kw)
        assert_matches(ref, got, dtype, scale, **tolerance(backend))


@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_pn_normal_patches_match_cpu(backend, rng, dtype):
    """PN normals, including zero normals where the CPU falls back ((0,0,1) on tensor grids, the
    surface normal at parameters and on triangles)."""
    ctrl = random_tensor(rng, 4, 3, 3).astype(dtype)
    npatch = rng.uniform(-1, 1, size=(4, 3, 2, 3)).astype(dtype)
    npatch[1] = 0.0
    tri = random_triangles(rng, 3, 3).astype(dtype)
    tri_n = rng.uniform(-1, 1, size=(3, 6, 3)).astype(dtype)
    tri_n[2] = 0.0
    cases = [(bezcore.evaluate, ctrl, npatch, dict(grid=6)), (bezcore.evaluate, ctrl, npatch, dict(uv=random_uv(rng, 20))),
             (bezcore.evaluate_triangles, tri, tri_n, dict(grid=6)),
             (bezcore.evaluate_triangles, tri, tri_n, dict(bary=random_bary(rng, 20)))]
    for fn, c, nc, sampling in cases:
        ref = fn(c, normals=True, derivatives=1, normal_patches=nc, **sampling)
        got = fn(c, normals=True, derivatives=1, normal_patches=nc, backend=backend, **sampling)
        assert_matches(ref, got, dtype, geometry_scale(c), **tolerance(backend))


@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_degenerate_normals_match_cpu(backend, rng, dtype):
    """Collapsed edges take the limit normal; a patch collapsed to a point the fallback."""
    ctrl = random_tensor(rng, 3, 3, 3)
    ctrl[0, 0, :, :] = ctrl[0, 0, 0, :]  # edge u = 0 collapsed (a teapot-lid corner)
    ctrl[1, :, 3, :] = ctrl[1, 0, 3, :]  # edge v = 1 collapsed
    ctrl[2] = 1.5  # a point
    tri = random_triangles(rng, 2, 3)
    tri[0, [0, 1, 4]] = tri[0, 0]  # the two control points next to corner 0 coincide with it
    for normals_only in (True, False):
        kw = dict(normals=True, derivatives=0 if normals_only else 2, dtype=dtype)
        for sampling in (dict(grid=5), dict(uv=random_uv(rng, 10))):
            assert_matches(bezcore.evaluate(ctrl, **kw, **sampling),
                           bezcore.evaluate(ctrl, backend=backend, **kw, **sampling), dtype, 2.0, **tolerance(backend))
        assert_matches(bezcore.evaluate_triangles(tri, grid=5, **kw),
                       bezcore.evaluate_triangles(tri, grid=5, backend=backend, **kw), dtype, 2.0, **tolerance(backend))


def test_vanishing_weight_is_an_error(backend):
    ctrl = random_tensor(np.random.default_rng(3), 2, 2, 2, rational=True)
    ctrl[1, 1, 1, 3] = -5.0  # the weight changes sign inside the domain
    with pytest.raises(bezcore.EvaluationError, match="patch 1"):
        bezcore.evaluate(ctrl, grid=4, backend=backend)


# --------------------------------------------------------------------------------------------
# OpenCL specifics

@needs_opencl
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_fp64_device_is_bit_identical_to_cpu(opencl, rng, dtype):
    if not opencl.fp64:
        pytest.skip("the device computes in float32")
    ctrl = random_tensor(rng, 20, 3, 3)
    tri = random_triangles(rng, 20, 4, rational=True)
    for fn, c, sampling in [(bezcore.evaluate, ctrl, dict(grid=17)), (bezcore.evaluate, ctrl, dict(uv=random_uv(rng, 50))),
                            (bezcore.evaluate_triangles, tri, dict(grid=9))]:
        ref = fn(c, derivatives=2, normals=True, dtype=dtype, **sampling)
        got = fn(c, derivatives=2, normals=True, dtype=dtype, backend=opencl, **sampling)
        for name, a in ref.arrays().items():
            np.testing.assert_array_equal(a, got.arrays()[name], err_msg=name)


@needs_opencl
def test_strategies_agree(rng):
    ctrl = random_tensor(rng, 9, 3, 2, rational=True)
    tri = random_triangles(rng, 5, 3)
    runs = []
    for s in ocl.STRATEGIES:
        be = make_backend(f"opencl-{s}")
        runs.append([bezcore.evaluate(ctrl, grid=11, derivatives=2, normals=True, backend=be),
                     bezcore.evaluate(ctrl, uv=random_uv(np.random.default_rng(1), 40), normals=True, backend=be),
                     bezcore.evaluate_triangles(tri, grid=7, derivatives=1, normals=True, backend=be)])
    for a, b in zip(runs[0], runs[1]):
        for name, x in a.arrays().items():
            np.testing.assert_array_equal(x, b.arrays()[name], err_msg=name)


@needs_opencl
def test_local_strategy_samples_read_their_own_patch(rng):
    """The "local" strategy puts several samples in one work-group (7 bicubic samples of 9
    work-items each); with 3 samples per patch every work-group straddles patches, which is
    where the seed blog's kernel read the wrong patch. Distinct patches, each compared."""
    be = make_backend("opencl-local")
    ctrl = random_tensor(rng, 41, 3, 3) + np.arange(41)[:, None, None, None]
    uv = rng.uniform(0, 1, size=(3, 2))
    ref = bezcore.evaluate(ctrl, uv=uv, derivatives=1, normals=True)
    got = bezcore.evaluate(ctrl, uv=uv, derivatives=1, normals=True, backend=be)
    assert_matches(ref, got, np.float64, geometry_scale(ctrl), **tolerance(be))
    shape = be._local_shape(False, 3, 3, 16 * 3 * 8, 1)
    assert shape["LOCAL_T"] == 9 and shape["LOCAL_S"] > 1  # the seed's 9 work-items per (u, v)
    tri = random_triangles(rng, 23, 3) + np.arange(23)[:, None, None]
    ref = bezcore.evaluate_triangles(tri, grid=2, normals=True)
    got = bezcore.evaluate_triangles(tri, grid=2, normals=True, backend=be)
    assert_matches(ref, got, np.float64, geometry_scale(tri), **tolerance(be))


@needs_opencl
def test_local_strategy_shared_tensor_edges_are_bit_identical(rng):
    """Each de Casteljau step r*a + s*b is symmetric under reversal, and at s = 0 it returns a:
    two bicubic patches sharing an edge (one reversed and transposed) give the same bits on it."""
    be = make_backend("opencl-local")
    a = random_tensor(rng, 1, 3, 3)[0]
    b = random_tensor(rng, 1, 3, 3)[0]
    b[:, 0] = a[::-1, 3]  # b's edge v = 0 is a's edge v = 1, reversed
    got = bezcore.evaluate(np.stack([a, b]), grid=9, normals=True, backend=be)
    np.testing.assert_array_equal(got.points[0, ::-1, 8], got.points[1, :, 0])


@needs_opencl
@pytest.mark.parametrize("triangular", [False, True], ids=["tensor", "triangle"])
def test_a_device_without_float64_says_float32(rng, triangular):
    """Devices without fp64 (here OpenCL(fp64=False)) compute in float32, and evaluate says so
    (it said float64, 2e-7 off, and took tol=1e-13). The default call runs the fast kernels in
    float32 (strategies, PN normals): close to the CPU, not its bits; precision="float32"
    and tol= give the float32 method's bits, whose bound tol is held to; float64 is refused."""
    be = make_backend("opencl-fp32")
    assert not be.fp64
    ctrl = random_triangles(rng, 6, 5) if triangular else random_tensor(rng, 6, 5, 5)
    run = bezcore.evaluate_triangles if triangular else bezcore.evaluate
    kw = dict(grid=9, derivatives=2, normals=True, dtype=np.float32)
    got = run(ctrl, backend=be, **kw)
    assert (got.method, got.precision) == ("bernstein", "float32")
    assert_matches(run(ctrl, **kw), got, np.float32, geometry_scale(ctrl), ulp_count=64, normal_tol=1e-4)
    normal_nets = rng.uniform(-1, 1, (6, 6, 3) if triangular else (6, 3, 3, 3))  # PN normals, as before
    pn = run(ctrl, grid=9, normals=True, normal_patches=normal_nets, backend=be)
    np.testing.assert_allclose(pn.normals, run(ctrl, grid=9, normals=True, normal_patches=normal_nets).normals,
                               atol=1e-5)
    method = run(ctrl, method="bernstein", precision="float32", backend=be, **kw)
    ref = run(ctrl, method="bernstein", precision="float32", **kw)
    for name, value in ref.arrays().items():
        np.testing.assert_array_equal(getattr(method, name), value, err_msg=name)
    assert run(ctrl, grid=9, backend=be, tol=1e-3).precision == "float32"
    for bad in (dict(precision="float64"), dict(method="bernstein", precision="float64")):
        with pytest.raises(ValueError, match="does not compute in float64"):
            run(ctrl, grid=9, backend=be, **bad)
    with pytest.raises(ValueError, match="no method can guarantee tol=1e-13"):
        run(ctrl, grid=9, backend=be, tol=1e-13)


@needs_opencl
@pytest.mark.parametrize("triangular", [False, True], ids=["tensor", "triangle"])
@pytest.mark.parametrize("strategy", ocl.STRATEGIES)
def test_chunked_equals_unchunked(rng, triangular, strategy):
    whole = make_backend(f"opencl-{strategy}")
    # room for 3 patches per output buffer (one per output) and batch: 10 patches run in 4
    # batches, the last one short
    samples = 8 * 9 // 2 if triangular else 64
    chunked = ocl.OpenCL(strategy=strategy, max_chunk_bytes=3 * samples * 3 * 8)
    if triangular:
        ctrl = random_triangles(rng, 10, 3, rational=True)
        args = [dict(grid=8), dict(bary=random_bary(rng, 20))]
        fn = bezcore.evaluate_triangles
    else:
        ctrl = random_tensor(rng, 10, 3, 3, rational=True)
        args = [dict(grid=8), dict(uv=random_uv(rng, 20))]
        fn = bezcore.evaluate
    for sampling in args:
        a = fn(ctrl, derivatives=1, normals=True, dtype=np.float64, backend=whole, **sampling)
        b = fn(ctrl, derivatives=1, normals=True, dtype=np.float64, backend=chunked, **sampling)
        assert chunked.last_profile["batches"] > 1
        for name, x in a.arrays().items():
            np.testing.assert_array_equal(x, b.arrays()[name], err_msg=name)



def bits(a):
    return np.ascontiguousarray(a).view(np.uint8)


@needs_opencl
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_vector_strategy_bits_on_full_and_partial_blocks(rng, dtype):
    """The "vector" strategy evaluates 8 grid lines per work-item in vector registers: grids of
    8, 16 and 19 lines have only full blocks or full and partial ones. Collapsed edges make
    whole blocks of degenerate normals, which are redone lane by lane by the scalar path; rational
    nets go through the vector quotient rule. Every output is the CPU's, bit for bit (signed
    zeros included)."""
    be = make_backend("opencl-vector")
    if not be.fp64:
        pytest.skip("the device computes in float32")
    poly = random_tensor(rng, 4, 3, 3)
    poly[0, 0, :, :] = poly[0, 0, 0, :]  # edge u = 0 collapsed: limit normals
    poly[1, :, 3, :] = poly[1, 0, 3, :]  # edge v = 1 collapsed
    poly[2] = 1.5  # a point: the fallback normal
    for ctrl in (poly, random_tensor(rng, 3, 2, 5, rational=True)):
        for N in (8, 16, 19):
            for kw in (dict(normals=True), dict(derivatives=2, normals=True), dict(derivatives=1)):
                ref = bezcore.evaluate(ctrl, grid=N, dtype=dtype, **kw)
                got = bezcore.evaluate(ctrl, grid=N, dtype=dtype, backend=be, **kw)
                assert be.last_profile["kernel_name"] == "grid_lanes"
                for name, a in ref.arrays().items():
                    assert np.array_equal(bits(a), bits(got.arrays()[name])), (name, N, kw)


@needs_opencl
def test_outputs_are_written_in_place_on_host_memory_devices(rng):
    """On a device that shares host memory (PoCL) the kernels write into the caller's out=
    arrays themselves; forced into batches, or given an array that is not element-aligned, the
    same job is downloaded instead. Each gives the CPU's values, in the caller's arrays."""
    be = make_backend("opencl-vector")
    if not be._shares_host_memory():
        pytest.skip("the device has its own memory")
    if not be.fp64:
        pytest.skip("the device computes in float32: not the CPU's bits")
    ctrl = random_tensor(rng, 6, 3, 3, rational=True)
    ref = bezcore.evaluate(ctrl, grid=12, derivatives=1, normals=True)
    shape = ref.points.shape
    for backend, in_place in ((be, True), (ocl.OpenCL(strategy="vector", max_chunk_bytes=2 * 144 * 3 * 8), False)):
        out = {name: np.full(shape, np.nan) for name in ("points", "normals", "du", "dv")}
        got = bezcore.evaluate(ctrl, grid=12, derivatives=1, normals=True, backend=backend, out=out)
        assert backend.last_profile["in_place"] is in_place
        for name, a in out.items():
            assert got.arrays()[name] is a or np.shares_memory(got.arrays()[name], a)
            np.testing.assert_array_equal(a, ref.arrays()[name], err_msg=name)
    # an array that is not element-aligned (a view at an odd byte offset): downloaded, not in place
    raw = bytearray(ref.points.nbytes + 1)
    odd = np.frombuffer(raw, dtype=np.float64, count=ref.points.size, offset=1).reshape(shape)
    assert not odd.flags.aligned
    out = {"points": odd, "normals": np.empty(shape), "du": np.empty(shape), "dv": np.empty(shape)}
    bezcore.evaluate(ctrl, grid=12, derivatives=1, normals=True, backend=be, out=out)
    assert be.last_profile["in_place"] is False
    np.testing.assert_array_equal(odd, ref.points)

@needs_opencl
@pytest.mark.parametrize("strategy", ["row", "vector"])
def test_weight_vanishing_at_a_sample_is_reported(monkeypatch, strategy):
    """The kernel's own |w| <= wtiny check, behind the CPU's domain check (disabled here); in
    the "vector" kernel the lane is redone by the scalar path, which reports it."""
    be = make_backend(f"opencl-{strategy}")
    monkeypatch.setattr(ocl._core, "check_patches", lambda *a: None)
    ctrl = random_tensor(np.random.default_rng(5), 3, 1, 1, rational=True)
    ctrl[2, 0, 0, :] = 0.0  # weight 0 at the corner (0, 0)
    for grid in (3, 11):  # a partial block; a full one and a partial one
        with pytest.raises(bezcore.EvaluationError, match="patch 2"):
            bezcore.evaluate(ctrl, grid=grid, backend=be)


@needs_opencl
def test_programs_are_built_once(opencl, rng):
    ctrl = random_tensor(rng, 2, 2, 2)
    bezcore.evaluate(ctrl, grid=4, normals=True, backend=opencl)
    programs = dict(opencl._state.programs)
    bezcore.evaluate(ctrl + 1.0, grid=5, normals=True, backend=opencl)
    bezcore.evaluate(ctrl, grid=4, normals=True, backend=ocl.OpenCL(device=opencl.device, strategy=opencl.strategy))
    assert opencl._state.programs.keys() == programs.keys()
    assert all(opencl._state.programs[k] is programs[k] for k in programs)


@needs_opencl
def test_backend_names_and_defaults(monkeypatch):
    assert ocl.default_opencl() is ocl.default_opencl()
    assert bezcore.backends.resolve_backend("opencl") is ocl.default_opencl()
    assert ocl.OpenCL().strategy in ocl.STRATEGIES
    monkeypatch.setenv("PYOPENCL_CTX", "0")
    assert ocl.OpenCL().device in ocl.opencl_devices()
    with pytest.raises(ValueError):
        ocl.OpenCL(strategy="nonsense")


@needs_opencl
def test_broken_kernel_raises_with_build_log(tmp_path):
    source_dir = ocl._kernel_dir()
    (tmp_path / "bezier_math.h").write_text((source_dir / "bezier_math.h").read_text())
    broken = (source_dir / "evaluate.cl").read_text().replace("real grid_s(", "real grid_s(undeclared_type x, ", 1)
    (tmp_path / "evaluate.cl").write_text(broken)
    be = ocl.OpenCL(kernel_dir=tmp_path)
    with pytest.raises(bezcore.BackendError, match="undeclared_type") as info:
        bezcore.evaluate(random_tensor(np.random.default_rng(0), 1, 1, 1), grid=2, backend=be)
    assert "evaluate.cl" in str(info.value)


@needs_opencl
def test_vector_strategy_falls_back_to_row_where_it_does_not_build(tmp_path, rng):
    """A compiler that cannot build the "vector" kernel (here: an error planted in its part of
    evaluate.cl) gets the "row" kernels, with one warning, and the same results."""
    source_dir = ocl._kernel_dir()
    text = (source_dir / "evaluate.cl").read_text()
    marker = "__kernel void grid_lanes(KERNEL_ARGS) {"
    assert marker in text
    (tmp_path / "evaluate.cl").write_text(text.replace(marker, "#error no vector builtins here\n" + marker, 1))
    for name in ("bezier_math.h",):
        (tmp_path / name).write_text((source_dir / name).read_text())
    be = ocl.OpenCL(strategy="vector", kernel_dir=tmp_path)
    ctrl = random_tensor(rng, 3, 3, 3)
    with pytest.warns(RuntimeWarning, match="'vector' strategy does not build"):
        got = bezcore.evaluate(ctrl, grid=9, normals=True, backend=be)
    assert be.last_profile["kernel_name"] == "grid_row"
    ref = bezcore.evaluate(ctrl, grid=9, normals=True)
    for name, a in ref.arrays().items():
        np.testing.assert_array_equal(a, got.arrays()[name], err_msg=name)


@needs_opencl
def test_kernel_dir_with_whitespace(tmp_path, rng):
    """-I cannot carry such a path everywhere: the header is then inlined into the source."""
    where = tmp_path / "with space"
    where.mkdir()
    for name in ("evaluate.cl", "bezier_math.h"):
        (where / name).write_text((ocl._kernel_dir() / name).read_text())
    ctrl = random_tensor(rng, 3, 2, 3)
    got = bezcore.evaluate(ctrl, grid=5, normals=True, backend=ocl.OpenCL(kernel_dir=where))
    ref = bezcore.evaluate(ctrl, grid=5, normals=True)
    assert_matches(ref, got, np.float64, geometry_scale(ctrl))


def test_missing_pyopencl_names_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pyopencl", None)  # makes `import pyopencl` fail
    assert ocl.opencl_devices() == []
    with pytest.raises(bezcore.BackendError, match=r'pip install "bezcore\[opencl\]"'):
        ocl.OpenCL()


def test_no_platform_names_what_to_install(monkeypatch):
    cl = pytest.importorskip("pyopencl")
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)

    def no_platform():
        raise cl.RuntimeError("clGetPlatformIDs failed: PLATFORM_NOT_FOUND_KHR")

    monkeypatch.setattr(cl, "get_platforms", no_platform)
    assert ocl.opencl_devices() == []
    with pytest.raises(bezcore.BackendError, match=r'pip install "bezcore\[opencl\]"'):
        ocl.OpenCL()
    monkeypatch.setattr(cl, "get_platforms", lambda: [])
    with pytest.raises(bezcore.BackendError, match="pocl-binary-distribution"):
        ocl.OpenCL()


@needs_opencl
def test_high_degrees_within_the_limit_do_not_overflow_the_device_stack():
    """A degree-(64, 64) net per work-item in the "vector" kernel (800 KiB), or horner's blocks
    at degree 52, times 64 work-items, passed the 8 MiB stack PoCL runs a work-group on: the
    process died (SIGSEGV). The work-groups are smaller now where the nets are large. Run in a
    child process, so a crash fails this test instead of ending the run."""
    import subprocess
    import textwrap

    script = textwrap.dedent("""
        import numpy as np, bezcore
        rng = np.random.default_rng(0)
        for strategy in ("vector", "row"):
            be = bezcore.OpenCL(strategy=strategy)
            c = rng.standard_normal((2, 65, 65, 3))
            ev, ref = (bezcore.evaluate(c, grid=5, normals=True, backend=b) for b in (be, "cpu"))
            assert np.array_equal(ev.points, ref.points) and np.array_equal(ev.normals, ref.normals), strategy
        w = rng.uniform(0.5, 2, (1, 49, 49, 1))
        r = np.concatenate([rng.standard_normal((1, 49, 49, 3)) * w, w], -1)
        assert np.array_equal(bezcore.evaluate(r, grid=5, backend="opencl").points, bezcore.evaluate(r, grid=5).points)
        c = rng.standard_normal((2, 53, 53, 3))
        try:  # (the kernels run; horner's float32 power basis then overflows at this degree)
            bezcore.evaluate(c, grid=9, backend="opencl", method="horner", precision="float32")
        except bezcore.EvaluationError as e:
            assert "gave NaN" in str(e)
        print("done")
    """)
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0 and run.stdout.strip() == "done", (run.returncode, run.stderr[-2000:])


@needs_opencl
def test_a_smaller_thread_stack_gives_smaller_groups():
    """PoCL's threads take the soft ulimit -s; under 512 KiB the fixed 2 MiB budget crashed the
    vector kernel at degree 64 (one work-item of 800 KiB). The budget follows the stack limit
    (a quarter of it), and the row kernels, with one copy of the net, serve where the vector
    kernel's would not fit."""
    import subprocess
    import textwrap

    script = textwrap.dedent("""
        import numpy as np, bezcore
        rng = np.random.default_rng(1)
        for d in (20, 40, 64):
            c = rng.standard_normal((1, d + 1, d + 1, 3))
            ev, ref = (bezcore.evaluate(c, grid=5, normals=True, backend=b) for b in ("opencl", "cpu"))
            assert np.array_equal(ev.points, ref.points) and np.array_equal(ev.normals, ref.normals), d
        c = rng.standard_normal((1, 61, 61, 3))
        ev, ref = (bezcore.evaluate(c, grid=5, backend=b, method="decasteljau", precision="float32")
                   for b in ("opencl", "cpu"))
        assert np.allclose(ev.points, ref.points, rtol=0, atol=1e-4)
        print("done")
    """)
    # (the shell sets the soft limit, KiB, before Python starts: glibc reads it at start)
    run = subprocess.run(["bash", "-c", 'ulimit -S -s 512 && exec "$0" -c "$1"', sys.executable, script],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0 and run.stdout.strip() == "done", (run.returncode, run.stderr[-2000:])


@needs_opencl
def test_the_local_strategy_takes_degrees_whose_nets_are_large():
    """The private-array cap on work-groups (for PoCL's stack) must not apply to "local", whose
    net sits in local memory and whose group is its own: from degree 26 it was refused."""
    rng = np.random.default_rng(3)
    c = rng.standard_normal((1, 31, 28, 3))
    got = bezcore.evaluate(c, grid=5, backend=make_backend("opencl-local")).points
    np.testing.assert_allclose(got, bezcore.evaluate(c, grid=5).points, rtol=0, atol=1e-12)
