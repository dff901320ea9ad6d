"""The float32 copy of an adaptive mesh: its rounding is measured and reported, and warned of
where it reaches a share of the tolerance (the bounds certify the vertices as evaluated, in
float64). Far from the origin a patch's float32 vertices move by more than a fine tolerance:
the measured error then exceeds the tolerance, by no more than the reported rounding."""
import warnings

import numpy as np
import pytest

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error, world_error
from bezcore.float32_rounding import VERTEX_ROUNDING, WARN_SHARE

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
    rounding = m.stats["float32_rounding"]
    assert rounding == pytest.approx(VERTEX_ROUNDING * np.abs(m.vertices).max(), rel=1e-6) and rounding > tol
    err = max(world_error(far, m, samples=17).values())
    assert tol < err <= tol + rounding  # over the tolerance, within the rounding reported
    with warnings.catch_warnings():
        warnings.simplefilter("error", bezcore.PrecisionWarning)
        m0 = bezcore.tessellate(near, tolerance=tol)
    assert m0.stats["float32_rounding"] < WARN_SHARE * tol and m0.stats["float32_rounding_px"] is None
    assert max(world_error(near, m0, samples=17).values()) <= tol


def test_on_screen_the_rounding_is_in_pixels(data_dir):
    far = one_patch(data_dir, 1e5)
    cam = bezcore.Camera.frame(view_bounds(far), azimuth=30, elevation=40, aspect=W / H)
    with pytest.warns(bezcore.PrecisionWarning, match="px"):
        m = bezcore.tessellate(far, cam, W, H)
    px = m.stats["float32_rounding_px"]
    assert px >= WARN_SHARE * 0.5
    assert max(screen_error(far, m, cam, W, H, samples=17).values()) <= 0.5 + px
    # render makes the same mesh and does not warn: its image is rasterized in float32 anyway
    with warnings.catch_warnings():
        warnings.simplefilter("error", bezcore.PrecisionWarning)
        f = bezcore.render(far, W, H, camera=cam, shadows=False, ssao=False)
    assert f.stats["tessellation"]["float32_rounding_px"] == pytest.approx(px, rel=1e-6)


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
            assert 0 < m.stats["float32_rounding_px"] < 0.1 * WARN_SHARE * 0.5
