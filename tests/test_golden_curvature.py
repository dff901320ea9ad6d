"""Small golden images of the teapot for each curvature view (and each style), compared with a
tolerance (mean absolute difference, PSNR, fraction of bad pixels) so regressions show while
rounding differences between machines do not.

Regenerate (after checking the change is intended, by looking at the images):
    PYTHONPATH=python python tests/test_golden_curvature.py
which rewrites tests/golden/teapot_curvature_<view>_<style>.png.
"""
import numpy as np
import pytest

from golden_images import GOLDEN, assert_matches_golden, render_teapot, within

BASE = {"level": 8, "ssao": False, "shadows": False}
CASES = {
    "gaussian_color": {"view": "gaussian"},
    "mean_bands": {"view": "mean", "curvature_style": "bands"},
    "max_gray": {"view": "max", "curvature_style": "gray"},
    "min_color": {"view": "min"},
    "mean_range": {"view": "mean", "curvature_range": (-0.05, 0.05)},
}


def render_case(name):
    return render_teapot(**{**BASE, **CASES[name]})


@pytest.mark.parametrize("name", sorted(CASES))
def test_teapot_curvature_golden(name):
    f = render_case(name)
    visible = f.patch_id != -1
    assert visible.sum() > 500
    assert np.isfinite(f.curvature[visible]).all()
    assert_matches_golden(f.rgb, f"teapot_curvature_{name}.png", "tests/test_golden_curvature.py")


def test_golden_comparison_sees_a_change():
    # the tolerance is not so loose that another quantity passes for this one
    assert not within(render_case("gaussian_color").rgb, render_case("min_color").rgb)


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    for case in CASES:
        out = render_case(case).save(GOLDEN / f"teapot_curvature_{case}.png")
        print("wrote", out)
