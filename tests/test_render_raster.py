"""The rasterizer: top-left fill rule (every pixel of a shared-edge mesh covered exactly once),
watertight closed surfaces from random views, and bit-identical results."""
import numpy as np
import pytest

import bezcore
from bezcore.rendering import raster_coverage

W = H = 64


def _grid_triangles(rng, n, lo, hi, jitter, angle=0.0, snap=None):
    """A jittered n x n grid of quads over [lo, hi]^2, each split on a random diagonal with
    random winding, rotated by `angle` about the image centre: (T, 3, 2)."""
    t = np.linspace(lo, hi, n + 1)
    x, y = np.meshgrid(t, t, indexing="ij")
    p = np.stack([x, y], -1)
    p[1:-1, 1:-1] += rng.uniform(-jitter, jitter, p[1:-1, 1:-1].shape)
    if snap is not None:
        p = np.round(p * snap) / snap
    c, s = np.cos(angle), np.sin(angle)
    ctr = np.array([W / 2, H / 2])
    p = (p - ctr) @ np.array([[c, -s], [s, c]]).T + ctr
    tris = []
    for i in range(n):
        for j in range(n):
            a, b, cc, d = p[i, j], p[i + 1, j], p[i + 1, j + 1], p[i, j + 1]
            pair = [(a, b, cc), (a, cc, d)] if rng.random() < 0.5 else [(a, b, d), (b, cc, d)]
            for tri in pair:
                tris.append(tri if rng.random() < 0.5 else tri[::-1])
    return np.array(tris)


def test_fan_covers_each_pixel_once():
    # 37 triangles around a centre off the pixel grid, plus a fan centred exactly on a pixel centre
    for centre in ((32.3, 31.7), (32.5, 32.5)):
        k = 37
        ang = np.linspace(0, 2 * np.pi, k + 1)
        rim = np.stack([centre[0] + 25 * np.cos(ang), centre[1] + 25 * np.sin(ang)], 1)
        tris = np.array([[centre, rim[i], rim[i + 1]] for i in range(k)])
        cov = raster_coverage(tris, W, H)
        assert cov.max() <= 1  # additive 0.5 never exceeds 0.5
        yy, xx = np.mgrid[0:H, 0:W] + 0.5
        inside = np.hypot(xx - centre[0], yy - centre[1]) < 25 * np.cos(np.pi / k) - 0.01
        assert np.all(cov[inside] == 1)  # no holes
        assert np.all(cov[np.hypot(xx - centre[0], yy - centre[1]) > 25.01] == 0)


@pytest.mark.parametrize("snap", [None, 2, 1])
def test_grid_of_quads_covers_each_pixel_once(rng, snap):
    # snap=2 / 1: vertices on half-pixel / pixel positions, so many edges pass exactly through
    # pixel centres or run along rows and columns of them: the top-left rule decides
    tris = _grid_triangles(rng, 12, -8.0, 72.0, 2.5, snap=snap)
    cov = raster_coverage(tris, W, H)
    assert cov.min() == 1 and cov.max() == 1


def test_random_rotations_cover_each_pixel_once(rng):
    for _ in range(20):
        angle = rng.uniform(0, 2 * np.pi)
        tris = _grid_triangles(rng, 10, -40.0, 104.0, 4.0, angle=angle)
        cov = raster_coverage(tris, W, H)
        assert cov.min() == 1 and cov.max() == 1, angle


def test_edges_and_degenerates():
    # an axis-aligned square split two ways; a zero-area triangle covers nothing
    sq = np.array([[[8, 8], [24, 8], [24, 24]], [[8, 8], [24, 24], [8, 24]]], float)
    cov = raster_coverage(sq, 32, 32)
    assert cov.sum() == 16 * 16 and cov.max() == 1
    assert cov[8:24, 8:24].min() == 1
    assert raster_coverage(np.array([[[1, 1], [5, 5], [9, 9]]], float), 16, 16).sum() == 0
    assert raster_coverage(np.zeros((0, 3, 2)), 8, 8).sum() == 0
    with pytest.raises(ValueError):
        raster_coverage(np.zeros((1, 3, 3)), 8, 8)
    with pytest.raises(ValueError):
        raster_coverage(np.zeros((0, 3, 2)), 0, 8)


def test_coverage_is_thread_independent(rng):
    tris = _grid_triangles(rng, 30, -10.0, 200.0, 3.0, angle=0.3)
    a = raster_coverage(tris, 190, 170, threads=1)
    b = raster_coverage(tris, 190, 170, threads=2)
    assert np.array_equal(a, b)


#: How far inside a projected triangle a pixel centre must be for _inside_any: one fixed-point
#: step of the rasterizer (kernels/raster.h, BZ_SUBPIXEL_BITS = 8). Snapping a vertex to 1/256 px
#: moves it by up to 1/512 px a coordinate, so an edge by up to sqrt(2)/512 px: a centre nearer
#: than that may fall on either side (a sliver at the torus's silhouette, 0.0014 px inside, did).
SNAP_MARGIN_PX = 2.0 ** -8


def _inside_any(mesh, camera, w, h, margin=SNAP_MARGIN_PX):
    """Pixel centres strictly inside (by `margin` pixels) some projected triangle: float64, NumPy,
    independent of the rasterizer. For a closed surface these are inside the silhouette."""
    view = camera.view_matrix()
    c, r = bezcore.camera.bounding_sphere(mesh.vertices.min(0), mesh.vertices.max(0))
    proj = camera.projection(w / h, camera.near_for(c, r))
    v = np.c_[mesh.vertices.astype(np.float64), np.ones(len(mesh.vertices))] @ (proj @ view).T
    sx = (v[:, 0] / v[:, 3] * 0.5 + 0.5) * w
    sy = (0.5 - v[:, 1] / v[:, 3] * 0.5) * h
    P = np.stack([sx, sy], 1)[mesh.triangles]  # (T, 3, 2)
    yy, xx = np.mgrid[0:h, 0:w] + 0.5
    pts = np.stack([xx.ravel(), yy.ravel()], 1)
    inside = np.zeros(len(pts), bool)
    for chunk in np.array_split(np.arange(len(P)), max(1, len(P) // 256)):
        T = P[chunk]
        a, b, cc = T[:, 0], T[:, 1], T[:, 2]
        area = (b[:, 0] - a[:, 0]) * (cc[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (cc[:, 0] - a[:, 0])
        ok = np.abs(area) > 1e-9
        T, area = T[ok], area[ok]
        sgn = np.sign(area)[:, None]
        d = []
        for i in range(3):
            p0, p1 = T[:, i], T[:, (i + 1) % 3]
            e = p1 - p0
            ln = np.hypot(e[:, 0], e[:, 1])[:, None]
            dist = (e[:, 0:1] * (pts[None, :, 1] - p0[:, 1:2]) - e[:, 1:2] * (pts[None, :, 0] - p0[:, 0:1])) / ln
            d.append(dist * sgn)
        inside |= np.any((d[0] > margin) & (d[1] > margin) & (d[2] > margin), axis=0)
    return inside.reshape(h, w)


@pytest.mark.parametrize("name,level", [("tor", 8), ("cube", None)])
@pytest.mark.parametrize("cull_back", [True, False])
def test_closed_surfaces_are_watertight(data_dir, rng, name, level, cull_back):
    # With back faces culled a crack between front faces shows the background (two-sided, the
    # back layer would hide it), so both settings are checked.
    scene = bezcore.load(data_dir / f"{name}.bv")
    mesh = bezcore.tessellate(scene, level=level)
    w, h = 72, 56
    for _ in range(30):
        cam = bezcore.Camera.frame(scene, azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89), aspect=w / h,
                                   margin=rng.uniform(0.6, 1.2))
        f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo",
                           two_sided=not cull_back)
        inside = _inside_any(mesh, cam, w, h)
        assert inside.sum() > 100
        holes = inside & (f.patch_id < 0)
        assert not holes.any(), (name, cam, np.argwhere(holes)[:5])


def test_render_is_deterministic_across_runs_and_threads():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    kw = dict(level=6, shadow_size=256, ground=True)
    a = bezcore.render(scene, 96, 64, threads=1, **kw)
    b = bezcore.render(scene, 96, 64, threads=2, **kw)
    c = bezcore.render(scene, 96, 64, threads=2, **kw)
    for name in ("rgb", "depth", "normal", "albedo", "ao", "shadow", "patch_id", "shadow_map"):
        x, y, z = getattr(a, name), getattr(b, name), getattr(c, name)
        assert x.tobytes() == y.tobytes() == z.tobytes(), name


def test_raster_header_is_opencl_c():
    """kernels/raster.h builds as OpenCL C, and a kernel using it covers the same pixels as the
    C++ rasterizer (skipped without an OpenCL runtime)."""
    cl = pytest.importorskip("pyopencl")
    from pathlib import Path

    try:
        ctx = cl.create_some_context(interactive=False)
    except Exception as exc:  # no platform / device
        pytest.skip(f"no OpenCL device: {exc}")
    kernels = Path(__file__).resolve().parents[1] / "kernels"
    src = """
    #include "raster.h"
    __kernel void cover(__global const long* v, int w, __global int* out) {
        int x = get_global_id(0), y = get_global_id(1);
        bz_edge e0 = bz_edge_setup(v[2], v[3], v[4], v[5]);
        bz_edge e1 = bz_edge_setup(v[4], v[5], v[0], v[1]);
        bz_edge e2 = bz_edge_setup(v[0], v[1], v[2], v[3]);
        out[y * w + x] = (bz_edge_at_pixel(e0, x, y) | bz_edge_at_pixel(e1, x, y) | bz_edge_at_pixel(e2, x, y)) >= 0;
    }"""
    prg = cl.Program(ctx, src).build(options=["-I", str(kernels)])
    queue = cl.CommandQueue(ctx)
    tri = np.array([[3.5, 2.25], [27.0, 9.5], [11.5, 30.0]])  # clockwise on screen: positive area
    fixed = np.round(tri * 256).astype(np.int64).ravel()
    mf = cl.mem_flags
    vb = cl.Buffer(ctx, mf.READ_ONLY | mf.COPY_HOST_PTR, hostbuf=fixed)
    out = np.zeros((32, 32), np.int32)
    ob = cl.Buffer(ctx, mf.WRITE_ONLY, out.nbytes)
    prg.cover(queue, (32, 32), None, vb, np.int32(32), ob)
    cl.enqueue_copy(queue, out, ob)
    ref = raster_coverage(tri[None], 32, 32)
    assert out.sum() > 100 and np.array_equal(out, ref)


def test_near_plane_clipping_and_perspective_correct_positions():
    # a large floor through the camera's near plane (it extends behind the eye), seen from 1 unit
    # above it looking along +x: covered exactly below the horizon, and every stored position
    # lies on its pixel's ray (perspective-correct weights; affine ones would leave the ray)
    s = 100.0
    v = np.array([[-s, -s, 0], [s, -s, 0], [s, s, 0], [-s, s, 0]], np.float32)
    mesh = bezcore.Mesh(v, np.tile(np.float32([0, 0, 1]), (4, 1)), np.array([[0, 1, 2], [0, 2, 3]], np.int32),
                        np.zeros(2, np.int32))
    w, h = 64, 48
    cam = bezcore.Camera((0, 0, 1), (1, 0, 1), fov=60, near=0.05)
    f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False)
    covered = f.patch_id >= 0
    assert not covered[: h // 2].any()  # above the horizon
    # below it, rays hit the floor within the square except very near the horizon
    t = np.tan(np.radians(30))
    ys = (np.arange(h) + 0.5)
    down = (2 * ys / h - 1) * t  # tangent of the angle below the horizontal, per row
    rows = (down > 1 / 80) & (ys > h / 2)
    assert covered[rows].all()
    # positions on the rays through the pixel centres
    xs = (np.arange(w) + 0.5)
    ray = np.stack(np.broadcast_arrays((2 * xs[None, :] / w - 1) * t * w / h, -(2 * ys[:, None] / h - 1) * t,
                                       -np.ones((h, w))), -1)
    ray /= np.linalg.norm(ray, axis=-1, keepdims=True)
    p = f.position[covered].astype(np.float64)
    p /= np.linalg.norm(p, axis=-1, keepdims=True)
    assert np.degrees(np.arccos(np.clip((p * ray[covered]).sum(-1), -1, 1))).max() < 0.01
