"""The CPU backend: the C++ core (SIMD across points, OpenMP threads across patches)."""
from __future__ import annotations

from .. import _core
from ..arguments import thread_count


class CPU:
    name = "cpu"

    def evaluate_arrays(self, ctrl, triangular, degrees, grid, params, derivatives, normals, outputs,
                        normal_patches, threads, method="bernstein", precision="float64"):
        ndeg = (0, 0)
        if normal_patches is not None:
            if triangular:
                from ..scene import triangle_degree

                d = triangle_degree(normal_patches.shape[1])
                ndeg = (d, d)
            else:
                ndeg = (normal_patches.shape[1] - 1, normal_patches.shape[2] - 1)
        _core.evaluate(ctrl, triangular, degrees[0], degrees[1], grid, params, derivatives, normals, outputs,
                       normal_patches, ndeg[0], ndeg[1], thread_count(threads), method, precision)

    def __repr__(self):
        return "CPU()"
