"""The OpenCL backend: ``kernels/evaluate.cl`` through PyOpenCL (PoCL on the CPU, or any OpenCL device).

With a device that computes in float64 (PoCL does) the results are those of the CPU backend, bit
for bit: the kernels use the same math header (``kernels/bezier_math.h``), the same operation
order and no contraction to fused multiply-adds. Devices without fp64 compute in float32.

The float32 methods (``method="bernstein" | "decasteljau" | "horner" | "vs" | "compensated" |
"forward"`` with ``precision="float32"``, tensor and triangular patches) run
``kernels/eval_methods.cl`` on the functions of ``kernels/eval_methods.h``: the CPU core's float32
bits. Rational patches with corner weights more than 1024x apart are reparametrised to standard
form as on the CPU: the nets by the core (``_core._standard_form``), the per-sample maps and chain
rule by ``kernels/standard_form.h`` on the device; float64 Bernstein then runs, as the CPU's
per-point path does, in eval_methods.cl in double (docs/METHODS.md, "OpenCL").

>>> import bezcore
>>> from bezcore.backends.opencl import OpenCL
>>> ev = bezcore.evaluate(ctrl, grid=32, normals=True, backend=OpenCL(strategy="row"))  # doctest: +SKIP
"""
from __future__ import annotations

import importlib.resources
import logging
import math
import os
import re
import threading
import time
import warnings
from pathlib import Path
from typing import Optional

import numpy as np

from .. import _core
from ..arguments import integer
from ..errors import BackendError, EvaluationError

log = logging.getLogger("bezcore")

INSTALL_HINT = 'pip install "bezcore[opencl]" (which brings pyopencl and the PoCL CPU runtime, pocl-binary-distribution)'

#: Evaluation strategies. "global": one sample per work-item, each reading its patch from global
#: memory. "row": one grid line (or a block of parameter points) per work-item, with the patch in
#: private memory; a tensor grid line reuses its row sums. "vector": on tensor grids without PN
#: normals, 8 grid lines per work-item computed at once in OpenCL vectors (double8), the row sums
#: once per block; elsewhere "row". "local": de Casteljau in local memory, several work-items
#: per sample (9 for a bicubic: one per point of the first level) with a barrier per level (the
#: seed blog's variant); within rounding of the others, not bit-identical. All but "local" give
#: the CPU backend's bits. "auto" is "vector" on CPU devices, the fastest on PoCL
#: (benchmarks/RESULTS.md: PoCL does not vectorise the scalar kernels across work-items), and
#: "row" elsewhere (GPUs run many more work-items than a CPU has lanes; not measured here).
#: "vector" uses clang's vector builtins; where its kernel does not build, "row" runs instead.
STRATEGIES = ("global", "row", "vector", "local")
_AUTO_STRATEGY = "vector"  # on CPU devices (_auto_strategy)
_LANES = 8  # samples per vector of the "vector" strategy (evaluate.cl: grid_lanes)

_OUTPUT_ORDER = ("points", "normals", "du", "dv", "duu", "duv", "dvv")  # the kernels' output slots
_LINE = 16  # parameter points per work-item of the "row" params kernel
_FRAME = 5  # reals per patch frame (tiny, wtiny, fallback normal)
_KERNELS = ("frames", "grid_global", "grid_row", "params_global", "params_row")
_LOCAL_KERNELS = ("frames", "grid_local", "params_local")  # evaluate.cl built with LOCAL_T, LOCAL_S
#: eval_methods.cl: the float32 methods on tensor patches (docs/METHODS.md, "OpenCL")
_METHODS_FILE = "eval_methods.cl"
_METHOD_KERNELS = ("prepare", "grid", "points")
_METHOD_IDS = {"bernstein": 1, "decasteljau": 2, "horner": 3, "vs": 4, "compensated": 5, "forward": 6}
_FORWARD_KERNELS = ("prepare", "fwd_cols", "fwd_rows")
_FORWARD_TRI_KERNELS = ("prepare", "fwd_tri")
#: (method, precision) pairs the OpenCL backend evaluates; float64 Bernstein is evaluate.cl
METHODS = (("bernstein", "float64"),) + tuple((m, "float32") for m in _METHOD_IDS)
_STANDARD_FORM_RATIO = 1024.0  # cpp/src/standard_form.hpp: kStandardFormRatio
_MAX_EXACT_BINOMIAL_DEGREE = 56  # cpp/src/method_eval.hpp
_MAX_TRIANGLE_HORNER_DEGREE = 33  # cpp/src/method_eval.hpp: kMaxTriangleHornerDegree
_NO_BAD_PATCH = np.iinfo(np.int32).max
_GROUP = 64  # work-items per work-group: fixed, so PoCL compiles one work-group function per kernel
#: ... but fewer where the work-items' private arrays (the control net, copied per work-item)
#: would together pass this: PoCL's CPU device keeps a work-group's private arrays on one
#: thread's stack (8 MiB where ulimit -s is 8 MiB; 64 items of 128 KiB crashed, 64 of 120 did
#: not), so a degree-(64, 64) net in the "vector" kernel (800 KiB an item) ended the process.
#: Where ulimit -s is smaller, a quarter of it (_private_budget).
_GROUP_PRIVATE_BYTES = 2 << 20


def _private_budget() -> int:
    """_GROUP_PRIVATE_BYTES, or a quarter of a thread's stack where that is smaller: PoCL's
    threads take the soft ulimit -s (at 2 MiB, 64 items of 40 KiB crashed)."""
    try:
        import resource

        soft = resource.getrlimit(resource.RLIMIT_STACK)[0]
    except (ImportError, OSError, ValueError):
        return _GROUP_PRIVATE_BYTES
    if soft == resource.RLIM_INFINITY or soft <= 0:
        return _GROUP_PRIVATE_BYTES
    return min(_GROUP_PRIVATE_BYTES, soft // 4)


def _import_pyopencl():
    try:
        import pyopencl
    except ImportError as e:
        raise BackendError(f"the OpenCL backend needs pyopencl: {INSTALL_HINT}") from e
    return pyopencl


def _device_order(device):
    """Sort key of opencl_devices(): GPUs and accelerators before CPUs, then by platform and device
    name and version, so that two installed PoCL platforms always yield the same first device."""
    cl = _import_pyopencl()
    rank = 0 if device.type & (cl.device_type.GPU | cl.device_type.ACCELERATOR) else 1
    return (rank, device.platform.name, device.platform.version, device.name, device.version)


def opencl_devices():
    """The OpenCL devices present, in bezcore's order of preference; [] without pyopencl or a
    platform. Never raises. Not each can compile (PyPI's PoCL on a CPU its LLVM does not know):
    the default device is the first that does, and OpenCL(device=) refuses one that does not."""
    try:
        cl = _import_pyopencl()
        platforms = cl.get_platforms()
    except Exception:  # no pyopencl, no ICD loader, or no platform (PLATFORM_NOT_FOUND_KHR)
        return []
    devices = []
    for platform in platforms:
        try:
            devices.extend(platform.get_devices())
        except Exception:  # a platform without devices
            continue
    try:
        return sorted(devices, key=_device_order)
    except Exception:
        return devices


def _default_device(cl):
    if os.environ.get("PYOPENCL_CTX"):
        try:
            device = cl.create_some_context(interactive=False).devices[0]
        except Exception as e:
            raise BackendError(f"PYOPENCL_CTX={os.environ['PYOPENCL_CTX']!r} selects no usable OpenCL device: {e}") from e
        error = _build_error(cl, device)
        if error is not None:
            raise BackendError(f"PYOPENCL_CTX={os.environ['PYOPENCL_CTX']!r} selects {device.name} "
                               f"({device.platform.version}), which cannot compile a kernel: {error}")
        return device
    devices = opencl_devices()
    if not devices:
        raise BackendError(f"no OpenCL platform or device found: {INSTALL_HINT}, or install your GPU vendor's OpenCL driver")
    # the first that compiles: PoCL 3.0 (PyPI's) cannot on a CPU its LLVM does not know (AMD
    # Zen 5: "unknown target CPU 'generic'"), and another PoCL beside it may
    failures = []
    for device in devices:
        error = _build_error(cl, device)
        if error is None:
            return device
        failures.append(f"{device.name} ({device.platform.version}): {error}")
    raise BackendError("no OpenCL device can compile a kernel: " + "; ".join(failures)
                       + ". On Debian/Ubuntu, tools/setup.sh installs the distribution's PoCL (pocl-opencl-icd) "
                       "where PyPI's cannot compile")


def _check_device(cl, device):
    """A device given to OpenCL(device=): a pyopencl Device that compiles a kernel (PyPI's PoCL
    lists CPUs its LLVM cannot compile for; their first evaluation failed with a build log)."""
    if not isinstance(device, cl.Device):
        raise TypeError(f"device must be a pyopencl.Device (one of bezcore.opencl_devices()), got {device!r}")
    error = _build_error(cl, device)
    if error is not None:
        raise BackendError(f"{device.name} ({device.platform.version}) cannot compile a kernel: {error}")


_build_errors = {}
_build_errors_lock = threading.Lock()


def _build_error(cl, device):
    """None where `device` compiles and runs a one-line kernel, else the last line of why not
    (once per device and process)."""
    with _build_errors_lock:
        return _probe(cl, device)


def _probe(cl, device):
    # (_build_error's work, under its lock: threads opening the backend at once probe once)
    key = device.int_ptr
    if key not in _build_errors:
        try:
            ctx = cl.Context([device])
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prg = cl.Program(ctx, "__kernel void probe(__global int* a) { a[0] = 7; }").build()
            queue = cl.CommandQueue(ctx)
            out = np.zeros(1, np.int32)
            buf = cl.Buffer(ctx, cl.mem_flags.WRITE_ONLY, out.nbytes)
            prg.probe(queue, (1,), None, buf)
            cl.enqueue_copy(queue, out, buf)
            _build_errors[key] = None if out[0] == 7 else "the probe kernel wrote the wrong value"
        except Exception as e:
            lines = [x.strip() for x in str(e).splitlines() if x.strip()]
            found = [x for x in lines if "error" in x.lower()]
            _build_errors[key] = (found or lines or [type(e).__name__])[-1]
    return _build_errors[key]


def _auto_strategy(cl, device) -> str:
    """What strategy="auto" means on `device`: "vector" on CPU devices, "row" elsewhere."""
    try:
        return _AUTO_STRATEGY if device.type & cl.device_type.CPU else "row"
    except Exception:
        return "row"


def _has_fp64(device) -> bool:
    try:
        return "cl_khr_fp64" in device.extensions and device.double_fp_config != 0
    except Exception:
        return False


def _kernel_dir() -> Path:
    """The kernel sources: bezcore/kernels/ in the installed package (CMake puts them in the
    wheel), else kernels/ of the source checkout this module lives in."""
    installed = importlib.resources.files("bezcore") / "kernels"
    if isinstance(installed, Path) and (installed / "evaluate.cl").is_file():
        return installed
    checkout = Path(__file__).resolve().parents[3] / "kernels"
    if (checkout / "evaluate.cl").is_file():
        return checkout
    raise BackendError(f"the OpenCL kernel sources (evaluate.cl) are missing from {installed} and {checkout}")


_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"[ \t]*$', re.M)


def _inline_includes(source: str, directory: Path) -> str:
    """#include "x.h" replaced by the file's text: for a kernel directory whose path has
    whitespace, which -I cannot pass to every OpenCL compiler."""
    return _INCLUDE.sub(lambda m: (directory / m.group(1)).read_text(), source)


class _DeviceState:
    """Context, queue and built programs of one device, shared by every OpenCL instance on it:
    programs are built once per (context, options). The lock serialises the use of the shared
    Kernel objects (their arguments are state)."""

    def __init__(self, cl, device):
        try:
            self.context = cl.Context([device])
            self.queue = cl.CommandQueue(self.context, properties=cl.command_queue_properties.PROFILING_ENABLE)
        except cl.Error as e:
            raise BackendError(f"cannot open OpenCL device {device.name}: {e}") from e
        self.programs = {}  # (kernel dir, options) -> {kernel name: Kernel}
        self.lock = threading.Lock()


_states = {}
_states_lock = threading.Lock()


def _device_state(cl, device) -> _DeviceState:
    with _states_lock:
        state = _states.get(device.int_ptr)
        if state is None:
            state = _states[device.int_ptr] = _DeviceState(cl, device)
        return state


class OpenCL:
    """The OpenCL evaluation backend; pass it as ``backend=`` (or use ``backend="opencl"``).

    ``device``: a pyopencl Device; default: the one ``PYOPENCL_CTX`` selects when set, else the
    first of :func:`opencl_devices` that compiles a kernel (BackendError where the one chosen
    cannot). ``strategy``: "global", "row", "vector", "local" or "auto"
    (:data:`STRATEGIES`). ``max_chunk_bytes``
    caps the device memory of one batch of patches (default: the device's maximum allocation);
    larger jobs run in batches. ``fp64``: compute in float64 (default: when the device can).
    ``kernel_dir``: a directory with evaluate.cl and bezier_math.h instead of the shipped ones.

    Instances on one device share its context, queue and programs; a program is built once per
    option set (degrees, dimension, outputs, precision) and its kernels kept. Device buffers are
    kept between calls (:meth:`release` frees them). ``last_profile`` holds the seconds the last
    call spent uploading, in kernels and downloading (OpenCL profiling events), its number of
    batches, ``in_place``: whether the kernels wrote straight into the output arrays (a
    device that shares host memory, such as PoCL, with the job in one batch), so that nothing
    was downloaded, and ``kernel_name``: the evaluation kernel that ran (evaluate.cl). Calls are serialised by a lock per device; ``threads`` is ignored (the OpenCL runtime
    schedules; PoCL reads POCL_MAX_PTHREAD_COUNT).
    """

    name = "opencl"

    def __init__(self, device=None, strategy: str = "auto", *, max_chunk_bytes: Optional[int] = None,
                 fp64: Optional[bool] = None, kernel_dir=None):
        if strategy != "auto" and strategy not in STRATEGIES:
            raise ValueError(f"strategy must be 'auto' or one of {STRATEGIES}, got {strategy!r}")
        cl = _import_pyopencl()
        self._cl = cl
        if device is not None:
            _check_device(cl, device)
        if max_chunk_bytes is not None:
            max_chunk_bytes = integer(max_chunk_bytes, "max_chunk_bytes", 1, 2 ** 62)
        self.device = _default_device(cl) if device is None else device
        self.strategy = _auto_strategy(cl, self.device) if strategy == "auto" else strategy
        can_fp64 = _has_fp64(self.device)
        if fp64 and not can_fp64:
            raise BackendError(f"{self.device.name} does not compute in float64")
        self.fp64 = can_fp64 if fp64 is None else bool(fp64)
        self._state = _device_state(cl, self.device)
        self.context, self.queue = self._state.context, self._state.queue
        self.max_chunk_bytes = max_chunk_bytes or int(self.device.max_mem_alloc_size)
        self._kernel_dir = Path(kernel_dir) if kernel_dir is not None else _kernel_dir()
        self._sources = {}  # file -> kernel source text
        self._buffers = {}  # role -> Buffer, grown on demand and reused
        self._lanes_warned = False
        self.last_profile = {}

    def __repr__(self):
        return (f"OpenCL(device={self.device.name!r}, platform={self.device.platform.name!r}, "
                f"strategy={self.strategy!r}, fp64={self.fp64})")

    # -- programs ---------------------------------------------------------------------------------
    def _kernels(self, defines: dict, file: str = "evaluate.cl") -> dict:
        options = tuple(sorted(defines.items()))
        key = (str(self._kernel_dir), file, options)
        kernels = self._state.programs.get(key)
        if kernels is None:
            kernels = self._state.programs[key] = self._build(options, file)
        return kernels

    def _build(self, key, file: str = "evaluate.cl") -> dict:
        cl = self._cl
        directory = self._kernel_dir
        if file not in self._sources:
            try:
                self._sources[file] = (directory / file).read_text()
            except OSError as e:
                raise BackendError(f"cannot read the OpenCL kernel source: {e}") from e
        source, options = self._sources[file], [f"-D{k}={v}" for k, v in key]
        if re.search(r"\s", str(directory)):
            source = _inline_includes(source, directory)
        else:
            options += ["-I", str(directory)]
        # float32 work (evaluate.cl without fp64, every eval_methods.cl kernel): divisions and
        # square roots correctly rounded, as on the CPU, where the device can
        if (file != "evaluate.cl" or not self.fp64) and \
                self.device.single_fp_config & cl.device_fp_config.CORRECTLY_ROUNDED_DIVIDE_SQRT:
            options.append("-cl-fp32-correctly-rounded-divide-sqrt")
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # pyopencl warns about any build log; it is logged below
                program = cl.Program(self.context, source).build(options=options)
        except cl.Error as e:  # the message carries the compiler's build log
            raise BackendError(f"building {directory / file} for {self.device.name} failed "
                               f"(options: {' '.join(options)}):\n{e}") from e
        build_log = program.get_build_info(self.device, cl.program_build_info.LOG).strip()
        log.debug("built %s (%s) in %.2f s%s", file, " ".join(options), time.perf_counter() - start,
                  f"; build log:\n{build_log}" if build_log else "")
        if file not in ("evaluate.cl", _METHODS_FILE):  # e.g. gbuffer.cl (opencl_render.py): every kernel
            return {k.function_name: k for k in program.all_kernels()}
        if file == _METHODS_FILE and dict(key)["METHOD"] == _METHOD_IDS["forward"]:
            names = _FORWARD_TRI_KERNELS if dict(key).get("TRI") else _FORWARD_KERNELS
            kernels = {name: cl.Kernel(program, name) for name in names}
            kernels["prepare"].set_scalar_arg_dtypes([None, np.int32, None, None, None])
            if "fwd_cols" in kernels:
                kernels["fwd_cols"].set_scalar_arg_dtypes([None, None, np.int32, np.int32])
            last = kernels["fwd_tri" if "fwd_tri" in kernels else "fwd_rows"]
            last.set_scalar_arg_dtypes([None, None, np.int32, np.int64, None, None, np.int32, np.int32])
            return kernels
        if file == _METHODS_FILE:
            kernels = {name: cl.Kernel(program, name) for name in _METHOD_KERNELS}
            kernels["prepare"].set_scalar_arg_dtypes([None, np.int32, None, None, None])
            for name in _METHOD_KERNELS[1:]:
                kernels[name].set_scalar_arg_dtypes([None, None, None, None, None, None, None, None, np.int32,
                                                     np.int64, None, None, np.int32, np.int32])
            return kernels
        names = _LOCAL_KERNELS if "LOCAL_T" in dict(key) else _KERNELS + (("grid_lanes",) if "LANES" in dict(key) else ())
        kernels = {name: cl.Kernel(program, name) for name in names}
        kernels["frames"].set_scalar_arg_dtypes([None, np.int32, None])
        for name in names[1:]:
            # ctrl, nctrl, frames, params, count, out0..out6 (one per output slot), bad, p_base, npatch
            kernels[name].set_scalar_arg_dtypes([None, None, None, None, np.int32] + [None] * 7 + [None, np.int32,
                                                                                                  np.int32])
        return kernels

    def _private_bytes_fit(self, private_bytes) -> bool:
        """Whether one work-item's `private_bytes` fit _private_budget on this device (a GPU
        spills private arrays to memory: always)."""
        return not self.device.type & self._cl.device_type.CPU or private_bytes <= _private_budget()

    def _group_size(self, kernel, private_bytes=0) -> int:
        """_GROUP, or the largest power of two the kernel allows on this device (private arrays
        of high degrees can limit it on GPUs), and whose work-items' `private_bytes` each (an
        estimate from the kernel's arrays, 2 to 8 times what they hold) stay within
        _private_budget together, on a CPU device (one work-item at least)."""
        limit = kernel.get_work_group_info(self._cl.kernel_work_group_info.WORK_GROUP_SIZE, self.device)
        budget = _private_budget() if self.device.type & self._cl.device_type.CPU else math.inf
        size = _GROUP
        while size > limit or (size > 1 and size * private_bytes > budget):
            size //= 2
        return max(size, 1)

    def _local_shape(self, triangular, degu, degv, net_bytes, need) -> dict:
        """LOCAL_T (work-items per sample: the points of the first de Casteljau level, at most
        _GROUP) and LOCAL_S (samples per work-group: _GROUP // LOCAL_T, fewer where two nets per
        sample would not fit the device's local memory) of the "local" strategy."""
        if triangular:
            kept = min(degu, need)
            first = degu * (degu + 1) // 2 if degu > kept else 1
        else:
            ku, kv = min(degu, need), min(degv, need)
            du, dv = int(degu > ku), int(degv > kv)
            first = (degu + 1 - du) * (degv + 1 - dv) if du or dv else 1
        lt = max(1, min(first, _GROUP))
        ls = max(1, _GROUP // lt)
        room = int(self.device.local_mem_size) - 1024  # what the runtime may keep for itself
        while ls > 1 and 2 * ls * net_bytes > room:
            ls -= 1
        if 2 * ls * net_bytes > room:
            raise BackendError(f"strategy 'local' needs {2 * net_bytes} bytes of local memory per sample for degree "
                               f"{degu}x{degv}; {self.device.name} has {self.device.local_mem_size}: use 'row'")
        return {"LOCAL_T": lt, "LOCAL_S": ls}

    def _buffer(self, role: str, nbytes: int):
        buf = self._buffers.get(role)
        if buf is None or buf.size < nbytes:
            self._buffers.pop(role, None)  # free the old one before allocating the new
            buf = self._cl.Buffer(self.context, self._cl.mem_flags.READ_WRITE, max(int(nbytes), 1))
            self._buffers[role] = buf
        return buf

    def _shares_host_memory(self) -> bool:
        """Whether the device works in host memory (PoCL, integrated GPUs): then buffers over the
        caller's arrays (CL_MEM_USE_HOST_PTR) are written in place."""
        try:
            return bool(self.device.host_unified_memory)
        except Exception:
            return False

    def release(self):
        """Frees the device buffers kept between calls."""
        with self._state.lock:
            self._buffers.clear()

    # -- evaluation -------------------------------------------------------------------------------
    def evaluate_arrays(self, ctrl, triangular, degrees, grid, params, derivatives, normals, outputs,
                        normal_patches, threads, method="bernstein", precision="float64"):
        """Fills the arrays in ``outputs`` like :meth:`bezcore.backends.cpu.CPU.evaluate_arrays`.

        ``method``/``precision``: float64 Bernstein (evaluate.cl), or one of the float32 methods
        of :data:`METHODS` (eval_methods.cl, the CPU core's bits), on tensor and triangular
        patches. Rational patches whose corner weights differ by more than 1024x are
        reparametrised to standard form as on the CPU: float64 Bernstein then takes, as there,
        the per-point path (eval_methods.cl in double). ``ValueError`` names what is supported
        otherwise."""
        ctrl = np.asarray(ctrl)
        _core.check_patches(ctrl, triangular, degrees[0], degrees[1])
        if (method, precision) == ("bernstein", "float64"):
            if not _needs_standard_form(ctrl, triangular):
                with self._state.lock:
                    self._evaluate(ctrl, triangular, degrees, grid, params, derivatives, normals, outputs,
                                   normal_patches)
                return
            # the CPU core's per-point path (evaluate.cpp: huge_weight_ratio), in double
            if not (self.fp64 and _has_fp64(self.device)):
                raise ValueError("rational patches whose corner weights differ by more than "
                                 f"{_STANDARD_FORM_RATIO:g}x are reparametrised to standard form, which the opencl "
                                 f"backend does in float64 only and {self.device.name} (fp64={self.fp64}) does not "
                                 "offer: use backend='cpu'")
            if normal_patches is not None and normals:
                raise ValueError("the opencl backend takes normal_patches= on rational patches reparametrised to "
                                 "standard form (corner weights differing by more than "
                                 f"{_STANDARD_FORM_RATIO:g}x) with backend='cpu' only")
            with self._state.lock:
                self._evaluate_method(ctrl, triangular, degrees, grid, params, derivatives, normals, outputs,
                                      "bernstein", work64=True)
            return
        self._check_method(ctrl, triangular, degrees, grid, derivatives, normals, normal_patches, method, precision)
        with self._state.lock:
            self._evaluate_method(ctrl, triangular, degrees, grid, params, derivatives, normals, outputs, method)

    def available_methods(self, triangular: bool):
        """The (method, precision) pairs this backend evaluates (``method="auto"`` with ``tol``
        chooses among them), for tensor and triangular patches alike: float64 Bernstein where it
        computes in float64 (``fp64``: evaluate.cl is float32 otherwise, which is no float64
        result), and the float32 methods (forward differencing where the device has fp64 for its
        start tables)."""
        return tuple(e for e in METHODS if (e[0] != "forward" or _has_fp64(self.device))
                     and (e != ("bernstein", "float64") or self.fp64))

    def _check_method(self, ctrl, triangular, degrees, grid, derivatives, normals, normal_patches, method, precision):
        if (method, precision) not in METHODS:
            supported = ", ".join(f"'{m}'" for m in _METHOD_IDS)
            fast = "'bernstein' in float64" if self.fp64 else "'bernstein' in float32 (no fp64 here)"
            raise ValueError(f"the opencl backend evaluates method '{method}' in {precision} with backend='cpu' only; "
                             f"it has {fast} and {supported} in float32")
        if normal_patches is not None and normals:
            fast = "in float64" if self.fp64 else "(in float32 here: no fp64) with no method or precision given"
            raise ValueError(f"the opencl backend takes normal_patches= with method 'bernstein' {fast}; "
                             f"use backend='cpu' for method '{method}' in {precision}")
        # the CPU core's checks (eval_methods.cpp: check_supported), in its order
        if triangular and method == "horner" and degrees[0] > _MAX_TRIANGLE_HORNER_DEGREE:
            raise EvaluationError("method 'horner' on triangles needs exact multinomials: degrees up to "
                                  f"{_MAX_TRIANGLE_HORNER_DEGREE}")
        if method in ("horner", "vs", "forward") and (derivatives > 0 or normals):
            raise ValueError(f"method '{method}' computes points only; derivatives and normals need "
                             "'bernstein', 'decasteljau' or 'compensated'")
        if method == "forward" and grid <= 0:
            raise ValueError("method 'forward' (forward differencing) works on uniform grids only: give grid=, not uv=")
        if method in ("horner", "vs") and max(degrees) > _MAX_EXACT_BINOMIAL_DEGREE:
            raise EvaluationError(f"method '{method}' needs exact binomials: degrees up to {_MAX_EXACT_BINOMIAL_DEGREE}")
        if method != "forward" and not _has_fp64(self.device) and _needs_standard_form(ctrl, triangular):
            # forward differencing skips the standard form, as on the CPU
            raise ValueError("rational patches whose corner weights differ by more than "
                             f"{_STANDARD_FORM_RATIO:g}x are reparametrised to standard form, which needs fp64 on the "
                             f"device for its maps and chain rule; {self.device.name} lacks it: use backend='cpu' for "
                             f"method '{method}' in {precision}")

    def _download(self, events, slots, flat_out, out_buf, p0, p1, stride, out_dtype):
        """Queues the copies of patches [p0, p1) of every requested output slot."""
        cl = _import_pyopencl()
        for q, n in enumerate(slots):
            if n in flat_out:
                events["download"].append(cl.enqueue_copy(
                    self.queue, flat_out[n][p0:p1], out_buf, src_offset=q * stride * out_dtype.itemsize,
                    is_blocking=False))

    def _finish(self, events, bad, batches, in_place=False):
        """Records the profile of the finished call and reports a vanishing weight."""
        self.last_profile = {k: sum(e.profile.end - e.profile.start for e in ev) * 1e-9 for k, ev in events.items()}
        self.last_profile["batches"] = batches
        self.last_profile["in_place"] = in_place
        if bad[0] != _NO_BAD_PATCH:
            raise EvaluationError(f"patch {bad[0]}: the rational weight vanishes at a sample point (|w| at most 1e-12 of the patch's largest |weight|)")

    def _evaluate_method(self, ctrl, triangular, degrees, grid, params, derivatives, normals, outputs, method,
                         work64=False):
        """eval_methods.cl: the float32 methods on tensor and triangular patches, or (work64)
        float64 Bernstein the way the CPU core's per-point path computes it."""
        cl = self._cl
        degu = int(degrees[0])
        degv = degu if triangular else int(degrees[1])
        npts = (degu + 1) * (degu + 2) // 2 if triangular else (degu + 1) * (degv + 1)
        P, dim = int(ctrl.shape[0]), int(ctrl.shape[-1])
        if ctrl.size != P * npts * dim:
            raise ValueError("control point array does not match the degrees")
        wreal = np.dtype(np.float64 if work64 else np.float32)  # the working precision
        # Parameters in the working precision, rounded as the CPU core rounds them (docs at the
        # top of eval_methods.cl). Grids: s = fl(j/(N-1)), r = fl((N-1-j)/(N-1)) from double
        # quotients, o = fl(0.5 - s) (tensor) or fl(1/3 - s) (triangle) from double, the normal
        # rule's offset. Tensor points: s = fl(u), r = 1 - s in the working precision, o as on
        # grids; triangle points: fl(u, v, w) and fl(1/3 - v, 1/3 - w). dpar: the same in double.
        offset = 1.0 / 3.0 if triangular else 0.5
        if grid > 0:
            j = np.arange(grid, dtype=np.float64)
            s64 = j / (grid - 1) if grid > 1 else np.zeros(1)
            r64 = (grid - 1 - j) / (grid - 1) if grid > 1 else np.ones(1)
            upar = np.ascontiguousarray(np.stack([s64.astype(wreal), r64.astype(wreal),
                                                  (offset - s64).astype(wreal)], axis=1))
            vpar = upar
            dpar = np.ascontiguousarray(np.stack([s64, r64], axis=1))
            samples = grid * (grid + 1) // 2 if triangular else grid * grid
            width, name = grid, "grid"
        else:
            params = np.ascontiguousarray(params, dtype=np.float64)
            samples = width = int(params.shape[0])
            name = "points"
            dpar = params
            if triangular:
                upar = np.ascontiguousarray(params.astype(wreal))
                vpar = np.ascontiguousarray(np.stack([(offset - params[:, 1]).astype(wreal),
                                                      (offset - params[:, 2]).astype(wreal),
                                                      np.zeros(samples, dtype=wreal)], axis=1))
            else:
                def triples(x):
                    sw = x.astype(wreal)
                    return np.ascontiguousarray(np.stack([sw, wreal.type(1) - sw, (offset - x).astype(wreal)], axis=1))

                upar, vpar = triples(params[:, 0]), triples(params[:, 1])
        slots = [n for n in _OUTPUT_ORDER
                 if n == "points" or (n == "normals" and normals) or (n in ("du", "dv") and derivatives >= 1)
                 or (n in ("duu", "duv", "dvv") and derivatives >= 2)]
        out_dtype = _check_outputs(outputs, slots, P * samples * 3)
        if P == 0 or samples == 0:
            return
        prep = np.dtype(np.float64 if _has_fp64(self.device) else np.float32)
        forward = method == "forward"
        if forward and prep != np.float64:
            raise ValueError(f"method 'forward' on OpenCL needs a device with fp64 for its start tables, which "
                             f"{self.device.name} lacks: use backend='cpu'")
        # Standard form (rational patches with corner weights more than 1024x apart; forward
        # differencing skips it, as on the CPU): the new nets and factors from the C++ core's
        # own functions (logarithms and exponentials, which device and host libraries round
        # differently), the per-sample maps and chain rule on the device (standard_form.h).
        src, factors = ctrl, None
        if dim == 4 and not forward and _needs_standard_form(ctrl, triangular):
            src, factors = _core._standard_form(np.asarray(ctrl, dtype=np.float64).reshape(P, npts, 4), triangular,
                                                degu, degv)
            factors = np.ascontiguousarray(factors)
        stdform = factors is not None and bool(np.any(factors[:, 0] != 0))
        if stdform and prep != np.float64:
            raise ValueError(f"the standard form needs fp64 on the device, which {self.device.name} lacks: "
                             "use backend='cpu'")
        kernels = self._kernels(dict(
            METHOD=_METHOD_IDS[method], PREP_FP64=int(prep == np.float64), WORK64=int(work64), TRI=int(triangular),
            STDFORM=int(stdform), OUT_T="double" if out_dtype == np.float64 else "float",
            DEGU=degu, DEGV=degv, DIM=dim, DERIVS=derivatives, NORMALS=int(bool(normals))), _METHODS_FILE)
        if method == "vs" and triangular:
            binom = np.zeros((degu + 1, degu + 1))
            for q in range(degu + 1):
                binom[q, :q + 1] = _core._binomials(q)
            binom = binom.ravel()
        elif method == "vs":
            binom = np.concatenate([np.asarray(_core._binomials(degu)), np.asarray(_core._binomials(degv))])
        else:
            binom = np.zeros(1)
        binom = np.ascontiguousarray(binom.astype(wreal))  # exact in double, rounded once (as the CPU)
        apatch = (3 if triangular else 4) * npts * dim if method == "horner" else 0
        w = wreal.itemsize

        per_patch_out = len(slots) * samples * 3 * out_dtype.itemsize
        qpatch = grid * (degv + 1) * dim if forward and not triangular else 0  # forward: the columns' values
        per_patch_in = npts * dim * prep.itemsize + (npts * dim + _FRAME + apatch + qpatch) * w + 24
        limit = min(self.max_chunk_bytes, int(self.device.max_mem_alloc_size))
        chunk = min(P, limit // max(per_patch_out, per_patch_in),
                    int(self.device.global_mem_size) // 2 // (per_patch_out + per_patch_in))
        if chunk < 1:
            raise BackendError(f"one patch's {samples} samples need {per_patch_out} bytes of device memory, more than "
                               f"the {limit} one buffer may take here: use a smaller grid or fewer parameter points")
        C = np.ascontiguousarray(src, dtype=prep).reshape(P, -1)
        flat_out = {n: outputs[n].reshape(P, -1) for n in slots if n in outputs}
        bad = np.array([_NO_BAD_PATCH], dtype=np.int32)
        try:
            prepare = kernels["prepare"]
            kernel = kernels[("fwd_tri" if triangular else "fwd_rows") if forward else name]
            # (eval_methods.cl: the kernels hold up to about 6 nets a work-item, horner's
            # power-basis blocks among them, in doubles; 8 is the estimate)
            net_bytes = npts * dim * 8
            group = self._group_size(kernel, 8 * net_bytes)
            pgroup = self._group_size(prepare, 8 * net_bytes)
            if forward and not triangular:
                cols = kernels["fwd_cols"]
                cgroup = self._group_size(cols, 8 * net_bytes)
                q_buf = self._buffer("m_q", chunk * qpatch * w)
            src_buf = self._buffer("m_src", chunk * npts * dim * prep.itemsize)
            ctrl_buf = self._buffer("m_ctrl", chunk * npts * dim * w)
            frame_buf = self._buffer("m_frames", chunk * _FRAME * w)
            power_buf = self._buffer("m_power", chunk * apatch * w)
            out_buf = self._buffer("out", chunk * per_patch_out)
            bad_buf = self._buffer("bad", 4)
            events = {"upload": [cl.enqueue_copy(self.queue, bad_buf, bad, is_blocking=False)],
                      "kernel": [], "download": []}
            if not forward:
                binom_buf = self._buffer("m_binom", binom.nbytes)
                upar_buf = self._buffer("m_upar", upar.nbytes)
                vpar_buf = upar_buf if vpar is upar else self._buffer("m_vpar", vpar.nbytes)
                events["upload"] += [cl.enqueue_copy(self.queue, binom_buf, binom, is_blocking=False),
                                     cl.enqueue_copy(self.queue, upar_buf, upar, is_blocking=False)]
                if vpar is not upar:
                    events["upload"].append(cl.enqueue_copy(self.queue, vpar_buf, vpar, is_blocking=False))
                if stdform:
                    dpar_buf = self._buffer("m_dpar", dpar.nbytes)
                    sform_buf = self._buffer("m_sform", chunk * 3 * 8)
                    events["upload"].append(cl.enqueue_copy(self.queue, dpar_buf, dpar, is_blocking=False))
                else:
                    dpar_buf = sform_buf = self._buffer("m_unused", 8)
            for p0 in range(0, P, chunk):
                p1 = min(P, p0 + chunk)
                pc = p1 - p0
                stride = pc * samples * 3  # values per output slot in this batch
                events["upload"].append(cl.enqueue_copy(self.queue, src_buf, C[p0:p1], is_blocking=False))
                if stdform:
                    events["upload"].append(cl.enqueue_copy(self.queue, sform_buf, factors[p0:p1], is_blocking=False))
                events["kernel"].append(prepare(self.queue, (-(-pc // pgroup) * pgroup,), (pgroup,), src_buf, pc,
                                                ctrl_buf, frame_buf, power_buf))
                items = -(-width * pc // group) * group
                if forward and triangular:
                    events["kernel"].append(kernel(self.queue, (items,), (group,), src_buf, frame_buf, grid, stride,
                                                   out_buf, bad_buf, p0, pc))
                elif forward:
                    citems = -(-(degv + 1) * pc // cgroup) * cgroup
                    events["kernel"].append(cols(self.queue, (citems,), (cgroup,), src_buf, q_buf, grid, pc))
                    events["kernel"].append(kernel(self.queue, (items,), (group,), q_buf, frame_buf, grid, stride,
                                                   out_buf, bad_buf, p0, pc))
                else:
                    events["kernel"].append(kernel(self.queue, (items,), (group,), ctrl_buf, frame_buf, power_buf,
                                                   binom_buf, upar_buf, vpar_buf, dpar_buf, sform_buf, width, stride,
                                                   out_buf, bad_buf, p0, pc))
                self._download(events, slots, flat_out, out_buf, p0, p1, stride, out_dtype)
            cl.enqueue_copy(self.queue, bad, bad_buf, is_blocking=True)
            self.queue.finish()
        except cl.Error as e:
            raise BackendError(f"OpenCL evaluation on {self.device.name} failed: {e}") from e
        self._finish(events, bad, -(-P // chunk))

    def _evaluate(self, ctrl, triangular, degrees, grid, params, derivatives, normals, outputs, normal_patches):
        cl = self._cl
        degu = int(degrees[0])
        degv = degu if triangular else int(degrees[1])
        npts = (degu + 1) * (degu + 2) // 2 if triangular else (degu + 1) * (degv + 1)
        P, dim = int(ctrl.shape[0]), int(ctrl.shape[-1])
        if ctrl.size != P * npts * dim:
            raise ValueError("control point array does not match the degrees")
        if grid > 0:
            samples = grid * (grid + 1) // 2 if triangular else grid * grid
        else:
            params = np.asarray(params)
            samples = int(params.shape[0])
        slots = [n for n in _OUTPUT_ORDER
                 if n == "points" or (n == "normals" and normals) or (n in ("du", "dv") and derivatives >= 1)
                 or (n in ("duu", "duv", "dvv") and derivatives >= 2)]
        out_dtype = _check_outputs(outputs, slots, P * samples * 3)
        pn_deg, pn_npts = (0, 0), 0
        if normal_patches is not None and normals:
            if triangular:
                from ..scene import triangle_degree

                d = triangle_degree(normal_patches.shape[1])
                pn_deg, pn_npts = (d, d), (d + 1) * (d + 2) // 2
            else:
                pn_deg = (normal_patches.shape[1] - 1, normal_patches.shape[2] - 1)
                pn_npts = (pn_deg[0] + 1) * (pn_deg[1] + 1)
            if normal_patches.size != P * pn_npts * 3:
                raise ValueError("normal patch array does not match its degrees")
        if P == 0 or samples == 0:
            return

        real = np.dtype(np.float64 if self.fp64 else np.float32)
        defines = dict(
            BZ_FP64=int(self.fp64), OUT_T="double" if out_dtype == np.float64 else "float", TRI=int(triangular),
            DEGU=degu, DEGV=degv, DIM=dim, DERIVS=derivatives, NORMALS=int(bool(normals)),
            PN_DEGU=pn_deg[0], PN_DEGV=pn_deg[1], LINE=_LINE)
        if self.strategy == "local":
            defines.update(self._local_shape(triangular, degu, degv, npts * dim * real.itemsize,
                                             max(derivatives, int(bool(normals)))))
        net_bytes = (npts * dim + pn_npts * 3) * real.itemsize
        # (the vector kernel copies the net as vectors of _LANES: where that would not fit the
        # stack, the row kernels, with one copy, serve)
        lanes = self.strategy == "vector" and not triangular and grid > 0 and not pn_npts and \
            self._private_bytes_fit(2 * net_bytes * _LANES)
        lanes_error = None
        if lanes:
            try:
                kernels = self._kernels(dict(defines, LANES=_LANES))
            except BackendError as e:  # a compiler without clang's vector builtins: the row kernels
                lanes, lanes_error = False, e
        if not lanes:
            kernels = self._kernels(defines)  # raises its own build error if this fails too
            if lanes_error is not None and not self._lanes_warned:
                self._lanes_warned = True
                warnings.warn(f"the OpenCL 'vector' strategy does not build on {self.device.name}; using 'row' "
                              f"({str(lanes_error).splitlines()[0]})", RuntimeWarning, stacklevel=4)

        # Batches of patches that fit the device: no buffer above max_chunk_bytes, all together
        # within half the device memory.
        per_patch_slot = samples * 3 * out_dtype.itemsize  # one output buffer per slot
        per_patch_in = (npts * dim + pn_npts * 3 + _FRAME) * real.itemsize
        limit = min(self.max_chunk_bytes, int(self.device.max_mem_alloc_size))
        chunk = min(P, limit // max(per_patch_slot, per_patch_in),
                    int(self.device.global_mem_size) // 2 // (len(slots) * per_patch_slot + per_patch_in))
        if chunk < 1:
            raise BackendError(f"one patch's {samples} samples need {per_patch_slot} bytes of device memory per output, "
                               f"more than the {limit} one buffer may take here: use a smaller grid or fewer parameter "
                               "points")

        C = np.ascontiguousarray(ctrl, dtype=real).reshape(P, -1)
        NC = np.ascontiguousarray(normal_patches, dtype=real).reshape(P, -1) if pn_npts else None
        par = np.ascontiguousarray(params, dtype=real) if grid == 0 else None
        flat_out = {n: outputs[n].reshape(P, -1) for n in slots if n in outputs}
        # A device that shares host memory (PoCL) writes into the caller's arrays: no download.
        # One batch only (a buffer over a part of an array would need an aligned start).
        in_place = (chunk >= P and all(n in flat_out and flat_out[n].flags.aligned for n in slots)
                    and self._shares_host_memory())  # element-aligned arrays only: the kernels' stores
        # tasks per patch (see evaluate.cl)
        if self.strategy == "local":
            name = "grid_local" if grid > 0 else "params_local"
            lt, ls = defines["LOCAL_T"], defines["LOCAL_S"]
        elif lanes:
            name, width = "grid_lanes", -(-grid // _LANES)
        elif grid > 0:
            name = "grid_global" if self.strategy == "global" else "grid_row"
            width = samples if self.strategy == "global" else grid
        else:
            name = "params_global" if self.strategy == "global" else "params_row"
            width = samples if self.strategy == "global" else -(-samples // _LINE)
        count = grid if grid > 0 else samples
        bad = np.array([_NO_BAD_PATCH], dtype=np.int32)
        try:
            kernel, frames = kernels[name], kernels["frames"]
            # (evaluate.cl: a net copied per work-item, as vectors of _LANES in grid_lanes, and
            # de Casteljau's rows; twice the net is the estimate)
            # ("local" keeps its net in local memory, not per work-item, and needs its own group)
            group = self._group_size(kernel, 0 if self.strategy == "local" else 2 * net_bytes * (_LANES if lanes else 1))
            fgroup = self._group_size(frames, 2 * net_bytes)
            if self.strategy == "local":
                if group < lt * ls:
                    raise BackendError(f"strategy 'local' needs work-groups of {lt * ls} items for degree "
                                       f"{degu}x{degv} on {self.device.name}, which allows {group}: use 'row'")
                group = lt * ls
            ctrl_buf = self._buffer("ctrl", chunk * npts * dim * real.itemsize)
            nctrl_buf = self._buffer("nctrl", chunk * pn_npts * 3 * real.itemsize) if pn_npts else None
            frame_buf = self._buffer("frames", chunk * _FRAME * real.itemsize)
            if in_place:
                flags = cl.mem_flags.WRITE_ONLY | cl.mem_flags.USE_HOST_PTR
                out_bufs = [cl.Buffer(self.context, flags, hostbuf=flat_out[n]) for n in slots]
            else:
                out_bufs = [self._buffer(f"out{q}", chunk * samples * 3 * out_dtype.itemsize) for q in range(len(slots))]
            out_args = out_bufs + [out_bufs[0]] * (7 - len(out_bufs))  # the kernels' out0..out6
            bad_buf = self._buffer("bad", 4)
            params_buf = self._buffer("params", par.nbytes) if grid == 0 else None
            events = {"upload": [cl.enqueue_copy(self.queue, bad_buf, bad, is_blocking=False)], "kernel": [], "download": []}
            if grid == 0:
                events["upload"].append(cl.enqueue_copy(self.queue, params_buf, par, is_blocking=False))
            for p0 in range(0, P, chunk):
                p1 = min(P, p0 + chunk)
                pc = p1 - p0
                events["upload"].append(cl.enqueue_copy(self.queue, ctrl_buf, C[p0:p1], is_blocking=False))
                if pn_npts:
                    events["upload"].append(cl.enqueue_copy(self.queue, nctrl_buf, NC[p0:p1], is_blocking=False))
                events["kernel"].append(frames(self.queue, (-(-pc // fgroup) * fgroup,), (fgroup,), ctrl_buf, pc,
                                               frame_buf))
                if self.strategy == "local":  # LOCAL_T items per sample, LOCAL_S samples per group
                    items = -(-samples * pc // ls) * group
                else:
                    items = -(-width * pc // group) * group
                events["kernel"].append(kernel(self.queue, (items,), (group,), ctrl_buf, nctrl_buf, frame_buf,
                                               params_buf, count, *out_args, bad_buf, p0, pc))
                for n, buf in zip(slots, out_bufs):
                    if in_place:  # mapping is what makes the kernel's writes visible to the host
                        mapped, ev = cl.enqueue_map_buffer(self.queue, buf, cl.map_flags.READ, 0, flat_out[n].shape,
                                                           out_dtype, is_blocking=False)
                        events["download"].append(ev)
                        mapped.base.release(self.queue)
                    elif n in flat_out:
                        events["download"].append(cl.enqueue_copy(self.queue, flat_out[n][p0:p1], buf,
                                                                  is_blocking=False))
            cl.enqueue_copy(self.queue, bad, bad_buf, is_blocking=True)
            self.queue.finish()
        except cl.Error as e:
            try:  # queued kernels may still write into the caller's arrays (in place): let them end
                self.queue.finish()
            except cl.Error:
                pass
            raise BackendError(f"OpenCL evaluation on {self.device.name} failed: {e}") from e
        self._finish(events, bad, -(-P // chunk), in_place)
        self.last_profile["kernel_name"] = name


def _needs_standard_form(ctrl, triangular) -> bool:
    """Whether the CPU core reparametrises some patch to standard form (evaluate.cpp:
    huge_weight_ratio; standard_form.hpp: kStandardFormRatio): rational, corner weights more
    than 1024x apart."""
    if ctrl.shape[-1] != 4 or ctrl.size == 0:
        return False
    c = np.asarray(ctrl)
    if triangular:
        n = c.shape[1]
        d = int(round((np.sqrt(8 * n + 1) - 3) / 2))
        w = np.abs(c[:, [0, d, n - 1], 3].astype(np.float64))
    else:
        w = np.abs(c[:, [0, 0, -1, -1], [0, -1, 0, -1], 3].astype(np.float64))
    lo, hi = w.min(axis=1), w.max(axis=1)
    return bool(np.any((lo > 0) & (hi > _STANDARD_FORM_RATIO * lo)))


def _check_outputs(outputs, slots, size):
    """The checks the C++ binding makes of the CPU backend's outputs; returns their dtype."""
    dtype = None
    for name, a in outputs.items():
        if name not in _OUTPUT_ORDER:
            raise ValueError(f"unknown output '{name}'")
        if name not in slots:
            raise ValueError(f"output '{name}' needs {'normals=True' if name == 'normals' else 'more derivatives'}")
        if not isinstance(a, np.ndarray) or not a.flags.c_contiguous or not a.flags.writeable:
            raise ValueError(f"output '{name}' must be a writeable C-contiguous array")
        if a.dtype not in (np.float32, np.float64) or (dtype is not None and a.dtype != dtype):
            raise ValueError("all outputs must have one dtype, float32 or float64")
        if a.size != size:
            raise ValueError(f"output '{name}' has {a.size} values, expected {size}")
        dtype = a.dtype
    return np.dtype(np.float64 if dtype is None else dtype)


_default = None
_default_lock = threading.Lock()


def default_opencl() -> OpenCL:
    """The shared OpenCL backend of ``backend="opencl"``, created on first use."""
    global _default
    with _default_lock:
        if _default is None:
            _default = OpenCL()
        return _default


__all__ = ["OpenCL", "opencl_devices", "default_opencl", "STRATEGIES", "METHODS", "INSTALL_HINT"]
