"""Axis-aligned bounds of point arrays, fast.

NumPy reduces a C-ordered (N, 3) array along N through a stride-3 inner loop, some 15x slower
than along contiguous rows, which made the bounds of a frame's sample points (view_bounds) take
longer than evaluating them. Min and max are exact, so reducing each part on its own and then
across parts gives the values and dtype that `np.concatenate(parts).min(axis=0)` would."""
from __future__ import annotations

import numpy as np


def point_bounds(parts):
    """(lo, hi) per coordinate over arrays of points (..., 3); empty parts are skipped. Raises
    ValueError when there are no points at all. NaNs propagate, as in np.min."""
    rows = [np.ascontiguousarray(np.reshape(p, (-1, 3)).T) for p in parts if np.size(p)]
    if not rows:
        raise ValueError("no points, so no bounds")
    lo = np.min([r.min(axis=1) for r in rows], axis=0)
    hi = np.max([r.max(axis=1) for r in rows], axis=0)
    return lo, hi
