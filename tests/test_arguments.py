"""Arguments that used to crash, wrap or be misread (an input-robustness probe of the API): each is
now a clear TypeError or ValueError naming the argument, or the right answer."""
import numpy as np
import pytest

import bezcore
from bezcore.arguments import MAX_THREADS
from bezcore.mesh import Mesh
from bezcore.rendering import raster_coverage


@pytest.fixture
def teapot(data_dir):
    return bezcore.load(data_dir / "teapot.bv")


def test_thread_counts_beyond_the_limit_are_refused(teapot, rng):
    # 10**6 threads segfaulted, 50,000 made OpenMP end the process
    P = rng.standard_normal((2, 4, 4, 3))
    cam = bezcore.Camera.frame(teapot, aspect=4 / 3)
    calls = [lambda n: bezcore.evaluate(P, grid=3, threads=n),
             lambda n: bezcore.tessellate(teapot, level=2, threads=n),
             lambda n: bezcore.tessellate(teapot, cam, 64, 48, threads=n),
             lambda n: bezcore.render(teapot, width=32, height=24, threads=n),
             lambda n: raster_coverage(np.zeros((1, 3, 2)), 8, 8, threads=n),
             bezcore.set_num_threads]
    for call in calls:
        for n in (MAX_THREADS + 1, 50000, 10**6, 2**31):
            with pytest.raises(ValueError, match=str(MAX_THREADS)):
                call(n)
    for n in (-1,):
        with pytest.raises(ValueError, match="threads"):
            bezcore.evaluate(P, grid=3, threads=n)
    # the C++ boundary checks too, whoever calls it
    with pytest.raises(ValueError, match="threads"):
        bezcore._core.set_num_threads(MAX_THREADS + 1)
    # what is allowed still works, and gives the same bits
    one = bezcore.evaluate(P, grid=3, threads=1).points
    assert np.array_equal(bezcore.evaluate(P, grid=3, threads=np.int64(3)).points, one)
    bezcore.set_num_threads(0)


@pytest.mark.parametrize("bad", [2.5, True, "2", None.__class__])
def test_non_integer_counts_are_refused(teapot, rng, bad):
    # grid=2.7 made a 2 x 2 grid, level=2.7 level 2, threads=2.5 two threads, True counted as 1
    P = rng.standard_normal((1, 3, 3, 3))
    with pytest.raises(TypeError, match="grid"):
        bezcore.evaluate(P, grid=bad)
    with pytest.raises(TypeError, match="level"):
        bezcore.tessellate(teapot, level=bad)
    with pytest.raises(TypeError, match="threads"):
        bezcore.evaluate(P, grid=3, threads=bad)
    with pytest.raises(TypeError, match="level"):
        bezcore.render(teapot, width=32, height=24, level=bad)
    for name in ("ssao_samples", "blur_radius"):
        with pytest.raises(TypeError, match=name):
            bezcore.render(teapot, width=32, height=24, **{name: bad})


@pytest.mark.parametrize("name", ["ssao_radius", "bias_constant", "bias_slope", "ssao_bias", "eye_separation"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -1.0])
def test_render_settings_must_be_finite(teapot, name, value):
    # ssao_radius=nan filled the AO buffer with NaN, bias_constant=nan changed the shadows
    with pytest.raises(ValueError, match=name):
        bezcore.render(teapot, width=32, height=24, **{name: value})


def test_weld_float64_and_meshes_without_normals(teapot):
    # the weld key was 12 bytes a vertex: float64 meshes failed with an IndexError
    m32 = bezcore.tessellate(teapot, level=3)
    m64 = bezcore.tessellate(teapot, level=3, dtype=np.float64)
    w32, w64 = m32.weld(), m64.weld()
    assert w64.vertices.dtype == np.float64 and len(w64.vertices) < len(m64.vertices)
    assert len(w64.vertices) == len(w32.vertices)  # the same vertices are shared
    # and nothing moved: the triangles kept are those with three distinct corners (the teapot's
    # collapsed sides make some with two equal ones, dropped)
    corners = m64.vertices[m64.triangles]
    distinct = ~(np.all(corners[:, 0] == corners[:, 1], 1) | np.all(corners[:, 1] == corners[:, 2], 1)
                 | np.all(corners[:, 0] == corners[:, 2], 1))
    assert 0 < np.sum(~distinct) and np.array_equal(w64.vertices[w64.triangles], corners[distinct])
    bare = Mesh(m32.vertices, None, m32.triangles, m32.patch_ids).weld()
    assert bare.normals is None and np.array_equal(bare.triangles, w32.triangles)


def test_indices_beyond_int32_are_refused_not_wrapped(teapot, tmp_path):
    # int64 indices + 2^32 were cast to the same int32 indices: the same image, a wrong file
    m = bezcore.tessellate(teapot, level=2)
    shifted = Mesh(m.vertices, m.normals, m.triangles.astype(np.int64) + 2**32, m.patch_ids, uv=m.uv)
    with pytest.raises(ValueError, match="int32"):
        bezcore.render(shifted, width=32, height=24)
    with pytest.raises(ValueError, match="int32"):
        shifted.save(tmp_path / "t.ply")
    with pytest.raises(ValueError, match="int32"):
        Mesh(m.vertices, m.normals, m.triangles, m.patch_ids.astype(np.int64) + 2**32).save(tmp_path / "p.ply")
    with pytest.raises(TypeError, match="integers"):
        Mesh(m.vertices, m.normals, m.triangles.astype(np.float64), m.patch_ids).save(tmp_path / "f.ply")


def test_complex_and_byte_order(rng):
    # complex input lost its imaginary part with only a warning; big-endian float32 came out float64
    P = rng.standard_normal((2, 4, 4, 3))
    with pytest.raises(TypeError, match="real"):
        bezcore.evaluate(P + 1j, grid=3)
    with pytest.raises(TypeError, match="real"):
        bezcore.evaluate(P, uv=[[0.5 + 1j, 0.5]])
    with pytest.raises(TypeError, match="real"):
        bezcore.Scene.from_patches(P + 1j)
    for dt in (">f4", ">f8"):
        big = P.astype(dt)
        e = bezcore.evaluate(big, grid=3)
        native = np.dtype(dt).newbyteorder("=")
        assert e.points.dtype == native
        assert np.array_equal(e.points, bezcore.evaluate(P.astype(native), grid=3).points)
    # an out= buffer in the other byte order is refused, and the message says that is why
    with pytest.raises(ValueError, match="native byte order; got shape .* float64, big-endian"):
        bezcore.evaluate(P, grid=3, out={"points": np.empty((2, 3, 3, 3), ">f8")})


def test_tessellate_takes_a_scene():
    with pytest.raises(TypeError, match="Scene"):
        bezcore.tessellate(np.zeros((1, 4, 4, 3)), level=3)


def test_mesh_save_names_and_camera_frame_arguments(teapot, tmp_path):
    # a .stl name raised RuntimeError (a traceback in the CLI), bytes paths a TypeError;
    # Camera.frame(fov=0) a ZeroDivisionError, margin=-1 put the camera on the other side silently
    m = bezcore.tessellate(teapot, level=2)
    with pytest.raises(ValueError, match=r"\.obj or \.ply"):
        m.save(tmp_path / "t.stl")
    m.save(bytes(tmp_path / "t.ply"))
    assert (tmp_path / "t.ply").stat().st_size > 0
    for kw, what in ((dict(fov=0), "fov"), (dict(fov=float("nan")), "fov"), (dict(margin=-1), "margin"),
                     (dict(margin=0), "margin"), (dict(margin=float("nan")), "margin")):
        with pytest.raises(ValueError, match=what):
            bezcore.Camera.frame(teapot, **kw)


def test_from_patches_shapes_and_degrees():
    # one tensor patch without its leading axis was reported as a bad triangular patch only;
    # degree 69 was taken and failed later, in tessellate or render
    with pytest.raises(ValueError, match=r"P\[None\]"):
        bezcore.Scene.from_patches(np.zeros((4, 4, 3)))
    with pytest.raises(ValueError, match="limit of 64"):
        bezcore.Scene.from_patches(np.zeros((1, 70, 2, 3)))
    with pytest.raises(ValueError, match="limit of 64"):
        bezcore.Scene.from_patches(np.zeros((1, 66 * 67 // 2, 3)))
    assert bezcore.Scene.from_patches(np.zeros((1, 65, 2, 3))).buckets[0].degree == (64, 1)


def test_from_patches_takes_rational_triangles():
    """(P, (d+1)(d+2)/2, 4) is a bucket of rational triangles (homogeneous, as rational tensor
    nets); it was refused, though the core evaluates and tessellates them. Its grid points
    against exact rational arithmetic of the homogeneous Bernstein sum, divided."""
    from fractions import Fraction
    from exact import triangle_point
    rng = np.random.default_rng(7)
    net = rng.standard_normal((2, 10, 4))
    net[..., 3] = rng.uniform(0.25, 4.0, (2, 10))  # weights of one sign
    bucket = bezcore.Scene.from_patches(net).buckets[0]
    assert (bucket.kind, bucket.degree, bucket.rational) == (bezcore.PatchKind.TRIANGLE, 3, True)
    got = bezcore.Scene.from_patches(net).evaluate(5, dtype=np.float64)[0].points  # (2, 15, 3)
    st = bezcore.mesh.triangle_grid_uv(5).astype(np.float64)  # quarters: exact
    for p in range(2):
        for (s, t), point in zip(st, got[p]):
            s, t = Fraction(s), Fraction(t)
            h = triangle_point(net[p].tolist(), 3, 1 - s - t, s, t)
            np.testing.assert_allclose(point, [float(c / h[3]) for c in h[:3]], rtol=1e-13, atol=1e-13)
    mixed = net.copy()
    mixed[1, 4, 3] = -0.5
    with pytest.raises(ValueError, match="array 0, patch 1: a rational triangle needs weights of one sign"):
        bezcore.Scene.from_patches(mixed)
    with pytest.raises(ValueError, match=r"\(P, \(d\+1\)\(d\+2\)/2, 3\|4\)"):
        bezcore.Scene.from_patches(np.zeros((1, 10, 5)))


def test_empty_rational_buckets_give_an_empty_mesh():
    """An empty rational bucket failed inside NumPy ("cannot reshape array of size 0") where an
    empty polynomial one gave no triangles (a review's case)."""
    cam = bezcore.Camera((0.5, -2, 2), (0.5, 0.5, 0))
    for shape in ((0, 6, 3), (0, 6, 4), (0, 3, 3, 3), (0, 3, 3, 4)):
        scene = bezcore.Scene.from_patches(np.zeros(shape))
        assert len(bezcore.tessellate(scene, cam, 64, 48).triangles) == 0, shape


def test_evaluation_flags_and_counts_are_what_they_say(rng):
    """derivatives=True or 1.0 passed `in (0, 1, 2)`: the CPU took True, pybind11 refused 1.0,
    the OpenCL build pasted "-DDERIVS=True" into the compiler; threads=-1 reached OpenCL."""
    P = rng.standard_normal((1, 4, 4, 3))
    from bezcore.backends import opencl

    backends = ["cpu"] + (["opencl"] if opencl.opencl_devices() else [])
    for backend in backends:
        for bad in (True, 1.0, np.float64(2.0), "1"):
            with pytest.raises(TypeError, match="derivatives must be an integer"):
                bezcore.evaluate(P, grid=3, derivatives=bad, backend=backend)
        with pytest.raises(ValueError, match="threads must be between 0"):
            bezcore.evaluate(P, grid=3, threads=-1, backend=backend)
        with pytest.raises(TypeError, match="normals must be True or False"):
            bezcore.evaluate(P, grid=3, normals="yes", backend=backend)
        assert bezcore.evaluate(P, grid=3, derivatives=np.int64(2), backend=backend).duv.shape == (1, 3, 3, 3)


def test_barycentric_rows_sum_to_one(rng):
    """Rows that sum to 1.1 (or 0) gave a point off the patch, a different one per method."""
    t = rng.standard_normal((1, 10, 3))
    for bad in ([[0.2, 0.3, 0.6]], [[0.0, 0.0, 0.0]], [[0.8, 1.2, 0.0]]):
        for method in ("bernstein", "horner", "decasteljau"):
            with pytest.raises(ValueError, match="bary row 0 .* sums to"):
                bezcore.evaluate_triangles(t, bary=bad, method=method)
    ok = np.array([[0.1, 0.2, 0.7]], np.float32)  # (1e-8 off in float32: within the tolerance)
    ref = bezcore.evaluate_triangles(t, bary=[[0.2, 0.7]]).points  # v, w with u = 1 - v - w
    got = bezcore.evaluate_triangles(t, bary=ok).points
    np.testing.assert_allclose(got, bezcore.evaluate_triangles(t, bary=ok.astype(np.float64)).points)
    assert np.isfinite(ref).all() and np.isfinite(got).all()
    outside = bezcore.evaluate_triangles(t, bary=[[1.5, -0.25, -0.25]]).points  # extrapolated, allowed
    assert np.isfinite(outside).all()
    with pytest.raises(TypeError, match="bary must be real"):  # was cast with a ComplexWarning
        bezcore.evaluate_triangles(t, bary=np.array([[0.2 + 1j, 0.3, 0.5]]))


@pytest.mark.parametrize("bad", [np.ones((1, 4, 4, 3), bool), np.full((1, 4, 4, 3), "1.5")])
def test_control_points_are_numbers(bad):
    with pytest.raises(TypeError, match="must be real numbers"):
        bezcore.evaluate(bad, grid=3)
    with pytest.raises(TypeError, match="must be real numbers"):
        bezcore.Scene.from_patches(bad)


def test_normal_patches_are_checked_against_the_patches():
    """normal_patches names the shape it wants and the control points' (the core said "does not
    match its degrees" for one patch too few, a (9, 9) array failed on a missing axis), and is
    refused without normals=True, where nothing reads it."""
    rng = np.random.default_rng(0)
    ctrl, tri = rng.uniform(-1, 1, (3, 4, 4, 3)), rng.uniform(-1, 1, (2, 10, 3))
    for bad in (np.ones((2, 3, 3, 3)), np.ones((9, 9)), np.ones((3, 3, 3, 2)), np.ones((3, 1, 3, 3))):
        with pytest.raises(ValueError, match=r"normal_patches must have shape \(P, k\+1, l\+1, 3\), one net of "
                                             r"3-D normals per patch, with P = 3 as the control points"):
            bezcore.evaluate(ctrl, grid=4, normals=True, normal_patches=bad)
    with pytest.raises(ValueError, match=r"\(P, \(k\+1\)\(k\+2\)/2, 3\).* got \(2, 5, 3\)"):
        bezcore.evaluate_triangles(tri, grid=3, normals=True, normal_patches=np.ones((2, 5, 3)))
    with pytest.raises(ValueError, match="which normals=True asks for"):
        bezcore.evaluate(ctrl, grid=4, normal_patches=np.ones((3, 3, 3, 3)))
    with pytest.raises(TypeError, match="normal_patches must be real"):
        bezcore.evaluate(ctrl, grid=4, normals=True, normal_patches=np.ones((3, 3, 3, 3), complex))
    # the shapes that are right still evaluate: per patch, for one patch, and for triangles
    n = rng.uniform(-1, 1, (3, 3, 3, 3))
    whole = bezcore.evaluate(ctrl, grid=4, normals=True, normal_patches=n).normals
    np.testing.assert_array_equal(bezcore.evaluate(ctrl[1], grid=4, normals=True, normal_patches=n[1]).normals,
                                  whole[1])
    assert bezcore.evaluate_triangles(tri, grid=3, normals=True, normal_patches=np.ones((2, 6, 3))).normals.shape == (2, 6, 3)


def test_zero_dimensional_arrays_are_their_scalars():
    """np.array(1.5) is a number as np.float64(1.5) is: the checks that came in for strings and
    bools refused it (Camera.frame's aspect, a light's intensity, render's switches)."""
    from bezcore.arguments import integer, real, switch

    assert real(np.array(1.5), "x") == 1.5 and integer(np.array(3), "n", 0, 9) == 3 and switch(np.array(True), "s")
    for bad, check in ((np.array([1.5]), lambda v: real(v, "x")), (np.array("1.5"), lambda v: real(v, "x")),
                       (np.array(1.5), lambda v: integer(v, "n", 0, 9)), (np.array(1), lambda v: switch(v, "s"))):
        with pytest.raises(TypeError):
            check(bad)
    scene = bezcore.load(bezcore.examples.path("teapot"))
    a = bezcore.Camera.frame(scene, aspect=np.array(1.5), margin=np.array(1.2))
    assert np.array_equal(a.eye, bezcore.Camera.frame(scene, aspect=1.5, margin=1.2).eye)
    assert bezcore.DirectionalLight((0, 0, -1), intensity=np.array(2.0)).intensity == 2.0
