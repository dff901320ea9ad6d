"""The golden-image comparison both golden tests use: tolerant (mean absolute difference,
PSNR, fraction of bad pixels), so regressions show while rounding differences between machines
do not; and the small teapot renders they compare."""
from pathlib import Path

import numpy as np
import pytest

import bezcore

GOLDEN = Path(__file__).resolve().parent / "golden"
SIZE = (96, 72)
MAX_MEAN_ABS = 1.5  # 8-bit codes
MIN_PSNR = 30.0  # dB
BAD_CODE = 48
MAX_BAD_FRACTION = 0.01


def render_teapot(azimuth=-60.0, **kw):
    scene = bezcore.load(bezcore.examples.path("teapot"))
    cam = bezcore.Camera.frame(scene, azimuth=azimuth, aspect=SIZE[0] / SIZE[1])
    return bezcore.render(scene, *SIZE, camera=cam, **kw)


def compare(a, b):
    """(mean absolute difference, PSNR in dB, fraction of pixels off by more than BAD_CODE)."""
    d = np.abs(a.astype(np.float64) - b.astype(np.float64))
    mse = float(np.mean(d ** 2))
    psnr = np.inf if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)
    return float(d.mean()), psnr, float(np.mean(d.max(-1) > BAD_CODE))


def within(a, b):
    mean_abs, psnr, bad = compare(a, b)
    return mean_abs <= MAX_MEAN_ABS and psnr >= MIN_PSNR and bad <= MAX_BAD_FRACTION


def assert_matches_golden(rgb, filename, regenerate_with):
    from PIL import Image

    path = GOLDEN / filename
    if not path.exists():
        pytest.fail(f"{path} is missing; run {regenerate_with} to create it")
    golden = np.asarray(Image.open(path).convert("RGB"))
    assert golden.shape == rgb.shape
    assert within(rgb, golden), (filename, compare(rgb, golden))
