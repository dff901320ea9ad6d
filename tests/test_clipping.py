"""Clipping planes: the cut mesh lies in the kept half-space, the section is watertight, the
G-buffer has no surface on the clipped side, a torus section shows the inside of its tube."""
import numpy as np
import pytest

import bezcore
from bezcore import Camera, Mesh
from bezcore.clipping import check_planes, clip_mesh

QUIET = {"ssao": False, "shadows": False}


def side(mesh, plane):
    v = np.asarray(mesh.vertices, np.float64)
    return v @ np.asarray(plane[:3], np.float64) + plane[3]


def boundary_edges(mesh):
    """Edges used by exactly one triangle (a closed welded mesh has none)."""
    t = np.asarray(mesh.triangles, np.int64)
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), 1)
    uniq, count = np.unique(e, axis=0, return_counts=True)
    return uniq[count == 1]


@pytest.fixture
def torus(data_dir):
    return bezcore.load(data_dir / "tor.bv")


def test_clipped_mesh_lies_in_the_half_space(torus):
    mesh = bezcore.tessellate(torus, level=12)
    planes = [(0.3, -1.0, 0.5, 0.4), (0, 0, 1, 0.2)]
    cut = clip_mesh(mesh, planes)
    assert 0 < len(cut.triangles) < len(mesh.triangles)
    scale = np.abs(mesh.vertices).max()
    for p in planes:
        assert side(cut, p).min() >= -1e-6 * scale
    # every original vertex on the kept side survives; every one off it is gone
    keep = np.all([side(mesh, p) > 1e-6 for p in planes], axis=0)
    kept = {tuple(v) for v in cut.vertices.tolist()}
    assert all(tuple(v) in kept for v in mesh.vertices[keep].tolist())
    # normals stay unit, uv carried within the patch domain
    np.testing.assert_allclose(np.linalg.norm(cut.normals, axis=1), 1, atol=1e-5)
    assert cut.uv.min() >= 0 and cut.uv.max() <= 1
    # winding kept: face normals agree with the vertex normals
    t = cut.triangles
    v = cut.vertices.astype(np.float64)
    fn = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    big = np.linalg.norm(fn, axis=1) > 1e-10
    assert (np.einsum("ij,ij->i", fn[big], cut.normals[t[big, 0]]) > 0).mean() > 0.999


def test_cut_of_a_closed_mesh_is_watertight_up_to_the_plane(torus):
    plane = (0.2, 1.0, -0.3, 0.15)
    for mesh in (bezcore.tessellate(torus, level=10).weld(), bezcore.tessellate(torus, level=10)):
        assert len(boundary_edges(mesh.weld())) == 0  # closed before the cut
        cut = clip_mesh(mesh, [plane]).weld()  # unwelded: cut vertices must still match bit for bit
        edges = boundary_edges(cut)
        assert len(edges) > 20
        s = side(cut, plane)
        # the only open edges are those of the section, on the plane
        assert np.abs(s[edges]).max() < 1e-5


def test_clipped_render_has_no_surface_on_the_clipped_side(torus):
    plane = (1.0, 0.5, 0.0, -0.5)
    cam = Camera((6, -7, 5), (0, 0, 0), up=(0, 0, 1), fov=40)
    f = bezcore.render(torus, 200, 150, camera=cam, clip=[plane], **QUIET)
    mask = f.patch_id >= 0
    v = cam.view_matrix()
    world = np.einsum("ji,hwj->hwi", v[:3, :3], f.position.astype(np.float64) - v[:3, 3])
    s = world @ np.array(plane[:3]) + plane[3]
    assert mask.sum() > 2000
    assert s[mask].min() > -1e-3
    full = bezcore.render(torus, 200, 150, camera=cam, **QUIET)
    assert (full.patch_id >= 0).sum() > mask.sum()


def test_torus_section_shows_the_inside_of_the_outer_wall(torus):
    # Torus R = 2, r = 1 about z, cut by y >= 0 and seen from -y: where a pixel's ray passes
    # through the section disk (x - 2)^2 + z^2 < 1, it enters the tube's interior at y = 0 and
    # meets the outer wall from inside at y1 = sqrt((2 + sqrt(1 - z^2))^2 - x^2).
    cam = Camera((0, -40, 0), (0, 0, 0), up=(0, 0, 1), fov=12)
    w, h = 240, 120
    f = bezcore.render(torus, w, h, camera=cam, clip=[(0, 1, 0, 0)], level=24, **QUIET)
    mask = f.patch_id >= 0
    v = cam.view_matrix()
    p = np.einsum("ji,hwj->hwi", v[:3, :3], f.position.astype(np.float64) - v[:3, 3])
    x, y, z = p[..., 0], p[..., 1], p[..., 2]
    assert y[mask].min() > -1e-3
    for sign in (1, -1):
        disk = mask & ((x - 2 * sign) ** 2 + z ** 2 < 0.8 ** 2)
        y1 = np.sqrt((2 + np.sqrt(np.clip(1 - z ** 2, 0, 1))) ** 2 - x ** 2)
        np.testing.assert_allclose(y[disk], y1[disk], atol=0.02)
        # the disk is all there: its area in pixels (near-orthographic: 40 / tan(6 deg) scale)
        px_per_world = (h / 2) / (40 * np.tan(np.radians(6)))
        expected = np.pi * 0.8 ** 2 * px_per_world ** 2
        assert disk.sum() > 0.9 * expected


def test_bad_planes_raise():
    for bad in ([(0, 0, 0, 1)], [(np.nan, 0, 1, 0)], [(0, 0, 1, np.inf)], [(1, 2, 3)], "x", [[1, 0, 0, 0, 5]]):
        with pytest.raises(ValueError):
            check_planes(bad)
    scene = bezcore.Scene.from_patches(np.zeros((1, 2, 2, 3)) + np.array([[[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]]))
    with pytest.raises(ValueError, match="zero normal"):
        bezcore.render(scene, 32, 24, clip=[(0, 0, 0, 1)], **QUIET)


def test_everything_clipped_renders_background():
    scene = bezcore.Scene.from_patches(np.array([[[[0, 0, 0], [0, 1, 0]], [[1, 0, 0], [1, 1, 0]]]], float))
    cam = Camera((0.5, 0.5, 3), (0.5, 0.5, 0), up=(0, 1, 0))
    f = bezcore.render(scene, 32, 24, camera=cam, clip=[(0, 0, 1, -1)], **QUIET)
    assert (f.patch_id == -1).all()


def test_clip_carries_curvature_linearly():
    v = np.array([[0, 0, 0], [2, 0, 0], [0, 2, 0]], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (3, 1))
    m = Mesh(v, n, np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32), uv=np.zeros((3, 2), np.float32))
    m.curvature = {"gaussian": np.array([0, 2, 0], np.float32), "mean": np.array([1, 3, 1], np.float32),
                   "k1": np.zeros(3, np.float32), "k2": np.zeros(3, np.float32),
                   "degenerate": np.array([False, True, False])}
    cut = clip_mesh(m, [(-1, 0, 0, 1)])  # keep x <= 1
    at_cut = np.isclose(cut.vertices[:, 0], 1) & np.isclose(cut.vertices[:, 1], 0)
    assert at_cut.sum() == 1
    assert cut.curvature["gaussian"][at_cut][0] == pytest.approx(1.0)
    assert cut.curvature["mean"][at_cut][0] == pytest.approx(2.0)
    assert cut.curvature["degenerate"][at_cut][0]  # undefined at one end: flagged
    assert cut.curvature["gaussian"].dtype == np.float32 and cut.curvature["degenerate"].dtype == bool


def test_vertices_on_the_plane_leave_no_slivers():
    # an octagon fanned from its centre, cut through the centre: by x >= 0 (through two rim
    # vertices too) and by a plane through the centre only. Exactly half the area stays, with
    # no zero-area triangle where a vertex lies on the plane.
    c, r = np.cos(np.pi / 4), np.sin(np.pi / 4)
    rim = [(1, 0), (c, r), (0, 1), (-c, r), (-1, 0), (-c, -r), (0, -1), (c, -r)]
    v = np.array([(0, 0, 0)] + [(x, y, 0) for x, y in rim], np.float32)
    t = np.array([[0, 1 + k, 1 + (k + 1) % 8] for k in range(8)], np.int32)
    m = Mesh(v, np.tile(np.array([0, 0, 1], np.float32), (9, 1)), t, np.zeros(8, np.int32))
    octagon = 8 * 0.5 * np.sin(np.pi / 4)
    for plane, ntris in (((1, 0, 0, 0), 4), ((1, 0.2, 0, 0), None)):
        cut = clip_mesh(m, [plane])
        vv = cut.vertices.astype(np.float64)
        area = np.linalg.norm(np.cross(vv[cut.triangles[:, 1]] - vv[cut.triangles[:, 0]],
                                       vv[cut.triangles[:, 2]] - vv[cut.triangles[:, 0]]), axis=1) / 2
        assert area.min() > 1e-3
        assert area.sum() == pytest.approx(octagon / 2, rel=1e-6)
        if ntris is not None:
            assert len(cut.triangles) == ntris


def test_cut_through_mesh_vertices_stays_watertight(torus):
    # planes through the torus' own grid vertices (z = 0 and x = 0 hold whole rows of them)
    mesh = bezcore.tessellate(torus, level=8)
    for plane in ((0, 0, 1, 0), (1, 0, 0, 0), (1, 0, 1, 0)):
        assert (side(mesh, plane) == 0).sum() > 8
        cut = clip_mesh(mesh, [plane]).weld()
        edges = boundary_edges(cut)
        assert len(edges) > 8
        assert np.abs(side(cut, plane)[edges]).max() < 1e-5


def test_planes_of_any_scale_cut_alike(torus):
    """(1e308, 1e308, 0, 0) overflowed in the distances: every vertex NaN, "mesh.uv has NaN or
    infinite values". Planes are scaled by a power of two first, exactly: the same cut, bit for
    bit, at any power-of-two scale."""
    mesh = bezcore.tessellate(torus, level=8)
    ref = clip_mesh(mesh, check_planes([(1.0, 1.0, 0.0, 0.25)]))
    for k in (1000, -1000, 3, 0):
        scale = 2.0 ** k
        cut = clip_mesh(mesh, check_planes([(scale, scale, 0.0, 0.25 * scale)]))
        assert np.array_equal(cut.vertices, ref.vertices) and np.array_equal(cut.triangles, ref.triangles), k
    huge = clip_mesh(mesh, check_planes([(1e308, 1e308, 0.0, 0.0)]))
    assert np.all(np.isfinite(huge.vertices)) and len(huge.triangles) > 0
    assert np.all(huge.vertices[:, 0] + huge.vertices[:, 1] >= -1e-9)
