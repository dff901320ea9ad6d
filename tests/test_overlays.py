"""Overlays: a flat quad's wireframe at its analytic pixels, hidden net lines stay hidden,
the bounding box, determinism."""
import math

import numpy as np
import pytest

import bezcore
from bezcore import Camera, Mesh
from bezcore.overlays import (BOUNDING_BOX_RGB, CONTROL_NET_RGB, WIREFRAME_RGB, box_segments, control_net_segments,
                              wireframe_segments)

QUIET = {"ssao": False, "shadows": False}


def code(rgb):
    return (np.asarray(rgb) * 255 + 0.5).astype(np.uint8)


def drawn(frame, rgb):
    return np.all(frame.rgb == code(rgb), axis=-1)


def project(cam, w, h, p):
    """Pixel coordinates (x right, y down; pixel centres at +0.5) of world points."""
    v = cam.view_matrix()
    q = np.asarray(p, np.float64) @ v[:3, :3].T + v[:3, 3]
    f = 1 / math.tan(math.radians(cam.fov) / 2)
    ndc = np.stack([f * h / w * q[:, 0] / -q[:, 2], f * q[:, 1] / -q[:, 2]], 1)
    return np.stack([(ndc[:, 0] * 0.5 + 0.5) * w, (0.5 - ndc[:, 1] * 0.5) * h], 1)


def unit_quad(z=0.0, half=1.0):
    v = np.array([[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    return Mesh(v, n, np.array([[0, 1, 2], [0, 2, 3]], np.int32), np.zeros(2, np.int32))


def test_wireframe_of_a_flat_quad_at_the_analytic_pixels():
    w = h = 128
    cam = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=30)
    f = bezcore.render(unit_quad(), w, h, camera=cam, wireframe=True, **QUIET)
    on = drawn(f, WIREFRAME_RGB)
    (x0, y1), (x1, y0) = project(cam, w, h, [[-1, -1, 0], [1, 1, 0]])
    c0, c1, r0, r1 = int(math.floor(x0)), int(math.floor(x1)), int(math.floor(y0)), int(math.floor(y1))
    assert (c0, c1) == (16, 111)  # 64 +- 64 * cot(15 deg) / 5
    # the four sides: whole columns/rows of pixels between the corners
    assert on[r0:r1 + 1, c0].all() and on[r0:r1 + 1, c1].all()
    assert on[r0, c0:c1 + 1].all() and on[r1, c0:c1 + 1].all()
    # the diagonal (0, 2) from (-1, -1) to (1, 1): y = x in the image's flipped rows
    ys, xs = np.nonzero(on)
    inner = (xs > c0 + 1) & (xs < c1 - 1) & (ys > r0 + 1) & (ys < r1 - 1)
    px, py = xs[inner] + 0.5, ys[inner] + 0.5
    # distance of each drawn inner pixel centre to the projected diagonal
    a, b = project(cam, w, h, [[-1, -1, 0], [1, 1, 0]])
    d = np.abs((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0])) / np.linalg.norm(b - a)
    assert d.max() < 0.75
    assert len(np.unique(ys[inner])) == (r1 - 1) - (r0 + 1) - 1  # one or more pixels on every inner row
    # nothing drawn outside the quad's pixels
    assert not on[:, :c0].any() and not on[:, c1 + 1:].any() and not on[:r0].any() and not on[r1 + 1:].any()


def test_hidden_control_net_lines_are_not_drawn_through_the_surface():
    # a flat quad A (degree 1) at z = 0 in front of a bigger biquadratic flat patch B at z = -1
    # whose net has inner lines x = 0 and y = 0 that pass behind A
    a = np.zeros((1, 2, 2, 3))
    a[0, :, :, 0] = [[-1, -1], [1, 1]]
    a[0, :, :, 1] = [[-1, 1], [-1, 1]]
    s = np.array([-1.5, 0.0, 1.5])
    b = np.zeros((1, 3, 3, 3))
    b[0, ..., 0], b[0, ..., 1] = np.meshgrid(s, s, indexing="ij")
    b[0, ..., 2] = -1
    scene = bezcore.Scene.from_patches(a, b)
    w = h = 160
    cam = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=30)
    f = bezcore.render(scene, w, h, camera=cam, control_net=True, **QUIET)
    on = drawn(f, CONTROL_NET_RGB)
    (ax0, ay1), (ax1, ay0) = project(cam, w, h, [[-1, -1, 0], [1, 1, 0]])
    # B's inner line x = 0 projects to the middle column; behind A it is hidden ...
    col = int(math.floor(project(cam, w, h, [[0, 0, -1]])[0, 0]))
    rows_behind = np.arange(int(ay0) + 2, int(ay1) - 1)
    assert not on[rows_behind, col].any()
    assert not on[int(ay0) + 2:int(ay1) - 1, int(ax0) + 2:int(ax1) - 1].any()  # A's inside: no net at all
    # ... and drawn where nothing is in front of it
    (_, by1), (_, by0) = project(cam, w, h, [[0, -1.5, -1], [0, 1.5, -1]])
    above = np.arange(int(by0) + 1, int(ay0) - 1)
    assert len(above) > 5 and on[above, col].all()
    # A's own net (its edges, on its surface) is visible
    assert on[int(ay0) + 5:int(ay1) - 5, int(math.floor(ax0))].all()


def test_bounding_box_of_a_cube_face_on():
    # a unit cube's mesh seen head-on: the near face of its box projects to a square
    w = h = 128
    cam = Camera((0, 0, 6), (0, 0, 0), up=(0, 1, 0), fov=40)
    scene = bezcore.loads("1\n8 6\n" + "\n".join(f"{x} {y} {z}" for x in (-1, 1) for y in (-1, 1) for z in (-1, 1))
                          + "\n4 0 1 3 2\n4 4 6 7 5\n4 0 4 5 1\n4 2 3 7 6\n4 0 2 6 4\n4 1 5 7 3\n")
    f = bezcore.render(scene, w, h, camera=cam, bounding_box=True, two_sided=True, **QUIET)
    on = drawn(f, BOUNDING_BOX_RGB)
    (x0, y1), (x1, y0) = project(cam, w, h, [[-1, -1, 1], [1, 1, 1]])
    c0, c1, r0, r1 = (int(math.floor(v)) for v in (x0, x1, y0, y1))
    assert on[r0:r1 + 1, c0].all() and on[r0:r1 + 1, c1].all() and on[r0, c0:c1 + 1].all()
    # the back face's edges are behind the cube: hidden, so nothing strictly inside the front square
    assert not on[r0 + 2:r1 - 1, c0 + 2:c1 - 1].any()


def test_segment_builders():
    assert box_segments((0, 0, 0), (1, 2, 3)).shape == (12, 2, 3)
    lengths = np.linalg.norm(np.diff(box_segments((0, 0, 0), (1, 2, 3)), axis=1)[:, 0], axis=1)
    assert sorted(lengths.tolist()) == [1.0] * 4 + [2.0] * 4 + [3.0] * 4
    # a bicubic net: 2 * 4 * 3 segments; a cubic triangle: 3 * (1 + 2 + 3)
    assert len(control_net_segments(bezcore.Scene.from_patches(np.zeros((1, 4, 4, 3))))) == 24
    assert len(control_net_segments(bezcore.Scene.from_patches(np.zeros((1, 10, 3))))) == 18
    # rational points are projected
    r = np.ones((1, 2, 2, 4))
    r[..., :3] = 2.0
    r[..., 3] = 2.0
    assert np.allclose(control_net_segments(bezcore.Scene.from_patches(r)), 1.0)
    assert len(wireframe_segments(unit_quad())) == 5


def test_overlays_on_a_mesh_without_scene_need_a_scene_for_the_net():
    with pytest.raises(ValueError, match="control_net"):
        bezcore.render(unit_quad(), 32, 32, control_net=True, **QUIET)


def test_overlays_are_deterministic(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    kw = dict(control_net=True, wireframe=True, bounding_box=True, level=6, **QUIET)
    a = bezcore.render(scene, 160, 120, **kw)
    b = bezcore.render(scene, 160, 120, **kw)
    assert np.array_equal(a.rgb, b.rgb)
    assert drawn(a, CONTROL_NET_RGB).sum() > 200 and drawn(a, WIREFRAME_RGB).sum() > 200


def test_overlays_refuse_the_shadow_map_view():
    with pytest.raises(ValueError, match="shadow_map"):
        bezcore.render(unit_quad(), 32, 32, view="shadow_map", wireframe=True)
