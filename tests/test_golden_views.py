"""Small golden images of the teapot for each analysis view and overlay, compared with a
tolerance (mean absolute difference, PSNR, fraction of bad pixels) so regressions show while
rounding differences between machines do not.

Regenerate (after checking the change is intended, by looking at the images):
    PYTHONPATH=python python tests/test_golden_views.py
which rewrites tests/golden/teapot_<case>.png.
"""
from pathlib import Path

import numpy as np
import pytest

import bezcore

GOLDEN = Path(__file__).resolve().parent / "golden"
SIZE = (96, 72)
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
MAX_MEAN_ABS = 1.5  # 8-bit codes
MIN_PSNR = 30.0  # dB
BAD_CODE = 48
MAX_BAD_FRACTION = 0.01


def render_case(name):
    kw = dict(CASES[name])
    scene = bezcore.load(bezcore.examples.path("teapot"))
    cam = bezcore.Camera.frame(scene, azimuth=kw.pop("azimuth", -60.0), aspect=SIZE[0] / SIZE[1])
    return bezcore.render(scene, *SIZE, camera=cam, **{**BASE, **kw})


def compare(a, b):
    d = np.abs(a.astype(np.float64) - b.astype(np.float64))
    mse = float(np.mean(d ** 2))
    psnr = np.inf if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
    return float(d.mean()), psnr, float(np.mean(d.max(-1) > BAD_CODE))


@pytest.mark.parametrize("name", sorted(CASES))
def test_teapot_golden(name):
    from PIL import Image

    f = render_case(name)
    mask = f.patch_id >= 0
    assert mask.sum() > 500
    # no NaN anywhere on the surface, whatever the view
    for buf in (f.position, f.normal, f.depth):
        assert np.isfinite(buf[mask]).all()
    path = GOLDEN / f"teapot_{name}.png"
    if not path.exists():
        pytest.fail(f"{path} is missing; run tests/test_golden_views.py to create it")
    golden = np.asarray(Image.open(path).convert("RGB"))
    assert golden.shape == f.rgb.shape
    mean_abs, psnr, bad = compare(f.rgb, golden)
    assert mean_abs <= MAX_MEAN_ABS and psnr >= MIN_PSNR and bad <= MAX_BAD_FRACTION, (name, mean_abs, psnr, bad)


def test_golden_comparison_sees_a_change():
    # the tolerance is not so loose that another view passes for this one
    a, b = render_case("highlight").rgb, render_case("reflection").rgb
    mean_abs, psnr, bad = compare(a, b)
    assert mean_abs > MAX_MEAN_ABS or psnr < MIN_PSNR or bad > MAX_BAD_FRACTION


if __name__ == "__main__":
    GOLDEN.mkdir(exist_ok=True)
    for case in CASES:
        out = render_case(case).save(GOLDEN / f"teapot_{case}.png")
        print("wrote", out)
