"""The OpenCL backend's default device is the first, in opencl_devices()'s order, that compiles a
kernel: PyPI's PoCL 3.0 compiles none on a CPU its LLVM does not know (AMD Zen 5), and another
PoCL beside it may. Fake devices, so this runs without OpenCL."""
import types

import pytest

from bezcore.backends import opencl
from bezcore.errors import BackendError


def fake(name, version):
    return types.SimpleNamespace(name=name, int_ptr=id(name), platform=types.SimpleNamespace(version=version))


def test_default_device_skips_devices_that_cannot_compile(monkeypatch):
    broken, working = fake("pthread-AMD EPYC", "PoCL 3.0-rc2"), fake("pthread-skylake-avx512-AMD EPYC", "PoCL 3.1")
    monkeypatch.delenv("PYOPENCL_CTX", raising=False)
    monkeypatch.setattr(opencl, "opencl_devices", lambda: [broken, working])
    errors = {broken.int_ptr: "error: unknown target CPU 'generic'", working.int_ptr: None}
    monkeypatch.setattr(opencl, "_build_error", lambda cl, d: errors[d.int_ptr])
    assert opencl._default_device(None) is working
    errors[working.int_ptr] = "error: something else"
    with pytest.raises(BackendError, match=r"no OpenCL device can compile a kernel: pthread-AMD EPYC \(PoCL 3.0-rc2\): "
                                           r"error: unknown target CPU 'generic'; pthread-skylake"):
        opencl._default_device(None)


def test_the_probe_reports_a_build_failure_in_one_line():
    cl = pytest.importorskip("pyopencl")
    devices = opencl.opencl_devices()
    if not devices:
        pytest.skip("no OpenCL device")
    results = [opencl._build_error(cl, d) for d in devices]
    assert any(r is None for r in results), results  # tools/setup.sh sees to one that compiles
    assert all(r is None or "\n" not in r for r in results)


def test_a_device_pyopencl_ctx_selects_must_compile(monkeypatch):
    broken = fake("pthread-AMD EPYC", "PoCL 3.0-rc2")
    cl = types.SimpleNamespace(create_some_context=lambda interactive: types.SimpleNamespace(devices=[broken]))
    monkeypatch.setenv("PYOPENCL_CTX", "1")
    monkeypatch.setattr(opencl, "_build_error", lambda cl, d: "error: unknown target CPU 'generic'")
    with pytest.raises(BackendError, match=r"PYOPENCL_CTX='1' selects pthread-AMD EPYC \(PoCL 3.0-rc2\), which cannot "
                                           r"compile a kernel: error: unknown target CPU 'generic'"):
        opencl._default_device(cl)
    monkeypatch.setattr(opencl, "_build_error", lambda cl, d: None)
    assert opencl._default_device(cl) is broken


def test_a_device_given_must_compile(monkeypatch):
    """OpenCL(device=d) probes d as the default's choice does: a device that cannot compile was
    taken, and its first evaluation failed with a build log; a device index or anything else but
    a Device failed on .int_ptr."""
    cl = types.SimpleNamespace(Device=types.SimpleNamespace)
    broken = fake("pthread-AMD EPYC", "PoCL 3.0-rc2")
    monkeypatch.setattr(opencl, "_build_error", lambda cl, d: "error: unknown target CPU 'generic'")
    with pytest.raises(BackendError, match=r"pthread-AMD EPYC \(PoCL 3.0-rc2\) cannot compile a kernel: "
                                           r"error: unknown target CPU 'generic'"):
        opencl._check_device(cl, broken)
    with pytest.raises(TypeError, match=r"device must be a pyopencl.Device \(one of bezcore.opencl_devices\(\)\), got 0"):
        opencl._check_device(cl, 0)
    monkeypatch.setattr(opencl, "_build_error", lambda cl, d: None)
    opencl._check_device(cl, broken)


def test_max_chunk_bytes_is_a_positive_integer():
    pytest.importorskip("pyopencl")
    if not opencl.opencl_devices():
        pytest.skip("no OpenCL device")
    for bad, err in ((-5, ValueError), (0, ValueError), (1.5, TypeError), ("4096", TypeError)):
        with pytest.raises(err, match="max_chunk_bytes must be"):
            opencl.OpenCL(max_chunk_bytes=bad)
    assert opencl.OpenCL(max_chunk_bytes=4096).max_chunk_bytes == 4096
