"""Array evaluation API: points, derivatives and normals of tensor-product and triangular patches."""
from __future__ import annotations

import math
from typing import Optional

import numpy as np

from . import methods as _methods
from .arguments import integer, switch, thread_count
from .backends import resolve_backend
from .coordinate_scale import RANGE, RANGE32, restore_scale, scale_into_range
from .errors import EvaluationError
from .memory import check_fits
from .scene import triangle_degree

OUTPUT_NAMES = ("points", "normals", "du", "dv", "duu", "duv", "dvv")
#: with curvature=True (bezcore/curvature.py, docs/CURVATURE.md)
CURVATURE_NAMES = ("gaussian", "mean", "k1", "k2", "degenerate")


class Evaluation:
    """Results of an evaluation; unrequested arrays are None.

    Tensor patches: ``grid=N`` gives arrays ``(P, N, N, 3)`` indexed [patch, i(u), j(v)];
    ``uv=(K, 2)`` gives ``(P, K, 3)``. Triangular patches: ``grid=N`` gives ``(P, N(N+1)/2, 3)``
    in BezierView order (rows of decreasing length); ``bary=(K, 3)`` gives ``(P, K, 3)``.
    For triangles ``du``/``dv`` are the derivatives along the second and third barycentric
    coordinates (s = v, t = w, u = 1 - s - t).

    With ``curvature=True``: ``gaussian``, ``mean``, ``k1`` >= ``k2`` (shaped like ``points``
    without its last axis, in the output dtype, never NaN; signs with respect to S_u x S_v, which
    is ``normals``' orientation except for PN kinds, whose normals come from the normal patch) and
    the bool ``degenerate`` (curvature undefined there; the values are 0). See docs/CURVATURE.md.
    """

    #: the method and working precision that computed the arrays (see docs/METHODS.md)
    method = "bernstein"
    precision = "float64"

    def __init__(self, **arrays):
        for name in OUTPUT_NAMES + CURVATURE_NAMES:
            setattr(self, name, arrays.get(name))

    def arrays(self) -> dict:
        return {n: getattr(self, n) for n in OUTPUT_NAMES + CURVATURE_NAMES if getattr(self, n) is not None}

    def __repr__(self):
        parts = ", ".join(f"{n}={a.shape}" for n, a in self.arrays().items())
        return f"Evaluation({parts})"


def _wanted(derivatives: int, normals: bool):
    names = ["points"]
    if normals:
        names.append("normals")
    if derivatives >= 1:
        names += ["du", "dv"]
    if derivatives >= 2:
        names += ["duu", "duv", "dvv"]
    return names


def _prepare_ctrl(ctrl, ndim_patch: int, what: str):
    a = np.asarray(ctrl)
    single = a.ndim == ndim_patch
    if single:
        a = a[None]
    if a.ndim != ndim_patch + 1 or a.shape[-1] not in (3, 4):
        raise ValueError(f"{what} must have shape {'(P, m+1, n+1, 3|4)' if ndim_patch == 3 else '(P, (d+1)(d+2)/2, 3|4)'}, got {np.shape(ctrl)}")
    if a.dtype.kind not in "iuf" and a.dtype != object:  # (bools, strings, dates: not coordinates)
        raise TypeError(f"{what} must be real numbers, got dtype {a.dtype}")
    if a.dtype.kind == "f" and a.dtype.itemsize in (4, 8):
        a = a.astype(a.dtype.newbyteorder("="), copy=False)  # float32 stays float32 in any byte order
    else:
        a = a.astype(np.float64)
    a = np.ascontiguousarray(a)
    return a, single


def _outputs(names, shape, dtype, out, single=False, inputs=()):
    """Fresh arrays, or the caller's `out` buffers (an Evaluation or a dict), checked in C++.
    For a single patch (`single`) the caller's arrays have no patch axis, as that call's results
    have; they are written through (1, ...) views. Buffers may overlap neither each other nor
    `inputs`, (name, array) pairs (the control points, the parameters, the normal patches): the
    evaluation would read what it had just written."""
    if out is None:
        return {n: np.empty(shape, dtype=dtype) for n in names}
    given = out.arrays() if isinstance(out, Evaluation) else dict(out)
    missing = [n for n in names if n not in given]
    if missing:
        raise ValueError(f"out= lacks {missing}")
    want = tuple(shape[1:]) if single else tuple(shape)
    result = {}
    for n in names:
        a = given[n]
        if single and isinstance(a, np.ndarray) and a.shape == tuple(shape):
            a = a[0]  # (1, ...) buffers, as this call's results had before, are taken too
        if not isinstance(a, np.ndarray) or a.shape != want or a.dtype != dtype:
            order = {">": "big-endian", "<": "little-endian"}.get(a.dtype.str[0], "no byte order") \
                if isinstance(a, np.ndarray) else ""
            got = f"shape {a.shape} and dtype {a.dtype.name}, {order}" if isinstance(a, np.ndarray) else type(a).__name__
            raise ValueError(f"out['{n}'] must be an array of shape {want} and dtype {np.dtype(dtype).name} "
                             f"in native byte order; got {got}")
        for other, b in [(f"out['{k}']", v) for k, v in result.items()] + [x for x in inputs if x[1] is not None]:
            if np.may_share_memory(a, b):
                raise ValueError(f"out['{n}'] overlaps {other}: every output needs its own memory")
        result[n] = a[None] if single else a
    return result


def _check_memory(shape, dtype, names, fresh, curvature):
    """ValueError, before anything is allocated, where the arrays the evaluation makes (its
    outputs unless out= gave them; with curvature, the float64 second-order evaluation behind it)
    pass the memory available: grid=32768 asks 25 GiB a patch and an array, which NumPy promised
    and the OOM killer took back."""
    values = math.prod(shape)
    # (curvature: the float64 evaluation's five derivative arrays and points, and its own five outputs)
    need = (len(names) * values * dtype.itemsize if fresh else 0) + \
        ((6 * values * 8 + 5 * (values // 3) * dtype.itemsize) if curvature else 0)
    if need < 1 << 26:  # (64 MiB: small calls, often in loops, skip reading /proc/meminfo)
        return
    check_fits(need, f"evaluating {shape[0]} patch{'' if shape[0] == 1 else 'es'} at {math.prod(shape[1:-1]):,} "
               "points each", "evaluate fewer patches or points a call")


def _resolve_dtype(dtype, ctrl):
    dt = np.dtype(ctrl.dtype if dtype is None else dtype)
    if dt not in (np.float32, np.float64):
        raise ValueError("dtype must be float32 or float64")
    return dt


def evaluate(ctrl, grid: Optional[int] = None, uv=None, *, derivatives: int = 0, normals: bool = False,
             dtype=None, out=None, backend="cpu", threads: Optional[int] = None, normal_patches=None,
             method: str = "auto", precision: Optional[str] = None, tol: Optional[float] = None,
             curvature: bool = False) -> Evaluation:
    """Evaluates tensor-product patches ``ctrl`` of shape ``(P, m+1, n+1, 3)`` (polynomial) or
    ``(P, m+1, n+1, 4)`` (homogeneous rational, x*w y*w z*w w) on ``grid=N`` (u_i = i/(N-1),
    v_j = j/(N-1)) or at ``uv=(K, 2)`` (outside [0, 1] the polynomial is extrapolated).

    ``derivatives`` 1 adds du, dv; 2 adds duu, duv, dvv. ``normals`` adds unit normals (the
    limit normal at degenerate points). ``dtype`` defaults to the input's. ``out`` reuses
    buffers from an earlier Evaluation (or a dict of arrays). ``normal_patches`` (P, k+1, l+1, 3)
    gives PN normals. A single patch (3-D array) gives arrays without the patch axis.

    ``method``: "bernstein", "decasteljau", "horner", "vs", "forward" (grids only),
    "compensated", or "auto" (default: float64 Bernstein; with ``tol=`` the fastest method and
    precision whose a-priori error bound is at most ``tol``, absolute in scene units).
    ``precision``: the working precision, "float32" or "float64" (default float64),
    independent of ``dtype``. See docs/METHODS.md for each method's bound and limits.
    ``curvature``: adds gaussian, mean, k1, k2 and degenerate (see :class:`Evaluation`), always
    from a float64 Bernstein evaluation of second derivatives, whatever method/precision/dtype
    (always new arrays: ``out=`` covers the other outputs).
    """
    a, single = _prepare_ctrl(ctrl, 3, "ctrl")
    m, n = a.shape[1] - 1, a.shape[2] - 1
    return _run(a, single, False, (m, n), grid, uv, derivatives, normals, dtype, out, backend, threads, normal_patches,
                method, precision, tol, curvature)


def evaluate_triangles(ctrl, grid: Optional[int] = None, bary=None, *, derivatives: int = 0, normals: bool = False,
                       dtype=None, out=None, backend="cpu", threads: Optional[int] = None,
                       normal_patches=None, method: str = "auto", precision: Optional[str] = None,
                       tol: Optional[float] = None, curvature: bool = False) -> Evaluation:
    """Evaluates triangular patches ``(P, (d+1)(d+2)/2, 3|4)`` (BezierView order) on ``grid=N``
    (N points per side) or at barycentric ``bary=(K, 3)`` (or (K, 2): v, w with u = 1 - v - w),
    each row summing to 1 (within BARY_SUM_TOLERANCE; else ValueError); negative coordinates
    extrapolate the polynomial beyond the triangle.
    ``method``/``precision``/``tol`` as for :func:`evaluate`, every method included ("horner",
    "vs" and "forward" compute points only; "forward" needs ``grid=``). ``curvature`` as for
    :func:`evaluate` (with respect to S_s x S_t)."""
    a, single = _prepare_ctrl(ctrl, 2, "ctrl")
    d = triangle_degree(a.shape[1])
    if bary is not None:
        b = _real_parameters(bary, "bary")
        if b.ndim == 2 and b.shape[1] == 2:
            b = np.column_stack([1.0 - b[:, 0] - b[:, 1], b[:, 0], b[:, 1]])
        elif b.ndim == 2 and b.shape[1] == 3 and len(b):
            # (u, v, w) that do not sum to 1 are no point of the patch: the methods read them
            # differently (horner renormalised them, the others took the homogeneous form)
            off = np.abs(b.sum(axis=1) - 1.0) > BARY_SUM_TOLERANCE * np.maximum(1.0, np.abs(b).sum(axis=1))
            if np.any(off & np.all(np.isfinite(b), axis=1)):
                k = int(np.argmax(off))
                raise ValueError(f"bary row {k} {b[k].tolist()} sums to {float(b[k].sum())!r}: barycentric coordinates sum to "
                                 f"1 (within {BARY_SUM_TOLERANCE:g}; or give (K, 2): v, w with u = 1 - v - w)")
        bary = b
    return _run(a, single, True, (d, d), grid, bary, derivatives, normals, dtype, out, backend, threads, normal_patches,
                method, precision, tol, curvature)


#: evaluate_triangles(bary=(K, 3)): each row sums to 1 within this (relative to its size, at
#: least 1): float32 rows (1e-7 off) pass, a typo's 1.1 does not.
BARY_SUM_TOLERANCE = 1e-6


def _real_parameters(params, name):
    """`params` as float64, refused where complex (a cast kept the real part, with a warning)."""
    if np.asarray(params).dtype.kind == "c":
        raise TypeError(f"{name} must be real, got dtype {np.asarray(params).dtype} (the parameters, as the "
                        "control points, are real numbers)")
    try:
        return np.asarray(params, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be an array of numbers, got {params!r}") from None


def _normal_patches(normal_patches, a, single, triangular, normals):
    """``normal_patches`` as an array like the control points: one (k+1, l+1, 3) net, or
    (k+1)(k+2)/2 points for triangles, per patch; ValueError naming both shapes otherwise (the
    core said "does not match its degrees", and a (9, 9) array failed on its missing axis), and
    where ``normals`` is False (nothing reads them)."""
    if not normals:
        raise ValueError("normal_patches= gives the normals, which normals=True asks for (without it they are not read)")
    npatch = np.ascontiguousarray(_real_parameters(normal_patches, "normal_patches"), dtype=a.dtype)
    if single and npatch.ndim == a.ndim - 1:
        npatch = npatch[None]
    want = "(P, (k+1)(k+2)/2, 3)" if triangular else "(P, k+1, l+1, 3)"
    ok = npatch.ndim == a.ndim and npatch.shape[0] == a.shape[0] and npatch.shape[-1] == 3 and all(
        n >= 2 for n in npatch.shape[1:-1])
    if ok and triangular:
        try:
            triangle_degree(npatch.shape[1])
        except ValueError:
            ok = False
    if not ok:
        given = tuple(np.shape(normal_patches))
        raise ValueError(f"normal_patches must have shape {want}, one net of 3-D normals per patch, with P = "
                         f"{a.shape[0]} as the control points {tuple(a.shape)}; got {given}")
    return npatch


def _run(a, single, triangular, degrees, grid, params, derivatives, normals, dtype, out, backend, threads, normal_patches,
         method="auto", precision=None, tol=None, curvature=False):
    if (grid is None) == (params is None):
        raise ValueError("give exactly one of grid= and uv=/bary=")
    derivatives = integer(derivatives, "derivatives", 0, 2)  # (True and 1.0 reached the kernels' build)
    switch(normals, "normals")
    switch(curvature, "curvature")
    thread_count(threads)  # (every backend: OpenCL took threads=-1)
    dt = _resolve_dtype(dtype, a)
    P = a.shape[0]
    if grid is not None:
        grid = integer(grid, "grid", 1, 32768)
        samples = (grid * (grid + 1) // 2,) if triangular else (grid, grid)
    else:
        params = np.ascontiguousarray(_real_parameters(params, "bary" if triangular else "uv"))
        width = 3 if triangular else 2
        if params.ndim != 2 or params.shape[1] != width:
            raise ValueError(f"{'bary' if triangular else 'uv'} must have shape (K, {width})")
        if not np.all(np.isfinite(params)):
            raise ValueError(f"{'bary' if triangular else 'uv'} must be finite (parameters with NaN or infinity)")
        samples = (params.shape[0],)
    npatch = None if normal_patches is None else _normal_patches(normal_patches, a, single, triangular, normals)
    shape = (P,) + samples + (3,)
    _check_memory(shape, dt, _wanted(derivatives, normals), out is None, curvature)
    outs = _outputs(_wanted(derivatives, normals), shape, dt, out, single,
                    inputs=(("the control points", a), ("the parameters (" + ("bary" if triangular else "uv") + ")", params),
                            ("normal_patches", npatch)))
    be = resolve_backend(backend)
    _methods.check_request(method, precision, triangular, grid is not None, derivatives > 0 or normals)
    available = be.available_methods(triangular) if hasattr(be, "available_methods") else None
    meth, prec = _methods.choose(a, triangular, degrees, grid, derivatives > 0 or normals, method, precision, tol, dt.name,
                                 available)
    # (the method is chosen on the given coordinates: tol is in their units)
    a, exponent = scale_into_range(a, RANGE32 if prec == "float32" else RANGE)
    # the backend's fast Bernstein path: float64, or where the backend has no float64 (an OpenCL
    # device without fp64) the same kernels in float32 (its strategies, PN normals), for the
    # default call; precision="float32" asked of a backend that has float64, and tol=, take the
    # float32 method (the CPU's bits, the bound tol is held to)
    no_float64 = available is not None and ("bernstein", "float64") not in available
    if (meth, prec) == ("bernstein", "float64") or (no_float64 and meth == "bernstein" and method == "auto"
                                                    and tol is None):
        be.evaluate_arrays(a, triangular, degrees, grid or 0, params, derivatives, normals, outs, npatch, threads)
    elif getattr(be, "name", "") in ("cpu", "opencl"):
        # the OpenCL backend has the float32 methods on tensor patches; it names what it lacks
        be.evaluate_arrays(a, triangular, degrees, grid or 0, params, derivatives, normals, outs, npatch, threads,
                           method=meth, precision=prec)
    else:
        raise ValueError(f"the {getattr(be, 'name', backend)} backend evaluates with method 'bernstein' in float64 only; "
                         f"use backend='cpu' for method '{meth}' in {prec}")
    if (meth, prec) != ("bernstein", "float64") and any(np.isnan(v).any() for v in outs.values()):
        # finite control points and parameters give no NaN: the method's own steps left the
        # working range (horner's power-basis coefficients at high degree in float32)
        raise EvaluationError(f"method {meth!r} in {prec} gave NaN at degree {degrees}: its intermediate values "
                              "passed the working precision's range; use method='bernstein' or precision='float64'")
    if curvature:
        from .curvature import evaluation_curvature

        outs.update(evaluation_curvature(a, triangular, grid, params, dtype=dt, backend=backend, threads=threads))
    if exponent is not None:
        restore_scale(outs, exponent)
    if single:
        # the caller's own arrays where out= gave them, else the patch's slice
        mine = (out.arrays() if isinstance(out, Evaluation) else dict(out)) if out is not None else {}
        outs = {k: mine[k] if k in mine and k in OUTPUT_NAMES and mine[k].ndim == v.ndim - 1 else v[0]
                for k, v in outs.items()}
    ev = Evaluation(**outs)
    ev.method, ev.precision = meth, prec
    return ev


__all__ = ["Evaluation", "evaluate", "evaluate_triangles"]
