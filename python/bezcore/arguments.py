"""Checks of scalar arguments shared by the public functions: integers that are integers (not
2.7, True or "3"), switches that are True or False, finite reals, and the thread count, with
messages that name the argument."""
from __future__ import annotations

import math
import numbers

import numpy as np

#: The most threads a call may ask for (docs/LIMITS.md). OpenMP itself fails far below the
#: largest int (50,000 threads ended the process), so the count is checked before it gets there.
MAX_THREADS = 1024

#: The most segments a patch side is cut into: tessellate's level= and the adaptive max_level=
#: (docs/LIMITS.md).
MAX_SEGMENTS = 4096

#: The longest side of an image or a shadow map, in pixels, samples or texels (docs/LIMITS.md).
MAX_SIDE = 16384


def _scalar(value):
    """A 0-d NumPy array as its scalar (np.array(1.5) is a number, as np.float64(1.5) is)."""
    return value[()] if isinstance(value, np.ndarray) and value.ndim == 0 else value


def integer(value, name: str, lo: int, hi: int) -> int:
    """`value` as an int in [lo, hi]: a Python or NumPy integer (not a bool, float or string)."""
    value = _scalar(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if not (lo <= int(value) <= hi):
        raise ValueError(f"{name} must be between {lo} and {hi}, got {int(value)}")
    return int(value)


def switch(value, name: str) -> bool:
    """`value` as a bool: True or False (NumPy's too), not a string, number or None ("no" was
    taken as true)."""
    value = _scalar(value)
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def real(value, name: str, *, positive: bool = False, non_negative: bool = False) -> float:
    """`value` as a finite float (a Python or NumPy real, not a bool or string)."""
    value = _scalar(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v) or (positive and not v > 0) or (non_negative and not v >= 0):
        need = "a positive" if positive else "a non-negative" if non_negative else "a finite"
        raise ValueError(f"{name} must be {need} number, got {value!r}")
    return v


def colour(value, name: str):
    """`value`, one number or three (linear RGB), as a (3,) float64 array: finite and
    non-negative (a negative light or albedo would take light away: no image means that)."""
    try:
        a = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be one number or three (R, G, B), got {value!r}") from None
    if not (np.all(np.isfinite(a)) and np.all(a >= 0)):
        raise ValueError(f"{name} must be finite and non-negative, got {a.tolist()}")
    return a


def thread_count(threads) -> int:
    """The `threads=` of a call: None or 0 for the default (bezcore.set_num_threads, OpenMP's),
    else 1 to MAX_THREADS."""
    return 0 if threads is None else integer(threads, "threads", 0, MAX_THREADS)


__all__ = ["MAX_THREADS", "colour", "integer", "real", "switch", "thread_count"]
