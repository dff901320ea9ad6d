"""Shared pieces of the OpenCL-against-CPU method tests (test_backends_methods*.py,
test_backends_standard_form.py): the skip without a device, the float32 methods, one backend
for the whole run (the `opencl` fixture), both evaluations of a request, the bit-for-bit
comparison, and homogeneous weighting of random nets. A test module takes `pytestmark` and the
fixture by importing them."""
import numpy as np
import pytest

from bezcore.backends import opencl as ocl

pytestmark = pytest.mark.skipif(not ocl.opencl_devices(), reason=f"no OpenCL device ({ocl.INSTALL_HINT})")

#: the float32 methods the OpenCL backend runs, and those of them with derivatives and normals
FLOAT32_METHODS = ("bernstein", "decasteljau", "horner", "vs", "compensated")
DERIVATIVE_METHODS = ("bernstein", "decasteljau", "compensated")

_backend = []


def shared_backend():
    """One OpenCL backend for the run, so its programs are built once."""
    if not _backend:
        _backend.append(ocl.OpenCL())
    return _backend[0]


@pytest.fixture
def opencl():
    return shared_backend()


def evaluate_both(f, C, backend, method, precision, **kw):
    """(cpu, opencl) Evaluations of the same method and precision with `f` (bezcore.evaluate or
    bezcore.evaluate_triangles); the OpenCL backend must run the method asked for."""
    a = f(C, method=method, precision=precision, backend="cpu", **kw)
    b = f(C, method=method, precision=precision, backend=backend, **kw)
    assert (b.method, b.precision) == (method, precision)
    return a, b


def assert_same(a, b):
    """The same arrays, dtypes, shapes and bits."""
    assert a.arrays().keys() == b.arrays().keys()
    for name, x in a.arrays().items():
        y = getattr(b, name)
        assert y.dtype == x.dtype and y.shape == x.shape
        np.testing.assert_array_equal(y, x, err_msg=name)


def random_net(rng, shape, dim):
    """Standard-normal control points of `shape` (patches x points...), homogeneous with weights
    in [0.5, 2] when dim == 4."""
    C = rng.standard_normal(shape + (dim,))
    if dim == 4:
        w = rng.uniform(0.5, 2.0, shape)
        C[..., :3] *= w[..., None]
        C[..., 3] = w
    return C


__all__ = ["shared_backend", "evaluate_both", "assert_same", "random_net"]
