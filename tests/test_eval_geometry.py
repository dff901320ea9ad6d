"""Geometry the evaluator must get right: the torus, degenerate normals, shared edges, rational
weights, and identical results across SIMD paths, threads and sampling modes."""
import os
import subprocess
import sys

import numpy as np
import pytest

import bezcore


def torus_distance(p, R=2.0, r=1.0):
    rho = np.hypot(p[..., 0], p[..., 1])
    return np.abs(np.hypot(rho - R, p[..., 2]) - r)


def exact_torus_patches():
    """The same construction as tor.bv with exact weights: a half circle (cubic, weights
    1, 1/3, 1/3, 1) swept by quarter circles (quadratic, weights 1, sqrt(2)/2, 1)."""
    profile = [(3.0, 0.0, 1.0), (3.0, 2.0, 1 / 3), (1.0, 2.0, 1 / 3), (1.0, 0.0, 1.0)]  # (rho, z, w)
    s = np.sqrt(0.5)
    patches = []
    for half in (1.0, -1.0):
        for q in range(4):
            c, sn = np.cos(q * np.pi / 2), np.sin(q * np.pi / 2)
            dirs = [((c, sn), 1.0), ((c - sn, sn + c), s), ((-sn, c), 1.0)]
            P = np.zeros((3, 4, 4))
            for a, ((dx, dy), wa) in enumerate(dirs):
                for k, (rho, z, wk) in enumerate(profile):
                    w = wa * wk
                    P[a, k] = [rho * dx * w, rho * dy * w, half * z * w, w]
            patches.append(P)
    return np.array(patches)


def test_torus_file_lies_on_torus(data_dir):
    s = bezcore.load(data_dir / "tor.bv")
    (ev,) = s.evaluate(grid=17, dtype=np.float64)
    # the file stores 5 significant digits (.66667, .70711): it is on the torus to that precision
    assert torus_distance(ev.points).max() < 3e-5


@pytest.mark.parametrize("dtype, tol", [(np.float32, 1e-6), (np.float64, 1e-13)])
def test_exact_torus(dtype, tol):
    ctrl = exact_torus_patches().astype(dtype)
    ev = bezcore.evaluate(ctrl, grid=33, normals=True, dtype=dtype)
    assert torus_distance(ev.points.astype(np.float64)).max() <= tol
    # normals are radial from the tube's core circle
    p = ev.points.astype(np.float64)
    rho = np.hypot(p[..., 0], p[..., 1])
    core = np.stack([2 * p[..., 0] / rho, 2 * p[..., 1] / rho, np.zeros_like(rho)], -1)
    radial = p - core
    radial /= np.linalg.norm(radial, axis=-1, keepdims=True)
    assert np.abs(np.abs(np.sum(radial * ev.normals, -1)) - 1).max() < (1e-5 if dtype == np.float32 else 1e-12)


def test_teapot_degenerate_normals(data_dir):
    s = bezcore.load(data_dir / "teapot.bv")
    for dtype in (np.float32, np.float64):
        (ev,) = s.evaluate(grid=9, normals=True, dtype=dtype)
        n = ev.normals
        assert np.isfinite(n).all()
        assert np.abs(np.linalg.norm(n, axis=-1) - 1).max() < 1e-6
        pts = s.buckets[0].points
        for p in range(28, 32):
            # find the collapsed boundary and compare its normals with the next row inwards
            if np.ptp(pts[p, 0], axis=0).max() == 0:
                edge, inner = n[p, 0], n[p, 1]
            elif np.ptp(pts[p, 3], axis=0).max() == 0:
                edge, inner = n[p, -1], n[p, -2]
            elif np.ptp(pts[p, :, 0], axis=0).max() == 0:
                edge, inner = n[p, :, 0], n[p, :, 1]
            else:
                edge, inner = n[p, :, -1], n[p, :, -2]
            assert np.sum(edge * inner, -1).min() > 0.9


def power_to_bernstein(c, n):
    """Bernstein coefficients of degree n of the polynomial sum c[k] t^k (exact zeros where the
    low powers are absent)."""
    from math import comb

    return np.array([sum(comb(i, k) / comb(n, k) * c[k] for k in range(min(i, len(c) - 1) + 1)) for i in range(n + 1)])


def both_legs_collapsed():
    """x = u^2, y = v^2, z = x + y + 5 x^2 (degree (4, 2)): S_u = S_v = 0 at the corner (0, 0),
    where the surface is smooth with the limit normal (-1, -1, 1) / sqrt(3) from every side."""
    bu, bu4 = power_to_bernstein([0, 0, 1], 4), power_to_bernstein([0, 0, 0, 0, 1], 4)
    bv = power_to_bernstein([0, 0, 1], 2)
    P = np.zeros((5, 3, 3))
    P[..., 0] = np.outer(bu, np.ones(3))
    P[..., 1] = np.outer(np.ones(5), bv)
    P[..., 2] = np.outer(bu + 5 * bu4, np.ones(3)) + np.outer(np.ones(5), bv)
    return P


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_a_corner_with_both_legs_collapsed_has_its_limit_normal(precision):
    """The first-order limit vanishes there too; the second-order one, (S_uu + S_uv) x (S_uv +
    S_vv) along the diagonal, is the surface's normal (before: the control net's, a dot
    product of -0.75 with it), on every backend."""
    from bezcore.backends import opencl as ocl

    P = both_legs_collapsed()
    true = np.array([-1.0, -1.0, 1.0]) / np.sqrt(3)
    uv = np.array([[0.0, 0.0], [1e-7, 1e-7], [0.5, 0.5]])
    backends = ["cpu"] + (["opencl"] if ocl.opencl_devices() else [])
    for backend in backends:
        ev = bezcore.evaluate(P, uv=uv, normals=True, derivatives=2, backend=backend, method="bernstein",
                              precision=precision)
        assert np.abs(ev.du[0]).max() == 0 and np.abs(ev.dv[0]).max() == 0  # both legs: zero
        assert ev.normals[0] @ true > 1 - 1e-6, (backend, ev.normals[0])
        assert ev.normals[1] @ true > 1 - 1e-6  # and beside it, regular, the same


def boundary_sequences(ctrl):
    """(edge name, control sequence) for the four boundaries of each tensor patch."""
    return {"u0": ctrl[0], "u1": ctrl[-1], "v0": ctrl[:, 0], "v1": ctrl[:, -1]}


def boundary_points(pts, edge):
    return {"u0": pts[0], "u1": pts[-1], "v0": pts[:, 0], "v1": pts[:, -1]}[edge]


@pytest.mark.parametrize("name", ["teapot.bv", "cubeg2.bv", "hex.bv"])
def test_shared_edges_bit_identical(data_dir, name):
    s = bezcore.load(data_dir / name)
    evs = s.evaluate(grid=11, dtype=np.float32)
    seen, matches = {}, 0
    for b, ev in zip(s.buckets, evs):
        c32 = b.points32
        for p in range(b.count):
            for edge, seq in boundary_sequences(c32[p]).items():
                fwd = seq.tobytes()
                rev = seq[::-1].tobytes()
                if len(set(map(tuple, seq))) == 1:
                    continue  # a collapsed edge
                pts = boundary_points(ev.points[p], edge)
                key = min(fwd, rev)
                flipped = key != fwd
                if key in seen:
                    other, oflipped = seen[key]
                    a = pts[::-1] if flipped else pts
                    o = other[::-1] if oflipped else other
                    assert a.tobytes() == o.tobytes(), f"edge of patch {p} differs from its neighbour"
                    matches += 1
                else:
                    seen[key] = (pts, flipped)
    # hex.bv: 8 of its 12 cube edges repeat their control points exactly (the others differ in
    # the file by a printed -0.000001)
    assert matches >= {"teapot.bv": 40, "cubeg2.bv": 100, "hex.bv": 8}[name]


def test_triangle_and_quad_edges_agree(rng):
    # a triangle whose edge w=0 is a quad's boundary row u=0, in reverse direction
    d = 3
    tri = rng.standard_normal((1, 10, 3))
    quad = rng.standard_normal((1, 4, 4, 3))
    quad[0, 0] = tri[0, :4][::-1]
    N = 9
    t = bezcore.evaluate_triangles(tri, grid=N).points[0, :N]
    q = bezcore.evaluate(quad, grid=N).points[0, 0]
    assert t.tobytes() == q[::-1].tobytes()


def test_same_results_on_every_simd_path_and_thread_count(data_dir, rng):
    s = bezcore.load(data_dir / "cubeg2.bv")
    rnd = rng.standard_normal((64, 4, 4, 3)).astype(np.float32)
    rat = np.concatenate([rng.standard_normal((8, 3, 5, 3)), rng.uniform(0.5, 2, (8, 3, 5, 1))], -1)

    def run(**kw):
        out = [e.arrays() for e in s.evaluate(grid=13, normals=True, derivatives=2, **kw)]
        out.append(bezcore.evaluate(rnd, grid=32, normals=True, **kw).arrays())
        out.append(bezcore.evaluate(rat, grid=10, normals=True, derivatives=2, **kw).arrays())
        return out

    supported = bezcore.info()["simd_supported"]
    reference = None
    try:
        for simd in supported:
            bezcore.set_simd(simd)
            for threads in (1, 2):
                got = run(threads=threads)
                if reference is None:
                    reference = got
                for g, r in zip(got, reference):
                    for k in r:
                        assert g[k].tobytes() == r[k].tobytes(), (simd, threads, k)
    finally:
        bezcore.set_simd("auto")
    assert "scalar" in supported


def test_bezcore_simd_environment_variable():
    code = "import bezcore; print(bezcore.info()['simd'])"
    env = dict(os.environ, BEZCORE_SIMD="scalar")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "scalar"


def test_grid_equals_uv_bit_for_bit(rng):
    for m, n, dim in [(3, 3, 3), (5, 2, 3), (2, 3, 4)]:
        ctrl = rng.standard_normal((4, m + 1, n + 1, dim))
        if dim == 4:
            ctrl[..., 3] = rng.uniform(0.5, 2, ctrl.shape[:-1])
        N = 6
        t = np.arange(N) / (N - 1)
        uv = np.stack(np.meshgrid(t, t, indexing="ij"), -1).reshape(-1, 2)
        g = bezcore.evaluate(ctrl, grid=N, derivatives=2, normals=True)
        p = bezcore.evaluate(ctrl, uv=uv, derivatives=2, normals=True)
        for k, a in g.arrays().items():
            # u = i/(N-1) as 1 - u is not always (N-1-i)/(N-1); compare where they agree exactly
            exact = np.isclose(1 - t, t[::-1], rtol=0, atol=0)
            sel = np.ix_(range(4), np.nonzero(exact)[0], np.nonzero(exact)[0])
            assert np.array_equal(a[sel], p.arrays()[k].reshape(a.shape)[sel]), k


def test_rational_weight_vanishing_is_an_error():
    # a quadratic curve with weights (1, -1, 1) has w(1/2) = 0, tensored with a line
    ctrl = np.zeros((1, 3, 2, 4))
    for a, w in enumerate((1.0, -1.0, 1.0)):
        for b in range(2):
            ctrl[0, a, b] = [a * w, b * w, 0, w]
    with pytest.raises(bezcore.EvaluationError, match="vanishes"):
        bezcore.evaluate(ctrl, grid=5)
    with pytest.raises(bezcore.EvaluationError):
        bezcore.evaluate(ctrl, uv=[[0.1, 0.1]])
    # mixed signs that do not vanish are fine: weights all negative
    ctrl[0, :, :, :] *= -1
    ctrl[0, 1, :, :] *= -1  # back to (-1, -1, -1) pattern: all negative
    assert np.isfinite(bezcore.evaluate(ctrl, grid=5).points).all()


def test_quarter_circle_on_unit_circle():
    s = np.sqrt(0.5)
    ctrl = np.array([[[[1, 0, 0, 1], [1, 0, 1, 1]], [[s, s, 0, s], [s, s, s, s]], [[0, 1, 0, 1], [0, 1, 1, 1]]]])
    for dtype, tol in ((np.float32, 2e-7), (np.float64, 4e-16)):
        p = bezcore.evaluate(ctrl.astype(dtype), grid=101).points.astype(np.float64)
        assert np.abs(np.hypot(p[..., 0], p[..., 1]) - 1).max() <= tol


def test_pn_normals_come_from_the_normal_patch():
    text = "10 1 1 1 1\n0 0 0  0 1 0  1 0 0  1 1 0\n1 0 0  1 0 0  1 0 0  1 0 0\n9 1 1\n0 0 0 1 0 0 0 1 0\n0 1 0 0 1 0 0 1 0\n"
    s = bezcore.loads(text)
    quad, tri = s.evaluate(grid=3, normals=True)
    assert np.allclose(quad.normals, [1, 0, 0]) and np.allclose(tri.normals, [0, 1, 0])


def test_out_buffers_reused_and_checked(rng):
    ctrl = rng.standard_normal((5, 4, 4, 3)).astype(np.float32)
    first = bezcore.evaluate(ctrl, grid=8, normals=True)
    again = bezcore.evaluate(ctrl * 2, grid=8, normals=True, out=first)
    assert again.points is first.points and np.allclose(again.points, 2 * bezcore.evaluate(ctrl, grid=8).points)
    with pytest.raises(ValueError):
        bezcore.evaluate(ctrl, grid=9, normals=True, out=first)
    ro = ctrl.copy()
    ro.flags.writeable = False
    assert np.array_equal(bezcore.evaluate(ro, grid=8).points, bezcore.evaluate(ctrl, grid=8).points)


def test_out_buffers_of_a_single_patch_are_reused(rng):
    """A single patch's results have no patch axis, and out= takes them back as they are (it
    asked for a (1, N, N, 3) shape before, so an Evaluation could not be reused)."""
    quad = rng.standard_normal((4, 4, 3))
    first = bezcore.evaluate(quad, grid=6, derivatives=1, normals=True)
    again = bezcore.evaluate(quad * 2, grid=6, derivatives=1, normals=True, out=first)
    assert again.points is first.points and again.du is first.du
    np.testing.assert_array_equal(again.points, bezcore.evaluate(quad * 2, grid=6).points)
    with pytest.raises(ValueError, match=r"shape \(7, 7, 3\)"):
        bezcore.evaluate(quad, grid=7, out=first)
    old_shape = {"points": np.empty((1, 6, 6, 3))}  # the shape the message once asked for: still taken
    got = bezcore.evaluate(quad, grid=6, out=old_shape)
    assert got.points.shape == (6, 6, 3) and np.shares_memory(got.points, old_shape["points"])
    np.testing.assert_array_equal(old_shape["points"][0], bezcore.evaluate(quad, grid=6).points)
    tri = rng.standard_normal((10, 3))
    t1 = bezcore.evaluate_triangles(tri, grid=5, normals=True)
    t2 = bezcore.evaluate_triangles(tri + 1, grid=5, normals=True, out=t1)
    assert t2.points is t1.points
    np.testing.assert_array_equal(t2.points, bezcore.evaluate_triangles(tri + 1, grid=5).points)


def test_out_buffers_that_overlap_are_refused(rng):
    ctrl = rng.standard_normal((2, 4, 4, 3))
    ev = bezcore.evaluate(ctrl, grid=4, normals=True)
    with pytest.raises(ValueError, match=r"out\['normals'\] overlaps out\['points'\]"):
        bezcore.evaluate(ctrl, grid=4, normals=True, out={"points": ev.points, "normals": ev.points})
    with pytest.raises(ValueError, match="overlaps the control points"):
        bezcore.evaluate(ctrl, grid=2, out={"points": ctrl[:, :2, :2]})  # would read what it wrote
    # the parameters and the normal patches too (the CPU read uv it had overwritten: 4e35 off)
    buf = np.empty((2, 8, 3))
    uv = buf.reshape(-1)[:16].reshape(8, 2)
    uv[:] = rng.uniform(size=(8, 2))
    with pytest.raises(ValueError, match=r"out\['points'\] overlaps the parameters \(uv\)"):
        bezcore.evaluate(ctrl, uv=uv, out={"points": buf})
    tri = rng.standard_normal((1, 10, 3))
    bary = np.empty((1, 6, 3))
    bary[0] = [[1, 0, 0], [0, 1, 0], [0, 0, 1], [0.5, 0.5, 0], [0, 0.5, 0.5], [0.5, 0, 0.5]]
    with pytest.raises(ValueError, match=r"overlaps the parameters \(bary\)"):
        bezcore.evaluate_triangles(tri, bary=bary[0], out={"points": bary})
    normals = np.empty((2, 3, 3, 3))
    with pytest.raises(ValueError, match=r"out\['normals'\] overlaps normal_patches"):
        bezcore.evaluate(ctrl, grid=3, normals=True, normal_patches=normals,
                         out={"points": np.empty((2, 3, 3, 3)), "normals": normals})


def test_arrays_through_pickle_work_as_the_originals(rng):
    # An array that came through pickle (multiprocessing sends arrays so) has its own float64
    # dtype object, equal to NumPy's but not the same one; the bindings compared the objects and
    # refused it ("control points must be float32 or float64").
    import pickle

    for dtype in (np.float64, np.float32):
        ctrl = rng.standard_normal((3, 4, 4, 3)).astype(dtype)
        normals = rng.standard_normal((3, 3, 3, 3)).astype(dtype)
        back, back_normals = pickle.loads(pickle.dumps((ctrl, normals)))
        assert back.dtype is not ctrl.dtype and back.dtype == ctrl.dtype
        want = bezcore.evaluate(ctrl, grid=5, normals=True, normal_patches=normals)
        got = bezcore.evaluate(back, grid=5, normals=True, normal_patches=back_normals)
        assert np.array_equal(got.points, want.points) and np.array_equal(got.normals, want.normals)
        tri = rng.standard_normal((2, 10, 3)).astype(dtype)
        assert np.array_equal(bezcore.evaluate_triangles(pickle.loads(pickle.dumps(tri)), grid=4).points,
                              bezcore.evaluate_triangles(tri, grid=4).points)
    scene, again = (bezcore.Scene.from_patches(a) for a in (ctrl, pickle.loads(pickle.dumps(ctrl))))
    cam = bezcore.Camera.frame(scene, aspect=4 / 3)
    assert np.array_equal(bezcore.tessellate(again, cam, 64, 48).triangles, bezcore.tessellate(scene, cam, 64, 48).triangles)
    assert np.array_equal(bezcore.render(again, width=32, height=24).rgb, bezcore.render(scene, width=32, height=24).rgb)


def test_bad_arguments(rng):
    ctrl = rng.standard_normal((2, 4, 4, 3))
    with pytest.raises(ValueError):
        bezcore.evaluate(ctrl)
    with pytest.raises(ValueError):
        bezcore.evaluate(ctrl, grid=4, uv=[[0, 0]])
    with pytest.raises(ValueError):
        bezcore.evaluate(ctrl, grid=4, derivatives=3)
    with pytest.raises(ValueError):
        bezcore.evaluate(rng.standard_normal((2, 4, 4, 5)), grid=4)
    with pytest.raises(bezcore.EvaluationError):
        bezcore.evaluate(rng.standard_normal((1, 70, 2, 3)), grid=4)
    single = bezcore.evaluate(ctrl[0], grid=4, normals=True)
    assert single.points.shape == (4, 4, 3) and single.normals.shape == (4, 4, 3)
    assert bezcore.evaluate(ctrl, grid=4).points.dtype == np.float64
    assert bezcore.evaluate(ctrl, grid=4, dtype=np.float32).points.dtype == np.float32


def test_zero_pn_normal_falls_back_to_the_surface_normal():
    # PN quad whose normal patch is zero: every sampling mode gives the surface normal (0, 0, 1)
    text = "10 1 1 1 1\n0 0 0  0 1 0  1 0 0  1 1 0\n" + "0 0 0  " * 4 + "\n"
    (b,) = bezcore.loads(text).buckets
    grid = bezcore.evaluate(b.points, grid=3, normals=True, normal_patches=b.normals).normals
    uv = bezcore.evaluate(b.points, uv=[[0.5, 0.5]], normals=True, normal_patches=b.normals).normals
    assert np.allclose(grid, [0, 0, -1]) or np.allclose(grid, [0, 0, 1])
    assert np.array_equal(uv[0, 0], grid[0, 1, 1])


def test_non_finite_control_points_are_refused():
    ctrl = np.zeros((2, 2, 2, 3))
    ctrl[1, 0, 1, 2] = np.nan
    with pytest.raises(bezcore.EvaluationError, match="patch 1 has a non-finite"):
        bezcore.evaluate(ctrl, grid=3)
    with pytest.raises(bezcore.EvaluationError):
        bezcore.evaluate_triangles(np.full((1, 3, 3), np.inf), grid=3)


def test_gil_is_released_during_evaluation(rng):
    import threading
    import time

    def count_for(seconds):
        n, end = 0, time.perf_counter() + seconds
        while time.perf_counter() < end:
            n += 1
        return n

    rate = count_for(0.05) / 0.05  # loop iterations per second with the GIL to ourselves
    ctrl = rng.standard_normal((4000, 4, 4, 3)).astype(np.float32)
    started, done = threading.Event(), threading.Event()

    def work():
        started.set()
        bezcore.evaluate(ctrl, grid=64, normals=True, threads=1)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    ticks, t0 = 0, time.perf_counter()
    while not done.is_set():
        time.perf_counter()
        ticks += 1
    duration = time.perf_counter() - t0
    worker.join()
    # with the GIL held for the whole call the loop could run for one switch interval (5 ms) at most
    assert duration > 0.1
    assert ticks > 0.1 * rate * duration, (ticks, rate, duration)
