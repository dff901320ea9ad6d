"""The OpenCL backend (PyOpenCL). Placeholder until the OpenCL work lands."""
from ..errors import BackendError


def opencl_devices():
    try:
        import pyopencl as cl
    except ImportError:
        return []
    out = []
    try:
        for p in cl.get_platforms():
            out.extend(p.get_devices())
    except cl.Error:
        return []
    return out


def default_opencl():
    raise BackendError("the OpenCL backend is not available yet")
