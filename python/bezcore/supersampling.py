"""Supersampling (``render(..., supersample=N)``): the passes run at N times the size each way,
and each pixel of the image is the mean light of its N x N samples, so that edges, silhouettes
and detail finer than a pixel (the teapot lid's gap, thin highlight stripes) are antialiased
rather than dotted. The mean is taken of light, not of codes (sRGB codes decoded, averaged,
encoded: ``_core.resolve_samples``, cpp/src/render/resolve.cpp), as a mean of codes would darken
every edge between light and dark."""
from __future__ import annotations

import numpy as np

from . import _core
from .arguments import integer

#: The most samples a side of a pixel (64 samples a pixel); the frame's sample count is bounded
#: as a frame's pixels are (rendering.MAX_SIDE, MAX_PIXELS and the memory free).
MAX_SUPERSAMPLE = 8


def checked_supersample(value) -> int:
    """``supersample=`` as an int in 1..MAX_SUPERSAMPLE (1: one sample a pixel, no resolve)."""
    return integer(value, "supersample", 1, MAX_SUPERSAMPLE)


def resolve(samples, factor: int, threads: int = 0):
    """An (factor H, factor W, 3) uint8 image averaged down to (H, W, 3), as light; the image
    itself where ``factor`` is 1."""
    if factor == 1:
        return samples
    return _core.resolve_samples(np.ascontiguousarray(samples, np.uint8), int(factor), int(threads))


def nearest_depth(depth, factor: int):
    """The nearest depth of each pixel's samples (H, W), from the samples' (factor H, factor W):
    what hides an overlay line drawn in the image's own pixels."""
    if factor == 1:
        return depth
    h, w = depth.shape[0] // factor, depth.shape[1] // factor
    return depth.reshape(h, factor, w, factor).min(axis=(1, 3))


__all__ = ["MAX_SUPERSAMPLE", "checked_supersample", "resolve", "nearest_depth"]
