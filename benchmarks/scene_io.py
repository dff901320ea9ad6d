"""Reading and writing a large .bv scene, measured side by side in one run (not a test).

The scene: K x K Utah teapots side by side (benchmarks/tessellation_uniform.py's field; default
K = 30: 28,800 bicubic patches, 460,800 control points, about 14 MB of text). Rows:
  bezcore    bezcore.load(path) and scene.save(path) (every number written as the shortest text
             that reads back to the same float64, so a save loads back bit for bit);
  NumPy      np.savetxt / np.loadtxt of the same control points as an (N, 3) table, "%.17g" (also
             bit for bit; no headers, groups or patch structure): the yardstick a NumPy user has
             for numbers as text.
Best of --repeat, alternating. The ratios are NumPy's time over bezcore's.

    PYTHONPATH=python python benchmarks/scene_io.py [--teapots 30] [--repeat 3]
        [--json benchmarks/results/scene_io.json]
"""
from __future__ import annotations

import argparse
import json
import platform
import tempfile
from pathlib import Path

import numpy as np

import bezcore

from tessellation import best_ms
from tessellation_uniform import teapot_field


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--teapots", type=int, default=30, help="teapots per side")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--json", default="benchmarks/results/scene_io.json")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        src, out, table = Path(tmp) / "field.bv", Path(tmp) / "saved.bv", Path(tmp) / "table.txt"
        src.write_text(teapot_field(args.teapots))
        scene = bezcore.load(src)
        points = scene.buckets[0].control_points(np.float64).reshape(-1, 3)
        scene.save(out)
        again = bezcore.load(out)
        assert np.array_equal(again.buckets[0].control_points(np.float64), scene.buckets[0].control_points(np.float64))
        np.savetxt(table, points, fmt="%.17g")
        assert np.array_equal(np.loadtxt(table), points)
        load, save, np_load, np_save = best_ms([lambda: bezcore.load(src), lambda: scene.save(out),
                                                lambda: np.loadtxt(table), lambda: np.savetxt(table, points, fmt="%.17g")],
                                               args.repeat)
        sizes = {"bv_bytes": src.stat().st_size, "saved_bytes": out.stat().st_size, "table_bytes": table.stat().st_size}
    print(f"{len(points) // 16} patches, {len(points)} control points; .bv {sizes['bv_bytes'] / 1e6:.1f} MB "
          f"(saved {sizes['saved_bytes'] / 1e6:.1f} MB), NumPy table {sizes['table_bytes'] / 1e6:.1f} MB")
    print(f"  bezcore load {load:8.1f} ms   NumPy loadtxt {np_load:8.1f} ms   NumPy / bezcore {np_load / load:.2f}x")
    print(f"  bezcore save {save:8.1f} ms   NumPy savetxt {np_save:8.1f} ms   NumPy / bezcore {np_save / save:.2f}x")
    res = {"machine": platform.processor() or platform.machine(), "patches": len(points) // 16, **sizes,
           "load_ms": load, "save_ms": save, "numpy_loadtxt_ms": np_load, "numpy_savetxt_ms": np_save,
           "repeat": args.repeat}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
