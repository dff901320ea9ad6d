"""Small golden images of the teapot for each analysis view and overlay, compared with a
tolerance (mean absolute difference, PSNR, fraction of bad pixels) so regressions show while
rounding differences between machines do not.

Regenerate (after checking the change is intended, by looking at the images):
    PYTHONPATH=python python tests/test_golden_views.py
which rewrites tests/golden/teapot_<case>.png.
"""
import numpy as np
import pytest

from golden_images import GOLDEN, assert_matches_golden, render_teapot, within

BASE = {"level": 8, "shadow_size": 256}
CASES = {
    "highlight": {"view": "highlight"},
    "reflection": {"view": "reflection"},
    "clip": {"clip": [(0, -1, 0, 0)], "azimuth": 80},
    "control_net": {"control_net": True},
    "wireframe": {"wireframe": True, "level": 2},  # coarse, so the edges stay apart at this size
    "bounding_box": {"bounding_box": True},
    "flip_normals": {"flip_normals": True, "two_sided": False},
}


def render_case(name):
    return render_teapot(**{**BASE, **CASES[name]})


@pytest.mark.parametrize("name", sorted(CASES))
def test_teapot_golden(name):
    f = render_case(name)
    mask = f.patch_id >= 0
    assert mask.sum() > 500
    # no NaN anywhere on the surface, whatever the view
    for buf in (f.position, f.normal, f.depth):
        assert np.isfinite(buf[mask]).all()
    assert_matches_golden(f.rgb, f"teapot_{name}.png", "tests/test_golden_views.py")


def test_golden_comparison_sees_a_change():
    # the tolerance is not so loose that another view passes for this one
    assert not within(render_case("highlight").rgb, render_case("reflection").rgb)


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    for case in CASES:
        out = render_case(case).save(GOLDEN / f"teapot_{case}.png")
        print("wrote", out)
