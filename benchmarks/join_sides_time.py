"""What the joined sides' matching costs, measured side by side in one run (not a test).

`bezcore.adaptive.join_sides` runs once per `tessellate` call, in both modes. Its second step
(the sides left without a partner, matched with end points that may differ; docs/TESSELLATION.md,
"Joined sides") is skipped at join_tolerance=0, which joins exact raisings only. Rows, best of
--repeat, the two settings alternating:
  default    join_sides(scene) (join_tolerance 1e-4: both steps)
  exact      join_sides(scene, 0) (the first step alone, with a gap of 0)
over the sample scenes, K x K teapots side by side (default K = 30: 28,800 patches, whose open
sides all go to the second step), and N separate small bicubics (default 50,000: every side alone,
the second step's worst case). Also the tessellate call that pays for it, for scale.

    PYTHONPATH=python python benchmarks/join_sides_time.py [--teapots 30] [--separate 50000] [--repeat 5]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import bezcore
from bezcore.adaptive import join_sides
from eval_throughput import best_of

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def best(fn, repeat):
    """The best of `repeat` runs of fn, in ms (eval_throughput's timer)."""
    return best_of(fn, repeat) * 1e3


def scenes(teapots, separate):
    for name in ("teapot", "cubeg2", "tor", "tri1"):
        yield name, bezcore.load(DATA / f"{name}.bv")
    pot = bezcore.load(DATA / "teapot.bv").buckets[0].points
    grid = [pot + [6.0 * i, 6.0 * j, 0] for i in range(teapots) for j in range(teapots)]
    yield f"{teapots}x{teapots} teapots", bezcore.Scene.from_patches(np.concatenate(grid))
    rng = np.random.default_rng(0)
    nets = rng.uniform(-1, 1, (separate, 4, 4, 3)) * 0.01 + rng.uniform(-10, 10, (separate, 1, 1, 3))
    yield f"{separate} separate bicubics", bezcore.Scene.from_patches(nets)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--teapots", type=int, default=30)
    ap.add_argument("--separate", type=int, default=50000)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    print(f"{'scene':>26} {'patches':>8} {'default ms':>11} {'exact ms':>9} {'ratio':>6} {'moved':>6} {'level 4 ms':>11}")
    for name, scene in scenes(args.teapots, args.separate):
        times = {"default": [], "exact": []}
        for _ in range(args.repeat):  # alternating
            times["default"].append(best(lambda: join_sides(scene), 1))
            times["exact"].append(best(lambda: join_sides(scene, 0), 1))
        d, e = min(times["default"]), min(times["exact"])
        moved = len(join_sides(scene)["corner_moves"])
        uniform = best(lambda: bezcore.tessellate(scene, level=4), 1)
        print(f"{name:>26} {len(scene):>8} {d:>11.2f} {e:>9.2f} {d / e:>6.2f} {moved:>6} {uniform:>11.1f}")


if __name__ == "__main__":
    main()
