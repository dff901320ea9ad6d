"""Compute backends behind one API: "cpu" (the C++ core) and "opencl" (PyOpenCL kernels).

Choose with ``backend="cpu" | "opencl" | "auto"`` or a backend object; the environment
variable ``BEZCORE_BACKEND`` gives the default for ``"auto"``.
"""
from __future__ import annotations

import os

from ..errors import BackendError
from .cpu import CPU

_cpu = CPU()


def resolve_backend(backend="cpu"):
    if backend is None:
        backend = "cpu"
    if not isinstance(backend, str):
        if hasattr(backend, "evaluate_arrays"):
            return backend
        raise ValueError(f"not a backend: {backend!r}")
    name = backend.lower()
    if name == "auto":
        name = os.environ.get("BEZCORE_BACKEND", "cpu").lower()
        if name == "auto":
            name = "cpu"
        if name not in ("cpu", "opencl"):  # (the message named 'auto', not the variable's value)
            raise BackendError(f"BEZCORE_BACKEND={os.environ['BEZCORE_BACKEND']!r} names no backend (expected "
                               "'cpu', 'opencl' or 'auto')")
    if name == "cpu":
        return _cpu
    if name == "opencl":
        from .opencl import default_opencl

        return default_opencl()
    raise BackendError(f"unknown backend '{backend}' (expected 'cpu', 'opencl' or 'auto')")


__all__ = ["resolve_backend", "CPU"]
