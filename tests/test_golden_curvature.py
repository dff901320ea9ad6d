"""Small golden images of the teapot for each curvature view (and each style), compared with a
tolerance (mean absolute difference, PSNR, fraction of bad pixels) so regressions show while
rounding differences between machines do not.

Regenerate (after checking the change is intended, by looking at the images):
    PYTHONPATH=python python tests/test_golden_curvature.py
which rewrites tests/golden/teapot_curvature_<view>_<style>.png.
"""
from pathlib import Path

import numpy as np
import pytest

import bezcore

GOLDEN = Path(__file__).resolve().parent / "golden"
SIZE = (96, 72)
BASE = {"level": 8, "ssao": False, "shadows": False}
CASES = {
    "gaussian_color": {"view": "gaussian"},
    "mean_bands": {"view": "mean", "curvature_style": "bands"},
    "max_gray": {"view": "max", "curvature_style": "gray"},
    "min_color": {"view": "min"},
    "mean_range": {"view": "mean", "curvature_range": (-0.05, 0.05)},
}
MAX_MEAN_ABS = 1.5  # 8-bit codes
MIN_PSNR = 30.0  # dB
BAD_CODE = 48
MAX_BAD_FRACTION = 0.01


def render_case(name):
    scene = bezcore.load(bezcore.examples.path("teapot"))
    cam = bezcore.Camera.frame(scene, azimuth=-60.0, aspect=SIZE[0] / SIZE[1])
    return bezcore.render(scene, *SIZE, camera=cam, **{**BASE, **CASES[name]})


def compare(a, b):
    d = np.abs(a.astype(np.float64) - b.astype(np.float64))
    mse = float(np.mean(d ** 2))
    psnr = np.inf if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
    return float(d.mean()), psnr, float(np.mean(d.max(-1) > BAD_CODE))


@pytest.mark.parametrize("name", sorted(CASES))
def test_teapot_curvature_golden(name):
    from PIL import Image

    f = render_case(name)
    visible = f.patch_id != -1
    assert visible.sum() > 500
    assert np.isfinite(f.curvature[visible]).all()
    path = GOLDEN / f"teapot_curvature_{name}.png"
    if not path.exists():
        pytest.fail(f"{path} is missing; run tests/test_golden_curvature.py to create it")
    golden = np.asarray(Image.open(path).convert("RGB"))
    assert golden.shape == f.rgb.shape
    mean_abs, psnr, bad = compare(f.rgb, golden)
    assert mean_abs <= MAX_MEAN_ABS and psnr >= MIN_PSNR and bad <= MAX_BAD_FRACTION, (name, mean_abs, psnr, bad)


def test_golden_comparison_sees_a_change():
    # the tolerance is not so loose that another quantity passes for this one
    a, b = render_case("gaussian_color").rgb, render_case("min_color").rgb
    mean_abs, psnr, bad = compare(a, b)
    assert mean_abs > MAX_MEAN_ABS or psnr < MIN_PSNR or bad > MAX_BAD_FRACTION


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    for case in CASES:
        out = render_case(case).save(GOLDEN / f"teapot_curvature_{case}.png")
        print("wrote", out)
