"""Axis-aligned bounds of point arrays, fast.

NumPy reduces a C-ordered (N, 3) array along N through a stride-3 inner loop, some 15x slower
than along contiguous rows, which made the bounds of a frame's sample points (view_bounds) take
longer than evaluating them. Min and max are exact, so reducing each part on its own and then
across parts gives the values and dtype that `np.concatenate(parts).min(axis=0)` would."""
from __future__ import annotations

import numpy as np


def point_bounds(parts):
    """(lo, hi) per coordinate over arrays of points (..., 3), in the dtype concatenating them
    would give; empty parts hold no points. Raises ValueError when there are no points at all
    or a part is not made of 3-vectors. NaNs propagate, as in np.min."""
    parts = [np.asarray(p) for p in parts]
    for p in parts:
        if p.ndim == 0 or p.shape[-1] != 3:
            raise ValueError(f"points must be 3-vectors (shape (..., 3)), got shape {p.shape}")
    rows = [np.ascontiguousarray(p.reshape(-1, 3).T) for p in parts if p.size]
    if not rows:
        raise ValueError("no points, so no bounds")
    dtype = np.result_type(*parts)
    lo = np.min([r.min(axis=1) for r in rows], axis=0).astype(dtype, copy=False)
    hi = np.max([r.max(axis=1) for r in rows], axis=0).astype(dtype, copy=False)
    return lo, hi
