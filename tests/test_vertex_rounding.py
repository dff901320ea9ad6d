"""The stored vertices of an adaptive mesh: their rounding is measured and reported, and warned
of where it reaches a share of the tolerance (the bounds certify the vertices as evaluated, in
float64). Far from the origin a patch's float32 vertices move by more than a fine tolerance:
the measured error then exceeds the tolerance, by no more than the reported rounding; in
float64 (dtype=) the same mesh keeps the tolerance, and cast to float32 it is the float32 one."""
import warnings

import numpy as np
import pytest

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error, world_error
from bezcore.vertex_rounding import VERTEX_ROUNDING, WARN_SHARE

W, H = 640, 480


def one_patch(data_dir, offset):
    """The teapot's first patch moved by `offset` (scene units along each axis)."""
    net = bezcore.load(data_dir / "teapot.bv").buckets[0].points[:1]
    return bezcore.Scene.from_patches(net + offset)


def test_far_from_the_origin_the_rounding_is_reported_and_warned_of(data_dir):
    far, near = one_patch(data_dir, 1e5), one_patch(data_dir, 0.0)
    tol = 2e-3
    with pytest.warns(bezcore.PrecisionWarning, match="float32"):
        m = bezcore.tessellate(far, tolerance=tol)
    assert m.stats["capped"] + m.stats["near_clamped"] + m.stats["unbounded"] + m.stats["strips_uncertified"] == 0
    rounding = m.stats["vertex_rounding"]
    assert rounding == pytest.approx(VERTEX_ROUNDING * np.abs(m.vertices).max(), rel=1e-6) and rounding > tol
    err = max(world_error(far, m, samples=17).values())
    assert tol < err <= tol + rounding  # over the tolerance, within the rounding reported
    with warnings.catch_warnings():
        warnings.simplefilter("error", bezcore.PrecisionWarning)
        m0 = bezcore.tessellate(near, tolerance=tol)
    assert m0.stats["vertex_rounding"] < WARN_SHARE * tol and m0.stats["vertex_rounding_px"] is None
    assert max(world_error(near, m0, samples=17).values()) <= tol


def test_on_screen_the_rounding_is_in_pixels(data_dir):
    far = one_patch(data_dir, 1e5)
    cam = bezcore.Camera.frame(view_bounds(far), azimuth=30, elevation=40, aspect=W / H)
    with pytest.warns(bezcore.PrecisionWarning, match="px"):
        m = bezcore.tessellate(far, cam, W, H)
    px = m.stats["vertex_rounding_px"]
    assert px >= WARN_SHARE * 0.5
    assert max(screen_error(far, m, cam, W, H, samples=17).values()) <= 0.5 + px
    # render makes the same mesh and neither warns nor measures on screen: its image is
    # rasterized in float32 anyway
    with warnings.catch_warnings():
        warnings.simplefilter("error", bezcore.PrecisionWarning)
        f = bezcore.render(far, W, H, camera=cam, shadows=False, ssao=False)
    t = f.stats["tessellation"]
    assert t["vertex_rounding_px"] is None and t["vertex_rounding"] == m.stats["vertex_rounding"]


def test_the_shared_scenes_are_far_below_the_warning(data_dir):
    for name in ("teapot", "tor", "tri1"):
        scene = bezcore.load(data_dir / f"{name}.bv")
        lo, hi = view_bounds(scene)
        mid = bezcore.Camera.frame((lo, hi), aspect=W / H)
        for scale in (1.0, 0.25):
            cam = bezcore.Camera(mid.target + scale * (mid.eye - mid.target), mid.target, fov=mid.fov)
            with warnings.catch_warnings():
                warnings.simplefilter("error", bezcore.PrecisionWarning)
                m = bezcore.tessellate(scene, cam, W, H)
            assert 0 < m.stats["vertex_rounding_px"] < 0.1 * WARN_SHARE * 0.5, (name, scale)


def test_float64_vertices_keep_the_tolerance_far_from_the_origin(data_dir):
    far = one_patch(data_dir, 1e5)
    cam = bezcore.Camera.frame(view_bounds(far), azimuth=30, elevation=40, aspect=W / H)
    with warnings.catch_warnings():
        warnings.simplefilter("error", bezcore.PrecisionWarning)
        m = bezcore.tessellate(far, tolerance=2e-3, dtype=np.float64)
        on_screen = bezcore.tessellate(far, cam, W, H, dtype=np.float64)
    assert m.vertices.dtype == m.normals.dtype == np.float64 and m.stats["vertex_rounding"] < 1e-10
    assert max(world_error(far, m, samples=17).values()) <= 2e-3
    assert max(screen_error(far, on_screen, cam, W, H, samples=17).values()) <= 0.5
    # the same mesh as float32 gives, bit for bit, once cast (the core evaluates in float64 either way)
    tor = bezcore.load(data_dir / "tor.bv")
    tor_cam = bezcore.Camera.frame(view_bounds(tor), aspect=W / H)
    for scene, kw in ((far, dict(tolerance=2e-3)), (bezcore.load(data_dir / "tri1.bv"), dict(tolerance=0.05)),
                      (tor, dict(camera=tor_cam, width=W, height=H, split=2))):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", bezcore.PrecisionWarning)
            a, b = bezcore.tessellate(scene, **kw), bezcore.tessellate(scene, **kw, dtype=np.float64)
        assert a.vertices.dtype == np.float32 and b.vertices.dtype == np.float64
        assert a.vertices.tobytes() == b.vertices.astype(np.float32).tobytes()
        assert a.normals.tobytes() == b.normals.astype(np.float32).tobytes()
        assert a.triangles.tobytes() == b.triangles.tobytes() and a.uv.tobytes() == b.uv.tobytes()


def test_the_screen_bound_covers_triangles_that_run_far_off_the_image():
    """A long flat patch 3e5 units from the origin, the eye just above it (a helper's review
    case): its few triangles reach hundreds of image widths to the sides, where the float32
    rounding moves each projected corner by r |p| / z^2, not by the steepest ray's r sec / z.
    Read as the screen-space interpolant of the projected corners, points on the image moved
    by 313 px, where the measure had said 8; it now takes each corner's own slope."""
    off = np.array([300000.0123457, 300000.0234567, 0.0345678])
    g = np.linspace(0, 1, 4)
    net = np.zeros((1, 4, 4, 3))
    for i in range(4):
        for j in range(4):
            net[0, i, j] = [-2000.0 + 4000.0 * g[i], (3.0 + 0.01 * g[i]) * (1 - g[j]) + 3000.0 * g[j], 0.0]
    scene = bezcore.Scene.from_patches(net + off)
    cam = bezcore.Camera(off + [0, 0, 1.0], off + [0, 100, 0.0], fov=40, near=0.5)
    kw = dict(cull=False, split=1)
    with pytest.warns(bezcore.PrecisionWarning):
        m32 = bezcore.tessellate(scene, cam, W, H, **kw)
    m64 = bezcore.tessellate(scene, cam, W, H, dtype=np.float64, **kw)
    assert m32.triangles.tobytes() == m64.triangles.tobytes() and m32.stats["near_clamped"] == 0
    view = bezcore.adaptive.camera_view(cam, W, H, 0.5, 0.5)
    m, f = view["world_to_view"], view["f_px"]

    def projected(points):
        h = np.asarray(points, np.float64) @ m[:3, :3].T + m[:3, 3]
        return f * h[:, :2] / -h[:, 2:], -h[:, 2]

    exact, depth = projected(m64.vertices)
    moved = np.linalg.norm(projected(m32.vertices)[0] - exact, axis=1)
    worst = 0.0
    for t in m64.triangles:  # the most a point of each triangle's screen interpolant on the image moves
        lam = np.array([(a, b, 40 - a - b) for a in range(41) for b in range(41 - a)]) / 40.0
        on = np.all(np.abs(lam @ exact[t]) <= [W / 2, H / 2], axis=1)
        if depth[t].min() >= 0.5 and on.any():
            worst = max(worst, float(np.max(lam[on] @ moved[t])))
    assert worst > 100 and worst <= m32.stats["vertex_rounding_px"]


def test_polyhedra_keep_their_precision_and_their_range(data_dir):
    """In a float64 mesh a polyhedron's corners are its own float64 vertices (the core's
    triangulation rounds them to float32); beyond float32's range a float32 mesh refuses one,
    in both modes, and a float64 mesh holds it."""
    scene = bezcore.load(data_dir / "tp_poly.bv")
    poly = scene.polyhedra[0]
    far = bezcore.Scene(polyhedra=[bezcore.Polyhedron(poly.vertices + 3e5 + 0.0123456789, poly.face_offsets,
                                                      poly.face_indices)])
    m = bezcore.tessellate(far, tolerance=1e-3, dtype=np.float64)
    assert np.array_equal(m.vertices, (poly.vertices + 3e5 + 0.0123456789)[poly.face_indices])
    huge = bezcore.Scene(polyhedra=[bezcore.Polyhedron(poly.vertices * 1e39, poly.face_offsets, poly.face_indices)])
    for kw in (dict(tolerance=1.0), dict(level=2)):
        with pytest.raises(bezcore.EvaluationError, match="polyhedron"):
            bezcore.tessellate(huge, **kw)
    assert np.array_equal(bezcore.tessellate(huge, level=2, dtype=np.float64).vertices,
                          (poly.vertices * 1e39)[poly.face_indices])
