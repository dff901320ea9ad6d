"""The adaptive tessellation's measured screen error on random patches from random views (a
measurement, not a test: tests/test_adaptive_tessellation.py keeps a few such cases).

Random wavy patches of degree 2 to 5 (bezcore.bench.random_patches: tensor, rational tensor,
triangular; and on request "ruled" and "ruled_triangle", patches with one straight side), one
per case, each from a random view at 640x480 with a tolerance of 0.25, 0.5 or 1 px, measured
with 49 samples per side and every triangle's edge midpoints and centroid
(bezcore.bench.tess_error.screen_error). Prints the worst cases per kind as a fraction of the
tolerance, apart from patches capped at max_level (not certified: `mesh.stats["capped"]`), how
many went over, and how many have a strip its bound does not certify
(`mesh.stats["strips_uncertified"]`).

    PYTHONPATH=python python benchmarks/tessellation_random_patches.py [--cases 80] [--seed 5]
        [--kinds triangle,tensor,rational,ruled,ruled_triangle]
"""
from __future__ import annotations

import argparse

import numpy as np

import bezcore
from bezcore.bench.random_patches import random_patch, random_view
from bezcore.bench.tess_error import screen_error

W, H = 640, 480


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=80, help="cases per kind")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--kinds", default="triangle,tensor,rational")
    args = ap.parse_args()
    for kind in args.kinds.split(","):
        rng = np.random.default_rng(args.seed)
        rows, capped, uncertified = [], [], 0
        for case in range(args.cases):
            net = random_patch(rng, kind)
            scene = bezcore.Scene.from_patches(net[None])
            cam = random_view(rng, scene, W / H)
            tol = float(rng.choice([0.25, 0.5, 1.0]))
            mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol, split=1)
            if mesh.stats["triangles"] == 0:
                continue
            frac = max(screen_error(scene, mesh, cam, W, H, samples=49).values()) / tol
            row = (frac, case, net.shape, tol, mesh.stats["triangles"])
            (capped if mesh.stats["capped"] else rows).append(row)
            uncertified += mesh.stats["strips_uncertified"] > 0
        rows.sort(reverse=True)
        print(f"{kind}: {len(rows)} certified cases, worst {rows[0][0]:.3f} of the tolerance, "
              f"{sum(r[0] > 1 for r in rows)} over; {uncertified} with a strip its bound does not certify"
              if rows else f"{kind}: no certified case")
        for r in rows[:3]:
            print(f"  {r[0]:.3f}: case {r[1]}, net {r[2]}, tolerance {r[3]} px, {r[4]} triangles")
        if capped:
            print(f"  capped at max_level (not certified): {len(capped)}, measured "
                  + ", ".join(f"{r[0]:.2f}" for r in sorted(capped, reverse=True)))


if __name__ == "__main__":
    main()
