"""Parts off the view held to a world tolerance (tessellate's off_view=U, render's mesh where
lights cast shadows): each part off the view stays within the view's tolerance as if it were on
it, or within U scene units, whichever is coarser, and U where its depth was clamped to the near
plane (beside or behind the eye), where "exact" caps whole patches. Measured with
bezcore.bench.tess_error.off_view_error; the parts on the view as screen_error measures them."""
import numpy as np
import pytest

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import off_view_error, screen_error
from bezcore.camera import bounding_sphere
from test_adaptive_tessellation import welded_edge_uses

W, H = 160, 120


def inside(scene):
    lo, hi = view_bounds(scene)
    c = (lo + hi) / 2
    return bezcore.Camera(c, c + np.array([1.0, 0, 0]))


@pytest.mark.parametrize("name", ["teapot", "tor"])
def test_parts_off_the_view_held_to_a_world_tolerance(data_dir, name):
    scene = bezcore.load(data_dir / f"{name}.bv")
    cam = inside(scene)
    lo, hi = view_bounds(scene)
    U = 2e-4 * float(np.linalg.norm(hi - lo))
    kw = dict(cull=False, split=1)
    exact = bezcore.tessellate(scene, cam, W, H, off_view="exact", **kw)
    held = bezcore.tessellate(scene, cam, W, H, off_view=U, **kw)
    coarse = bezcore.tessellate(scene, cam, W, H, off_view="coarse", **kw)
    assert held.stats["off_view"] == U
    assert exact.stats["capped"] > 0  # pieces beside the eye, their depth clamped
    assert held.stats["capped"] == 0 and held.stats["near_clamped"] == 0
    assert len(coarse.triangles) < len(held.triangles) < len(exact.triangles) / 4
    assert 0 < max(screen_error(scene, held, cam, W, H, samples=17).values()) <= 0.5
    worst = max(off_view_error(scene, held, cam, W, H, 0.5, U, samples=17).values())
    assert 0.1 < worst <= 1, worst
    # the measure sees what the coarse mesh leaves out there
    assert max(off_view_error(scene, coarse, cam, W, H, 0.5, U, samples=17).values()) > 1
    if name == "tor":  # closed, every edge on two triangles (coarse makes some quads twice)
        assert np.all(welded_edge_uses(held) == 2)


def test_an_off_view_tolerance_holds_no_side_finer_than_exact(data_dir):
    """Within the larger of two tolerances is within one of them: no side takes a finer level
    than "exact" gives it (nor an interior window, but the grid with the fewest cells may then
    be finer in one direction, and strips beside sides coarser than their grid may add
    triangles: here the counts still fall). At Camera.frame nothing lies off the view, and a
    tolerance finer than the view's everywhere changes nothing: the same mesh, bit for bit."""
    scene = bezcore.load(data_dir / "cubeg2.bv")
    lo, hi = view_bounds(scene)
    framed = bezcore.Camera.frame((lo, hi), aspect=W / H)
    views = [bezcore.Camera(framed.target + s * (framed.eye - framed.target), framed.target, fov=framed.fov)
             for s in (1.0, 0.3)] + [inside(scene)]
    for cam in views:
        kw = dict(cull=False, split=1)
        exact = bezcore.tessellate(scene, cam, W, H, off_view="exact", **kw)
        with pytest.warns(bezcore.PrecisionWarning):  # 1e-9 is far below the float32 vertices' rounding
            same = bezcore.tessellate(scene, cam, W, H, off_view=1e-9, **kw)
        if cam is views[0] or exact.stats["near_clamped"] == 0:
            assert np.array_equal(exact.vertices, same.vertices) and np.array_equal(exact.triangles, same.triangles)
        held = bezcore.tessellate(scene, cam, W, H, off_view=1e-2, **kw)
        if cam is views[0]:
            assert np.array_equal(exact.vertices, held.vertices) and np.array_equal(exact.triangles, held.triangles)
        if exact.stats["near_clamped"] == 0:
            assert np.all(held.stats["edge_levels"] <= exact.stats["edge_levels"])
            assert len(held.triangles) <= len(exact.triangles)
        else:  # beside the eye "exact" caps what held certifies
            assert held.stats["capped"] == 0 < exact.stats["capped"]


def test_off_view_takes_coarse_exact_or_a_positive_number(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    cam = inside(scene)
    for bad in ("none", 0, -1.0, float("inf"), float("nan"), True):
        with pytest.raises(ValueError, match="off_view"):
            bezcore.tessellate(scene, cam, W, H, off_view=bad)
    assert bezcore.tessellate(scene, cam, W, H, off_view=3).stats["off_view"] == 3.0


def test_render_holds_shadow_casters_off_the_view_to_shadow_map_texels(data_dir):
    """With shadows, render holds the parts off the view to tolerance_px texels of the finest
    shadow map: from inside the teapot a fraction of the exact mesh's triangles, and the image
    as the exact mesh gives it (the shadow edges within a texel, the parts on the view within
    the tolerance)."""
    scene = bezcore.load(data_dir / "teapot.bv")
    cam = inside(scene)
    held = bezcore.render(scene, W, H, camera=cam, shadow_size=512)
    exact = bezcore.render(scene, W, H, camera=cam, shadow_size=512, off_view="exact")
    t_held, t_exact = held.stats["tessellation"], exact.stats["tessellation"]
    # the default key light is directional: texels of 2 r / size, r the radius of the sphere
    # around the scene
    _, r = bounding_sphere(*view_bounds(scene))
    assert t_held["off_view"] == pytest.approx(0.5 * 2 * r / 512, rel=1e-12)
    assert t_exact["off_view"] == "exact" and t_exact["capped"] > 0 and t_held["capped"] == 0
    assert t_held["patches_culled"] == 0  # shadow casters are kept
    assert t_held["triangles"] < t_exact["triangles"] / 10
    mse = np.mean((held.rgb.astype(np.float64) - exact.rgb.astype(np.float64)) ** 2)
    assert 0 < mse and 10 * np.log10(255.0 ** 2 / mse) >= 40
    assert np.array_equal(held.patch_id >= 0, exact.patch_id >= 0)
    with pytest.raises(ValueError, match="off_view"):
        bezcore.render(scene, W, H, camera=cam, off_view="some")
    with pytest.raises(ValueError, match="off_view"):
        bezcore.render(scene, W, H, camera=cam, off_view="exact", level=4)
    for bad in (None, "0.5", True):  # checked before the shadow-map tolerance is made of it
        with pytest.raises(ValueError, match="tolerance_px"):
            bezcore.render(scene, W, H, camera=cam, tolerance_px=bad)


def test_render_off_view_follows_the_lights(data_dir):
    """A point light's texels are finest at the near side of the sphere; a point light inside
    the sphere casts no shadows, so the parts off the view are coarse (and patches culled)."""
    scene = bezcore.load(data_dir / "teapot.bv")
    cam = inside(scene)
    lo, hi = view_bounds(scene)
    far = hi + 3 * (hi - lo)
    stats = bezcore.render(scene, W, H, camera=cam, ssao=False, shadow_size=256,
                           lights=[bezcore.PointLight(far)]).stats["tessellation"]
    center, r = bounding_sphere(lo, hi)
    near, tan_half = bezcore.PointLight(far)._frustum(center, r, 256)
    assert stats["off_view"] == pytest.approx(0.5 * 2 * tan_half * near / 256, rel=1e-12)
    inside_light = [bezcore.PointLight((lo + hi) / 2)]
    stats = bezcore.render(scene, W, H, camera=cam, ssao=False, lights=inside_light).stats["tessellation"]
    assert stats["off_view"] == "coarse" and stats["patches_culled"] > 0


def test_each_eye_of_an_anaglyph_has_its_own_mesh(data_dir):
    """An anaglyph tessellates once per eye, for that eye: from inside the teapot each mesh is
    within the tolerance for its eye, a fraction of the exact mesh, and the image as the exact
    meshes give it."""
    scene = bezcore.load(data_dir / "teapot.bv")
    cam = inside(scene)
    held = bezcore.render(scene, W, H, camera=cam, anaglyph=True, shadow_size=512)
    exact = bezcore.render(scene, W, H, camera=cam, anaglyph=True, shadow_size=512, off_view="exact")
    eyes_held, eyes_exact = held.stats["tessellation_eyes"], exact.stats["tessellation_eyes"]
    assert held.stats["tessellation"] == eyes_held[0] and len(eyes_held) == 2
    assert held.stats["triangles_eyes"] == [s["triangles"] for s in eyes_held]
    for h, e in zip(eyes_held, eyes_exact):
        assert h["capped"] == 0 < e["capped"] and h["triangles"] < e["triangles"] / 10
    mse = np.mean((held.rgb.astype(np.float64) - exact.rgb.astype(np.float64)) ** 2)
    assert 0 < mse and 10 * np.log10(255.0 ** 2 / mse) >= 40
    # each eye's mesh, made again as render makes it (one grid per patch, the quotient bound on
    # screen), is within the tolerance for that eye
    dist = float(np.linalg.norm(cam.target - cam.eye))
    right = cam.view_matrix()[0, :3]
    sphere = bounding_sphere(*view_bounds(scene))
    for sign, stats in zip((-1, 1), eyes_held):
        eye = bezcore.Camera(cam.eye + sign * 0.02 * dist * right, cam.target, cam.up, cam.fov, cam.near, cam.far)
        m = bezcore.tessellate(scene, eye, W, H, cull=False, off_view=stats["off_view"], split=1, tight_bounds=False)
        assert len(m.triangles) == stats["triangles"]
        near = eye.near_for(*sphere)
        assert 0 < max(screen_error(scene, m, eye, W, H, samples=9, near=near).values()) <= 0.5
