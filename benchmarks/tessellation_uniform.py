"""Uniform tessellation of a large scene, measured side by side in one run (not a test).

A scene of K x K Utah teapots side by side (32 bicubic patches each; default K = 30: 28,800
patches), every patch side cut into `--level` segments (default 8: 81 vertices and 128
triangles a patch). Rows:
  bezcore    bezcore.tessellate(scene, level=L): vertices, unit normals, (u, v), triangles and
             patch ids, one Mesh; at 1 and 2 threads;
  NumPy      the mesh a NumPy user would build: the separable Bernstein contraction with matmul
             for points and derivatives (benchmarks/eval_throughput.py's evaluator, float32), cross
             products and norms for the normals, then the triangle indices (one patch's grid
             triangles plus each patch's vertex offset) and patch ids;
  evaluate   bezcore.evaluate(ctrl, grid=L+1, normals=True) alone, into reused buffers: the floor
             under the first row.
Best of --repeat, alternating. The ratio is NumPy's time over bezcore's at the default thread
count.

    PYTHONPATH=python python benchmarks/tessellation_uniform.py [--teapots 30] [--level 8] [--repeat 5]
        [--json benchmarks/results/tessellation_uniform.json]
"""
from __future__ import annotations

import argparse
import json
import platform
import tempfile
from pathlib import Path

import numpy as np

import bezcore
from bezcore.mesh import grid_triangles

from eval_throughput import NumpyEvaluator
from tessellation import best_ms

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def teapot_field(k):
    """k x k teapots 220 units apart, as .bv text (the teapot's own lines, x and y shifted)."""
    lines = (DATA / "teapot.bv").read_text().splitlines()
    out = []
    for i in range(k):
        for j in range(k):
            for line in lines:
                tokens = line.split()
                if len(tokens) < 3:  # a patch header ("4 3") or a blank line
                    out.append(line)
                    continue
                v = [float(t) for t in tokens]
                for c in range(0, len(v), 3):
                    v[c] += 220.0 * i
                    v[c + 1] += 220.0 * j
                out.append(" ".join(f"{x:.2f}" for x in v))
    return "\n".join(out) + "\n"


def numpy_mesh(ev, P, N):
    out = ev.run()
    local = grid_triangles(N)
    offsets = (N * N * np.arange(P, dtype=np.int64)).astype(np.int32)
    triangles = (local[None] + offsets[:, None, None]).reshape(-1, 3)
    patch_ids = np.repeat(np.arange(P, dtype=np.int32), len(local))
    return out["points"].reshape(-1, 3), out["normals"].reshape(-1, 3), triangles, patch_ids


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--teapots", type=int, default=30, help="teapots per side")
    ap.add_argument("--level", type=int, default=8)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--json", default="benchmarks/results/tessellation_uniform.json")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "teapots.bv"
        path.write_text(teapot_field(args.teapots))
        scene = bezcore.load(path)
    ctrl = scene.buckets[0].control_points(np.float32)
    P, N = len(ctrl), args.level + 1
    ev = NumpyEvaluator(ctrl, N)
    buffers = bezcore.evaluate(ctrl, grid=N, normals=True)
    mesh = bezcore.tessellate(scene, level=args.level)
    ref = numpy_mesh(ev, P, N)
    # the same mesh: same triangles and ids, points within float32 rounding of NumPy's
    assert np.array_equal(mesh.triangles, ref[2]) and np.array_equal(mesh.patch_ids, ref[3])
    diff = float(np.max(np.abs(mesh.vertices - ref[0])))
    t1, t2, tn, te = (ms / 1e3 for ms in best_ms([lambda: bezcore.tessellate(scene, level=args.level, threads=1),
                           lambda: bezcore.tessellate(scene, level=args.level),
                           lambda: numpy_mesh(ev, P, N),
                           lambda: bezcore.evaluate(ctrl, grid=N, normals=True, out=buffers)], args.repeat))
    rows = {"bezcore_tessellate_1_thread_s": t1, "bezcore_tessellate_s": t2, "numpy_mesh_s": tn,
            "bezcore_evaluate_s": te}
    print(f"{P} patches, level {args.level} ({len(mesh.triangles)} triangles, {len(mesh.vertices)} vertices; "
          f"max |bezcore - NumPy| {diff:.1e})")
    print(f"  bezcore tessellate, 1 thread      {t1 * 1e3:8.1f} ms")
    print(f"  bezcore tessellate, {bezcore.info()['threads']} threads     {t2 * 1e3:8.1f} ms")
    print(f"  NumPy mesh (matmul + indices)     {tn * 1e3:8.1f} ms")
    print(f"  bezcore evaluate alone (out=)     {te * 1e3:8.1f} ms")
    print(f"  NumPy / bezcore: {tn / t2:.2f}x")
    out = {"machine": platform.processor() or platform.machine(), "threads": bezcore.info()["threads"],
           "patches": P, "level": args.level, "triangles": int(len(mesh.triangles)), "max_diff": diff,
           "repeat": args.repeat, **rows, "ratio_numpy_over_bezcore": tn / t2}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
