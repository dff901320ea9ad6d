"""Evaluation at scattered parameters, measured side by side in one run (not a test).

`bezcore.evaluate(ctrl, uv=...)` against the evaluator a NumPy user would write for scattered
points: per point the tensor products of the Bernstein vectors (K, (m+1)(n+1)), then one
matrix product per output with the control points (float64, BLAS), plus cross products and
norms for the normals and a division for rational nets. Every patch takes the same K points.

  S1  256 random bicubic patches at 1,089 random (u, v): points; points and unit normals
  S2  one bicubic patch at 262,144 random (u, v): points and unit normals
  S3  256 random biquintic patches at 1,089 random (u, v): points
  S4  the torus (8 rational patches of degree (2, 3)) at 16,384 random (u, v): points
  S5  256 random cubic triangles at 1,089 random barycentric points: points; points and normals
      (`evaluate_triangles(ctrl, bary=...)`; NumPy: the triangle's Bernstein basis per point)
  S6  256 random triangles of degree 6 (past the kernels' fixed degrees) at the same points:
      points

bezcore writes float32 (float64 arithmetic rounded once); rows at 1 thread and at the default
thread count; best of --repeat. The ratio is bezcore's 1-thread rate over NumPy's (NumPy's
BLAS may use every core).

    PYTHONPATH=python python benchmarks/eval_points.py [--repeat 7] [--json benchmarks/results/eval_points.json]
"""
from __future__ import annotations

import argparse
import json
import os
import platform
from math import comb, factorial
from pathlib import Path

import numpy as np

import bezcore
from bezcore.bench.accuracy import best_of


def bernstein(n, t, derivative=False):
    """(K, n+1) Bernstein values of degree n at t, or their derivatives."""
    if not derivative:
        return np.stack([comb(n, i) * t**i * (1 - t) ** (n - i) for i in range(n + 1)], 1)
    low = bernstein(n - 1, t)
    d = np.zeros((len(t), n + 1))
    d[:, 1:] += n * low
    d[:, :-1] -= n * low
    return d


class NumpyPoints:
    """Scattered-point evaluation with tensor-product basis rows and matmul (float64)."""

    def __init__(self, ctrl, uv, normals):
        self.P = ctrl.reshape(ctrl.shape[0], -1, ctrl.shape[-1])  # (P, (m+1)(n+1), dim)
        m, n = ctrl.shape[1] - 1, ctrl.shape[2] - 1
        u, v = uv[:, 0], uv[:, 1]
        Bu, Bv = bernstein(m, u), bernstein(n, v)
        self.normals = normals
        self.W = (Bu[:, :, None] * Bv[:, None, :]).reshape(len(uv), -1)
        if normals:
            self.Wu = (bernstein(m, u, True)[:, :, None] * Bv[:, None, :]).reshape(len(uv), -1)
            self.Wv = (Bu[:, :, None] * bernstein(n, v, True)[:, None, :]).reshape(len(uv), -1)

    def run(self):
        H = np.matmul(self.W, self.P)  # (P, K, dim)
        rational = self.P.shape[-1] == 4
        points = H[..., :3] / H[..., 3:] if rational else H
        if not self.normals:
            return points, None
        su, sv = np.matmul(self.Wu, self.P), np.matmul(self.Wv, self.P)
        if rational:  # quotient rule: (H' w - H w') / w^2, the w^2 cancels in the unit normal
            su = su[..., :3] * H[..., 3:] - H[..., :3] * su[..., 3:]
            sv = sv[..., :3] * H[..., 3:] - H[..., :3] * sv[..., 3:]
        n = np.cross(su, sv)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        return points, n


PEER = "NumPy (basis rows + matmul, float64)"


def triangle_basis(d, bary):
    """(K, (d+1)(d+2)/2) Bernstein values of degree d in BezierView order (rows k of w, columns j
    of v; i = d - j - k goes with u)."""
    u, v, w = bary.T
    cols = [factorial(d) // (factorial(d - j - k) * factorial(j) * factorial(k)) * u ** (d - j - k) * v**j * w**k
            for k in range(d + 1) for j in range(d + 1 - k)]
    return np.stack(cols, 1)


class NumpyTriangles:
    """Triangles at barycentric points: basis rows and matmul; S_v, S_w from the degree d - 1
    basis and the control-point differences (float64)."""

    def __init__(self, ctrl, bary, normals):
        self.P, self.normals = ctrl, normals
        n = ctrl.shape[1]
        d = int(round((np.sqrt(8 * n + 1) - 3) / 2))
        self.B = triangle_basis(d, bary)
        if normals:
            low = triangle_basis(d - 1, bary)
            index = {(j, k): k * (d + 1) - k * (k - 1) // 2 + j for k in range(d + 1) for j in range(d + 1 - k)}
            Dv, Dw = np.zeros((len(bary), n)), np.zeros((len(bary), n))
            for k in range(d):
                for j in range(d - k):
                    col = low[:, k * d - k * (k - 1) // 2 + j] * d
                    Dv[:, index[(j + 1, k)]] += col
                    Dv[:, index[(j, k)]] -= col
                    Dw[:, index[(j, k + 1)]] += col
                    Dw[:, index[(j, k)]] -= col
            self.Dv, self.Dw = Dv, Dw

    def run(self):
        points = np.matmul(self.B, self.P)
        if not self.normals:
            return points, None
        n = np.cross(np.matmul(self.Dv, self.P), np.matmul(self.Dw, self.P))
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        return points, n


def case(name, ctrl, uv, normals, repeat, triangular=False):
    K = len(uv)
    points = ctrl.shape[0] * K
    rows = {}
    def ours(**kw):
        if triangular:
            return bezcore.evaluate_triangles(ctrl, bary=uv, normals=normals, **kw)
        return bezcore.evaluate(ctrl, uv=uv, normals=normals, **kw)

    for label, threads in (("1 thread", 1), ("default threads", None)):
        rows[f"bezcore, {label}"] = points / best_of(lambda: ours(dtype=np.float32, threads=threads), repeat)
    peer = (NumpyTriangles if triangular else NumpyPoints)(ctrl, uv, normals)
    rows[PEER] = points / best_of(peer.run, repeat)
    ours = ours(dtype=np.float64)
    p, n = peer.run()
    diff = float(np.abs(ours.points - p).max())
    if normals:
        diff = max(diff, float(np.abs(ours.normals - n).max()))
    row = {"case": name, "points": points, "normals": normals, "rates_per_s": rows,
           "ratio_bezcore_1_thread_vs_numpy": rows["bezcore, 1 thread"] / rows[PEER],
           "max_abs_diff_vs_numpy": diff}
    print(f"{name:34s} " + "  ".join(f"{k}: {v / 1e6:7.1f} M/s" for k, v in rows.items()) +
          f"  ratio {row['ratio_bezcore_1_thread_vs_numpy']:.2f}x  max diff {diff:.1e}", flush=True)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--json", default="benchmarks/results/eval_points.json")
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    bicubic = rng.standard_normal((256, 4, 4, 3))
    uv = rng.random((1089, 2))
    torus = bezcore.load(bezcore.examples.path("tor")).buckets[0]
    torus_ctrl = np.ascontiguousarray(torus.points)
    rows = [
        case("S1 256 bicubic x 1,089: points", bicubic, uv, False, args.repeat),
        case("S1 256 bicubic x 1,089: + normals", bicubic, uv, True, args.repeat),
        case("S2 1 bicubic x 262,144: + normals", bicubic[:1], rng.random((262144, 2)), True, args.repeat),
        case("S3 256 biquintic x 1,089: points", rng.standard_normal((256, 6, 6, 3)), uv, False, args.repeat),
        case("S4 torus (rational) x 16,384: points", torus_ctrl, rng.random((16384, 2)), False, args.repeat),
    ]
    bary = rng.random((1089, 3))
    bary /= bary.sum(axis=1, keepdims=True)
    cubic_triangles = rng.standard_normal((256, 10, 3))
    rows += [case("S5 256 cubic triangles x 1,089: points", cubic_triangles, bary, False, args.repeat, True),
             case("S5 the same: + normals", cubic_triangles, bary, True, args.repeat, True),
             case("S6 256 sextic triangles x 1,089: points", rng.standard_normal((256, 28, 3)), bary, False,
                  args.repeat, True)]
    out = {"machine": {"cpu": platform.processor() or platform.machine(), "cores": os.cpu_count(),
                       "load_average": os.getloadavg(), "bezcore": bezcore.info()},
           "numpy": np.__version__, "repeat": args.repeat, "cases": rows}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=1, default=str))


if __name__ == "__main__":
    main()
