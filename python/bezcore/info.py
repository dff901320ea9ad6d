"""What this build of bezcore runs on: version, SIMD kernels, threads, OpenCL devices."""
from __future__ import annotations

import numbers

from . import _core
from .arguments import MAX_THREADS


def info() -> dict:
    """Version, the SIMD instruction set chosen at run time (``BEZCORE_SIMD`` overrides), the
    supported ones, the default thread count, and OpenCL availability with its devices."""
    d = dict(_core.info())
    try:
        from .backends.opencl import opencl_devices

        devices = opencl_devices()
        d["opencl"] = {"available": bool(devices), "devices": [str(x) for x in devices]}
    except Exception as exc:  # any failure to reach OpenCL is reported, never raised here
        d["opencl"] = {"available": False, "devices": [], "reason": str(exc)}
    return d


def set_num_threads(n: int) -> None:
    """Default thread count of the CPU backend (<= 0: OpenMP's default, OMP_NUM_THREADS; at most
    arguments.MAX_THREADS)."""
    if isinstance(n, bool) or not isinstance(n, numbers.Integral):
        raise TypeError(f"the thread count must be an integer, got {n!r}")
    if n > MAX_THREADS:
        raise ValueError(f"the thread count must be at most {MAX_THREADS} (<= 0: the default), got {n}")
    _core.set_num_threads(max(int(n), 0))


def set_simd(name: str) -> None:
    """Forces the SIMD kernels: 'scalar', 'avx2', 'avx512' or 'auto'."""
    _core.set_simd(name)
