"""Evaluation methods and precisions, and ``method="auto"``'s choice (docs/METHODS.md).

``auto`` without ``tol`` is the float64 Bernstein fast path. With ``tol`` (absolute, in scene
units) it takes the first entry of :func:`auto_order` (fastest first, as measured by
``bezcore bench accuracy``) whose a-priori error bound -- computed by the C++ core from the
control points, the degree, the precision and the output dtype -- is at most ``tol``.
"""
from __future__ import annotations

from . import _core

METHODS = ("bernstein", "decasteljau", "horner", "vs", "forward", "compensated")
PRECISIONS = ("float32", "float64")
TRIANGLE_METHODS = METHODS
DERIVATIVE_METHODS = ("bernstein", "decasteljau", "compensated")

# Fastest first (benchmarks/RESULTS.md, "Speed against accuracy"): the SIMD float64 Bernstein
# kernel beats every scalar per-point method; then Volk-Schumaker and Horner; forward
# differencing moves up to second on fine grids (see auto_order), where its start-up cost per
# row is paid back.
AUTO_ORDER = (
    ("bernstein", "float64"),
    ("vs", "float32"),
    ("vs", "float64"),
    ("horner", "float32"),
    ("horner", "float64"),
    ("forward", "float32"),
    ("forward", "float64"),
    ("bernstein", "float32"),
    ("decasteljau", "float32"),
    ("decasteljau", "float64"),
    ("compensated", "float32"),
    ("compensated", "float64"),
)
# forward differencing is the fastest per-point method once grid >= FORWARD_GRID_FACTOR * (degree + 1)
FORWARD_GRID_FACTOR = 16


def auto_order(degrees, grid):
    """AUTO_ORDER for this job: forward differencing first after float64 Bernstein on fine grids."""
    if grid and grid >= FORWARD_GRID_FACTOR * (max(degrees) + 1):
        fwd = [e for e in AUTO_ORDER if e[0] == "forward"]
        return (AUTO_ORDER[0],) + tuple(fwd) + tuple(e for e in AUTO_ORDER[1:] if e[0] != "forward")
    return AUTO_ORDER


def supports(method: str, triangular: bool, grid: bool, derivatives: bool) -> bool:
    if triangular and method not in TRIANGLE_METHODS:
        return False
    if derivatives and method not in DERIVATIVE_METHODS:
        return False
    if method == "forward" and not grid:
        return False
    return True


def check(method: str, precision) -> None:
    if method != "auto" and method not in METHODS:
        raise ValueError(f"unknown method {method!r}; expected 'auto' or one of {', '.join(METHODS)}")
    if precision is not None and precision not in PRECISIONS:
        raise ValueError(f"precision must be 'float32' or 'float64', got {precision!r}")


def check_request(method: str, precision, triangular: bool, grid: bool, derivatives: bool) -> None:
    """ValueError naming what is supported when `method` cannot do what was asked."""
    check(method, precision)
    if method == "auto" or supports(method, triangular, grid, derivatives):
        return
    if triangular and method not in TRIANGLE_METHODS:
        raise ValueError(f"method '{method}' is not available for triangular patches; use {', '.join(TRIANGLE_METHODS)}")
    if method == "forward" and not grid:
        raise ValueError("method 'forward' (forward differencing) works on uniform grids only: give grid=, not uv=")
    raise ValueError(f"method '{method}' computes points only; derivatives and normals need {', '.join(DERIVATIVE_METHODS)}")


def error_bound(ctrl, triangular, degrees, grid, method, precision, out_dtype) -> float:
    """The a-priori bound on the absolute error of the points (max over the patches)."""
    return _core.error_bound(ctrl, triangular, int(degrees[0]), int(degrees[1]), int(grid or 0), method, precision,
                             "float32" if str(out_dtype) == "float32" else "float64")


def choose(ctrl, triangular, degrees, grid, derivatives, method, precision, tol, out_dtype, available=None):
    """(method, precision) to run. ``available``: the (method, precision) pairs the backend has
    (None: all); ``auto`` with ``tol`` chooses among those only. A backend without float64
    Bernstein (an OpenCL device without fp64) runs Bernstein in float32 where no precision is
    given, labelled so, and refuses float64: its float32 is no float64 result."""
    check(method, precision)
    if tol is not None and not tol > 0:
        raise ValueError("tol must be a positive number (absolute, in scene units)")
    if method != "auto" or tol is None:
        m = "bernstein" if method == "auto" else method
        no_float64 = available is not None and ("bernstein", "float64") not in available
        if precision is None:  # (Bernstein: float64, or float32 on a backend without float64)
            precision = "float32" if no_float64 and m == "bernstein" else "float64"
        if no_float64 and (m, precision) == ("bernstein", "float64"):
            raise ValueError("this backend does not compute in float64 (an OpenCL device without fp64, or "
                             "OpenCL(fp64=False)): ask for precision='float32', or use backend='cpu'")
        return m, precision
    best = None
    for m, p in auto_order(degrees, grid):
        if (precision is not None and p != precision) or not supports(m, triangular, bool(grid), derivatives):
            continue
        if available is not None and (m, p) not in available:
            continue
        b = error_bound(ctrl, triangular, degrees, grid, m, p, out_dtype)
        if b <= tol:
            return m, p
        if best is None or b < best[0]:
            best = (b, m, p)
    if best is None:
        raise ValueError(f"no method{'' if precision is None else ' in ' + precision} on this backend can evaluate "
                         "what was asked; use backend='cpu'")
    hint = ("leave precision= unset" if precision is not None
            else "ask for float64 output" if str(out_dtype) == "float32" else "raise tol")
    raise ValueError(f"no method can guarantee tol={tol:g}: the smallest a-priori bound is {best[0]:.3g} "
                     f"({best[1]} in {best[2]}, {out_dtype} output); {hint}")


__all__ = ["METHODS", "PRECISIONS", "AUTO_ORDER", "auto_order", "check_request", "choose", "error_bound", "supports"]
