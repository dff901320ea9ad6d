"""Supersampling (``render(..., supersample=N)``): the passes run at N times the size each way,
and each pixel of the image is the mean light of its N x N samples, so that edges, silhouettes
and detail finer than a pixel (the teapot lid's gap, thin highlight stripes) are antialiased
rather than dotted. Images of colour are averaged as light, not as codes (sRGB codes decoded,
averaged, encoded: ``_core.resolve_samples``, cpp/src/render/resolve.cpp), as a mean of codes
would darken every edge between light and dark; images of data whose codes are linear in the
value (render's views shadow, ao, depth, normal, position, uv) as codes, so that a pixel half in
shadow shows half the visibility."""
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


def resolve(samples, factor: int, threads: int = 0, *, as_light: bool = True, covered=None):
    """An (factor H, factor W, 3) uint8 image averaged down to (H, W, 3): as light (sRGB
    colour), or with ``as_light=False`` as codes (data shown linearly); the image itself where
    ``factor`` is 1. With ``covered`` (factor H, factor W) bool, the pair (image, alpha): each
    pixel the mean of its covered samples (of all, where none is) and its covered share as a
    code, for an image over a transparent background."""
    samples = np.asarray(samples)
    if samples.dtype != np.uint8:  # (a cast would make colours in 0..1 black)
        raise TypeError(f"resolve takes a uint8 image of codes, got {samples.dtype}")
    if factor == 1:
        return samples if covered is None else (samples, np.where(covered, 255, 0).astype(np.uint8))
    return _core.resolve_samples(samples, int(factor), bool(as_light), int(threads),
                                 None if covered is None else np.asarray(covered, bool))


def pixels_with_any(mask, factor: int) -> int:
    """How many pixels have a sample where the (factor H, factor W) ``mask`` is True."""
    mask = np.asarray(mask, bool)
    h, w = mask.shape[0] // factor, mask.shape[1] // factor
    return int(np.count_nonzero(mask.reshape(h, factor, w, factor).any(axis=(1, 3))))


def nearest_depth(depth, factor: int):
    """The nearest depth of each pixel's samples (H, W), from the samples' (factor H, factor W):
    what hides an overlay line drawn in the image's own pixels."""
    if factor == 1:
        return depth
    h, w = depth.shape[0] // factor, depth.shape[1] // factor
    return depth.reshape(h, factor, w, factor).min(axis=(1, 3))


__all__ = ["MAX_SUPERSAMPLE", "checked_supersample", "resolve", "pixels_with_any", "nearest_depth"]
