"""Sub-patches (tessellate's split=): every tensor-product patch cut into k x k sub-patches by
de Casteljau at 1/2, every triangular patch into the k^2 triangles of its lattice of step 1/k,
each with levels of its own. The mesh stays within the tolerance, its vertices lie on the patch
at their parameters, shared sides stay crack-free (the torus closed, also with neighbours
reversed and transposed; a prism of triangles and quads closed), and split="auto" cuts only
while the sub-patches average fine grids and the count falls, leaving far views as they were,
bit for bit."""
import itertools
from pathlib import Path

import numpy as np
import pytest

import bezcore
from bezcore.adaptive import (AUTO_SPLIT_MAX, AUTO_SPLIT_SUB_PATCHES, AUTO_SPLIT_TRIANGLE_WEIGHT, AUTO_SPLIT_TRIANGLES,
                              auto_split_weight, view_bounds)
from bezcore.bench.tess_error import screen_error, world_error
from bezcore.evaluation import evaluate
from bezcore.scene import triangle_degree
from test_adaptive_tessellation import _half_cylinders, framed, welded_edge_uses
from test_render_raster import _inside_any

W, H = 640, 480


@pytest.mark.parametrize("name", ["teapot", "cubeg2", "tor"])
@pytest.mark.parametrize("split", [2, 4])
def test_sub_patches_keep_the_tolerance(data_dir, name, split):
    scene = bezcore.load(data_dir / f"{name}.bv")
    for scale in (0.6, 1.0):
        cam = framed(scene, scale)
        m = bezcore.tessellate(scene, cam, W, H, split=split)
        assert m.stats["split"] == split and m.stats["capped"] == 0
        worst = max(screen_error(scene, m, cam, W, H, samples=17).values())
        assert 0.1 < worst <= 0.5, (scale, worst)
    lo, hi = view_bounds(scene)
    tol = 2e-3 * float(np.linalg.norm(hi - lo))
    m = bezcore.tessellate(scene, tolerance=tol, split=split)
    assert 0 < max(world_error(scene, m, samples=17).values()) <= tol


def test_sub_patch_vertices_lie_on_their_patch_at_their_parameters(data_dir):
    """Mesh.uv is in the parameters of the file's patch: each vertex is that patch's point there
    (float64 evaluation of the whole patch, independent of the split)."""
    scene = bezcore.load(data_dir / "tor.bv")  # rational
    m = bezcore.tessellate(scene, framed(scene, 0.5), W, H, split=4)
    b = scene.buckets[0]
    radius = float(np.linalg.norm(np.subtract(*view_bounds(scene))))
    for p, net in zip(b.patch_index, b.points):
        verts = np.unique(m.triangles[m.patch_ids == p])
        ref = evaluate(net[None], uv=m.uv[verts].astype(np.float64), dtype=np.float64).points.reshape(-1, 3)
        assert np.max(np.abs(ref - m.vertices[verts])) < 1e-6 * radius
        # every side of the patch is cut into its edge level's segments (summed over the sub-patches)
        uv = m.uv[verts]
        for s, (axis, at) in enumerate(((1, 0.0), (0, 1.0), (1, 1.0), (0, 0.0))):
            on = uv[uv[:, axis] == at][:, 1 - axis]
            assert len(np.unique(on)) == m.stats["edge_levels"][p, s] + 1


@pytest.mark.parametrize("split", [2, 4, 16])  # ("auto" goes up to 64 where sub-patches stay fine)
def test_sub_patches_of_the_torus_stay_watertight(data_dir, rng, split):
    scene = bezcore.load(data_dir / "tor.bv")
    w, h = 72, 56
    for _ in range(8):
        cam = bezcore.Camera.frame(view_bounds(scene), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=w / h, margin=rng.uniform(0.6, 1.2))
        mesh = bezcore.tessellate(scene, cam, w, h, tolerance_px=float(rng.uniform(0.3, 3.0)), cull=False,
                                  split=split)
        assert np.all(welded_edge_uses(mesh) == 2)
        f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo", two_sided=False)
        inside = _inside_any(mesh, cam, w, h)
        assert inside.sum() > 100 and not (inside & (f.patch_id < 0)).any()


def reoriented(patches, rng):
    """The tensor patches (control-point arrays) as a scene read from .bv text, each at random
    reversed (rows in the other order) and transposed (u and v swapped): neighbours then hold
    their shared sides the other way round. Kind 8 (rational) for homogeneous points, else 5."""
    text = ""
    for p in patches:
        q = p[::-1] if rng.random() < 0.5 else p
        q = np.ascontiguousarray(q.transpose(1, 0, 2) if rng.random() < 0.5 else q)
        kind, dim = (8, 4) if q.shape[-1] == 4 else (5, 3)
        text += f"{kind}\n{q.shape[0] - 1} {q.shape[1] - 1}\n" + "\n".join(
            " ".join(repr(float(c)) for c in r) for r in q.reshape(-1, dim)) + "\n"
    return bezcore.loads(text)


def test_sub_patches_of_reversed_and_transposed_neighbours_stay_watertight(data_dir, rng):
    """Neighbours holding their shared side the other way round (reversed, or u and v swapped)
    cut it into the same halves: still closed after welding by exact position."""
    mixed = reoriented(bezcore.load(data_dir / "tor.bv").buckets[0].points, rng)
    for split in (2, 4, 8, 16):
        for az in (10.0, 250.0):
            cam = bezcore.Camera.frame(view_bounds(mixed), azimuth=az, elevation=35, aspect=W / H)
            m = bezcore.tessellate(mixed, cam, W, H, tolerance_px=0.7, cull=False, split=split)
            assert np.all(welded_edge_uses(m) == 2), (split, az)
    # from inside, with the parts off the view coarse: no crack (an edge on one triangle only)
    lo, hi = view_bounds(mixed)
    cam = bezcore.Camera((lo + hi) / 2, (lo + hi) / 2 + np.array([1.0, 0.2, 0]))
    m = bezcore.tessellate(mixed, cam, 160, 120, cull=False, off_view="coarse")
    assert m.stats["split"] > 1 and np.all(welded_edge_uses(m) % 2 == 0)


def fine_on_average(mesh):
    """Whether the mesh's sub-patches not culled average AUTO_SPLIT_TRIANGLES or more (the
    scenes here have no polyhedra: every triangle is a patch's; the meshes culled, so the
    count is the one "auto" chose on)."""
    return len(mesh.triangles) >= AUTO_SPLIT_TRIANGLES * mesh.stats["sub_patches_kept"]


def test_closed_polynomial_surface_stays_watertight_with_tight_bounds(data_dir, rng):
    """hex.bv is closed and polynomial: its sides' levels on screen come from the numerator
    bound (tight_bounds, tessellate's default), which both patches on a side run alike, with
    neighbours reversed or transposed too, at one grid per patch, with sub-patches and "auto"."""
    mixed = reoriented(bezcore.load(data_dir / "hex.bv").buckets[0].points, rng)
    for _ in range(4):
        cam = bezcore.Camera.frame(view_bounds(mixed), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=W / H, margin=rng.uniform(0.6, 1.2))
        for split in (1, 4, "auto"):
            m = bezcore.tessellate(mixed, cam, W, H, tolerance_px=float(rng.uniform(0.25, 1.0)), cull=False,
                                   split=split)
            assert np.all(welded_edge_uses(m) == 2), split


def half_rational_hex(data_dir, rng):
    """hex.bv (closed, polynomial) with about half its patches made rational: weights that vary
    inside each and stay one value along its sides (1, 2 or 0.5, so that x w / w is x exactly),
    so that every side is still the polynomial curve the neighbour has; neighbours reoriented."""
    patches = []
    for p in bezcore.load(data_dir / "hex.bv").buckets[0].points:
        if rng.random() < 0.5:
            w = np.full(p.shape[:2], float(rng.choice([1.0, 2.0, 0.5])))
            w[1:-1, 1:-1] *= rng.uniform(0.5, 2.0, (p.shape[0] - 2, p.shape[1] - 2))
            p = np.concatenate([p * w[..., None], w[..., None]], axis=-1)
        patches.append(p)
    mixed = reoriented(patches, rng)
    assert {b.points.shape[-1] for b in mixed.buckets} == {3, 4}
    return mixed


def test_polynomial_and_rational_patches_share_sides_without_cracks(data_dir, rng):
    """A rational side of one weight takes its level and its vertices as a polynomial side
    does (half_rational_hex): still closed after welding, with render's options (tight_bounds
    off) as with tessellate's, with sub-patches, and no background shows through when
    rasterized."""
    mixed = half_rational_hex(data_dir, rng)
    for _ in range(3):
        cam = bezcore.Camera.frame(view_bounds(mixed), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=W / H, margin=rng.uniform(0.6, 1.2))
        for tight in (False, True):
            for split in (1, 4, "auto"):
                m = bezcore.tessellate(mixed, cam, W, H, tolerance_px=float(rng.uniform(0.25, 1.0)), cull=False,
                                       split=split, tight_bounds=tight)
                assert np.all(welded_edge_uses(m) == 2), (tight, split)
    # rasterized, render's mesh (one grid per patch, the quotient bound alone) shows no background
    # (reoriented patches face either way: both sides drawn; a small image, as _inside_any is slow)
    w, h = 96, 72
    mesh = bezcore.tessellate(mixed, cam, w, h, cull=False, split=1, tight_bounds=False)
    f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo", two_sided=True)
    inside = _inside_any(mesh, cam, w, h)
    assert inside.sum() > 100 and not (inside & (f.patch_id < 0)).any()


def test_sub_patches_of_a_rational_side_of_weight_3_match_a_polynomial_neighbour(rng):
    """A rational side of one weight that is not a power of two (3), whose Euclidean points x w / w
    are the polynomial neighbour's points exactly: its sub-patch sides are cut from the Euclidean net
    (halving x w and dividing gave other last bits at split 2 and 4), and the sub-patch corners
    on it are its points, so the two sides carry the same float64 vertices at every split (a
    review's case)."""
    m = 3
    grid = np.stack(np.meshgrid(np.arange(m + 1) / m, np.arange(m + 1) / m, indexing="ij"), -1)
    for _ in range(6):
        a = np.concatenate([grid, 0.3 * np.sin(grid.sum(-1, keepdims=True))], -1) + rng.uniform(-0.05, 0.05, (4, 4, 3))
        b = np.concatenate([grid + [1, 0], 0.3 * np.cos(grid.prod(-1, keepdims=True))], -1) + rng.uniform(-0.05, 0.05, (4, 4, 3))
        w = np.full((m + 1, m + 1), 3.0)
        w[1:-1, 1:-1] *= rng.uniform(0.5, 2.0, (m - 1, m - 1))
        r = np.concatenate([b * w[..., None], w[..., None]], -1)
        r[0, :, :3] = a[m] * 3.0
        a[m] = r[0, :, :3] / 3.0  # the neighbour's side: the rational side's Euclidean points
        scene = bezcore.Scene.from_patches(a[None], r[None])
        cam = bezcore.Camera.frame(view_bounds(scene), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-60, 60),
                                   aspect=W / H)
        for split in (1, 2, 4):
            mesh = bezcore.tessellate(scene, cam, W, H, cull=False, split=split, tight_bounds=False, dtype=np.float64)
            side = []
            for p, at in ((0, 1.0), (1, 0.0)):
                v = np.unique(mesh.triangles[mesh.patch_ids == p])
                side.append(np.unique(mesh.vertices[v[mesh.uv[v, 0] == at]], axis=0))
            assert len(side[0]) > m and np.array_equal(side[0], side[1]), split


def test_sub_patch_sides_of_one_weight_inside_a_patch_stay_on_the_surface(rng):
    """Weights that vary along u only make every sub-patch side across v one weight, inside the
    patch too: those inside take their points from the rational net's halves (the Euclidean
    net's halves are another curve there), so every vertex is the surface's point at its (u, v)."""
    net = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    net = np.concatenate([net, rng.uniform(-0.3, 0.3, (4, 4, 1))], -1)
    w = np.array([1.0, 0.3, 2.5, 1.0])[:, None] * np.ones((1, 4))
    rational = np.concatenate([net * w[..., None], w[..., None]], -1)
    scene = bezcore.Scene.from_patches(rational[None])
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=W / H)
    for split in (2, 4):
        m = bezcore.tessellate(scene, cam, W, H, cull=False, split=split, dtype=np.float64)
        ref = evaluate(rational[None], uv=m.uv.astype(np.float64), dtype=np.float64).points.reshape(-1, 3)
        assert np.max(np.abs(ref - m.vertices)) < 1e-6, split


def test_a_rational_side_collapsed_to_a_point_is_that_point_in_every_sub_patch(rng):
    """A rational side collapsed to one point, its weights varying along it: the sub-patch
    sides on it, whose homogeneous halves divided need not be equal, and the sub-patch corners
    on it are the point itself, bit for bit (a review's case: 2 of 4 and 6 of 8 were not)."""
    net = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    net = np.concatenate([net, rng.uniform(-0.3, 0.3, (4, 4, 1))], -1)
    net[0] = [0.1, 0.7, 0.3]
    w = rng.uniform(0.5, 3.0, (4, 4))
    rational = np.concatenate([net * w[..., None], w[..., None]], -1)
    apex = rational[0, :, :3] / rational[0, :, 3:]
    assert np.all(apex == apex[0])  # (the side is one point as read)
    scene = bezcore.Scene.from_patches(rational[None])
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=W / H)
    for split in (1, 2, 4):
        m = bezcore.tessellate(scene, cam, W, H, cull=False, split=split, dtype=np.float64)
        v = np.unique(m.triangles)
        on = v[m.uv[v, 0] == 0.0]
        assert len(on) > split and np.array_equal(m.vertices[on], np.broadcast_to(apex[0], (len(on), 3))), split


def test_sub_patches_kept_are_those_with_triangles(data_dir):
    """stats["sub_patches_kept"] (what "auto" averages over, on culled meshes) counts the
    sub-patches not culled:
    every one of them, without culling; from close by, the (patch, sub-square) pairs that hold
    a triangle's centre (in the file's patch parameters)."""
    scene = bezcore.load(data_dir / "teapot.bv")
    for k in (1, 2, 4):
        whole = bezcore.tessellate(scene, framed(scene), W, H, split=k, cull=False)
        assert whole.stats["sub_patches_kept"] == 32 * k * k
        m = bezcore.tessellate(scene, framed(scene, 0.25), W, H, split=k)
        centre = m.uv[m.triangles].astype(np.float64).mean(axis=1)
        cell = np.minimum(np.floor(centre * k), k - 1).astype(np.int64)
        held = {(int(p), int(a), int(b)) for p, (a, b) in zip(m.patch_ids, cell)}
        assert m.stats["sub_patches_kept"] == len(held) < 32 * k * k


def test_auto_split_leaves_far_views_and_cuts_close_ones(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    far = framed(scene, 4.0)  # (32 grids of 61 triangles on average; from 3x they average 82)
    auto, one = bezcore.tessellate(scene, far, W, H), bezcore.tessellate(scene, far, W, H, split=1)
    assert one.stats["sub_patches_kept"] == 32 and not fine_on_average(one)
    assert auto.stats["split"] == 1 and auto.stats["split_tried"] == {1: len(one.triangles)}
    for key in ("vertices", "normals", "triangles", "patch_ids", "uv"):
        assert getattr(auto, key).tobytes() == getattr(one, key).tobytes()
    # (from 0.15x most sub-patches are culled: over all of them k = 2 would average 83
    # triangles, over those kept 463, so "auto" goes on to k = 4)
    for scale in (1.0, 0.25, 0.15):
        close = framed(scene, scale)
        auto = bezcore.tessellate(scene, close, W, H)
        k, tried = auto.stats["split"], auto.stats["split_tried"]
        assert k > 1 and tried[k] == len(auto.triangles) == min(tried.values())
        # each k tried was cut further because its sub-patches averaged fine grids, and the
        # last one tried stopped the doubling: at the limit, coarse on average, or no fewer
        meshes = {j: bezcore.tessellate(scene, close, W, H, split=j) for j in tried}
        assert all(len(meshes[j].triangles) == n for j, n in tried.items())
        assert all(fine_on_average(meshes[j]) for j in tried if j < max(tried))
        last = max(tried)
        assert (last == AUTO_SPLIT_MAX or 32 * (2 * last) ** 2 > AUTO_SPLIT_SUB_PATCHES
                or not fine_on_average(meshes[last]) or tried[last] >= tried[last // 2])
        assert meshes[k].triangles.tobytes() == auto.triangles.tobytes()
        assert len(auto.triangles) < 0.85 * tried[1]
        assert max(screen_error(scene, auto, close, W, H, samples=17).values()) <= 0.5


def test_auto_split_tries_no_k_beyond_its_sub_patch_budget(data_dir, monkeypatch):
    """Every sub-patch is cut and tested for culling, kept or not, so "auto" tries no k whose
    sub-patches over the scene would pass AUTO_SPLIT_SUB_PATCHES. From inside the teapot its
    sub-patches are fine on average at k = 4, so "auto" tries 8; with the budget at 4 x 4 per
    patch it stops at 4, with the same count there."""
    import bezcore.adaptive

    teapot = bezcore.load(data_dir / "teapot.bv")
    lo, hi = view_bounds(teapot)
    c = (lo + hi) / 2
    cam = bezcore.Camera(c, c + np.array([1.0, 0, 0]), fov=bezcore.Camera.frame((lo, hi), aspect=4 / 3).fov)
    free = bezcore.tessellate(teapot, cam, 1024, 768).stats["split_tried"]
    assert 8 in free and fine_on_average(bezcore.tessellate(teapot, cam, 1024, 768, split=4))
    assert 32 * 16 ** 2 <= AUTO_SPLIT_SUB_PATCHES  # (the budget would let it try 16 too)
    monkeypatch.setattr(bezcore.adaptive, "AUTO_SPLIT_SUB_PATCHES", 32 * 4 ** 2)
    held = bezcore.tessellate(teapot, cam, 1024, 768)
    assert held.stats["split"] == 4 and held.stats["split_tried"] == {j: free[j] for j in (1, 2, 4)}


def test_auto_split_keeps_the_coarser_k_where_a_cut_adds_triangles():
    """Four half cylinders (rational, straight along z) at 1024 x 768: one grid each averages
    over AUTO_SPLIT_TRIANGLES, so "auto" tries k = 2, which has more; it keeps k = 1, bit for bit."""
    scene = _half_cylinders()
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=1024 / 768)
    auto, one = bezcore.tessellate(scene, cam, 1024, 768), bezcore.tessellate(scene, cam, 1024, 768, split=1)
    tried = auto.stats["split_tried"]
    assert fine_on_average(one) and sorted(tried) == [1, 2] and tried[2] > tried[1] == len(one.triangles)
    assert auto.stats["split"] == 1 and auto.triangles.tobytes() == one.triangles.tobytes()
    assert auto.vertices.tobytes() == one.vertices.tobytes()


def test_auto_split_counts_what_a_whole_exact_mesh_holds(data_dir):
    """Kept whole and exact (as render keeps a mesh for shadows), the parts off the view count
    in full: a patch at the near plane stays capped in every sub-patch there, so "auto" does
    not cut; with culling, the same view is cut and the capped parts are culled."""
    scene = bezcore.load(data_dir / "teapot.bv")
    cam = framed(scene, 0.1, w=160, h=120)
    whole = dict(cull=False, off_view="exact")
    auto = bezcore.tessellate(scene, cam, 160, 120, **whole)
    assert auto.stats["capped"] > 0 and fine_on_average(auto)
    assert auto.stats["split"] == 1 and auto.stats["split_tried"] == {1: len(auto.triangles)}
    assert len(bezcore.tessellate(scene, cam, 160, 120, split=2, **whole).triangles) > len(auto.triangles)
    culled = bezcore.tessellate(scene, cam, 160, 120, off_view="exact")
    assert culled.stats["split"] > 1 and culled.stats["capped"] == 0 and len(culled.triangles) < len(auto.triangles) / 10


def test_split_with_bad_values_is_refused(data_dir):
    teapot = bezcore.load(data_dir / "teapot.bv")
    for bad in (0, 3, 128, True, "2", 2.0, None):
        with pytest.raises(ValueError, match="split"):
            bezcore.tessellate(teapot, framed(teapot), W, H, split=bad)
    # outside the adaptive mode split= means nothing: refused, not ignored
    with pytest.raises(ValueError, match="split"):
        bezcore.tessellate(teapot, level=8, split=2)
    with pytest.raises(ValueError, match="split"):
        bezcore.tessellate(teapot, split=4)  # no camera, no tolerance: uniform
    assert bezcore.tessellate(teapot, level=8, split=1).stats["mode"] == "uniform"
    with pytest.raises(ValueError, match="split"):
        bezcore.render(teapot, 64, 48, level=4, split=2)
    with pytest.raises(ValueError, match="split"):
        bezcore.render(bezcore.tessellate(teapot, level=4), 64, 48, split="auto")


def test_cli_split(tmp_path, capsys, data_dir):
    import json

    from bezcore.cli import main

    bv, out = str(data_dir / "teapot.bv"), str(tmp_path / "t.ply")
    view = ["--tolerance", "0.5", "--camera", "150,-60,90,90,0,60"]
    assert main(["tessellate", bv, "-o", out, *view, "--split", "2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["split"] == 2
    assert main(["tessellate", bv, "-o", out, "--level", "4", "--split", "4"]) == 2
    assert "split" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["tessellate", bv, "-o", out, *view, "--split", "3"])
    assert "power of two" in capsys.readouterr().err
    assert main(["render", bv, "-o", str(tmp_path / "r.png"), "--size", "64x48", "--split", "auto"]) == 0


def test_culling_keeps_the_image_where_auto_cuts_patches(data_dir):
    """render(split="auto") chooses with culling on whether or not it culls: the same image."""
    scene = bezcore.load(data_dir / "teapot.bv")
    c = framed(scene, 0.15, w=320, h=240)  # close by: most patches off the image, some grids fine
    kw = dict(camera=c, shadows=False, ssao=True, split="auto")
    a = bezcore.render(scene, 320, 240, cull=True, **kw)
    b = bezcore.render(scene, 320, 240, cull=False, **kw)
    ta, tb = a.stats["tessellation"], b.stats["tessellation"]
    assert ta["split"] == tb["split"] > 1 and ta["culled_frustum"] > 0 and tb["culled_frustum"] == 0
    assert a.rgb.tobytes() == b.rgb.tobytes()


def test_sub_patches_are_deterministic_across_threads_and_certify_their_uniform_level(data_dir):
    scene = bezcore.load(data_dir / "cubeg2.bv")
    c = framed(scene, 0.5)
    a = bezcore.tessellate(scene, c, W, H, split=4, threads=1)
    for threads in (2, 3):
        b = bezcore.tessellate(scene, c, W, H, split=4, threads=threads)
        for key in ("vertices", "normals", "triangles", "patch_ids", "uv"):
            assert getattr(a, key).tobytes() == getattr(b, key).tobytes(), (key, threads)
    level = a.stats["uniform_level"]
    assert level is not None and level % 4 == 0
    uniform = bezcore.tessellate(scene, level=level)
    assert max(screen_error(scene, uniform, c, W, H, samples=9).values()) <= 0.5


def prism():
    """A closed curved prism: two cubic triangular caps and three bicubic sides. Every control
    point is an integer point of the flat prism's lattices (so exact, and the same from both
    patches of a side) moved by one smooth map, so the patches across a side hold the same
    points bit for bit."""
    base = np.array([[0.0, 0, 0], [6, 0, 0], [0, 6, 0]])
    up = np.array([0.0, 0, 6])

    def warp(p):
        return p + 0.9 * np.sin(0.4 * p[..., [1, 2, 0]] + 0.3) * np.array([1.0, -1.0, 0.7])

    def rows(points):
        return "\n".join(" ".join(repr(float(c)) for c in q) for q in warp(np.asarray(points))) + "\n"

    text = ""
    for corners in (base[[0, 2, 1]], base + up):  # the caps, each facing out
        # BezierView order: rows k, columns j, i = 3 - j - k with corner 0
        text += "3 3\n" + rows([(( 3 - j - k) * corners[0] + j * corners[1] + k * corners[2]) / 3
                                 for k in range(4) for j in range(4 - k)])
    for a, b in ((0, 1), (1, 2), (2, 0)):  # the sides, rows along the base edge
        text += "5 3 3\n" + rows([((3 - i) * base[a] + i * base[b]) / 3 + j * up / 3
                                   for i in range(4) for j in range(4)])
    return bezcore.loads(text)


@pytest.mark.parametrize("split", [2, 4, 8])
def test_sub_triangles_and_sub_patches_of_a_closed_prism_stay_watertight(rng, split):
    """Triangular caps and tensor sides cut alike: the sub-triangle sides on a cap's side are the
    halves of halves the tensor patch across makes of it, and the two sub-triangles on a side
    between them make one curve of it, so the prism stays closed after welding by exact
    position, at mixed levels and from any side."""
    scene = prism()
    assert sorted(b.kind.name for b in scene.buckets) == ["TENSOR_GENERAL", "TRIANGLE"]
    w, h = 200, 150
    mixed = 0
    for _ in range(6):
        cam = bezcore.Camera.frame(view_bounds(scene), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=w / h, margin=rng.uniform(0.5, 1.2))
        mesh = bezcore.tessellate(scene, cam, w, h, tolerance_px=float(rng.uniform(0.4, 2.0)) / split,
                                  cull=False, split=split, dtype=np.float64)
        # (finer with k: mixed levels along the sides; float64, where a last-bit difference
        # between two sub-triangles' rows shows: float32 vertices round most of them away)
        assert mesh.stats["split"] == split
        assert np.all(welded_edge_uses(mesh) == 2)
        mixed += len(np.unique(mesh.stats["edge_levels"][:2, :3])) > 1  # (the caps' sides)
        f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo", two_sided=False)
        inside = _inside_any(mesh, cam, w, h)
        assert inside.sum() > 100 and not (inside & (f.patch_id < 0)).any()
    assert mixed >= 3  # the caps' sides did take different levels


def test_sub_triangles_keep_the_tolerance_and_lie_on_their_patch(data_dir):
    """tri1 cut at k = 2 and 4: within the tolerance (measured), and every vertex is its file
    patch's point at its Mesh.uv (float64 evaluation of the whole patch, independent of the
    split); each side of a patch cut into its edge level's segments, summed over the
    sub-triangles along it."""
    scene = bezcore.load(data_dir / "tri1.bv")
    b = scene.buckets[0]
    radius = float(np.linalg.norm(np.subtract(*view_bounds(scene))))
    for scale in (0.4, 1.0):
        cam = framed(scene, scale)
        for split in (2, 4):
            m = bezcore.tessellate(scene, cam, W, H, split=split)
            assert m.stats["split"] == split and m.stats["capped"] == 0
            assert np.all(m.stats["edge_levels"][:, 3] == -1)  # (no fourth side, as without split)
            worst = max(screen_error(scene, m, cam, W, H, samples=17).values())
            assert 0.1 < worst <= 0.5, (scale, split, worst)
            for p, net in zip(b.patch_index, b.points):
                verts = np.unique(m.triangles[m.patch_ids == p])
                uv = m.uv[verts].astype(np.float64)
                ref = bezcore.evaluate_triangles(net[None], bary=uv, dtype=np.float64).points.reshape(-1, 3)
                assert np.max(np.abs(ref - m.vertices[verts])) < 1e-6 * radius
                s, t = m.uv[verts, 0], m.uv[verts, 1]
                for side, on, along in ((0, t == 0, s), (1, s + t == 1, t), (2, s == 0, t)):
                    assert len(np.unique(along[on])) == m.stats["edge_levels"][p, side] + 1, (p, side)


def test_auto_split_cuts_triangular_patches_seen_close_by(data_dir, monkeypatch):
    """From close by, where one lattice per patch reaches the near plane and is capped, "auto"
    cuts tri1 and keeps the tolerance with a small fraction of the triangles; a sub-triangle
    counts AUTO_SPLIT_TRIANGLE_WEIGHT times against the cap on sub-patches. From
    Camera.frame's distance cutting adds triangles, so it stays at k = 1, bit for bit."""
    scene = bezcore.load(data_dir / "tri1.bv")
    near = framed(scene, 0.1)
    one = bezcore.tessellate(scene, near, W, H, split=1)
    auto = bezcore.tessellate(scene, near, W, H)
    assert one.stats["capped"] > 0 and auto.stats["split"] > 4 and auto.stats["capped"] == 0
    assert len(auto.triangles) < len(one.triangles) / 10
    assert max(screen_error(scene, auto, near, W, H, samples=17).values()) <= 0.5
    monkeypatch.setattr(bezcore.adaptive, "AUTO_SPLIT_SUB_PATCHES", 3 * 4 ** 2 * AUTO_SPLIT_TRIANGLE_WEIGHT)
    held = bezcore.tessellate(scene, near, W, H)
    assert held.stats["split"] == 4 and sorted(held.stats["split_tried"]) == [1, 2, 4]
    monkeypatch.undo()
    mid = framed(scene, 1.0)
    whole = bezcore.tessellate(scene, mid, W, H, split=1)
    auto = bezcore.tessellate(scene, mid, W, H)
    assert auto.stats["split"] == 1 and sorted(auto.stats["split_tried"]) == [1, 2]
    assert auto.triangles.tobytes() == whole.triangles.tobytes() and auto.vertices.tobytes() == whole.vertices.tobytes()


def test_sub_triangles_along_a_collapsed_side_keep_the_mesh_manifold():
    """A ball of three gores from (0, 0, -1) to (0, 0, 1): two quintic triangles, each with a side
    collapsed to a pole, and a 5 x 5 tensor patch (tests/data/gore_ball.bv, a helper's case).
    An upright sub-triangle along a collapsed side has two corners at the pole, so its other two
    sides are two curves between the same two points; at level 1 both were one chord, which its
    inner triangles and its neighbours' shared: an edge of four triangles after welding at
    split = 8. Such sides take level 2 at least."""
    scene = bezcore.load(Path(__file__).parent / "data" / "gore_ball.bv")
    cam = bezcore.Camera((1.33941378, 4.13604741, 0.6934456), (0.24990833, -0.0032014, 0.0), fov=40.0)
    for split in (1, 2, 4, 8, 16):
        m = bezcore.tessellate(scene, cam, 240, 180, tolerance_px=2.0, cull=False, split=split, dtype=np.float64)
        assert np.all(welded_edge_uses(m) == 2), split


def raised_triangles(nets):
    """Triangular nets (P, (d+1)(d+2)/2, 3) in BezierView order raised by one degree (float64):
    the same surfaces."""
    d = triangle_degree(nets.shape[1])
    at = lambda j, k, n: k * (n + 1) - k * (k - 1) // 2 + j
    out = np.zeros((len(nets), (d + 2) * (d + 3) // 2, nets.shape[2]))
    for k in range(d + 2):
        for j in range(d + 2 - k):
            i = d + 1 - j - k
            for count, jj, kk in ((i, j, k), (j, j - 1, k), (k, j, k - 1)):
                if count:
                    out[:, at(j, k, d + 1)] += count * nets[:, at(jj, kk, d)]
            out[:, at(j, k, d + 1)] /= d + 1
    return out


def test_auto_split_weighs_sub_triangles_by_degree(data_dir, monkeypatch):
    """A sub-triangle counts AUTO_SPLIT_TRIANGLE_WEIGHT (d / 3)^2 against the cap on
    sub-patches (their cut and bounds cost grows with the degree): tri1 raised to degree 6, the
    same surface, stops a doubling before tri1 under the same cap."""
    cubic = bezcore.load(data_dir / "tri1.bv")
    nets = cubic.buckets[0].points
    for _ in range(3):
        nets = raised_triangles(nets)
    sextic = bezcore.Scene.from_patches(nets)
    bary = np.random.default_rng(3).dirichlet(np.ones(3), 50)
    same = [bezcore.evaluate_triangles(s.buckets[0].points, bary=bary, dtype=np.float64).points for s in (cubic, sextic)]
    assert np.abs(same[0] - same[1]).max() < 1e-12 * np.abs(same[0]).max()
    assert [auto_split_weight(b) for b in (cubic.buckets[0], sextic.buckets[0])] == [8, 32]
    assert auto_split_weight(bezcore.load(data_dir / "teapot.bv").buckets[0]) == 1
    near = framed(cubic, 0.1)
    monkeypatch.setattr(bezcore.adaptive, "AUTO_SPLIT_SUB_PATCHES", 3 * 4 ** 2 * 8)
    assert max(bezcore.tessellate(cubic, near, W, H).stats["split_tried"]) == 4
    held = bezcore.tessellate(sextic, near, W, H)
    assert held.stats["split"] == 2 and sorted(held.stats["split_tried"]) == [1, 2]


def test_a_rational_sub_triangle_side_collapsed_with_weights_that_vary_is_one_point():
    """A rational quadratic triangle whose side u = 0 is one point Q with weights that vary
    (a review's case; (Q w) / w == Q for each): cut into pieces, some pieces' homogeneous
    points divided to one point an ulp from Q while the others did not, so vertices at the
    pole were Q in one sub-triangle and Q' in the next (at k = 4). The side's Euclidean halves,
    Q itself, come first now: one position at the pole at every split."""
    q = np.array([0.1234567891, -0.3141592653, 1.0123456789])
    net = np.array([
        [-0.0928153265923016, 0.03712613063692064, -1.8333811461777334, 1.856306531846032],
        [1.0022833251341934, -0.2984112162663587, -0.03877265612316167, 0.9995796236495774],
        [0.23464716085933865, -0.5971043001984306, 1.9241067347838927, 1.9006420187169653],
        [-0.6241480630056683, 1.0893173727931387, 0.09114267946410264, 1.1889935423049482],
        [0.11240199303397197, -0.2860282355246217, 0.921696350417147, 0.9104561511228544],
        [0.23464716085933865, -0.5971043001984306, 1.9241067347838927, 1.9006420187169653]])
    assert all(np.all(net[i, :3] / net[i, 3] == q) for i in (2, 4, 5))  # side 1: points 2, 4, 5
    from bezcore.scene import PatchBucket, PatchKind
    scene = bezcore.Scene([PatchBucket(PatchKind.TRIANGLE, 2, net[None], patch_index=np.array([0], np.int32))])
    cam = bezcore.Camera((0.10260699487293462, 0.0353831594774577, -2.1227936248771284),
                         (0.06814362108707428, -0.08511777222156525, 0.01234784722328186), fov=40.0)
    for split in (1, 2, 4, 8):
        m = bezcore.tessellate(scene, cam, 240, 180, tolerance_px=2.0, cull=False, split=split, dtype=np.float64)
        near = m.vertices[np.linalg.norm(m.vertices - q, axis=1) < 1e-9]
        assert len(near) > 1 and np.all(near == q), split


def test_a_closed_rational_ball_with_poles_keeps_the_tolerance_where_certified():
    """A closed ball of two rational quintic triangles and two rational bi-quintic tensor
    patches, each with a side collapsed to a pole (tests/data/rational_pole_ball.npz, from a
    second review's generator). Whole at 0.2 px, the rational bounds ask more than max_level
    (256) of three patches: stats count them capped, and one measured 0.2072 px (the open case
    of the twenty-fifth session). Where nothing is capped, by a higher max_level or by
    sub-patches, the mesh is within the tolerance; and "auto", kept whole, cuts it (it stopped
    at k = 1 on any capped patch, though none reaches the near plane: 279,464 triangles,
    uncertified, against 48,718 at k = 16)."""
    from bezcore.scene import PatchBucket, PatchKind
    z = np.load(Path(__file__).parent / "data" / "rational_pole_ball.npz")
    scene = bezcore.Scene([
        PatchBucket(PatchKind.TRIANGLE, 5, z["triangles"], patch_index=np.array([0, 1], np.int32)),
        PatchBucket(PatchKind.RATIONAL, (5, 5), z["tensor0"], patch_index=np.array([2], np.int32)),
        PatchBucket(PatchKind.RATIONAL, (5, 5), z["tensor1"], patch_index=np.array([3], np.int32))])
    cam = bezcore.Camera(z["eye"], z["target"], z["up"], fov=float(z["fov"]))
    whole = dict(tolerance_px=0.2, cull=False, dtype=np.float64)
    capped = bezcore.tessellate(scene, cam, 240, 180, split=1, **whole)
    assert capped.stats["capped"] > 0 and capped.stats["near_clamped"] == 0
    assert np.all(welded_edge_uses(capped) == 2)
    meshes = [bezcore.tessellate(scene, cam, 240, 180, split=1, max_level=1024, **whole)]
    meshes += [bezcore.tessellate(scene, cam, 240, 180, split=k, **whole) for k in (2, 4)]
    auto = bezcore.tessellate(scene, cam, 240, 180, **whole)
    assert auto.stats["split"] > 1 and len(auto.triangles) < len(capped.triangles) / 4
    for m in meshes + [auto]:
        assert m.stats["capped"] == 0 and np.all(welded_edge_uses(m) == 2)
        assert max(screen_error(scene, m, cam, 240, 180, samples=17).values()) <= 0.2


def pinched_octahedron_ball(weights, d=2):
    """Eight rational triangles of degree d over the octahedron's faces, on the unit sphere
    but for the edge from +z to +x, pinched to one point P = (1, 0, 1) / sqrt(2) with the side's
    weights `weights` (P w, w), the same points in both triangles on it."""
    e = np.eye(3, dtype=int)
    p = np.array([1.0, 0, 1]) / np.sqrt(2)
    pinched = {tuple((d - t) * e[2] + t * e[0]): weights[t] for t in range(d + 1)}
    nets = []
    for sx, sy, sz in itertools.product((1, -1), repeat=3):
        c = [sx * e[0], sy * e[1], sz * e[2]]
        if sx * sy * sz < 0:
            c = [c[0], c[2], c[1]]  # outward
        net = []
        for k in range(d + 1):  # BezierView order
            for j in range(d + 1 - k):
                key = tuple((d - j - k) * c[0] + j * c[1] + k * c[2])
                x, w = (p, pinched[key]) if key in pinched else (np.array(key, float) / np.linalg.norm(key), 1.0)
                net.append(np.concatenate([x * w, [w]]))
        nets.append(net)
    return bezcore.Scene.from_patches(np.array(nets))


def test_a_side_pinched_to_a_point_its_weights_divide_an_ulp_off_has_no_crack():
    """A side of three control points at one point P with weights 3.5, 2.1 and 0.8: (P 3.5) /
    3.5 is an ulp off P, so its Euclidean points are not one point. Cut in two, one piece's
    Euclidean halves were one point (P), the other's not (it took its homogeneous points, an
    ulp off): at the lattice point between them the patch had two positions, a crack (split 2
    and 8; a review's case). A side is taken as one point by its pieces only where the whole
    side is. Split 1 and 2 close; from 4 on, the side's own vertices (P and an ulp off, a
    sliver row) leave an edge between those two points used by more than two triangles
    (LIMITS), but none by one."""
    scene = pinched_octahedron_ball([3.5, 2.1, 0.8])
    cam = bezcore.Camera((3.0, -2.0, 2.5), (0, 0, 0), fov=40.0)
    for split in (1, 2, 4, 8):
        m = bezcore.tessellate(scene, cam, 240, 180, tolerance_px=1.0, split=split, dtype=np.float64, cull=False)
        uses = welded_edge_uses(m)
        assert np.all(uses >= 2) and (split > 2 or np.all(uses == 2)), (split, np.unique(uses))
        at = {}
        for t in range(len(m.triangles)):
            for v in m.triangles[t]:
                key = (int(m.patch_ids[t]), *m.uv[v].tolist())
                assert at.setdefault(key, m.vertices[v].tolist()) == m.vertices[v].tolist(), (split, key)
