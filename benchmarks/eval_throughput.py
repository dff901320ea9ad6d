"""Evaluation throughput, measured side by side in one run (not a test).

W1: 10,000 random bicubic patches on a 32x32 grid with unit normals, float32.
W2: the Utah teapot (32 bicubic patches) on a 64x64 grid with unit normals, float32.

Rows: bezcore CPU at 1 and 2 threads, writing into reused buffers (out=) and into fresh
arrays; a straightforward NumPy evaluator (Bernstein basis matrices and matmul, float32) into
reused and fresh arrays; and the machine's store rates measured in the same run (the physical
limit: 24 bytes written per point), into a reused buffer and into freshly allocated memory.

OpenCL rows (where a device is present; --no-opencl skips them), one per strategy of
bezcore.backends.opencl.STRATEGIES: kernel-only (the kernels' profiling events: the frames
kernel and the evaluation kernel, no transfers) and end-to-end (wall clock of
bezcore.evaluate(..., backend=OpenCL(strategy=...), out=...): upload, kernels, and the download
into the reused host arrays, or on a device that shares host memory (PoCL) the map that makes
the kernel's writes into them visible; also with fresh outputs), best of the repeats, after one
warm-up call that builds the program. On W1 also the kernel-only rate of points alone (no
normals), the seed blog's workload.

    python benchmarks/eval_throughput.py [--json benchmarks/results/eval_throughput.json] [--repeat 5]
        [--no-opencl]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import bezcore
from bezcore import _core

BYTES_PER_POINT = 24  # 3 floats of position + 3 floats of normal


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def bernstein_matrix(n, N, deriv):
    t = np.linspace(0.0, 1.0, N)
    from math import comb

    B = np.stack([comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)], 1)
    if deriv == 0:
        return B.astype(np.float32)
    Bl = np.stack([comb(n - 1, i) * t**i * (1 - t) ** (n - 1 - i) for i in range(n)], 1)
    D = np.zeros_like(B)
    D[:, 1:] += n * Bl
    D[:, :-1] -= n * Bl
    return D.astype(np.float32)


class NumpyEvaluator:
    """The evaluator a NumPy user would write: separable Bernstein contraction with matmul."""

    def __init__(self, P, N):
        self.P = P
        self.N = N
        n = P.shape[1] - 1
        self.B, self.D = bernstein_matrix(n, N, 0), bernstein_matrix(n, N, 1)
        count = P.shape[0]
        self.R = np.empty((count, n + 1, N, 3), np.float32)
        self.Rd = np.empty_like(self.R)

    def run(self, out=None):
        P, N, B, D = self.P, self.N, self.B, self.D
        count, m1 = P.shape[0], P.shape[1]
        if out is None:
            out = {k: np.empty((count, N, N, 3), np.float32) for k in ("points", "normals", "du", "dv")}
        np.matmul(B, P, out=self.R)  # R[p,a,j,c] = sum_b B[j,b] P[p,a,b,c]
        np.matmul(D, P, out=self.Rd)
        R2 = self.R.reshape(count, m1, N * 3)
        Rd2 = self.Rd.reshape(count, m1, N * 3)
        np.matmul(B, R2, out=out["points"].reshape(count, N, N * 3))
        np.matmul(D, R2, out=out["du"].reshape(count, N, N * 3))
        np.matmul(B, Rd2, out=out["dv"].reshape(count, N, N * 3))
        n = out["normals"]
        su, sv = out["du"], out["dv"]
        np.multiply(su[..., 1], sv[..., 2], out=n[..., 0])
        n[..., 0] -= su[..., 2] * sv[..., 1]
        np.multiply(su[..., 2], sv[..., 0], out=n[..., 1])
        n[..., 1] -= su[..., 0] * sv[..., 2]
        np.multiply(su[..., 0], sv[..., 1], out=n[..., 2])
        n[..., 2] -= su[..., 1] * sv[..., 0]
        with np.errstate(invalid="ignore", divide="ignore"):  # the teapot's collapsed edges give 0/0
            n /= np.linalg.norm(n, axis=-1, keepdims=True)
        return out


def store_rates(points, repeat):
    """GB/s and points/s of plain parallel stores of 24 bytes per point."""
    floats = points * BYTES_PER_POINT // 4
    reused = np.empty(floats, np.float32)
    rows = {}
    for threads in (1, 2):
        t = best_of(lambda: _core.parallel_fill(reused, 1.0, threads), repeat)
        rows[f"stores reused, {threads} thr"] = points / t

        def fresh():
            buf = np.empty(floats, np.float32)
            _core.parallel_fill(buf, 1.0, threads)
            del buf

        t = best_of(fresh, repeat)
        rows[f"stores fresh, {threads} thr"] = points / t
    return rows


def opencl_backends():
    """One OpenCL backend per strategy, or {} without a device."""
    from bezcore.backends import opencl as ocl

    if not ocl.opencl_devices():
        return {}
    return {s: ocl.OpenCL(strategy=s) for s in ocl.STRATEGIES}


def _auto_strategy():
    from bezcore.backends import opencl as ocl

    return ocl.OpenCL().strategy  # what strategy="auto" picks on the default device


def measure_opencl(P, N, repeat, backends, points_only):
    """Kernel-only and end-to-end points/s of each strategy (see the module's docstring)."""
    points = P.shape[0] * N * N
    rows = {}
    ref = bezcore.evaluate(P, grid=N, normals=True)
    for strategy, be in backends.items():
        out = bezcore.evaluate(P, grid=N, normals=True, backend=be)  # builds the program
        rows[f"_max_abs_diff_opencl_{strategy}_vs_cpu"] = float(max(
            np.abs(ref.points - out.points).max(), np.abs(ref.normals - out.normals).max()))
        kernel, wall = [], []
        for _ in range(repeat):
            t = time.perf_counter()
            bezcore.evaluate(P, grid=N, normals=True, backend=be, out=out)
            wall.append(time.perf_counter() - t)
            kernel.append(be.last_profile["kernel"])
        rows[f"opencl {strategy}, kernel-only"] = points / min(kernel)
        rows[f"opencl {strategy}, end-to-end"] = points / min(wall)
        rows[f"opencl {strategy}, end-to-end, fresh outputs"] = points / best_of(
            lambda: bezcore.evaluate(P, grid=N, normals=True, backend=be), repeat)
        if points_only:
            pts = bezcore.evaluate(P, grid=N, backend=be)
            kernel = []
            for _ in range(repeat):
                bezcore.evaluate(P, grid=N, backend=be, out=pts)
                kernel.append(be.last_profile["kernel"])
            rows[f"opencl {strategy}, points only, kernel-only"] = points / min(kernel)
    return rows


def measure(name, P, N, repeat, with_numpy=True, backends=None, points_only=False):
    points = P.shape[0] * N * N
    rows = {}
    out = bezcore.evaluate(P, grid=N, normals=True)
    for threads in (1, 2):
        rows[f"bezcore out=, {threads} thr"] = points / best_of(
            lambda: bezcore.evaluate(P, grid=N, normals=True, out=out, threads=threads), repeat)
        rows[f"bezcore fresh, {threads} thr"] = points / best_of(
            lambda: bezcore.evaluate(P, grid=N, normals=True, threads=threads), repeat)
    if with_numpy:
        ne = NumpyEvaluator(P, N)
        reused = ne.run()
        rows["numpy reused"] = points / best_of(lambda: ne.run(reused), max(2, repeat // 2))
        rows["numpy fresh"] = points / best_of(lambda: ne.run(), max(2, repeat // 2))
        # the two evaluators agree (NumPy in float32, bezcore in float64 rounded once)
        got = bezcore.evaluate(P, grid=N, normals=True)
        rows["_max_abs_diff_vs_numpy"] = float(np.abs(got.points - reused["points"]).max())
    rows.update(store_rates(points, repeat))
    if backends:
        rows.update(measure_opencl(P, N, max(3, repeat // 2) if points > 10**6 else repeat, backends, points_only))
    return {"workload": name, "points": points, "rates": rows}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json", default="benchmarks/results/eval_throughput.json")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--no-opencl", action="store_true", help="skip the OpenCL rows")
    args = ap.parse_args()
    backends = {} if args.no_opencl else opencl_backends()

    rng = np.random.default_rng(1)
    w1 = rng.standard_normal((10000, 4, 4, 3)).astype(np.float32)
    teapot = bezcore.load(bezcore.examples.path("teapot")).buckets[0].points32
    machine = {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(), "bezcore": bezcore.info(),
               "load_average": os.getloadavg()}
    if backends:
        dev = next(iter(backends.values())).device
        machine["opencl_device"] = f"{dev.name} ({dev.platform.name} {dev.platform.version})"
        machine["POCL_MAX_PTHREAD_COUNT"] = os.environ.get("POCL_MAX_PTHREAD_COUNT")
    results = {
        "machine": machine,
        "workloads": [measure("W1: 10,000 random bicubic, 32x32, normals, float32", w1, 32, args.repeat,
                              backends=backends, points_only=True),
                      measure("W2: teapot, 64x64, normals, float32", teapot, 64, args.repeat * 20, backends=backends)],
    }
    for w in results["workloads"]:
        r = w["rates"]
        print(f"\n{w['workload']}  ({w['points']:,} points)")
        for k, v in r.items():
            if not k.startswith("_"):
                print(f"  {k:28s} {v / 1e6:10.1f} M points/s   ({v * BYTES_PER_POINT / 1e9:5.2f} GB/s)")
        print(f"  ratio bezcore(out=, 2 thr) / numpy(reused): {r['bezcore out=, 2 thr'] / r['numpy reused']:.1f}x")
        print(f"  bezcore(out=, 2 thr) / stores reused (2 thr): {r['bezcore out=, 2 thr'] / r['stores reused, 2 thr']:.0%}")
        print(f"  bezcore(fresh, 2 thr) / stores fresh (2 thr): {r['bezcore fresh, 2 thr'] / r['stores fresh, 2 thr']:.0%}")
        print(f"  max |bezcore - numpy| = {r['_max_abs_diff_vs_numpy']:.2e}")
        if "opencl global, kernel-only" in r and "opencl local, kernel-only" in r:
            print(f"  opencl kernel-only global / local: "
                  f"{r['opencl global, kernel-only'] / r['opencl local, kernel-only']:.2f}x"
                  + (f" (points only: {r['opencl global, points only, kernel-only'] / r['opencl local, points only, kernel-only']:.2f}x)"
                     if "opencl local, points only, kernel-only" in r else ""))
        auto = _auto_strategy()
        if f"opencl {auto}, end-to-end" in r:
            print(f"  opencl end-to-end (auto = {auto}) / bezcore(out=, 2 thr): "
                  f"{r[f'opencl {auto}, end-to-end'] / r['bezcore out=, 2 thr']:.2f}; fresh outputs: "
                  f"{r[f'opencl {auto}, end-to-end, fresh outputs'] / r['bezcore fresh, 2 thr']:.2f}")
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(results, indent=2))
    print(f"\nwrote {args.json}")


if __name__ == "__main__":
    main()
