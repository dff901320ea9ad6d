"""Shared pieces of the OpenCL-against-CPU method tests (test_backends_methods*.py,
test_backends_standard_form.py): one backend for the whole run, both evaluations of a request,
the bit-for-bit comparison, and homogeneous weighting of random nets."""
import numpy as np

from bezcore.backends import opencl as ocl

_backend = []


def shared_backend():
    """One OpenCL backend for the run, so its programs are built once."""
    if not _backend:
        _backend.append(ocl.OpenCL())
    return _backend[0]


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
