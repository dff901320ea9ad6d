"""bezcore: Bezier-surface scenes loaded, evaluated exactly and fast, tessellated and rendered.

>>> import bezcore
>>> scene = bezcore.load(bezcore.examples.path("teapot"))
>>> mesh = bezcore.tessellate(scene, level=16)
"""
import logging as _logging

from . import examples
from .errors import BackendError, BezcoreError, EvaluationError, ParseError, PrecisionWarning
from .evaluation import Evaluation, evaluate, evaluate_triangles
from .info import info, set_num_threads, set_simd
from .mesh import Mesh, tessellate
from .camera import Camera
from .curvature import mesh_curvature
from .frame import Frame
from .lights import DirectionalLight, PointLight
from .rendering import RenderError, render
from .frame_buffers import free_frame_buffers
from .scene import Group, PatchBucket, PatchKind, Polyhedron, Scene, load, loads

__version__ = "0.1.0"

_logging.getLogger("bezcore").addHandler(_logging.NullHandler())


def opencl_devices():
    """The OpenCL devices present, in bezcore's order of preference (empty when no OpenCL runtime
    is installed). Not each may compile kernels: ``OpenCL()`` takes the first that does, and
    ``OpenCL(device=d)`` refuses one that does not."""
    from .backends.opencl import opencl_devices as _devices

    return _devices()


def __getattr__(name):
    if name == "OpenCL":
        from .backends.opencl import OpenCL

        return OpenCL
    raise AttributeError(name)


__all__ = [
    "BackendError", "BezcoreError", "EvaluationError", "ParseError", "PrecisionWarning", "Evaluation", "evaluate",
    "evaluate_triangles", "info", "set_num_threads", "set_simd", "Mesh", "tessellate", "Group",
    "PatchBucket", "PatchKind", "Polyhedron", "Scene", "load", "loads", "opencl_devices", "examples",
    "render", "Camera", "Frame", "DirectionalLight", "PointLight", "RenderError", "mesh_curvature",
    "free_frame_buffers",
]
