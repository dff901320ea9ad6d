"""Highlight and reflection lines against analytic planes: straight, parallel, spaced by the step."""
import math

import numpy as np
import pytest

import bezcore
from bezcore import Camera, Mesh
from bezcore.highlight_lines import check_light_line, line_distance, line_field, reflect

QUIET = {"ssao": False, "shadows": False}


def plane_scene(half=4.0):
    """A bilinear patch: the square [-half, half]^2 in z = 0, normal +z."""
    ctrl = np.zeros((1, 2, 2, 3))
    ctrl[0, :, :, 0] = [[-half, -half], [half, half]]
    ctrl[0, :, :, 1] = [[-half, half], [-half, half]]
    return bezcore.Scene.from_patches(ctrl)


def stripe_centres(profile, dark_below=128):
    """Darkness-weighted centres (in pixels, pixel centres at i + 0.5) of the dark runs of a
    1-D profile of 8-bit values, leaving out runs that touch either end."""
    dark = profile < dark_below
    centres, k, n = [], 0, len(profile)
    while k < n:
        if not dark[k]:
            k += 1
            continue
        j = k
        while j < n and dark[j]:
            j += 1
        if k > 0 and j < n:
            lo, hi = max(k - 2, 0), min(j + 2, n)  # the soft edges belong to the stripe too
            w = 255.0 - profile[lo:hi].astype(np.float64)
            w = np.clip(w - w.min(), 0, None)
            centres.append(float(np.sum(w * (np.arange(lo, hi) + 0.5)) / np.sum(w)))
        k = j
    return np.array(centres)


def world_from_gbuffer(frame, cam):
    """World-space position of each covered pixel from the view-space G-buffer."""
    v = cam.view_matrix()
    rot, t = v[:3, :3], v[:3, 3]
    return np.einsum("ji,hwj->hwi", rot, frame.position.astype(np.float64) - t)


def test_highlight_lines_on_a_plane_are_straight_and_spaced_by_the_step():
    # Plane z = 0 seen head-on; light line through (x0, 0, 3) along y. Then B x N = +x and
    # d(P) = x0 - x: one stripe per x = x0 - k * step, vertical in the image.
    w, h, fov, dist = 256, 192, 60.0, 6.0
    step, x0 = 0.5, 0.3
    cam = Camera((0, 0, dist), (0, 0, 0), up=(0, 1, 0), fov=fov)
    f = bezcore.render(plane_scene(6.0), w, h, camera=cam, view="highlight", highlight_step=step,
                       highlight_line=((x0, 0, 3), (0, 1, 0)), highlight_width=0.25, **QUIET)
    assert (f.patch_id >= 0).all()
    # world x of pixel column centres on the plane
    half_w = dist * math.tan(math.radians(fov) / 2) * w / h
    px_per_world = (w / 2) / half_w
    red = f.rgb[..., 0]
    rows = range(10, h - 10, 7)
    per_row = [stripe_centres(red[y]) for y in rows]
    n = len(per_row[0])
    assert n >= 10
    # straight: every row finds the same stripes at the same columns
    for c in per_row:
        assert len(c) == n
        np.testing.assert_allclose(c, per_row[0], atol=0.05)
    x_world = (per_row[0] - w / 2) / px_per_world
    # evenly spaced by the step, each at x0 - k * step
    np.testing.assert_allclose(np.diff(x_world), step, atol=0.1 / px_per_world)
    k = np.round((x0 - x_world) / step)
    np.testing.assert_allclose(x_world, x0 - k * step, atol=0.1 / px_per_world)


def test_highlight_field_matches_the_analytic_distance_from_an_oblique_camera():
    # tilted light direction, camera at an angle: the view-space field must equal the
    # world-space formula (A - P) . (B x N) / |B x N| with N = +z
    cam = Camera((1.5, -3.0, 4.0), (0.2, 0.1, 0), up=(0, 0, 1), fov=50)
    a, b = np.array([0.4, -0.2, 2.5]), np.array([1.0, 2.0, 0.5])
    f = bezcore.render(plane_scene(), 160, 120, camera=cam, view="highlight", highlight_step=0.3,
                       highlight_line=(a, b), **QUIET)
    mask = f.patch_id >= 0
    assert mask.sum() > 5000
    d = line_field("highlight", f.position, f.normal, cam.view_matrix(), (a, b), mask)
    p = world_from_gbuffer(f, cam)
    bn = np.cross(b / np.linalg.norm(b), [0, 0, 1.0])
    expected = np.einsum("hwk,k->hw", a - p, bn / np.linalg.norm(bn))
    np.testing.assert_allclose(d[mask], expected[mask], atol=1e-4)
    assert np.isnan(d[~mask]).all()


def test_reflection_lines_on_a_plane_are_straight_and_parallel():
    # Plane z = 0 seen from straight above; light line through (0, 0, 2) along x, parallel to
    # the plane. The reflected ray from P is the ray from the mirrored eye E' = (0, 0, -dist)
    # through P, so d depends on y only: stripes are rows of the image, straight and parallel.
    w, h, dist = 192, 192, 5.0
    cam = Camera((0, 0, dist), (0, 0, 0), up=(0, 1, 0), fov=60)
    line = ((0, 0, 2.0), (1, 0, 0))
    f = bezcore.render(plane_scene(), w, h, camera=cam, view="reflection", highlight_step=0.4,
                       highlight_line=line, **QUIET)
    red = f.rgb[..., 0]
    cols = range(8, w - 8, 9)
    per_col = [stripe_centres(red[:, x]) for x in cols]
    n = len(per_col[0])
    assert n >= 4
    for c in per_col:
        assert len(c) == n
        np.testing.assert_allclose(c, per_col[0], atol=0.05)
    # and the field against the mirrored-eye formula, independent of the reflection code
    mask = f.patch_id >= 0
    d = line_field("reflection", f.position, f.normal, cam.view_matrix(), line, mask)
    p = world_from_gbuffer(f, cam)
    r = p - np.array([0, 0, -dist])
    bx = np.cross([1.0, 0, 0], r)
    expected = np.einsum("hwk,hwk->hw", np.array(line[0]) - p, bx) / np.linalg.norm(bx, axis=-1)
    np.testing.assert_allclose(d[mask], expected[mask], atol=2e-4)


def test_reflection_lines_from_an_oblique_eye_are_still_parallel_to_the_light():
    # the level sets of d on the plane are the planes through E' containing B: lines y = const
    cam = Camera((0.7, -2.5, 3.0), (0, 0, 0), up=(0, 0, 1), fov=55)
    line = ((0.3, 0.2, 1.5), (1, 0, 0))
    f = bezcore.render(plane_scene(), 160, 120, camera=cam, view="reflection", highlight_step=0.4,
                       highlight_line=line, **QUIET)
    mask = f.patch_id >= 0
    d = line_field("reflection", f.position, f.normal, cam.view_matrix(), line, mask)
    p = world_from_gbuffer(f, cam)
    # d is a function of world y alone: pixels whose y agree to 1e-3 have d agreeing closely
    y, dv = p[mask][:, 1], d[mask]
    order = np.argsort(y)
    y, dv = y[order], dv[order]
    close = np.diff(y) < 1e-4
    assert close.sum() > 100
    assert np.max(np.abs(np.diff(dv)[close])) < 5e-3


def test_line_distance_formula_and_parallel_case():
    # skew lines: x axis through the origin and the line (0, 1, 5) + t z... distance 1 along y
    p = np.array([[0.0, 0, 0]])
    d = line_distance(p, np.array([[1.0, 0, 0]]), np.array([0, 1.0, 5]), np.array([0, 0, 1.0]))
    assert abs(abs(d[0]) - 1.0) < 1e-12
    # parallel lines 2 apart: no NaN, the parallel distance
    d = line_distance(p, np.array([[0, 0, 3.0]]), np.array([2.0, 0, 0]), np.array([0, 0, 1.0]))
    assert d[0] == pytest.approx(2.0)
    # reflection about +z flips the z component
    np.testing.assert_allclose(reflect(np.array([0.6, 0, -0.8]), np.array([0, 0, 1.0])), [0.6, 0, 0.8])


@pytest.mark.parametrize("bad", [((0, 0, 1), (0, 0, 0)), ((0, 0, np.nan), (1, 0, 0)), ((0, 0), (1, 0, 0)), "line"])
def test_bad_light_lines_raise(bad):
    with pytest.raises(ValueError):
        check_light_line(bad)


@pytest.mark.parametrize("kw", [{"highlight_step": 0}, {"highlight_step": -1.0}, {"highlight_step": np.inf},
                                {"highlight_width": 0.0}, {"highlight_width": 1.5},
                                {"highlight_line": ((0, 0, 1), (0, 0, 0))}])
def test_bad_highlight_settings_raise(kw):
    with pytest.raises(ValueError):
        bezcore.render(plane_scene(), 32, 24, view="highlight", **kw, **QUIET)


def test_views_on_the_teapot_have_no_nan_and_stripes(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    for view in ("highlight", "reflection"):
        f = bezcore.render(scene, 160, 120, view=view, **QUIET)
        mask = f.patch_id >= 0
        cam = Camera.frame(scene, aspect=160 / 120)
        lo, hi = scene.bounds()
        c = (lo + hi) / 2
        r = np.linalg.norm(hi - lo) / 2
        from bezcore.highlight_lines import default_light_line
        d = line_field(view, f.position, f.normal, cam.view_matrix(), default_light_line(c, r), mask)
        assert np.isfinite(d[mask]).all()
        # both stripe and surface colours appear
        red = f.rgb[..., 0][mask]
        assert (red < 60).sum() > 100 and (red > 180).sum() > 100
