"""Sides that two patches share with other control points (a degree-elevated copy, or points
rounded apart) are joined to one curve, so that the mesh does not crack there: cubeg2.bv's cubic
and quintic patches, and built pairs whose gap is known exactly (fractions.Fraction)."""
import json
from fractions import Fraction

import numpy as np
import pytest

import bezcore
from bezcore.adaptive import join_sides, view_bounds
from bezcore.bench.tess_error import screen_error
from bezcore.cli import main
from test_adaptive_tessellation import welded_edge_uses
from test_render_raster import _inside_any

W, H = 320, 240


def raised_exactly(points, degree):
    """The curve `points` (float rows) raised to `degree` in exact rational arithmetic."""
    p = [[Fraction(float(c)) for c in row] for row in points]
    while len(p) - 1 < degree:
        n = len(p) - 1
        p = [p[0]] + [[Fraction(i, n + 1) * a + (1 - Fraction(i, n + 1)) * b for a, b in zip(p[i - 1], p[i])]
                      for i in range(1, n + 1)] + [p[-1]]
    return p


def exact_gap(lower, higher):
    """The largest distance between the control points of `lower`, raised exactly, and `higher`."""
    r = raised_exactly(lower, len(higher) - 1)
    return max(float(sum((a - Fraction(float(b))) ** 2 for a, b in zip(x, y))) ** 0.5 for x, y in zip(r, higher))


def side_pair(rng, noise, lower="tensor", rational=False):
    """A patch of degree 3 (or a quadratic triangle) on y >= 0 and a tensor patch on y <= 0
    whose side on y = 0 is the first one's side raised to degree 5 (3 for the triangle),
    exactly, then moved by up to `noise` in x and z off its end points: the control points
    of both, the raised side's, and that side's exact gap. Every side point has y = 0 and
    no other does, so the vertices with y == 0 are the two patches' vertices on the side.
    `rational`: the second patch homogeneous, weight 2 along the side and varying inside."""
    if lower == "triangle":
        side = np.array([[0.0, 0.0, 0.1], [0.5, 0.0, 0.35], [1.0, 0.0, -0.05]])
        first = np.array([*side, [0.25, 0.5, 0.2], [0.75, 0.5, 0.1], [0.5, 1.0, 0.0]])[None]
        high = 3
    else:
        first = np.zeros((4, 4, 3))
        for i in range(4):
            for j in range(4):
                first[i, j] = (i / 3, j / 3, rng.uniform(-0.3, 0.3))
        side = first[:, 0]
        first = first[None]
        high = 5
    raised = np.array([[float(c) for c in row] for row in raised_exactly(side, high)])
    raised[1:-1, [0, 2]] += rng.uniform(-noise, noise, (high - 1, 2))
    second = np.zeros((high + 1, 4, 3))
    for j in range(4):
        second[:, j] = raised + (0, -j / 3, 0)
        if j:
            second[:, j, 2] += rng.uniform(-0.2, 0.2, high + 1)
    if rational:
        w = np.full(second.shape[:2], 2.0)
        w[:, 1:] *= rng.uniform(0.5, 1.5, (high + 1, 3))
        second = np.concatenate([second * w[..., None], w[..., None]], axis=-1)
    return first, second[None], exact_gap(side, raised)


def on_side(mesh, patch):
    """The vertices (as bytes) of `patch` with y == 0: its vertices on the shared side."""
    used = np.unique(mesh.triangles[mesh.patch_ids == patch])
    v = mesh.vertices[used]
    return {r.tobytes() for r in v[v[:, 1] == 0]}


def side_closed(mesh, on_side=lambda v: v[:, 1] == 0):
    """After welding, every edge between two vertices on the side (`on_side` of the welded
    vertices: y = 0) has a triangle on each side of it."""
    welded = mesh.weld()
    t = welded.triangles
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), axis=1)
    on = on_side(welded.vertices)
    e = e[on[e[:, 0]] & on[e[:, 1]]]
    _, counts = np.unique(e, axis=0, return_counts=True)
    return len(counts) >= 3 and bool(np.all(counts == 2))


def pair_camera():
    return bezcore.Camera((0.6, -1.5, 2.2), (0.5, 0.0, 0.0), fov=50)


@pytest.mark.parametrize("lower", ["tensor", "triangle"])
@pytest.mark.parametrize("rational", [False, True])
def test_a_raised_side_takes_the_lower_degree_curve(rng, lower, rational):
    first, second, gap = side_pair(rng, 1e-7, lower, rational)
    scene = bezcore.Scene.from_patches(first, second)
    for dtype in (np.float32, np.float64):
        mesh = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=0.5, dtype=dtype)
        assert mesh.stats["sides_joined"] == 1
        assert mesh.stats["join_gap"] == pytest.approx(gap, rel=1e-9, abs=1e-15)
        a, b = on_side(mesh, 0), on_side(mesh, 1)
        assert len(a) >= 4 and a == b and side_closed(mesh)
        err = screen_error(scene, mesh, pair_camera(), W, H, samples=21)
        assert max(err.values()) <= 0.5
        # without the join the two sides are other curves: other bits
        apart = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=0.5, dtype=dtype, join_tolerance=0)
        assert apart.stats["sides_joined"] == 0
        assert on_side(apart, 0) != on_side(apart, 1) and not side_closed(apart)


@pytest.mark.parametrize("split", [1, 2, 8, "auto"])
def test_joined_sides_hold_for_reoriented_neighbours_and_sub_patches(rng, split):
    """The second patch held the other way along the side, or u and v swapped: its side's
    curve is given in its own direction, and with split cut as the first patch cuts its own."""
    first, second, _ = side_pair(rng, 1e-7)
    for shape in (lambda q: q, lambda q: q[:, ::-1], lambda q: q.transpose(0, 2, 1, 3), lambda q: q[:, :, ::-1],
                  lambda q: q.transpose(0, 2, 1, 3)[:, ::-1]):  # (the side as side 0, 0 reversed, 3, 2 and 1)
        scene = bezcore.Scene.from_patches(first, np.ascontiguousarray(shape(second)))
        for tol in (0.3, 1.0):
            mesh = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=tol, split=split)
            assert mesh.stats["sides_joined"] == 1
            assert on_side(mesh, 0) == on_side(mesh, 1) and side_closed(mesh)
            assert max(screen_error(scene, mesh, pair_camera(), W, H, samples=21).values()) <= tol


def curve_size(points):
    """The diagonal of the box of a curve's control points: what the join tolerance scales."""
    return float(np.linalg.norm(points.max(axis=0) - points.min(axis=0)))


def test_sides_beyond_the_join_tolerance_stay_their_own():
    """Points about 1e-3 apart on a side of size about 1 are other curves at the default (1e-4
    of the curve's size) and one within 1e-2; so are end points that differ (their corner then
    moves), and none is joined at 0."""
    rng = np.random.default_rng(5)
    first, second, gap = side_pair(rng, 1e-3)
    size = curve_size(first[0][:, 0])
    scene = bezcore.Scene.from_patches(first, second)
    assert 1e-4 * size < gap < 1e-2 * size
    assert join_sides(scene)["joined"] == 0
    wide = join_sides(scene, 1e-2)
    assert wide["joined"] == 1 and wide["gap"] == pytest.approx(gap, rel=1e-9)
    assert wide["gap_ratio"] == pytest.approx(gap / size, rel=1e-9)
    moved = second.copy()
    moved[0, -1, 0, 0] += 1e-9  # an end point: the sides no longer meet there
    for tolerance, joined in ((1e-2, 1), (1e-4, 0), (0, 0)):
        j = join_sides(bezcore.Scene.from_patches(first, moved), tolerance)
        assert j["joined"] == joined and len(j["corner_moves"]) == joined, tolerance
    np.testing.assert_array_equal(j_moves(first, moved), [[moved[0, -1, 0], first[0, -1, 0]]])
    for bad in (-1e-6, 2e-2, float("nan"), True, "1e-5"):
        with pytest.raises(ValueError, match="join_tolerance"):
            join_sides(scene, bad)
    cam = pair_camera()
    with pytest.raises(ValueError, match="join_tolerance"):
        bezcore.tessellate(scene, cam, W, H, join_tolerance=1.0)


def j_moves(first, second, tolerance=1e-2):
    return join_sides(bezcore.Scene.from_patches(first, second), tolerance)["corner_moves"]


def test_cubeg2_cubic_and_quintic_patches_meet_without_cracks(data_dir, rng):
    """cubeg2.bv's 48 sides between its cubic and quintic patches are the cubic sides raised to
    degree 5 and written with 6 decimals (up to 8.2e-7 apart, 9.5e-6 of the cubic side's size,
    within the default 1e-4). Joined, the surface is closed
    after welding from random views, at every split, in both precisions, and no background
    shows inside its silhouette; without the join it is open."""
    scene = bezcore.load(data_dir / "cubeg2.bv")
    joins = join_sides(scene)
    assert joins["joined"] == 48 and 5e-7 < joins["gap"] < 1e-6 and 5e-6 < joins["gap_ratio"] < 1e-5
    w, h = 96, 72
    for _ in range(3):
        cam = bezcore.Camera.frame(view_bounds(scene), azimuth=rng.uniform(0, 360), elevation=rng.uniform(-89, 89),
                                   aspect=w / h, margin=rng.uniform(0.7, 1.1))
        tol = float(rng.uniform(0.25, 1.0))
        for split, dtype in ((1, np.float32), (2, np.float64), ("auto", np.float32)):
            mesh = bezcore.tessellate(scene, cam, w, h, tolerance_px=tol, cull=False, split=split, dtype=dtype)
            assert np.all(welded_edge_uses(mesh) == 2), (split, np.bincount(welded_edge_uses(mesh)))
        f = bezcore.render(mesh, w, h, camera=cam, ssao=False, shadows=False, view="albedo", two_sided=False)
        inside = _inside_any(mesh, cam, w, h)
        assert inside.sum() > 100 and not (inside & (f.patch_id < 0)).any()
        apart = bezcore.tessellate(scene, cam, w, h, tolerance_px=tol, cull=False, join_tolerance=0)
        assert np.any(welded_edge_uses(apart) == 1)


@pytest.mark.parametrize("backend", ["cpu", "opencl"])
@pytest.mark.parametrize("lower", ["tensor", "triangle"])
def test_uniform_grids_take_the_joined_sides_rows(rng, backend, lower):
    """level=N: a joined side takes the row of the side whose curve it took, in its own
    direction (the second patch held either way, or transposed), on either backend, so the
    grids meet bit for bit; cubeg2 closes at every level."""
    if backend == "opencl" and not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    first, second, _ = side_pair(rng, 1e-7, lower)
    for shape in (lambda q: q, lambda q: q[:, ::-1], lambda q: q.transpose(0, 2, 1, 3), lambda q: q[:, :, ::-1],
                  lambda q: q.transpose(0, 2, 1, 3)[:, ::-1]):
        scene = bezcore.Scene.from_patches(first, np.ascontiguousarray(shape(second)))
        for level in (1, 4, 7):
            for dtype in (np.float32, np.float64):
                mesh = bezcore.tessellate(scene, level=level, backend=backend, dtype=dtype)
                assert mesh.stats["sides_joined"] == 1
                assert len(on_side(mesh, 0)) == level + 1 and on_side(mesh, 0) == on_side(mesh, 1)
                assert side_closed(mesh) or level == 1  # (level 1: one edge on the side)
                # each vertex where it was, within the gap (1e-7) and float32's rounding
                own = bezcore.tessellate(scene, level=level, backend=backend, dtype=dtype, join_tolerance=0)
                assert np.abs(mesh.vertices.astype(float) - own.vertices).max() < 1e-6
        apart = bezcore.tessellate(scene, level=7, backend=backend, join_tolerance=0)
        assert apart.stats["sides_joined"] == 0 and on_side(apart, 0) != on_side(apart, 1)


def test_uniform_cubeg2_closes_at_every_level(data_dir):
    scene = bezcore.load(data_dir / "cubeg2.bv")
    for level in (1, 3, 8, 16):
        mesh = bezcore.tessellate(scene, level=level)
        assert mesh.stats["sides_joined"] == 48 and np.all(welded_edge_uses(mesh) == 2), level
    assert np.any(welded_edge_uses(bezcore.tessellate(scene, level=8, join_tolerance=0)) == 1)


def tri_index(j, k, d):
    return k * (d + 1) - k * (k - 1) // 2 + j


def turned_triangle(points, turn):
    """A triangular patch (BezierView order) with its corners renumbered, the same surface:
    its side 0 becomes side 1 (turn 1, the same direction) or side 2 (turn 2, reversed)."""
    d = int(round((np.sqrt(8 * len(points) + 1) - 3) / 2))
    out = np.empty_like(points)
    for k in range(d + 1):
        for j in range(d + 1 - k):
            i = d - j - k
            ni, nj, nk = (k, i, j) if turn == 1 else (j, k, i)
            out[tri_index(nj, nk, d)] = points[tri_index(j, k, d)]
    return out


@pytest.mark.parametrize("turn", [0, 1, 2])
@pytest.mark.parametrize("lower", ["tensor", "triangle"])
def test_joined_sides_on_every_side_in_both_modes(rng, turn, lower):
    """The lower degree's patch holds the side as any of its sides (a triangle turned; a tensor
    patch reversed, so that both patches run the side from its larger end point), in the
    adaptive mode (whole and cut into sub-patches) and in the uniform one: closed, and every
    vertex within the gap of where it was."""
    first, second, _ = side_pair(rng, 1e-7, lower)
    if turn:
        first = (turned_triangle(first[0], turn) if lower == "triangle" else first[:, ::-1] if turn == 1
                 else first[:, ::-1].transpose(0, 2, 1, 3))[None] if lower == "triangle" else \
            np.ascontiguousarray(first[:, ::-1] if turn == 1 else first[:, ::-1].transpose(0, 2, 1, 3))
    for shape in (lambda q: q, lambda q: q[:, ::-1]):
        scene = bezcore.Scene.from_patches(np.ascontiguousarray(first), np.ascontiguousarray(shape(second)))
        for split in (1, 2, 4):  # (the triangle's sub-triangles take the curve's pieces as the tensor's do)
            mesh = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=0.5, split=split, dtype=np.float64)
            assert mesh.stats["sides_joined"] == 1 and on_side(mesh, 0) == on_side(mesh, 1) and side_closed(mesh)
            assert max(screen_error(scene, mesh, pair_camera(), W, H, samples=21).values()) <= 0.5
        for level in (3, 6):
            grid = bezcore.tessellate(scene, level=level)
            own = bezcore.tessellate(scene, level=level, join_tolerance=0)
            assert grid.stats["sides_joined"] == 1 and on_side(grid, 0) == on_side(grid, 1) and side_closed(grid)
            assert np.abs(grid.vertices.astype(float) - own.vertices).max() < 1e-6


@pytest.mark.parametrize("turn", [0, 1, 2])
def test_a_triangle_takes_a_lower_degree_curve_in_its_sub_triangles(rng, turn):
    """A cubic triangle whose side is a quadratic tensor side raised (exactly, then moved by
    1e-7): the triangle takes the tensor's curve, and cut into sub-triangles each sub-triangle
    side on it takes that curve's piece along it, the tensor's own halves, whichever of its
    sides the triangle holds it as (turned): closed at every split, within the tolerance."""
    first = np.zeros((3, 4, 3))  # degree (2, 3) on y >= 0; its side v = 0 (along u) on y = 0
    for i in range(3):
        for j in range(4):
            first[i, j] = (i / 2, j / 3, rng.uniform(-0.3, 0.3) if j else 0.2 * (i - 1) ** 2)
    raised = np.array([[float(c) for c in row] for row in raised_exactly(first[:, 0], 3)])
    raised[1:3, [0, 2]] += rng.uniform(-1e-7, 1e-7, (2, 2))
    tri = [*raised]  # row k = 0 is side 0 (w = 0); the other rows on y < 0
    for k in range(1, 4):
        tri += [(j / 3 + k / 6, -k / 3, rng.uniform(-0.2, 0.2)) for j in range(4 - k)]
    second = turned_triangle(np.array(tri), turn)[None]
    scene = bezcore.Scene.from_patches(first[None], second)
    for split in (1, 2, 4):
        mesh = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=0.5, split=split, dtype=np.float64)
        assert mesh.stats["sides_joined"] == 1 and mesh.stats["split"] == split
        assert on_side(mesh, 0) == on_side(mesh, 1) and side_closed(mesh), split
        assert max(screen_error(scene, mesh, pair_camera(), W, H, samples=21).values()) <= 0.5
    apart = bezcore.tessellate(scene, pair_camera(), W, H, tolerance_px=0.5, split=4, join_tolerance=0,
                               dtype=np.float64)
    assert apart.stats["sides_joined"] == 0 and not side_closed(apart)


def test_a_rational_patch_joined_on_one_side_keeps_its_other_neighbour():
    """A rational patch P joined along one side (weight 3 there) shares a corner with a
    rational neighbour R across its other side (weights that vary, the same points). In the
    uniform mode the corner stays P's own, so the side P shares with R stays closed (a
    review's case: copying the whole row, corners too, opened it). Weight 3: P's corners,
    (3 x) / 3, are x here in float64, and the float32 grid's corners are that division rounded,
    so the joined side is closed at its ends too, in both precisions (they were open in float32
    while the grid divided in float32). test_corners_move_where_a_side_of_one_weight_misses_its_neighbour
    has the corners that miss."""
    rng = np.random.default_rng(1)
    first, second, _ = side_pair(rng, 1e-7)
    q = second[0]
    w = np.full(q.shape[:2], 3.0)
    w[:, 1:] = rng.uniform(1.5, 4.5, (q.shape[0], 3))
    w[0, 1:] = [3.3, 2.7, 1.9]  # P's side u = 0 of weights that vary
    p = np.concatenate([q * w[..., None], w[..., None]], -1)
    r = np.stack([p[0]] * q.shape[0])  # R's side u = 1 is P's side u = 0, bit for bit
    for i in range(q.shape[0]):
        r[i, :, 0] = -(q.shape[0] - 1 - i) / (q.shape[0] - 1) * 0.7 * r[i, :, 3]
        r[i, 1:, 2] += 0.01 * i
    r[-1] = p[0]
    scene = bezcore.Scene.from_patches(first, np.stack([p, r]))
    for level in (4, 7):
        for dtype in (np.float32, np.float64):
            mesh = bezcore.tessellate(scene, level=level, dtype=dtype)
            assert mesh.stats["sides_joined"] == 1
            assert side_closed(mesh, lambda v: (v[:, 0] == 0) & (v[:, 1] <= 0)), level  # the side P shares with R
            assert on_side(mesh, 0) == on_side(mesh, 1) and len(on_side(mesh, 0)) == level + 1, (level, dtype)


def test_which_sides_join_depends_on_the_sides_alone(rng):
    """The tolerance is a share of each curve's own size: a large patch far off changes
    nothing; an empty bucket joins nothing and tessellates to nothing; many curves between the
    same two end points (a sphere's gores) are compared by their points at 1/2 and not joined."""
    first, second, gap = side_pair(rng, 1e-7)
    alone = join_sides(bezcore.Scene.from_patches(first, second))
    big = first * 1000 + 5000
    beside = join_sides(bezcore.Scene.from_patches(first, second, big))
    assert alone["joined"] == beside["joined"] == 1 and alone["gap"] == beside["gap"] == pytest.approx(gap, rel=1e-9)
    empty = bezcore.Scene.from_patches(np.zeros((0, 4, 4, 3)))
    assert join_sides(empty)["joined"] == 0
    assert len(bezcore.tessellate(empty, pair_camera(), W, H).triangles) == 0
    assert len(bezcore.tessellate(empty, level=4).triangles) == 0
    gores = []
    for g in range(400):  # (each meridian's angle from one integer, so neighbours share its bits)
        ring = [(np.cos(t), np.sin(t)) for t in 2 * np.pi * (np.arange(3 * g, 3 * g + 4) % 1200) / 1200]
        gores.append([[(0.0, 0.0, 1.0) if i == 0 else (0.0, 0.0, -1.0) if i == 3 else
                       (np.sin(np.pi * i / 3) * x, np.sin(np.pi * i / 3) * y, np.cos(np.pi * i / 3)) for (x, y) in ring]
                      for i in range(4)])
    assert join_sides(bezcore.Scene.from_patches(np.array(gores)))["joined"] == 0
    # the same about the x axis: the points at 1/2 all have x = 0 (a search along x alone
    # compared each with each), and one meridian rounded apart from its neighbour's still joins
    about_x = np.array(gores)[..., [2, 0, 1]]
    about_x[5, 1:3, 0, 1] += 1e-9
    joins = join_sides(bezcore.Scene.from_patches(about_x))
    assert joins["joined"] == 1 and joins["gap"] == pytest.approx(1e-9, rel=1e-3)


def test_cli_tessellate_reports_and_takes_the_join_tolerance(tmp_path, capsys, data_dir):
    from bezcore.cli import main

    out = str(tmp_path / "c.obj")
    assert main(["tessellate", str(data_dir / "cubeg2.bv"), "-o", out, "--level", "4", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["sides_joined"] == 48 and 5e-7 < stats["join_gap"] < 1e-6
    assert main(["tessellate", str(data_dir / "cubeg2.bv"), "-o", out, "--tolerance", "0.5", "--join-tolerance", "0"]) == 0
    assert "joined" not in capsys.readouterr().out
    assert main(["tessellate", str(data_dir / "cubeg2.bv"), "-o", out, "--tolerance", "0.5"]) == 0
    assert "48 sides shared as other control points joined" in capsys.readouterr().out


def test_render_takes_the_join_tolerance(tmp_path, capsys):
    """render tessellates with join_tolerance= (adaptively and with level=), as does the command
    line's --join-tolerance; a given mesh has been joined already, so the setting is refused."""
    first, second, _ = side_pair(np.random.default_rng(5), 1e-3)  # joined within 1e-2, not at the default
    scene = bezcore.Scene.from_patches(first, second)
    cam = pair_camera()
    for level in (None, 8):
        plain = bezcore.render(scene, 64, 48, camera=cam, level=level)
        wide = bezcore.render(scene, 64, 48, camera=cam, level=level, join_tolerance=1e-2)
        assert plain.stats["tessellation"]["sides_joined"] == 0, level
        assert wide.stats["tessellation"]["sides_joined"] == 1, level
    with pytest.raises(ValueError, match="join_tolerance"):
        bezcore.render(bezcore.tessellate(scene, level=4), 64, 48, camera=cam, join_tolerance=1e-2)
    with pytest.raises(ValueError, match="join_tolerance"):
        bezcore.render(scene, 64, 48, camera=cam, mesh=bezcore.tessellate(scene, level=4), join_tolerance=0)
    with pytest.raises(ValueError, match="join_tolerance"):
        bezcore.render(scene, 64, 48, camera=cam, join_tolerance=1.0)
    # the default with a mesh is no request: the settings spread from QUALITY still render
    mesh = bezcore.tessellate(scene, level=4)
    for frame in (bezcore.render(scene, 64, 48, camera=cam, **{**bezcore.rendering.QUALITY, "mesh": mesh}),
                  bezcore.render(mesh, 64, 48, camera=cam, join_tolerance=1e-4)):
        assert frame.stats["triangles"] == len(mesh.triangles)
    path = tmp_path / "pair.bv"
    scene.save(path)
    for extra in ([], ["--level", "8"]):
        args = ["render", str(path), "-o", str(tmp_path / "p.png"), "--size", "64x48", "--json", *extra]
        assert main(args) == 0
        assert json.loads(capsys.readouterr().out)["frames"][0]["tessellation"]["sides_joined"] == 0
        assert main(args + ["--join-tolerance", "1e-2"]) == 0
        assert json.loads(capsys.readouterr().out)["frames"][0]["tessellation"]["sides_joined"] == 1


def one_weight_neighbours(rng, weight):
    """A bicubic on y <= 0 and a rational bicubic on y >= 0 whose shared side (on y = 0) is the
    bicubic's side, written as x w, w with weight `weight` along it, chosen so that x w / w is
    not x at an end point: the two sides are other curves by an ulp, their corners too."""
    grid = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    while True:
        a = np.concatenate([grid * [1, -1], rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
        a[..., :2] += rng.uniform(-0.05, 0.05, (4, 4, 2))
        a[:, 0, 1] = 0
        if not np.array_equal(a[[0, -1], 0] * weight / weight, a[[0, -1], 0]):
            break
    b = np.concatenate([grid, rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
    b[..., :2] += rng.uniform(-0.05, 0.05, (4, 4, 2))
    b[:, 0] = a[:, 0]
    w = rng.uniform(0.5, 2.0, (4, 4))
    w[:, 0] = weight
    return a, np.concatenate([b * w[..., None], w[..., None]], -1)


def shared_side_closed(mesh):
    """After welding, every edge on y = 0 (the shared side) is used twice, and there are some."""
    m = mesh.weld()
    edges, uses = m.edge_uses()
    on = (m.vertices[edges[:, 0], 1] == 0) & (m.vertices[edges[:, 1], 1] == 0)
    return on.sum() >= 2 and bool(np.all(uses[on] == 2))


def meshes_of_both_modes(scene, backend="cpu"):
    """The scene's meshes: uniform levels 3 and 7, world tolerances, and from a view at split 1
    and 2 (adaptive on the CPU only), each in float32 and float64."""
    runs = [dict(level=3), dict(level=7)]
    if backend == "cpu":
        runs += [dict(tolerance=1e-2), dict(tolerance=1e-3)]
        runs += [dict(camera=pair_camera(), width=W, height=H, split=k, cull=False) for k in (1, 2)]
    for kw in runs:
        for dtype in (np.float32, np.float64):
            yield kw, dtype, bezcore.tessellate(scene, dtype=dtype, backend=backend, **kw)


@pytest.mark.parametrize("backend", ["cpu", "opencl"])
@pytest.mark.parametrize("weight", [3.0, 0.1])
def test_corners_move_where_a_side_of_one_weight_misses_its_neighbour(rng, backend, weight):
    """A rational side of one weight whose x w / w is not the polynomial neighbour's x, at an end
    point too: joined with end points that differ, and both patches' corners there take the
    curve's end point, so the side closes in both modes and precisions (it stayed open: 100 of
    200 such meshes). The corners move by an ulp, which join_gap reports."""
    if backend == "opencl" and not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    for _ in range(3):
        a, hb = one_weight_neighbours(rng, weight)
        scene = bezcore.Scene.from_patches(a[None], hb[None])
        j = join_sides(scene)
        assert j["joined"] == 1 and 1 <= len(j["corner_moves"]) <= 2
        # each corner moves from the rational side's end, x w / w, to the bicubic's
        ends = a[[0, -1], 0]
        for frm, to in j["corner_moves"]:
            k = np.nonzero(np.all(ends == to, axis=1))[0]
            assert len(k) == 1 and np.array_equal(frm, hb[[0, -1][k[0]], 0, :3] / weight)
        assert 0 < j["gap"] < 1e-15
        for kw, dtype, mesh in meshes_of_both_modes(scene, backend):
            assert mesh.stats["corners_moved"] == len(j["corner_moves"]) and mesh.stats["sides_joined"] == 1
            assert shared_side_closed(mesh), (kw, dtype)
        # join_tolerance=0 joins exact raisings only: the side stays open
        assert not shared_side_closed(bezcore.tessellate(scene, level=7, dtype=np.float64, join_tolerance=0))


def three_at_a_corner(corner):
    """Polynomial C (y <= 0), rational A (x, y >= 0) and rational B (x <= 0) about the origin:
    A's side v = 0 has weight 3 and the points of C's side v = 1 (its corner A[0, 0] at
    `corner`); A's side u = 0 has weights that vary and is B's side u = 1, bit for bit."""
    g = np.arange(4) / 3

    def net(x0, y0, z):
        n = np.zeros((4, 4, 3))
        n[..., 0], n[..., 1], n[..., 2] = x0 + g[:, None], y0 + g[None, :], z
        return n

    z = 0.1 * np.sin(np.arange(16).reshape(4, 4))
    a = net(0, 0, z)
    a[0, 0] = corner
    wa = np.full((4, 4), 1.25)
    wa[:, 0], wa[0, 1:] = 3.0, (1.5, 0.75, 1.1)
    ha = np.concatenate([a * wa[..., None], wa[..., None]], -1)
    c = net(0, -1, -z)
    c[:, -1] = a[:, 0]
    b = net(-1, 0, z[::-1])
    hb = np.concatenate([b * 0.9, np.full((4, 4, 1), 0.9)], -1)
    hb[-1] = ha[0]
    return bezcore.Scene.from_patches(c[None], np.stack([ha, hb]))


def closed_but_for(mesh, outline):
    """After welding, every edge whose midpoint is not on `outline` (of the midpoints) is used
    twice, and none more than twice."""
    m = mesh.weld()
    edges, uses = m.edge_uses()
    on = outline(m.vertices[edges].mean(axis=1))
    return bool(np.all(uses[~on] == 2) and np.all(uses <= 2))


def square_outline(n):
    """The outline of [0, n] x [0, n] (midpoints within 1e-6 of it)."""
    return lambda mid: np.any((np.abs(mid[:, :2]) < 1e-6) | (np.abs(mid[:, :2] - n) < 1e-6), axis=1)


def test_a_moved_corner_moves_for_the_neighbour_across_the_other_side(rng):
    """Rational A's side v = 0 (weight 3, missing polynomial C's corner) joins C's; its side
    u = 0 (weights that vary) is rational B's, bit for bit. A's corner there moves onto C's, and
    B's corner, the same point as A's, moves with it: nothing opens inside the three."""
    while True:
        corner = np.array([0.0, 0.0, rng.uniform(0.05, 0.2)])
        if not np.array_equal(corner * 3 / 3, corner):
            break
    scene = three_at_a_corner(corner)

    def outline(mid):
        return ((np.abs(np.abs(mid[:, 0]) - 1) < 1e-6) | (np.abs(np.abs(mid[:, 1]) - 1) < 1e-6)
                | ((mid[:, 0] == 0) & (mid[:, 1] < 0)) | ((mid[:, 1] == 0) & (mid[:, 0] < 0)))

    for kw, dtype, mesh in meshes_of_both_modes(scene):
        assert mesh.stats["corners_moved"] == 1, kw
        assert closed_but_for(mesh, outline), (kw, dtype)


def test_sides_whose_end_points_were_rounded_apart_are_sewn(rng):
    """Two bicubics sharing a side whose every point, end points included, was rounded apart by
    about 1e-9 (data written with few digits): joined, the corners moved, closed in both modes;
    at 1e-10 of the side's size they stay apart, and open."""
    grid = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    a = np.concatenate([grid * [1, -1], rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
    a[:, 0, 1] = 0
    b = np.concatenate([grid, rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
    b[:, 0] = a[:, 0]
    b[:, 0, [0, 2]] += rng.uniform(-1e-9, 1e-9, (4, 2))  # y stays 0: the side's points are those with y = 0
    scene = bezcore.Scene.from_patches(np.stack([a, b]))
    j = join_sides(scene)
    assert j["joined"] == 1 and len(j["corner_moves"]) == 2 and 0 < j["gap"] < 2e-9
    for kw, dtype, mesh in meshes_of_both_modes(scene):
        assert mesh.stats["join_gap"] == j["gap"] and shared_side_closed(mesh), (kw, dtype)
    apart = bezcore.tessellate(scene, level=7, dtype=np.float64, join_tolerance=1e-10)
    assert apart.stats["sides_joined"] == 0 and not shared_side_closed(apart)


def test_cli_reports_the_corners_moved(tmp_path, capsys, rng):
    """`bezcore tessellate` says how many corner points moved, in --json and in words."""
    a, hb = one_weight_neighbours(rng, 3.0)
    path = tmp_path / "pair.bv"
    bezcore.Scene.from_patches(a[None], hb[None]).save(path)
    moved = len(join_sides(bezcore.load(path))["corner_moves"])
    assert moved >= 1
    out = str(tmp_path / "pair.obj")
    assert main(["tessellate", str(path), "-o", out, "--level", "5", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["sides_joined"] == 1 and stats["corners_moved"] == moved and 0 < stats["join_gap"] < 1e-15
    assert main(["tessellate", str(path), "-o", out, "--tolerance", "0.5"]) == 0
    assert f"{moved} corner point{'s' if moved > 1 else ''} moved onto a neighbour's" in capsys.readouterr().out
    # welded, only the outline is open: 6 sides of 6 edges (the seam's float32 vertices would
    # mostly agree even apart: the float64 tests above show the crack)
    assert main(["tessellate", str(path), "-o", out, "--level", "6", "--weld", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["open_edges"] == 36


def test_a_sheet_whose_patches_were_rounded_apart_is_sewn(rng):
    """A 6 x 6 sheet of bicubics, every control point of every patch moved by up to 1e-7 on its
    own (patches fitted one by one): every inner side is joined, and at each inner corner the
    four patches' corners (four points) move onto one, through chains of joins (a review's
    case: the core's check of a joined curve's end points refused one whose side's own end
    was the point the others moved to). Welded, only the outline is open, in both modes."""
    n = 6
    g = np.stack(np.meshgrid(np.arange(3 * n + 1) / 3, np.arange(3 * n + 1) / 3, indexing="ij"), -1)
    pts = np.concatenate([g, 0.3 * np.sin(g[..., :1]) * np.cos(g[..., 1:])], -1)
    nets = np.stack([pts[3 * i:3 * i + 4, 3 * j:3 * j + 4] + rng.uniform(-1e-7, 1e-7, (4, 4, 3))
                     for i in range(n) for j in range(n)])
    scene = bezcore.Scene.from_patches(nets)
    j = join_sides(scene)
    assert j["joined"] == 2 * n * (n - 1) and len(j["corner_moves"]) == 3 * (n - 1) ** 2 + 4 * (n - 1)
    assert j["gap"] < 4e-7
    cam = bezcore.Camera((n / 2, -n, n), (n / 2, n / 2, 0))
    runs = [dict(level=5), dict(tolerance=1e-3), dict(camera=cam, width=W, height=H, cull=False),
            dict(camera=cam, width=W, height=H, cull=False, split=2)]
    for kw in runs:
        for dtype in (np.float32, np.float64):
            assert closed_but_for(bezcore.tessellate(scene, dtype=dtype, **kw), square_outline(n)), (kw, dtype)


def pole_fan(rng, moved=np.zeros(3), count=6):
    """`count` bicubics around a pole at the origin, each with its side u = 0 collapsed to it,
    neighbours sharing their radial sides; patch 0's copy of the pole (its collapsed side and
    its radial sides' ends there) moved by `moved`."""
    z = {(k, i): rng.uniform(-0.2, 0.2) for k in range(count) for i in range(1, 4)}

    def radial(k, i):
        a = 2 * np.pi * (k % count) / count
        return np.array([i / 3 * np.cos(a), i / 3 * np.sin(a), z[(k % count, i)]]) if i else np.zeros(3)

    nets = np.zeros((count, 4, 4, 3))
    for k in range(count):
        for i in range(4):
            for j in range(4):
                a = 2 * np.pi * (k + j / 3) / count
                nets[k, i, j] = (radial(k, i) if j == 0 else radial(k + 1, i) if j == 3 else np.zeros(3) if i == 0 else
                                 (i / 3 * np.cos(a), i / 3 * np.sin(a), rng.uniform(-0.2, 0.2)))
    nets[0, 0] += moved
    return nets


def test_a_pole_rounded_apart_in_one_patch_stays_one_point(rng):
    """Six patches about a pole; patch 0's pole is 1e-9 off the others'. Its radial sides join
    its neighbours' and every patch's pole moves onto one point: the whole collapsed row, not
    only its corners, in the uniform mode, and every sub-patch corner on it with split (a
    review's case: the pole became an edge used by up to 30 triangles). Closed but for the
    outer rim, nothing used more than twice."""
    scene = bezcore.Scene.from_patches(pole_fan(rng, np.array([1e-9, -7e-10, 3e-10])))
    assert len(join_sides(scene)["corner_moves"]) == 1
    runs = [dict(level=4), dict(level=7)] + [dict(tolerance=1e-3, split=k) for k in (1, 2, 4)]
    for kw in runs:
        for dtype in (np.float32, np.float64):
            m = bezcore.tessellate(scene, dtype=dtype, **kw).weld()
            edges, uses = m.edge_uses()
            rim = np.all(m.uv[edges][..., 0] == 1, axis=1)  # (the outer sides, u = 1, shared with none)
            assert np.all(uses[~rim] == 2) and np.all(uses <= 2) and rim.sum() > 0, (kw, dtype)


def test_a_strip_thinner_than_the_tolerance_keeps_its_width():
    """A bicubic strip 1 long and 5e-5 wide (below 1e-4 of its length): its two long sides are
    within the tolerance of each other, but joining them would draw each short side's ends
    onto one point and collapse the strip (a review's case: area 0, or folded in the uniform
    mode). A join is undone when a corner it moves bends any side by more than the tolerance
    times that side's size."""
    def strip(x0):
        return np.array([[(x0 + i / 3, 5e-5 * j / 3, 0.05 * np.sin(3 * (x0 + i / 3))) for j in range(4)] for i in range(4)])

    for count in (1, 3):
        scene = bezcore.Scene.from_patches(np.stack([strip(k) for k in range(count)]))
        j = join_sides(scene)
        assert j["joined"] == 0 and len(j["corner_moves"]) == 0
        for kw in (dict(level=6), dict(tolerance=1e-4)):
            m = bezcore.tessellate(scene, dtype=np.float64, **kw)
            v, t = m.vertices, m.triangles
            area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1).sum()
            assert area == pytest.approx(5e-5 * count, rel=0.01), kw


def test_a_raised_copy_with_end_points_apart_joins_at_every_scale():
    """A quadratic side and its raising to degree 3, the raised copy's end points 1e-12 of the
    size apart: joined at every scale (the raised polygon's box is 2/3 as tall, so the two
    windows fall in grids of other powers of two: the search missed 6 of 25 scales)."""
    def pair(scale):
        q = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 3.0], [2.0, 0.0, 0.0]]) * scale
        a = np.stack([q + [0, j / 3 * scale, 0.1 * scale * (j > 0)] for j in range(4)], 1)
        r = np.array([q[0], (q[0] + 2 * q[1]) / 3, (2 * q[1] + q[2]) / 3, q[2]])
        b = np.stack([r + [0, -j / 3 * scale, -0.1 * scale * (j > 0)] for j in range(4)], 1)
        b[0, 0, 0] += 1e-12 * scale
        b[-1, 0, 0] -= 1e-12 * scale
        return bezcore.Scene.from_patches(a[None], b[None])

    for scale in np.geomspace(1, 4, 25):
        scene = pair(scale)
        assert join_sides(scene)["joined"] == 1, scale
        assert shared_side_closed(bezcore.tessellate(scene, level=6, dtype=np.float64)), scale


def test_uniform_stats_report_the_moves_when_no_row_is_copied(rng):
    """Patches whose groups give other levels copy no row, but their corners still move: the
    stats say so, with the gap and its ratio (the ratio read 0 while the gap did not)."""
    a = one_weight_neighbours(rng, 3.0)[0]
    grid = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    b = np.concatenate([grid, rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
    b[:, 0] = a[:, 0]
    b[0, 0, 0] += 1e-9
    def rows(net):
        return "\n".join(" ".join(repr(float(x)) for x in p) for p in net.reshape(-1, 3))

    text = f"group 1 coarse #2\n4 3\n{rows(a)}\ngroup 2 fine #3\n4 3\n{rows(b)}\n"
    m = bezcore.tessellate(bezcore.loads(text))
    assert len(m.triangles) == 2 * 4 * 4 + 2 * 8 * 8
    assert m.stats["sides_joined"] == 0 and m.stats["corners_moved"] == 1
    assert m.stats["join_gap"] > 0 and m.stats["join_gap_ratio"] > 0


@pytest.mark.parametrize("seed", range(6))
def test_grids_with_some_sides_rounded_apart_close(seed):
    """A 3 x 3 grid of bicubics in which one to three patches' copies of a side were rounded
    apart by up to 1e-9, end points included or not: exact joins, joins with end points that
    differ and corners shared with patches that were not moved, mixed (a review's random
    grids: 12 of 30 refused in the adaptive mode before its fix). Closed but for the outline in
    both modes, at split 1, 2 and auto."""
    rng = np.random.default_rng(seed)
    n = 3
    g = np.stack(np.meshgrid(np.arange(3 * n + 1) / 3, np.arange(3 * n + 1) / 3, indexing="ij"), -1)
    pts = np.concatenate([g, rng.uniform(-0.3, 0.3, g.shape[:2] + (1,))], -1)
    nets = np.stack([pts[3 * i:3 * i + 4, 3 * j:3 * j + 4] for i in range(n) for j in range(n)])
    for _ in range(int(rng.integers(1, 4))):
        k, side = int(rng.integers(n * n)), int(rng.integers(4))
        rows = [(slice(None), 0), (-1, slice(None)), (slice(None), -1), (0, slice(None))][side]
        idx = np.arange(4) if rng.integers(2) else np.arange(1, 3)
        copy = nets[k][rows]
        copy[idx] += rng.uniform(-1e-9, 1e-9, (len(idx), 3))
        nets[k][rows] = copy
    scene = bezcore.Scene.from_patches(nets)
    cam = bezcore.Camera((n / 2, -n, n), (n / 2, n / 2, 0))
    runs = [dict(level=2), dict(level=5)] + [dict(camera=cam, width=W, height=H, cull=False, split=k) for k in (1, 2, "auto")]
    for kw in runs:
        for dtype in (np.float32, np.float64):
            assert closed_but_for(bezcore.tessellate(scene, dtype=dtype, **kw), square_outline(n)), (kw, dtype)


def test_a_pole_with_one_corner_written_apart_joins_its_seams(rng):
    """Six patches about a pole; patch 0's corner at the pole (one point of its collapsed side)
    is 1.3e-9 off. Its radial side joins the neighbour's: the pole side then draws together,
    which the bending rule allows for a side under 1/64 of the join's reach (it counts as a
    point already). The seams close; what stays open is that side's own row, within 1e-8 of
    the pole (it is not a point in the net, so its vertices are its curve's)."""
    nets = pole_fan(rng)
    nets[0, 0, 0] += [1e-9, -7e-10, 3e-10]
    scene = bezcore.Scene.from_patches(nets)
    j = join_sides(scene)
    assert j["joined"] == 1 and len(j["corner_moves"]) == 1
    for kw in (dict(level=3), dict(level=6), dict(tolerance=1e-3), dict(tolerance=1e-3, split=2)):
        for dtype in (np.float32, np.float64):
            m = bezcore.tessellate(scene, dtype=dtype, **kw).weld()
            edges, uses = m.edge_uses()
            rim = np.all(m.uv[edges][..., 0] == 1, axis=1)
            near_pole = np.all(np.linalg.norm(m.vertices[edges], axis=2) < 1e-8, axis=1)
            assert np.all(uses[~rim & ~near_pole] == 2) and np.all(uses <= 2), (kw, dtype)
