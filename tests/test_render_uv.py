"""(u, v) end to end: Mesh.uv from tessellate, the G-buffer's perspective-correct uv buffer
(Frame.uv), view="uv", against analytic planes seen head-on and at an angle."""
import math

import numpy as np
import pytest

import bezcore
from bezcore import Camera, Mesh
from bezcore.cli import main

# A parallelogram patch: S(u, v) = O + u A + v B, deliberately not axis-aligned so that (u, v)
# is not simply (x, y). Degree (1, 1) in BezierView kind 5 (u degree, v degree, then the points
# with v running fastest: P00 P01 P10 P11).
O = np.array([-0.9, -0.7, 0.0])
A = np.array([1.6, 0.3, 0.0])
B = np.array([-0.2, 1.2, 0.0])
QUIET = {"ssao": False, "shadows": False}


def bv_quad(o, a, b):
    pts = [o, o + b, o + a, o + a + b]
    return "5 1 1\n" + "\n".join(" ".join(repr(float(c)) for c in p) for p in pts) + "\n"


def pixel_rays(cam, w, h):
    """World-space ray (origin, unit-free direction) through each pixel centre, (H, W, 3)."""
    px, py = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    ndc_x, ndc_y = 2 * px / w - 1, 1 - 2 * py / h
    t = math.tan(math.radians(cam.fov) / 2)
    d_view = np.stack([ndc_x * t * (w / h), ndc_y * t, -np.ones_like(px)], -1)
    rot = cam.view_matrix()[:3, :3]
    return np.asarray(cam.eye, float), d_view @ rot  # rot^T d for each pixel


def analytic_uv(cam, w, h, o, a, b):
    """(u, v) where each pixel centre's ray meets the plane O + uA + vB (exact, float64)."""
    eye, d = pixel_rays(cam, w, h)
    M = np.stack([np.broadcast_to(a, d.shape), np.broadcast_to(b, d.shape), -d], -1)
    sol = np.linalg.solve(M, np.broadcast_to(eye - o, d.shape)[..., None])[..., 0]
    return sol[..., :2]


def uv_tolerance(uv):
    """Per-pixel bound on |rendered - exact| (each component). Vertices snap to 1/256 px per axis
    (8 subpixel bits), so each moves by at most sqrt(2)/256 px. A covered pixel centre lies in
    the snapped triangle, where perspective-correct weights are convex, so the interpolated
    (u, v) is the exact (u, v) at a point at most sqrt(2)/256 px away: the error is at most
    |grad uv| * sqrt(2)/256. |grad uv| (per pixel) here: the largest change of the exact map to
    the four neighbouring pixel centres, times sqrt(2) (two axes), times 2 for its variation
    within a pixel; plus float32 rounding of the stored weights, vertices and values."""
    d = np.zeros(uv.shape[:2])
    for ax in (0, 1):
        step = np.abs(np.diff(uv, axis=ax)).max(-1)
        pad = [(0, 0), (0, 0)]
        pad[ax] = (1, 0)
        d = np.maximum(d, np.pad(step, pad, mode="edge"))
        pad[ax] = (0, 1)
        d = np.maximum(d, np.pad(step, pad, mode="edge"))
    return 2 * d * math.sqrt(2) * math.sqrt(2) / 256 + 4e-6


def render_uv(scene, cam, w, h, **kw):
    return bezcore.render(scene, w, h, camera=cam, view="uv", **{**QUIET, **kw})


# --- Mesh.uv --------------------------------------------------------------------------------

def test_mesh_uv_tensor_patch(rng):
    pts = rng.standard_normal((3, 4, 3))  # degree (2, 3)
    text = "5 2 3\n" + "\n".join(" ".join(repr(float(c)) for c in p) for p in pts.reshape(-1, 3)) + "\n"
    scene = bezcore.loads(text)
    level = 5
    N = level + 1
    m = bezcore.tessellate(scene, level=level)
    assert m.uv.shape == (N * N, 2) and m.uv.dtype == np.float32
    g = m.uv.reshape(N, N, 2)
    i, j = np.meshgrid(np.arange(N), np.arange(N), indexing="ij")
    assert np.array_equal(g[..., 0], (i / level).astype(np.float32))
    assert np.array_equal(g[..., 1], (j / level).astype(np.float32))
    # each vertex is the patch at its (u, v)
    ev = bezcore.evaluate(scene.buckets[0].control_points(np.float64)[0], uv=m.uv.astype(np.float64))
    assert np.abs(ev.points - m.vertices).max() < 1e-5


def test_mesh_uv_triangular_patch(rng):
    pts = rng.standard_normal((10, 3))  # cubic triangle
    text = "3 3\n" + "\n".join(" ".join(repr(float(c)) for c in p) for p in pts) + "\n"
    scene = bezcore.loads(text)
    level = 4
    N = level + 1
    m = bezcore.tessellate(scene, level=level)
    assert m.uv.shape == (N * (N + 1) // 2, 2) and m.uv.dtype == np.float32
    k = 0
    for a in range(N):  # BezierView order: rows a of length N - a; (s, t) = (b, a) / level
        for b in range(N - a):
            assert tuple(m.uv[k]) == (np.float32(b / level), np.float32(a / level))
            k += 1
    assert np.all(m.uv.sum(1) <= 1 + 1e-6)
    ev = bezcore.evaluate_triangles(scene.buckets[0].control_points(np.float64)[0], bary=m.uv.astype(np.float64))
    assert np.abs(ev.points - m.vertices).max() < 1e-5


def test_mesh_uv_polyhedra_weld_and_empty(tmp_path):
    s = bezcore.loads("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n", format="off")
    m = bezcore.tessellate(s)
    assert m.uv.shape == (len(m.vertices), 2) and np.all(m.uv == 0)
    # two quads sharing an edge: welded vertices keep the first patch's uv
    two = bezcore.loads(bv_quad(O, A, B) + bv_quad(O + A, A, B))
    m = bezcore.tessellate(two, level=2)
    w = m.weld()
    assert len(w.vertices) == 9 + 9 - 3 and w.uv.shape == (len(w.vertices), 2)
    key = {tuple(v): tuple(t) for v, t in zip(m.vertices[::-1], m.uv[::-1])}  # first occurrence wins
    assert all(key[tuple(v)] == tuple(t) for v, t in zip(w.vertices, w.uv))
    faceless = bezcore.Polyhedron(np.eye(3), np.array([0], np.int32), np.zeros(0, np.int32))  # (OFF refuses it)
    empty = bezcore.tessellate(bezcore.Scene(polyhedra=[faceless]))
    assert empty.uv.shape == (0, 2)


def test_mesh_uv_saved_in_ply_and_obj(tmp_path):
    m = bezcore.tessellate(bezcore.loads(bv_quad(O, A, B)), level=3)
    m.save(tmp_path / "q.ply")
    data = (tmp_path / "q.ply").read_bytes()
    head, body = data.split(b"end_header\n", 1)
    assert b"property float nz\nproperty float u\nproperty float v\nelement face" in head
    rec = np.frombuffer(body[:len(m.vertices) * 32], np.float32).reshape(-1, 8)
    assert np.array_equal(rec[:, :3], m.vertices) and np.array_equal(rec[:, 6:], m.uv)
    m.save(tmp_path / "q.obj")
    lines = (tmp_path / "q.obj").read_text().splitlines()
    vt = np.array([[float(x) for x in ln.split()[1:]] for ln in lines if ln.startswith("vt ")], np.float32)
    assert np.array_equal(vt, m.uv)
    assert "f 1/1/1 5/5/5 6/6/6" in lines
    back = bezcore.load(tmp_path / "q.obj")  # the reader takes i/t/n corners
    assert back.polyhedra[0].face_count == len(m.triangles)


# --- the G-buffer's uv ----------------------------------------------------------------------

@pytest.mark.parametrize("level", [1, 8])
def test_uv_plane_head_on(level):
    w, h = 96, 80
    scene = bezcore.loads(bv_quad(O, A, B))
    centre = O + 0.5 * (A + B)
    cam = Camera(centre + [0.05, -0.03, 3.0], centre, up=(0, 1, 0), fov=40)
    f = render_uv(scene, cam, w, h, level=level)
    assert f.uv.shape == (h, w, 2) and f.uv.dtype == np.float32
    covered = f.patch_id == 0
    assert 0.3 < covered.mean() < 0.9
    exact = analytic_uv(cam, w, h, O, A, B)
    tol = uv_tolerance(exact)
    assert tol[covered].max() < 5e-4  # a small fraction (1/45) of one pixel's step in (u, v)
    err = np.abs(f.uv - exact).max(-1)
    assert np.all(err[covered] <= tol[covered]), (err[covered].max(), tol[covered].max())
    # every pixel whose centre is well inside the patch is covered, and none well outside
    inside = np.all((exact > 0.01) & (exact < 0.99), -1)
    outside = np.any((exact < -0.01) | (exact > 1.01), -1)
    assert covered[inside].all() and not covered[outside].any()
    assert np.all((f.uv[covered] >= 0) & (f.uv[covered] <= 1))
    assert np.all(np.isnan(f.uv[~covered]))


@pytest.mark.parametrize("tilt", [45, 70])
def test_uv_plane_at_an_angle_is_perspective_correct(tilt):
    w, h = 120, 90
    scene = bezcore.loads(bv_quad(O, A, B))
    centre = O + 0.5 * (A + B)
    t = math.radians(tilt)  # angle between the view axis and the plane's normal
    axis = np.array([0.3 * math.sin(t), -math.sin(t), math.cos(t)])
    axis[:2] *= math.sin(t) / np.linalg.norm(axis[:2])
    cam = Camera(centre + 2.2 * axis, centre, up=(0, 0, 1), fov=50)
    f = render_uv(scene, cam, w, h, level=1)  # two big triangles: the correction matters most
    covered = f.patch_id == 0
    assert covered.mean() > 0.1
    exact = analytic_uv(cam, w, h, O, A, B)
    tol = uv_tolerance(exact)
    err = np.abs(f.uv - exact).max(-1)
    assert np.all(err[covered] <= tol[covered]), (err[covered].max(), tol[covered].max())
    assert np.all((f.uv[covered] >= 0) & (f.uv[covered] <= 1))

    # The test can tell: interpolating (u, v) affinely in screen space (no perspective
    # correction) over the same two triangles misses by far more than the tolerance.
    proj = cam.projection(w / h, cam.near_for(centre, 2.0))
    corners = np.array([O, O + B, O + A, O + A + B])  # grid vertex i*2 + j at (u, v) = (i, j)
    cuv = np.array([[0, 0], [0, 1], [1, 0], [1, 1]], float)
    clip = (np.c_[corners, np.ones(4)] @ cam.view_matrix().T) @ proj.T
    scr = np.c_[(clip[:, 0] / clip[:, 3] * 0.5 + 0.5) * w, (0.5 - clip[:, 1] / clip[:, 3] * 0.5) * h]
    px, py = np.meshgrid(np.arange(w) + 0.5, np.arange(h) + 0.5)
    affine = np.full((h, w, 2), np.nan)
    for tri in bezcore.mesh.grid_triangles(2):
        p0, p1, p2 = scr[tri]
        d = (p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1])
        l1 = ((px - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (py - p0[1])) / d
        l2 = ((p1[0] - p0[0]) * (py - p0[1]) - (px - p0[0]) * (p1[1] - p0[1])) / d
        inside = (l1 >= 0) & (l2 >= 0) & (l1 + l2 <= 1)
        val = (1 - l1 - l2)[..., None] * cuv[tri[0]] + l1[..., None] * cuv[tri[1]] + l2[..., None] * cuv[tri[2]]
        affine[inside] = val[inside]
    both = covered & ~np.isnan(affine[..., 0])
    assert (np.abs(affine - exact).max(-1)[both] > 10 * tol[both]).mean() > 0.5


def test_patch_id_and_uv_agree():
    """Two patches side by side (and a ground plane): each pixel's uv is its own patch's."""
    w, h = 128, 72
    O2 = O + A
    scene = bezcore.loads(bv_quad(O, A, B) + bv_quad(O2, A, B))
    centre = O + A + 0.5 * B
    cam = Camera(centre + [0.2, -1.5, 2.6], centre, up=(0, 0, 1), fov=55)
    f = render_uv(scene, cam, w, h, level=3)
    exact = {0: analytic_uv(cam, w, h, O, A, B), 1: analytic_uv(cam, w, h, O2, A, B)}
    for pid in (0, 1):
        sel = f.patch_id == pid
        assert sel.sum() > 500
        assert np.all(np.abs(f.uv - exact[pid]).max(-1)[sel] <= uv_tolerance(exact[pid])[sel])
    assert np.all(np.isnan(f.uv[f.patch_id == -1])) and not np.isnan(f.uv[f.patch_id >= 0]).any()
    # the shared edge: patch 0 ends at u = 1 where patch 1 starts at u = 0
    row = f.patch_id[h // 2]
    k = np.nonzero((row[:-1] == 0) & (row[1:] == 1))[0]
    assert len(k) == 1 and f.uv[h // 2, k[0], 0] > 0.95 and f.uv[h // 2, k[0] + 1, 0] < 0.05
    g = bezcore.render(scene, 64, 48, view="uv", ground=True, **QUIET)
    ground = g.patch_id == bezcore.rendering.GROUND_PATCH_ID
    assert ground.any() and np.all((g.uv[ground] >= 0) & (g.uv[ground] <= 1))


def test_uv_view_image_and_determinism():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    f1 = bezcore.render(scene, 96, 64, level=6, view="uv", threads=1, **QUIET)
    f2 = bezcore.render(scene, 96, 64, level=6, view="uv", threads=2, **QUIET)
    assert np.array_equal(f1.uv, f2.uv, equal_nan=True) and np.array_equal(f1.rgb, f2.rgb)
    cov = f1.patch_id >= 0
    assert np.all((f1.uv[cov] >= 0) & (f1.uv[cov] <= 1))
    code = (f1.uv[cov] * 255 + 0.5).astype(np.uint8)
    assert np.array_equal(f1.rgb[cov][:, :2], code) and np.all(f1.rgb[cov][:, 2] == 0)
    assert np.all(f1.rgb[~cov] == 255)
    # a Mesh without uv renders (0, 0) on the covered pixels
    m = bezcore.tessellate(scene, level=3)
    bare = Mesh(m.vertices, m.normals, m.triangles, m.patch_ids)
    f = bezcore.render(bare, 48, 32, view="uv", **QUIET)
    assert np.all(f.uv[f.patch_id >= 0] == 0) and np.isnan(f.uv[f.patch_id == -1]).all()
    with pytest.raises(ValueError, match="uv"):
        bezcore.render(Mesh(m.vertices, m.normals, m.triangles, m.patch_ids, uv=m.uv[:5]), 16, 16, **QUIET)
    bad = m.uv.copy()
    bad[0] = np.nan
    with pytest.raises(ValueError, match="uv"):
        bezcore.render(Mesh(m.vertices, m.normals, m.triangles, m.patch_ids, uv=bad), 16, 16, **QUIET)


def test_cli_view_uv(tmp_path):
    from PIL import Image

    out = tmp_path / "uv.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "64x48", "--view", "uv", "--no-ssao",
                 "--no-shadows"]) == 0
    img = np.asarray(Image.open(out).convert("RGB"))
    assert img.shape == (48, 64, 3) and img[..., 0].std() > 0 and img[..., 1].std() > 0
