"""Adaptive tessellation (issue 6): the screen-error bound holds when measured, the closed torus
stays watertight at mixed levels from 30 views, culling drops only what the image cannot show,
and an adaptive render matches a very fine uniform one."""
import json
import math
from pathlib import Path

import numpy as np
import pytest

import bezcore
from bezcore.adaptive import _buckets, view_bounds
from bezcore.bench.random_patches import random_patch, random_view, ruled_patch
from bezcore.bench.tess_error import project, screen_error
from bezcore.scene import weights_in_float32_range
from test_render_raster import _inside_any

W, H = 640, 480


def framed(scene, scale=1.0, azimuth=-60.0, elevation=25.0, w=W, h=H):
    """Camera.frame's view of the scene, moved `scale` times as far from the target."""
    c = bezcore.Camera.frame(view_bounds(scene), azimuth=azimuth, elevation=elevation, aspect=w / h)
    return bezcore.Camera(c.target + scale * (c.eye - c.target), c.target, fov=c.fov)


def welded_edge_uses(mesh):
    t = mesh.weld().triangles
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    return counts


@pytest.mark.parametrize("name", ["teapot", "cubeg2", "tor", "tri1"])
@pytest.mark.parametrize("scale", [0.6, 1.0, 3.0])
def test_screen_error_within_tolerance(data_dir, name, scale):
    scene = bezcore.load(data_dir / f"{name}.bv")
    cam = framed(scene, scale)
    for tol in (0.5, 2.0):
        mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol)
        assert mesh.stats["strips_uncertified"] == 0  # every strip is within by its bound
        err = screen_error(scene, mesh, cam, W, H, samples=21)
        assert err, "nothing measured"
        worst = max(err.values())
        assert worst <= tol, (name, scale, tol, worst)
        # and not absurdly finer than asked: the bounds are within a small factor of the truth
        assert worst > tol / 4, (name, scale, tol, worst)


@pytest.mark.parametrize("triangular", [True, False])
def test_screen_error_within_tolerance_on_random_patches(triangular):
    # Beyond the four scenes: random patches of degree 2 to 5 from random views, distances and
    # tolerances. Before the strips of triangular patches were bounded, a whole-cell strip along
    # a side at the lattice's level, where it met a thin side's row, went to 1.5 times the
    # tolerance (the quartic below) until every side got a thin strip.
    rng = np.random.default_rng(20261213 + triangular)
    cases = [(random_patch(rng, "triangle" if triangular else "tensor"), None) for _ in range(12)]
    if triangular:
        quartic = np.array([
            [0.0407, 0.0139, 0.0167], [0.3892, -0.0303, -0.0927], [0.6081, -0.0820, -0.4818], [0.8618, 0.0343, 0.2167],
            [1.0586, 0.0800, -0.1166], [0.0020, 0.1692, 0.0759], [0.2770, 0.2223, 0.2425], [0.7452, 0.1668, 0.2951],
            [0.8349, 0.3449, -0.2128], [0.1057, 0.5625, 0.0015], [0.2332, 0.5304, 0.3346], [0.5819, 0.6946, -0.0645],
            [0.0616, 0.7278, 0.2924], [0.2729, 0.7146, -0.3656], [-0.0491, 1.0318, 0.5081]])
        cases.append((quartic, (bezcore.Camera((-0.5759, 2.7714, 4.6593), (0.5048, 0.5009, 0.1712), fov=40.0), 0.25)))
    w, h = 640, 480
    for net, fixed in cases:
        scene = bezcore.Scene.from_patches(net[None])
        if fixed is None:
            cam = random_view(rng, scene, w / h)
            tol = float(rng.choice([0.25, 0.5, 1.0]))
        else:
            cam, tol = fixed
        mesh = bezcore.tessellate(scene, cam, w, h, tolerance_px=tol)
        assert mesh.stats["strips_uncertified"] == 0
        err = screen_error(scene, mesh, cam, w, h, samples=49)
        assert err and max(err.values()) <= tol, (net.shape, tol, err)


@pytest.mark.parametrize("name", ["teapot", "cubeg2", "tor", "tri1"])
def test_certified_uniform_level_meets_the_tolerance(data_dir, name):
    """stats["uniform_level"]: the least uniform level the same bounds certify. The uniform mesh
    at that level is within the tolerance when measured (the certificate is a bound, so the
    measured least level may be lower), and a quarter of that level is not."""
    scene = bezcore.load(data_dir / f"{name}.bv")
    cam = framed(scene)
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5)
    level = mesh.stats["uniform_level"]
    kept = mesh.stats["interior_levels"][:, 0] > 0
    assert level == mesh.stats["uniform_levels"][kept].max() and np.all(mesh.stats["uniform_levels"][~kept] == 0)
    uniform = bezcore.tessellate(scene, level=level)
    assert max(screen_error(scene, uniform, cam, W, H, samples=21).values()) <= 0.5
    coarse = bezcore.tessellate(scene, level=max(1, level // 4))
    assert max(screen_error(scene, coarse, cam, W, H, samples=21).values()) > 0.5


def test_certified_uniform_level_is_none_when_all_is_culled(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    c = framed(scene)
    away = bezcore.Camera(c.eye, c.eye + (c.eye - c.target))
    mesh = bezcore.tessellate(scene, away, W, H)
    assert mesh.stats["uniform_level"] is None and not mesh.stats["uniform_levels"].any()


def test_no_certified_uniform_level_where_depths_are_clamped_to_the_near_plane():
    """A near plane through the patch clamps its pieces' depths (stats["near_clamped"]): its
    levels are not certified, and neither is a uniform level from the same bounds."""
    rng = np.random.default_rng(3)
    clamped = 0
    for _ in range(6):
        net = random_patch(rng, "tensor")
        scene = bezcore.Scene.from_patches(net[None])
        cam = random_view(rng, scene, W / H)
        depth = (net.reshape(-1, 3) - cam.eye) @ ((cam.target - cam.eye) / np.linalg.norm(cam.target - cam.eye))
        near = depth.min() + 0.1 * (depth.max() - depth.min())
        stats = bezcore.tessellate(scene, bezcore.Camera(cam.eye, cam.target, fov=cam.fov, near=near), W, H).stats
        if stats["near_clamped"]:
            clamped += 1
            assert stats["uniform_levels"][0] == 0 and stats["uniform_level"] is None
        free = bezcore.tessellate(scene, cam, W, H).stats  # the default near plane, in front of it
        assert free["near_clamped"] == 0 and free["uniform_level"] > 0
    assert clamped >= 3


def test_tight_bounds_give_fewer_triangles_within_the_tolerance(data_dir):
    """Polynomial patches on screen are rational (the depths are the weights): tight_bounds (the
    default) bounds them by the quotient rule's exact numerators too, as rational patches always
    are. Fewer triangles, still within the tolerance and certified; rational patches (the
    torus) give the same bits either way; render keeps the quotient bound alone."""
    for name, fewer in (("hex", 0.9), ("teapot", 0.95), ("tor", None)):
        scene = bezcore.load(data_dir / f"{name}.bv")
        cam = framed(scene)
        tight = bezcore.tessellate(scene, cam, W, H, split=1)
        loose = bezcore.tessellate(scene, cam, W, H, split=1, tight_bounds=False)
        if fewer is None:
            assert tight.triangles.tobytes() == loose.triangles.tobytes()
            assert tight.vertices.tobytes() == loose.vertices.tobytes()
        else:
            assert len(tight.triangles) < fewer * len(loose.triangles), name
        for m in (tight, loose):
            assert m.stats["capped"] == m.stats["near_clamped"] == m.stats["strips_uncertified"] == 0
            assert max(screen_error(scene, m, cam, W, H, samples=17).values()) <= 0.5
        frame = bezcore.render(scene, W, H, camera=cam, shadows=False, ssao=False)
        assert frame.stats["tessellation"]["triangles"] == len(loose.triangles)
    with pytest.raises(TypeError, match="tight_bounds"):
        bezcore.tessellate(scene, cam, W, H, tight_bounds=1)
    with pytest.raises(ValueError, match="tight_bounds= applies where render tessellates adaptively"):
        bezcore.render(scene, 64, 48, camera=cam, level=4, tight_bounds=True)


def test_coarser_tolerance_and_distance_give_fewer_triangles(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    near, far = framed(scene, 1.0), framed(scene, 3.0)
    # (one grid per patch: "auto" would cut the near view's patches, which are finer)
    n = {k: len(bezcore.tessellate(scene, c, W, H, tolerance_px=t, split=1).triangles)
         for k, c, t in (("near", near, 0.5), ("far", far, 0.5), ("coarse", near, 2.0))}
    assert n["far"] < n["near"] / 3 and n["coarse"] < n["near"] / 2.5


def test_closed_torus_watertight_from_30_views_at_mixed_levels(data_dir, rng):
    scene = bezcore.load(data_dir / "tor.bv")
    w, h = 72, 56
    mixed = 0
    for _ in range(30):
        cam = bezcore.Camera.frame(view_bounds(scene), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=w / h, margin=rng.uniform(0.6, 1.2))
        mesh = bezcore.tessellate(scene, cam, w, h, tolerance_px=float(rng.uniform(0.3, 3.0)), cull=False)
        counts = welded_edge_uses(mesh)
        assert np.all(counts == 2), np.bincount(counts)
        levels = mesh.stats["edge_levels"]
        mixed += len(np.unique(levels)) > 1
        f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo", two_sided=False)
        inside = _inside_any(mesh, cam, w, h)
        assert inside.sum() > 100
        assert not (inside & (f.patch_id < 0)).any()
    assert mixed == 30  # every view mixed levels across the edges


def _two_patch_scene(curved_second, groups=False):
    """Two bicubic patches sharing the edge x = 1: a flat one and one bent (or flat), the
    second in another group with another subdivision hint when `groups`."""
    def patch(x0, bend):
        rows = []
        for i in range(4):
            for j in range(4):
                x, y = x0 + i / 3, j / 3
                z = bend * np.sin(np.pi * i / 3) * (j % 2) if bend else 0.0
                rows.append(f"{x:.17g} {y:.17g} {z:.17g}")
        return "5 3 3\n" + "\n".join(rows) + "\n"
    text = ("group 1 a #1\n" if groups else "") + patch(0.0, 0.0)
    text += ("group 2 b #5\n" if groups else "") + patch(1.0, 0.6 if curved_second else 0.0)
    return bezcore.loads(text)


@pytest.mark.parametrize("groups", [False, True])
def test_shared_edge_between_flat_and_curved_patches_has_no_t_junction(groups):
    scene = _two_patch_scene(True, groups)
    cam = bezcore.Camera((1, -3, 2.5), (1, 0.5, 0))
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5)
    e = mesh.stats["edge_levels"]
    interior = mesh.stats["interior_levels"]
    assert interior[1].max() > interior[0].max()  # the bent patch is finer
    assert e[0, 1] == e[1, 3]  # u = 1 of the first is u = 0 of the second
    counts = welded_edge_uses(mesh)
    # open edges only on the outer boundary of the two-patch sheet: none along x = 1
    w = mesh.weld()
    t = w.triangles
    edges = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    uniq, cnt = np.unique(edges, axis=0, return_counts=True)
    assert cnt.max() == 2
    open_e = uniq[cnt == 1]
    mid = w.vertices[open_e].mean(1)
    on_shared = np.abs(mid[:, 0] - 1.0) < 1e-6
    assert not on_shared.any()
    assert counts.size


def test_sides_collapsed_to_a_point_are_that_point_in_float64(data_dir):
    """The teapot's lid and bottom patches have a side collapsed to one point. Such a side takes
    the interior level, which the patches around the point need not share, and its curve summed
    at two levels differed in the last bits (78 of 366 such vertices were not the point): every
    vertex on it is the point itself, bit for bit, so the patches meet at one vertex."""
    scene = bezcore.load(data_dir / "teapot.bv")
    b = scene.buckets[0]
    on_points = 0
    for scale in (1.0, 0.5, 0.25):
        for split in (1, 2, "auto"):
            m = bezcore.tessellate(scene, framed(scene, scale), W, H, split=split, dtype=np.float64, cull=False)
            for p, net in zip(b.patch_index, b.points):
                for axis, at, side in ((0, 0.0, net[0]), (0, 1.0, net[-1]), (1, 0.0, net[:, 0]), (1, 1.0, net[:, -1])):
                    if np.all(side == side[0]):
                        v = np.unique(m.triangles[m.patch_ids == p])
                        on = v[m.uv[v, axis] == at]
                        on_points += len(on)
                        assert np.array_equal(m.vertices[on], np.broadcast_to(side[0], (len(on), 3))), (p, scale, split)
    assert on_points > 100


def test_triangular_and_tensor_patches_share_vertices_bit_for_bit():
    # a bilinear-ish bicubic quad and a cubic triangle sharing its edge y = 0 (x from 0 to 1)
    edge = [(k / 3, 0.0, 0.3 * np.sin(np.pi * k / 3)) for k in range(4)]
    quad = []
    for i in range(4):
        for j in range(4):
            x, _, z = edge[i]
            quad.append((x, j / 3, z))
    tri = []
    for k in range(4):  # rows k = 0..3 of BezierView order; row 0 is the shared edge
        for j in range(4 - k):
            if k == 0:
                tri.append(edge[j])
            else:
                tri.append((j / 3 + k / 6, -k / 3, 0.0))
    text = "5 3 3\n" + "\n".join(" ".join(repr(float(c)) for c in p) for p in quad) + "\n"
    text += "3 3\n" + "\n".join(" ".join(repr(float(c)) for c in p) for p in tri) + "\n"
    scene = bezcore.loads(text)
    cam = bezcore.Camera((0.5, -1.5, 3), (0.5, 0, 0))
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.2)
    on_edge = lambda pid: {tuple(v) for v in mesh.vertices[np.unique(mesh.triangles[mesh.patch_ids == pid])]
                           if abs(v[1]) == 0.0}
    a, b = on_edge(0), on_edge(1)
    assert len(a) > 4 and a == b


def test_culling_drops_off_screen_patches_and_keeps_the_image(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    c = bezcore.Camera((250, -150, 120), (120, 0, 50), fov=20)  # the spout: most patches off-screen
    culled = bezcore.tessellate(scene, c, 160, 120, cull=True)
    kept = bezcore.tessellate(scene, c, 160, 120, cull=False)
    assert culled.stats["culled_frustum"] > 0 and len(culled.triangles) < len(kept.triangles)
    off = np.nonzero(culled.stats["interior_levels"][:, 0] == 0)[0]
    assert not np.isin(culled.patch_ids, off).any()  # culled patches give no triangles
    kw = dict(camera=c, shadows=False, ssao=True)
    a = bezcore.render(scene, 160, 120, cull=True, **kw)
    b = bezcore.render(scene, 160, 120, cull=False, **kw)
    assert a.stats["tessellation"]["culled_frustum"] > 0 and b.stats["tessellation"]["culled_frustum"] == 0
    assert a.rgb.tobytes() == b.rgb.tobytes()
    # a camera looking away from everything: nothing at all
    away = bezcore.Camera(c.eye, c.eye + (c.eye - c.target))
    assert len(bezcore.tessellate(scene, away, 160, 120).triangles) == 0


def test_backface_culling_one_sided_keeps_the_image(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")  # from above: the bottom faces away everywhere
    c = framed(scene, 1.0, elevation=60)
    m = bezcore.tessellate(scene, c, 160, 120, two_sided=False)
    assert m.stats["culled_backface"] > 0
    kw = dict(camera=c, shadows=False, ssao=False, two_sided=False)
    a = bezcore.render(scene, 160, 120, cull=True, **kw)
    b = bezcore.render(scene, 160, 120, cull=False, **kw)
    assert a.stats["tessellation"]["culled_backface"] > 0
    assert np.array_equal(a.patch_id >= 0, b.patch_id >= 0)
    assert a.rgb.tobytes() == b.rgb.tobytes()


def _facing(points, uv, eye):
    """(S - E) . (S_u x S_v) of a polynomial tensor patch (m+1, n+1, 3) at parameters uv (K, 2),
    in float64 from the Bernstein basis (no bezcore code): positive where the surface faces away."""
    m, n = points.shape[0] - 1, points.shape[1] - 1

    def basis(t, d):  # B_i^d(t) and its derivative, (K, d + 1) each
        i = np.arange(d + 1)
        c = np.array([math.comb(d, k) for k in i], float)
        b = c * t[:, None] ** i * (1 - t[:, None]) ** (d - i)
        lower = np.zeros((len(t), d + 2))
        if d > 0:
            j = np.arange(d)
            lower[:, 1:-1] = np.array([math.comb(d - 1, k) for k in j]) * t[:, None] ** j * (1 - t[:, None]) ** (d - 1 - j)
        return b, d * (lower[:, :-1] - lower[:, 1:])

    bu, du = basis(uv[:, 0], m)
    bv, dv = basis(uv[:, 1], n)
    S = np.einsum("ki,kj,ijc->kc", bu, bv, points)
    Su = np.einsum("ki,kj,ijc->kc", du, bv, points)
    Sv = np.einsum("ki,kj,ijc->kc", bu, dv, points)
    return np.einsum("kc,kc->k", S - eye, np.cross(Su, Sv))


@pytest.mark.parametrize("split", [1, 2])
def test_back_faces_within_patches_are_dropped_and_the_image_kept(data_dir, split):
    scene = bezcore.load(data_dir / "teapot.bv")
    (bucket,) = scene.buckets
    rows = {int(o): i for i, o in enumerate(bucket.patch_index)}
    for azimuth, elevation in ((-60, 25), (30, -20), (150, 60)):
        cam = framed(scene, 1.0, azimuth=azimuth, elevation=elevation)
        one = bezcore.tessellate(scene, cam, W, H, two_sided=False, split=split, dtype=np.float64)
        two = bezcore.tessellate(scene, cam, W, H, two_sided=True, split=split, dtype=np.float64)
        # the same levels: the one-sided mesh is the two-sided one less what faces away
        key = lambda m: {m.vertices[t].tobytes(): (int(p), t) for t, p in zip(m.triangles, m.patch_ids)}
        kept, every = key(one), key(two)
        assert set(kept) <= set(every)

        def sub_patch(m, t, p):  # (patch, i, j): the sub-patch holding triangle t
            i, j = np.minimum((m.uv[t].astype(np.float64).mean(0) * split).astype(int), split - 1)
            return p, int(i), int(j)

        # (sub-)patches culled whole, by the test on the whole net or left with no triangle
        whole = {sub_patch(two, t, p) for p, t in every.values()} - {sub_patch(one, t, p) for p, t in kept.values()}
        dropped = [(p, t) for k, (p, t) in every.items() if k not in kept and sub_patch(two, t, p) not in whole]
        assert len(dropped) > 0.05 * len(two.triangles), (len(dropped), len(two.triangles))
        assert one.stats["back_faces_dropped"] == len(dropped)
        # every dropped triangle's parameter triangle faces away, sampled in float64, and so
        # does the triangle itself (an image without culling would draw one facing the eye)
        g = np.linspace(0, 1, 6)
        bary = np.array([(a, b, 1 - a - b) for a in g for b in g if a + b <= 1 + 1e-12])
        eye = np.asarray(cam.eye, float)
        for patch, t in dropped:
            uv = bary @ two.uv[t].astype(np.float64)
            assert (_facing(bucket.points[rows[patch]], uv, eye) > 0).all(), patch
            a, b, c = two.vertices[t]
            assert np.linalg.det(np.stack([a - eye, b - eye, c - eye])) > 0, patch
        # and the image is the one without any culling (render's default: one grid per patch)
        kw = dict(camera=cam, shadows=False, ssao=True, two_sided=False, split=split)
        a = bezcore.render(scene, 160, 120, cull=True, **kw)
        b = bezcore.render(scene, 160, 120, cull=False, **kw)
        assert a.stats["triangles"] < b.stats["triangles"]
        assert a.rgb.tobytes() == b.rgb.tobytes()


def test_one_sided_culling_keeps_the_image_of_an_open_surface():
    # Random bicubic and rational patches curled about y (a review's case): open sheets whose
    # back faces show beside their silhouettes. A chord triangle of a part facing away can face
    # the eye itself (a sliver along a thin line); without culling the rasterizer draws it, so
    # only triangles that face away on screen too may be dropped (75 pixels differed before).
    scene = bezcore.load(Path(__file__).parent / "data" / "open_curled_patches.bv")
    cam = bezcore.Camera([3.9525065025184505, -2.2759031150224636, 2.6577148947134535],
                         [-0.016134187579154968, 0.5490349158644676, 0.11428996920585632], fov=40.0)
    kw = dict(camera=cam, shadows=False, ssao=True, two_sided=False, split=4)
    a = bezcore.render(scene, 320, 240, cull=True, **kw)
    b = bezcore.render(scene, 320, 240, cull=False, **kw)
    assert a.stats["tessellation"]["back_faces_dropped"] > 0
    assert a.rgb.tobytes() == b.rgb.tobytes()


def test_float64_meshes_drop_only_triangles_facing_away_in_float32_too():
    # Far from the origin float32 rounding moves vertices by a good part of a pixel; render
    # rasterizes float32 copies of a float64 mesh, so a dropped triangle must face away there
    # too, beyond the rasterizer's snapping (twice its area past perimeter / 128 px; a review
    # found 34 pixels changed where only the float64 vertices were checked).
    scene = bezcore.load(Path(__file__).parent / "data" / "open_curled_patches.bv")
    shift = np.array([3e4, 2e4, 0.0])
    for b in scene.buckets:
        b.points[..., :3] += shift * (b.points[..., 3:4] if b.points.shape[-1] == 4 else 1.0)
    cam = bezcore.Camera(np.array([3.9525065025184505, -2.2759031150224636, 2.6577148947134535]) + shift,
                         np.array([-0.016134187579154968, 0.5490349158644676, 0.11428996920585632]) + shift, fov=40.0)
    w, h = 320, 240
    with pytest.warns(bezcore.PrecisionWarning):  # (float32 would move the mesh that far)
        bezcore.tessellate(scene, cam, w, h, two_sided=False, split=1)
    one = bezcore.tessellate(scene, cam, w, h, two_sided=False, split=1, dtype=np.float64)
    every = bezcore.tessellate(scene, cam, w, h, two_sided=False, split=1, cull=False, dtype=np.float64)
    kept = {one.vertices[t].tobytes() for t in one.triangles}
    dropped = [t for t, p in zip(every.triangles, every.patch_ids)
               if p in one.patch_ids and every.vertices[t].tobytes() not in kept]  # (not patches culled whole)
    assert len(dropped) == one.stats["back_faces_dropped"] > 100
    for copy in (np.float64, np.float32):
        px, _ = project(every.vertices[np.array(dropped).ravel()].astype(copy), cam, w, h)
        p = px.reshape(-1, 3, 2)  # pixels, y down: a triangle facing away has a positive area there
        e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
        area2 = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        perimeter = sum(np.linalg.norm(p[:, (k + 1) % 3] - p[:, k], axis=1) for k in range(3))
        assert (area2 > perimeter / 128).all(), (copy, int((area2 <= perimeter / 128).sum()))


def test_shadow_casters_off_screen_are_kept(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    c = bezcore.Camera((250, -150, 120), (120, 0, 50), fov=20)
    f = bezcore.render(scene, 160, 120, camera=c)  # default lights cast shadows
    assert f.stats["tessellation"]["culled_frustum"] == 0


def test_adaptive_render_matches_a_fine_uniform_render(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    kw = dict(ground=True, shadow_size=1024)
    a = bezcore.render(scene, 256, 192, **kw)
    ref = bezcore.render(scene, 256, 192, level=96, **kw)
    assert a.stats["tessellation"]["mode"] == "adaptive"
    mse = np.mean((a.rgb.astype(np.float64) - ref.rgb.astype(np.float64)) ** 2)
    psnr = 10 * np.log10(255.0 ** 2 / mse) if mse > 0 else np.inf
    assert psnr >= 40, psnr
    assert a.stats["triangles"] < ref.stats["triangles"] / 10


@pytest.mark.parametrize("name", ["teapot", "cubeg2"])
def test_deterministic_across_threads(data_dir, name):
    # patches go to whichever thread is free, so the order they are done in varies: the mesh may not
    scene = bezcore.load(data_dir / f"{name}.bv")
    c = framed(scene)
    a = bezcore.tessellate(scene, c, W, H, threads=1)
    for threads in (2, 3):
        b = bezcore.tessellate(scene, c, W, H, threads=threads)
        for key in ("vertices", "normals", "triangles", "patch_ids", "uv"):
            assert getattr(a, key).tobytes() == getattr(b, key).tobytes(), (key, threads)
        for key in ("edge_levels", "interior_levels", "uniform_levels"):
            assert np.array_equal(a.stats[key], b.stats[key]), (key, threads)


@pytest.mark.parametrize("name", ["teapot", "tri1"])
def test_screen_error_keeps_up_with_a_fine_mesh(data_dir, name):
    """The measure the tests and benchmarks rest on: with each triangle's own points it finds at
    least what 97 x 97 jittered samples find on a mesh of 24 x 24 cells, from 5 x 5 jittered
    ones; those alone fall short of it."""
    scene = bezcore.load(data_dir / f"{name}.bv")
    cam = framed(scene)
    mesh = bezcore.tessellate(scene, level=24)
    with_points = max(screen_error(scene, mesh, cam, W, H, samples=5).values())
    dense = max(screen_error(scene, mesh, cam, W, H, samples=97, triangle_points=False).values())
    sparse = max(screen_error(scene, mesh, cam, W, H, samples=5, triangle_points=False).values())
    assert with_points >= 0.98 * dense and sparse < 0.9 * dense, (with_points, dense, sparse)


@pytest.mark.parametrize("name", ["teapot", "tri1", "tor"])
def test_world_tolerance_mode(data_dir, name):
    scene = bezcore.load(data_dir / f"{name}.bv")
    lo, hi = view_bounds(scene)
    tol = 2e-3 * float(np.linalg.norm(hi - lo))
    m = bezcore.tessellate(scene, tolerance=tol)
    assert m.stats["mode"] == "adaptive" and m.stats["tolerance"] == tol
    from bezcore.bench.tess_error import world_error

    worst = max(world_error(scene, m, samples=17).values())
    assert tol / 8 < worst <= tol, (worst, tol)


def test_uniform_mode_is_unchanged(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    assert len(bezcore.tessellate(scene, level=8).triangles) == 32 * 2 * 64
    assert bezcore.tessellate(scene).stats["mode"] == "uniform"


def test_bad_arguments(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    c = framed(scene)
    with pytest.raises(TypeError, match="level=N"):
        bezcore.tessellate(scene, 8)
    with pytest.raises(ValueError, match="tolerance_px"):
        bezcore.tessellate(scene, c, W, H, tolerance_px=0)
    with pytest.raises(ValueError, match="tolerance_px"):
        bezcore.tessellate(scene, c, W, H, tolerance_px=float("nan"))
    with pytest.raises(ValueError, match="width"):
        bezcore.tessellate(scene, c, 0, H)
    with pytest.raises(ValueError, match="max_level"):
        bezcore.tessellate(scene, c, W, H, max_level=0)
    with pytest.raises(ValueError, match="tolerance"):
        bezcore.tessellate(scene, tolerance=-1)
    with pytest.raises(ValueError, match="float32 or float64"):
        bezcore.tessellate(scene, c, W, H, dtype=np.float16)


def test_near_plane_clamp_and_cap_are_reported(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    lo, hi = view_bounds(scene)
    inside = bezcore.Camera((lo + hi) / 2, (lo + hi) / 2 + np.array([1.0, 0, 0]))
    # every part held to the tolerance (off_view="coarse" leaves the clamped pieces, all off
    # the view, out: test_parts_off_the_view_stay_coarse; one grid per patch, since "auto"
    # would cut the patches and cull the sub-patches at the near plane)
    m = bezcore.tessellate(scene, inside, 160, 120, max_level=24, off_view="exact", split=1)
    assert m.stats["near_clamped"] > 0
    assert m.stats["max_level"] <= 24
    assert m.stats["capped"] > 0


@pytest.mark.parametrize("name", ["teapot", "tor"])
def test_parts_off_the_view_stay_coarse(data_dir, name):
    """From inside the scene, pieces of patches reach the eye: held to the tolerance (off_view=
    "exact") they cap their patches at max_level. off_view="coarse" (the default with cull)
    holds only what the view can show: far fewer triangles, every patch certified, the measured
    error (every sample whose surface or mesh point is on screen) within the tolerance, the
    closed torus still closed, and the image as the exact mesh gives it."""
    scene = bezcore.load(data_dir / f"{name}.bv")
    lo, hi = view_bounds(scene)
    cam = bezcore.Camera((lo + hi) / 2, (lo + hi) / 2 + np.array([1.0, 0, 0]))
    w, h = 160, 120
    # one grid per patch (split=1): what off_view alone does (sub-patches: test_sub_patches_*)
    exact = bezcore.tessellate(scene, cam, w, h, cull=False, off_view="exact", split=1)
    follows = bezcore.tessellate(scene, cam, w, h, cull=False, split=1)
    assert follows.stats["off_view"] == "exact" and exact.stats["off_view"] == "exact"  # follows cull
    coarse = bezcore.tessellate(scene, cam, w, h, cull=False, off_view="coarse", split=1)
    assert exact.stats["capped"] > 0
    assert coarse.stats["capped"] == 0 and coarse.stats["near_clamped"] == 0
    assert coarse.stats["uniform_level"] is not None
    assert len(coarse.triangles) < len(exact.triangles) / 10
    err = screen_error(scene, coarse, cam, w, h, samples=17)
    assert 0 < max(err.values()) <= 0.5, err
    if name == "tor":  # no crack: no edge on one triangle only (off the view, whole half tubes at
        # one segment each make the same quad twice, so a few edges have four)
        uses = welded_edge_uses(coarse)
        assert np.all(uses % 2 == 0) and np.mean(uses == 2) > 0.99
        assert np.all(welded_edge_uses(exact) == 2)
    default = bezcore.tessellate(scene, cam, w, h)
    assert default.stats["off_view"] == "coarse" and len(default.triangles) <= len(coarse.triangles)
    kw = dict(camera=cam, shadows=False, ssao=False)
    a, b = bezcore.render(coarse, w, h, **kw), bezcore.render(exact, w, h, **kw)
    assert np.array_equal(a.patch_id >= 0, b.patch_id >= 0)
    mse = np.mean((a.rgb.astype(np.float64) - b.rgb.astype(np.float64)) ** 2)
    assert mse == 0 or 10 * np.log10(255.0 ** 2 / mse) >= 50
    for kw in (dict(camera=cam), dict(level=4), dict(tolerance=0.1)):
        with pytest.raises(ValueError, match="off_view"):
            bezcore.tessellate(scene, off_view="none", **kw)


def test_render_holds_parts_off_the_view_for_shadows_and_stereo(data_dir):
    """Shadow maps see what the view does not: render holds the parts off the view to
    shadow-map texels then (test_off_view_tolerance), and otherwise (culling or not) only the
    view; each eye of an anaglyph has its own mesh, held the same way."""
    scene = bezcore.load(data_dir / "teapot.bv")
    c = bezcore.Camera((250, -150, 120), (120, 0, 50), fov=20)
    mode = lambda **kw: bezcore.render(scene, 96, 72, camera=c, ssao=False, **kw).stats["tessellation"]["off_view"]
    assert isinstance(mode(), float) and mode() > 0  # the default lights cast shadows
    assert mode(shadows=False) == "coarse" and mode(shadows=False, cull=False) == "coarse"
    assert mode(shadows=False, anaglyph=True) == "coarse"


def test_cli_tessellate_and_render_adaptive(tmp_path, capsys):
    import json

    from bezcore.cli import main

    out = tmp_path / "t.ply"
    assert main(["tessellate", "example:teapot", "-o", str(out), "--tolerance", "1.0", "--size", "320x240",
                 "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["mode"] == "adaptive" and d["tolerance_px"] == 1.0 and out.stat().st_size > 0
    scene = bezcore.load(bezcore.examples.path("teapot"))
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=320 / 240)
    mesh = bezcore.tessellate(scene, cam, 320, 240, tolerance_px=1.0)
    assert d["triangles"] == len(mesh.triangles) and d["uniform_level"] == mesh.stats["uniform_level"] > 0
    assert d["capped"] == d["unbounded"] == 0
    assert main(["tessellate", "example:teapot", "-o", str(out), "--tolerance", "1.0", "--size", "320x240",
                 "--no-tight-bounds", "--json"]) == 0
    loose = bezcore.tessellate(scene, cam, 320, 240, tolerance_px=1.0, tight_bounds=False)
    assert json.loads(capsys.readouterr().out)["triangles"] == len(loose.triangles) != len(mesh.triangles)
    assert main(["tessellate", "example:teapot", "-o", str(out), "--camera", "300,-300,200,0,0,60", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["mode"] == "adaptive"
    assert main(["tessellate", "example:teapot", "-o", str(out), "--camera", "1,2,3"]) != 0
    assert "--camera wants" in capsys.readouterr().err
    png = tmp_path / "r.png"
    assert main(["render", "example:teapot", "-o", str(png), "--size", "96x72", "--tolerance", "2", "--no-ssao",
                 "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["frames"][0]["tessellation"]["mode"] == "adaptive"
    assert r["frames"][0]["tessellation"]["tolerance_px"] == 2.0


def test_reversed_and_transposed_neighbours_stay_watertight(data_dir, rng):
    """The torus with every patch reversed in u and/or transposed (so shared sides run the
    other way in one of their two patches) still welds into a closed edge-manifold mesh."""
    scene = bezcore.load(data_dir / "tor.bv")
    b = scene.buckets[0]
    nets = []
    for p in b.points:
        q = p[::-1] if rng.random() < 0.5 else p
        nets.append(np.ascontiguousarray(q.transpose(1, 0, 2)) if rng.random() < 0.5 else np.ascontiguousarray(q))
    text = ""
    for q in nets:
        m, n = q.shape[0] - 1, q.shape[1] - 1
        text += f"8\n{m} {n}\n" + "\n".join(" ".join(repr(float(c)) for c in r) for r in q.reshape(-1, 4)) + "\n"
    mixed = bezcore.loads(text)
    for az in (10.0, 130.0, 250.0):
        cam = bezcore.Camera.frame(view_bounds(mixed), azimuth=az, elevation=35, aspect=W / H)
        m = bezcore.tessellate(mixed, cam, W, H, tolerance_px=0.7, cull=False)
        assert np.all(welded_edge_uses(m) == 2)
    # close by and from inside, with the parts off the view coarse: still no crack (an edge on
    # one triangle only), though coarse half tubes may make the same quad twice
    lo, hi = view_bounds(mixed)
    coarse = 0
    for k in range(8):
        base = bezcore.Camera.frame((lo, hi), azimuth=float(rng.uniform(0, 360)), elevation=float(rng.uniform(-80, 80)))
        target = lo + rng.uniform(0.2, 0.8, 3) * (hi - lo)
        cam = bezcore.Camera(target + [0.05, 0.15, 0.3][k % 3] * (base.eye - base.target), target, fov=base.fov)
        m = bezcore.tessellate(mixed, cam, 160, 120, cull=False, off_view="coarse")
        assert np.all(welded_edge_uses(m) % 2 == 0)
        coarse += int((m.stats["interior_levels"] == 1).any())
    assert coarse >= 4  # the views did leave patches coarse


def test_wireframe_keeps_back_faces(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    c = framed(scene, 1.0, elevation=60)
    f = bezcore.render(scene, 96, 72, camera=c, shadows=False, ssao=False, two_sided=False, wireframe=True)
    assert f.stats["tessellation"]["culled_backface"] == 0
    g = bezcore.render(scene, 96, 72, camera=c, shadows=False, ssao=False, two_sided=False)
    assert g.stats["tessellation"]["culled_backface"] > 0


def test_contradictory_modes_are_refused(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    with pytest.raises(ValueError, match="not both"):
        bezcore.tessellate(scene, framed(scene), W, H, tolerance=0.1)
    with pytest.raises(ValueError, match="give one"):
        bezcore.tessellate(scene, level=4, tolerance=0.1)
    m = bezcore.tessellate(scene, framed(scene), W, H, tolerance_px=np.float32(0.5))
    assert m.stats["mode"] == "adaptive"


def _bicubic_with_inner_weight(w):
    """A curved rational bicubic, homogeneous, all weights 1 but the inner point (1, 1)."""
    net = np.zeros((1, 4, 4, 4))
    for i in range(4):
        for j in range(4):
            net[0, i, j, :3] = i, j, 0.3 * (i - 1.5) ** 2 - 0.2 * (j - 1.5) ** 2
            net[0, i, j, 3] = 1.0
    net[0, 1, 1] *= w if w != 0 else 1.0
    net[0, 1, 1, 3] = w
    return bezcore.Scene.from_patches(net)


@pytest.mark.parametrize("w", [-0.5, -1.0])
def test_negative_weight_net_positive_on_its_domain_is_bounded(w):
    # The weight function stays positive (the evaluator takes it); its 4 x 4 pieces have positive
    # weights, so the patch gets a certified level rather than the fallback, and keeps to it.
    scene = _bicubic_with_inner_weight(w)
    cam = bezcore.Camera((6, -7, 5), (1.5, 1.5, 0))
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5)
    assert mesh.stats["unbounded"] == 0
    err = screen_error(scene, mesh, cam, W, H, samples=65)
    assert 0 < max(err.values()) <= 0.5


def _half_cylinders(z_cuts=(0.0, 1.0, 2.0)):
    """A closed circle of radius 1 about the z axis made of two semicircles, each with its middle
    point at infinity (weights 1, 0, 1), swept along z between the cuts: rational (2, 1) patches.
    The upper rows run the other way round in u and v (same orientation), so the shared seams
    at the inner cuts meet reversed."""
    nets = []
    for k in range(len(z_cuts) - 1):
        for half in (1.0, -1.0):
            net = np.zeros((3, 2, 4))
            for j, z in enumerate(z_cuts[k:k + 2]):
                net[0, j] = [half, 0, z, 1]
                net[1, j] = [0, half, 0, 0]
                net[2, j] = [-half, 0, z, 1]
            if k % 2:
                net = net[::-1, ::-1]
            nets.append(net)
    return bezcore.Scene.from_patches(np.array(nets))


def test_zero_weight_nets_are_bounded_and_watertight(rng):
    # A point at infinity has no Euclidean point to bound; the net of one degree more describes
    # the same surface with positive weights, so the patches get certified levels, keep to
    # them, and the seams where both neighbours raise the same side close.
    scene = _half_cylinders()
    for _ in range(6):
        cam = random_view(rng, scene, W / H)
        tol = float(rng.choice([0.25, 0.5, 1.0]))
        mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol, cull=False)
        assert mesh.stats["unbounded"] == 0 and mesh.stats["capped"] == 0
        worst = max(screen_error(scene, mesh, cam, W, H, samples=49).values())
        assert tol / 4 < worst <= tol, (tol, worst)
        # the v direction is straight: one segment along the axis per patch, not the fallback's 32
        assert np.all(mesh.stats["interior_levels"][:, 1] == 1)
        counts = welded_edge_uses(mesh)
        assert counts.max() == 2
        t = mesh.weld()
        e = np.sort(np.concatenate([t.triangles[:, [0, 1]], t.triangles[:, [1, 2]], t.triangles[:, [2, 0]]]), axis=1)
        edges, uses = np.unique(e, axis=0, return_counts=True)
        z = t.vertices[edges[uses == 1]][..., 2]  # open edges: only the two end circles
        assert np.all((np.abs(z) < 1e-6) | (np.abs(z - 2) < 1e-6))
    # random rational patches with an inner point at infinity (1 px: their meshes are large)
    for _ in range(4):
        net = random_patch(rng, "rational")
        i, j = int(rng.integers(1, net.shape[0] - 1)), int(rng.integers(0, net.shape[1]))
        net[i, j] = [*rng.normal(0, 0.1, 2), rng.normal(0, 0.2), 0.0]
        one = bezcore.Scene.from_patches(net[None])
        cam = random_view(rng, one, W / H)
        mesh = bezcore.tessellate(one, cam, W, H, tolerance_px=1.0)
        assert mesh.stats["unbounded"] == 0
        assert max(screen_error(one, mesh, cam, W, H, samples=33).values()) <= 1.0


def _arc_sweep(sign=1.0):
    """A semicircle in v (weights 1, 0, 1: its middle point at infinity) swept along a bent
    quadratic in u, times `sign` (-1: the same surface, every weight negated or zero), and a
    strip of weights `sign` beside it, from its side v = 0 (the strip's v = 1) out to y = 2."""
    sweep = np.zeros((3, 3, 4))
    for i in range(3):
        x, z = i / 2, 0.3 * (i - 1) ** 2
        sweep[i, 0] = [x, 1, z, 1]
        sweep[i, 1] = [0, 0, 1, 0]
        sweep[i, 2] = [x, -1, z, 1]
    strip = np.zeros((3, 2, 4))
    strip[:, 1] = sweep[:, 0]
    strip[:, 0] = sweep[:, 0] + [0, 1, 0, 0]
    return bezcore.Scene.from_patches(sign * sweep[None], sign * strip[None])


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_zero_weights_inside_the_columns_and_negated_nets_are_bounded(sign):
    # zeros on every row's middle column take a raise in v (in u they never clear), and a net
    # whose weights are all <= 0 is the same surface as its negative: its sides agree with a
    # neighbour whose weights are all negative (a crack before: levels 32 against 1)
    scene = _arc_sweep(sign)
    cam = bezcore.Camera((2.5, -3, 2.5), (0.3, 0, 0.3))
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5, cull=False)
    assert mesh.stats["unbounded"] == 0 and mesh.stats["capped"] == 0
    assert max(screen_error(scene, mesh, cam, W, H, samples=49).values()) <= 0.5
    levels = mesh.stats["edge_levels"]
    assert levels[0][0] == levels[1][2]  # the sweep's v = 0 is the strip's v = 1
    assert welded_edge_uses(mesh).max() == 2
    if sign < 0:
        same = bezcore.tessellate(_arc_sweep(1.0), cam, W, H, tolerance_px=0.5, cull=False)
        assert np.array_equal(levels, same.stats["edge_levels"])
        assert np.array_equal(mesh.stats["interior_levels"], same.stats["interior_levels"])


def test_ruled_patch_between_a_straight_side_and_a_curve_keeps_the_tolerance():
    # A planar ruled patch, degree (1, 2), between a straight side (u = 0, level 1) and a
    # parabola (u = 1): S_vv grows from 0 at the straight side, which the side's own level
    # cannot see. The grid gets 1 x 92 cells; a strip a quarter cell wide (a quarter of the
    # patch) measured 1.25 px at every tolerance, 2.37 px with the parabola lifted, until thin
    # lines came nearer the side; a width from a model of that growth still left the lifted
    # one at 0.353 px for 0.25. The strips' own bound (stitch_certified) holds both.
    net = np.array([[[-0.5, 1, 0.3], [-0.5, 0, 0.3], [-0.5, -1, 0.3]],
                    [[0.0, 1, 0.3], [-0.5, 0, 0.3], [0.0, -1, 0.3]]])
    lifted = net.copy()
    lifted[1, 1, 2] = 0.8
    cam = bezcore.Camera((2.5, -3, 2.5), (0.3, 0, 0.3))
    for n in (net, lifted):
        scene = bezcore.Scene.from_patches(n[None])
        for tol in (0.25, 0.5, 2.0):
            mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol)
            assert mesh.stats["strips_uncertified"] == 0
            worst = max(screen_error(scene, mesh, cam, W, H, samples=65).values())
            assert tol / 4 < worst <= tol, (tol, worst)


def test_ruled_patch_quadratic_across_keeps_the_tolerance():
    # From a one-off sample of patches with a straight side: quadratic across, 1.26 times the
    # tolerance with the model's width (the growth of the curvature across taken as linear).
    net = np.array([[[0.188361, -0.417532, 1.296988], [0.22051, 0.115326, 0.380804]],
                    [[-1.158519, -1.260211, 0.54206], [0.33184, -0.437567, 0.808401]],
                    [[-2.505398, -2.102891, -0.212867], [-0.810501, -0.774904, -0.414343]]])
    cam = bezcore.Camera((-3.151182, 2.902365, 4.550487), (-1.137935, -0.993782, 0.441323))
    scene = bezcore.Scene.from_patches(net[None])
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.25)
    assert mesh.stats["strips_uncertified"] == 0
    assert max(screen_error(scene, mesh, cam, W, H, samples=49).values()) <= 0.25


@pytest.mark.parametrize("triangular", [False, True])
def test_random_ruled_patches_keep_the_tolerance(triangular):
    # Patches with one straight side (level 1) whose curvature grows away from it: before the
    # strips had their own bound, 110 of 200 such tensors went over the tolerance (up to 14
    # times), and 6 of 200 with a modelled width (benchmarks/tessellation_random_patches.py
    # --kinds ruled); with the thin rows a quarter cell from each side, 36 of 200 such
    # triangles, up to 2.3 times (--kinds ruled_triangle). Here a sample of each, each from a
    # random view: with the modelled width one of these tensors went to 1.5 times, with the
    # quarter-cell rows one of these triangles to 2.12 times (stitch_triangle_certified now
    # puts near rows beside the sides whose strip its bound does not certify).
    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(12):
        net = ruled_patch(rng, triangular)
        scene = bezcore.Scene.from_patches(net[None])
        cam = random_view(rng, scene, W / H)
        tol = float(rng.choice([0.25, 0.5, 1.0]))
        mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol)
        if mesh.stats["capped"] or mesh.stats["near_clamped"] or mesh.stats["patches_culled"]:
            continue
        assert mesh.stats["strips_uncertified"] == 0
        assert max(screen_error(scene, mesh, cam, W, H, samples=33).values()) <= tol
        checked += 1
    assert checked >= 9


def test_triangle_pieces_on_screen_when_the_net_reaches_behind_the_near_plane(data_dir):
    # tri1's cubics have a centre control point far off the surface. From Camera.frame the
    # one of patch 2 lies nearer the eye than the near plane, which is set from the surface,
    # so its net had no screen projection and took the world-space bound: level 41 here,
    # where a uniform level of 18 measures within 0.5 px on screen. Its 16 pieces are all in
    # front, and each is now projected and bounded on its own.
    scene = bezcore.load(data_dir / "tri1.bv")
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=W / H)
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5)
    levels = mesh.stats["interior_levels"][:, 0]
    assert levels[2] <= 30 and levels[2] < levels[0], levels
    assert mesh.stats["near_clamped"] == 0 and mesh.stats["strips_uncertified"] == 0
    assert max(screen_error(scene, mesh, cam, W, H, samples=33).values()) <= 0.5


def test_triangle_with_every_side_at_the_lattice_level_stays_within_the_tolerance():
    """A quarter of one of tri1's patches (cut at the midpoints twice) from half Camera.frame's
    distance: its three sides and its lattice all take level 12. The stitch then joined each
    side to the lattice's outer row, which cut each corner's two cells along the long diagonal,
    and the tessellator checks no strips where no side is coarser than the lattice: 0.58 px for
    0.5, reported certified. It is now the plain lattice, every triangle a cell. (The levels are
    those of the quotient bound on screen, tight_bounds=False: the numerator bound gives the
    sides 11.)"""
    net = np.array([[-2.25, -4.5, -4.5], [-3.25, -4.0, -5.0], [-4.0, -3.25, -5.0], [-4.5, -2.25, -4.5],
                    [-3.25, -5.0, -4.0], [-4.375, -4.375, -4.375], [-5.0, -3.25, -4.0], [-4.0, -5.0, -3.25],
                    [-5.0, -4.0, -3.25], [-4.5, -4.5, -2.25]])
    scene = bezcore.Scene.from_patches(net[None])
    cam = bezcore.Camera((7.228783406459218, -12.520620136898186, 6.741674123151421), (0.0, 0.0, 0.0), fov=40.0)
    mesh = bezcore.tessellate(scene, cam, 1024, 768, tight_bounds=False)
    assert list(mesh.stats["edge_levels"][0, :3]) == [12, 12, 12] and mesh.stats["interior_levels"][0, 0] == 12
    assert mesh.stats["strips_uncertified"] == 0 and len(mesh.triangles) == 144
    assert max(screen_error(scene, mesh, cam, 1024, 768, samples=17).values()) <= 0.5


def test_pieces_on_screen_when_the_net_reaches_behind_the_near_plane():
    # One control point of this random quartic-by-cubic lies behind the near plane, so the
    # patch's net has no screen projection; its sides' control points are all in front and
    # take their levels on screen, where world space cannot match them at any strip width: its
    # strips stayed uncertified until each strip piece was bounded on screen on its own, and
    # its interior took the world-space bound until each interior piece was too.
    net = np.array([
        [[-0.010041, -0.002472, 0.207256], [0.049004, 0.370363, 0.113939], [-0.158214, 0.715174, -0.85348],
         [0.044759, 0.925347, 0.004141]],
        [[0.379944, -0.044735, -0.144044], [0.240717, 0.322708, -0.373387], [0.206495, 0.642155, 1.114693],
         [0.233328, 0.977338, 0.085176]],
        [[0.597221, 0.064863, -0.206472], [0.482196, 0.426576, 0.957605], [0.432896, 0.514898, -0.019007],
         [0.359526, 1.105869, -0.076631]],
        [[0.862542, 0.013349, -1.106021], [0.864007, 0.35877, 0.328599], [0.748431, 0.692989, 0.549079],
         [0.91681, 1.074876, 1.050317]],
        [[0.96574, 0.055701, -0.559505], [1.057026, 0.207825, 0.57305], [0.891288, 0.736327, 0.770631],
         [0.916059, 0.90757, 0.396531]]])
    scene = bezcore.Scene.from_patches(net[None])
    cam = bezcore.Camera((1.221875, 1.265956, 2.78443), (0.473398, 0.51693, -0.064195), fov=40.0)
    lo, hi = view_bounds(scene)
    near = cam.near_for((lo + hi) / 2, np.linalg.norm(hi - lo) / 2)
    depth = (net.reshape(-1, 3) - cam.eye) @ ((cam.target - cam.eye) / np.linalg.norm(cam.target - cam.eye))
    assert depth.min() < near < np.sort(depth)[1]  # the premise: one point behind the near plane
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.25)
    assert mesh.stats["strips_uncertified"] == 0 and mesh.stats["near_clamped"] == 0
    assert max(screen_error(scene, mesh, cam, W, H, samples=33).values()) <= 0.25
    # The interior too: its 16 pieces are in front and each is bounded on screen on its own,
    # 83 x 47 cells, where the world-space bound took 105 x 88 (18,847 triangles, now 7,993).
    nu, nv = mesh.stats["interior_levels"][0]
    assert nu * nv < 0.5 * 105 * 88, (nu, nv)


def _zero_run_net():
    """A rational (10, 1) net whose weights in u are 1, 0 x 9, 1: the weight function (1 - u)^10 +
    u^10 is positive, but four raisings of the degree leave a zero."""
    net = np.zeros((1, 11, 2, 4))
    for i in range(11):
        for j in range(2):
            w = 1.0 if i in (0, 10) else 0.0
            net[0, i, j] = [i / 10 * w, j * w, 0.1 * (i % 3) * w if w else 0.05 * (i % 3), w]
    return bezcore.Scene.from_patches(net)


def test_zero_weights_elevation_cannot_clear_take_the_counted_fallback():
    scene = _zero_run_net()
    cam = bezcore.Camera((0.5, -3, 2), (0.5, 0.5, 0))
    mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5)
    assert mesh.stats["unbounded"] == 1
    assert mesh.stats["interior_levels"][0].tolist() == [32, 32]
    assert np.isfinite(mesh.vertices).all()
    assert bezcore.tessellate(_bicubic_with_inner_weight(1.0), cam, W, H).stats["unbounded"] == 0
    low = bezcore.tessellate(scene, cam, W, H, tolerance_px=0.5, max_level=8).stats  # the fallback keeps max_level
    assert low["edge_levels"].max() <= 8 and low["interior_levels"][0].tolist() == [8, 8]


def test_cli_tessellate_says_what_is_not_certified(tmp_path, capsys, data_dir):
    from bezcore.cli import main

    net = _zero_run_net().buckets[0].points[0].reshape(-1, 4)
    bv = tmp_path / "zero_weight.bv"
    bv.write_text("8 10 1\n" + "\n".join(" ".join(repr(float(x)) for x in p) for p in net) + "\n")
    assert main(["tessellate", str(bv), "-o", str(tmp_path / "t.ply"), "--tolerance", "0.5",
                 "--camera", "0.5,-3,2,0.5,0.5,0"]) == 0
    out = capsys.readouterr().out
    assert ("not certified within the tolerance: 0 patches capped at max_level, 0 reaching the near plane, "
            "1 without a bound, 0 with a strip") in out
    # from inside the teapot some patches' hulls reach the near plane (their depth is clamped,
    # so their level is not certified either), where every part is held to the tolerance ...
    teapot = ["tessellate", str(data_dir / "teapot.bv"), "-o", str(tmp_path / "t.ply"), "--tolerance", "0.5",
              "--camera", "0,0,30,0,100,30"]
    assert main(teapot + ["--off-view", "exact", "--split", "1"]) == 0
    out = capsys.readouterr().out
    assert "not certified within the tolerance" in out and " 0 reaching the near plane" not in out
    # (cut into sub-patches, as split="auto" does here, the part at the near plane is culled)
    assert main(teapot + ["--off-view", "exact", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["split"] > 1 and stats["near_clamped"] == 0 and stats["capped"] == 0
    # ... but those pieces all lie off the view: by default they need no level, and all is certified
    assert main(teapot + ["--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["off_view"] == "coarse" and stats["near_clamped"] == 0 and stats["capped"] == 0
    assert stats["uniform_level"] is not None


@pytest.mark.parametrize("name", ["teapot.bv", "cubeg2.bv", "tri1.bv", "cube.bv", "tp_poly.bv"])
def test_view_bounds_are_the_sampled_surface_bounds(data_dir, name):
    # the plain way: every sample point in float64, reduced together (view_bounds reduces per part)
    from bezcore.adaptive import BOUNDS_GRID
    from bezcore.evaluation import evaluate, evaluate_triangles

    scene = bezcore.load(data_dir / name)
    pts = [np.asarray(p.vertices, np.float64) for p in scene.polyhedra if len(p.vertices)]
    for b in scene.buckets:
        fn = evaluate_triangles if b.triangular else evaluate
        pts.append(fn(b.control_points(np.float32), grid=BOUNDS_GRID, dtype=np.float32).points.reshape(-1, 3))
    allp = np.concatenate([np.asarray(p, np.float64) for p in pts])
    lo, hi = view_bounds(scene)
    assert lo.dtype == hi.dtype == np.float64
    assert lo.tobytes() == allp.min(axis=0).tobytes() and hi.tobytes() == allp.max(axis=0).tobytes()
    for threads in (1, 3):  # the caller's thread count (tessellate, render pass theirs) changes no bit
        lo_t, hi_t = view_bounds(scene, threads)
        assert lo_t.tobytes() == lo.tobytes() and hi_t.tobytes() == hi.tobytes()


def test_levels_do_not_depend_on_the_scale_of_the_weights():
    # Homogeneous coordinates times one constant are the same surface. The numerator bounds take
    # w^3, which underflowed or overflowed for weights far from 1 (1e-100: a level too low, 1e300:
    # level 1); each net's weights are now scaled by a power of two first.
    net = np.zeros((1, 4, 4, 4))
    for i in range(4):
        for j in range(4):
            net[0, i, j] = i, j, 0.3 * (i - 1.5) ** 2 - 0.2 * (j - 1.5) ** 2, 1.0
    net[0, 1, 1] *= 3.0
    net[0, 2, 2] /= 3.0
    for split in (1, "auto"):  # one grid (a level over 100), and sub-patches (halved nets, then scaled)
        levels = set()
        for scale in (1.0, 1e-100, 1e-106, 1e110, 1e300):
            st = bezcore.tessellate(bezcore.Scene.from_patches(net * scale), tolerance=1e-3, split=split).stats
            levels.add((tuple(st["edge_levels"][0]), tuple(st["interior_levels"][0]), st["triangles"], st["split"]))
        assert len(levels) == 1
        assert next(iter(levels))[1][0] > 100 if split == 1 else next(iter(levels))[3] > 1


def test_weights_far_from_one_render_the_same_image():
    # The float32 copy of the control points (view bounds, uniform meshes, rendering) read weights
    # of 1e-100 as 0 ("the weight vanishes") and 1e300 as inf ("non-finite"). Patches with such
    # weights are now scaled by a power of two for that copy; the float64 points keep the user's.
    net = np.zeros((2, 4, 4, 4))
    for i in range(4):
        for j in range(4):
            net[:, i, j] = i, j, 0.3 * (i - 1.5) ** 2 - 0.2 * (j - 1.5) ** 2, 1.0
    net[0, 1, 1] *= 3.0
    net[1, :, :, 0] += 4.0
    net[1, 2, 1] *= 0.5
    ref = bezcore.render(bezcore.Scene.from_patches(net), width=64, height=48)
    assert (ref.rgb != ref.rgb[0, 0]).any()
    for scale in (2.0 ** -340, 2.0 ** 900, 1e-100, 1e300):
        scaled = net.copy()
        scaled[1] *= scale  # one patch far from 1, the other not: scaled per patch
        scene = bezcore.Scene.from_patches(scaled)
        for level in (None, 8):
            img = bezcore.render(scene, width=64, height=48, level=level)
            want = ref if level is None else bezcore.render(bezcore.Scene.from_patches(net), width=64, height=48, level=8)
            assert np.array_equal(img.rgb, want.rgb), (scale, level)
        assert np.array_equal(scene.buckets[0].points, scaled)  # the user's values are kept
    in_range = net * 2.0 ** 20
    assert weights_in_float32_range(in_range) is in_range


def test_subnormal_weights_are_scaled_in_two_steps():
    # A largest weight under 2^-1022 needs a scale over 2^1022 for the float32 copy: 2^1061 in
    # one step overflowed to inf (NaN points, refused as "beyond float32's range"). A dyadic net
    # times 2^-1060 is exact in float64 (subnormal, but no bit lost): the same surface, the same
    # meshes and images.
    net = np.zeros((1, 4, 4, 4))
    for i in range(4):
        for j in range(4):
            net[0, i, j] = i, j, (i * j % 3) / 8, 1.0 + (i == j == 1)
    tiny = net * 2.0 ** -1060
    assert np.array_equal(np.ldexp(tiny, 1060), net)
    assert np.array_equal(weights_in_float32_range(tiny), net / 4)  # its largest weight, 2, to 1/2
    a, b = bezcore.Scene.from_patches(net), bezcore.Scene.from_patches(tiny)
    assert np.array_equal(bezcore.tessellate(b, level=6).vertices, bezcore.tessellate(a, level=6).vertices)
    assert np.array_equal(bezcore.render(b, 64, 48, level=6).rgb, bezcore.render(a, 64, 48, level=6).rgb)
    # the adaptive mode and float64 meshes evaluate the scaled net too: evaluated as it is, its
    # subnormal sums lost bits (vertices 1e-4 of their size off)
    assert np.array_equal(bezcore.tessellate(b, level=6, dtype=np.float64).vertices,
                          bezcore.tessellate(a, level=6, dtype=np.float64).vertices)
    cam = bezcore.Camera.frame(view_bounds(a), aspect=4 / 3)
    assert np.array_equal(bezcore.tessellate(b, cam, 320, 240).vertices, bezcore.tessellate(a, cam, 320, 240).vertices)


def test_coordinates_too_large_for_the_bounds_are_capped_not_coarse():
    # At 1e200 the squares in the bounds overflow (inf - inf = NaN); a NaN bound used to be dropped
    # by the max over pieces (level 1, silently). Now it is no bound: capped, and counted.
    net = np.zeros((1, 4, 4, 3))
    for i in range(4):
        for j in range(4):
            net[0, i, j] = i, j, 0.3 * (i - 1.5) ** 2
    ok = bezcore.tessellate(bezcore.Scene.from_patches(net), tolerance=1e-3).stats
    assert ok["capped"] == 0 and ok["interior_levels"][0, 0] > 1
    # (the core's own levels: tessellate refuses a scene beyond float32's range, as its mesh is float32)
    far = bezcore.Scene.from_patches(net * 1e200)
    with pytest.raises(bezcore.EvaluationError, match="float32"):
        bezcore.tessellate(far, tolerance=1e197, max_level=16)
    huge = _buckets(far, None, 1e197, 16, True, False, False, math.inf, 1, 1)
    assert huge["totals"]["capped"] == 1 and huge["interior_levels"][0].tolist() == [16, 16]
