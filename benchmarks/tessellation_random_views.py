"""The adaptive tessellation's measured screen error over random views (a measurement, not a
test: tests/test_adaptive_tessellation.py checks fixed views).

For each scene, random azimuths, elevations and distances about Camera.frame, at 640x480 and
tolerances 0.25 and 1 px: the largest measured error (bezcore.bench.tess_error.screen_error,
25 samples per patch side and every triangle's edge midpoints and centroid) as a fraction of
the tolerance. Prints the worst views and how many went over.

    PYTHONPATH=python python benchmarks/tessellation_random_views.py [--scenes teapot,cubeg2,tor,tri1]
        [--views 16] [--seed 1]
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
W, H = 640, 480


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scenes", default="teapot,cubeg2,tor,tri1")
    ap.add_argument("--views", type=int, default=16, help="views per scene (each at two tolerances)")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    rows = []
    for name in args.scenes.split(","):
        scene = bezcore.load(DATA / f"{name}.bv")
        bounds = view_bounds(scene)
        for _ in range(args.views):
            az, el = rng.uniform(-180, 180), rng.uniform(-60, 60)
            base = bezcore.Camera.frame(bounds, azimuth=az, elevation=el, aspect=W / H)
            scale = float(rng.choice([0.4, 0.7, 1.5, 4.0]))
            cam = bezcore.Camera(base.target + scale * (base.eye - base.target), base.target, fov=base.fov)
            for tol in (0.25, 1.0):
                mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol, split=1)
                err = screen_error(scene, mesh, cam, W, H, samples=25)
                rows.append((max(err.values(), default=0.0) / tol, name, round(az), round(el), scale, tol,
                             len(mesh.triangles)))
    rows.sort(reverse=True)
    for r in rows[:6]:
        print(f"{r[0]:.3f} of the tolerance: {r[1]} azimuth {r[2]} elevation {r[3]} distance x{r[4]} "
              f"tolerance {r[5]} px, {r[6]} triangles")
    for name in args.scenes.split(","):
        print(f"{name}: worst {max(r[0] for r in rows if r[1] == name):.3f}")
    print(f"{len(rows)} views, {sum(r[0] > 1 for r in rows)} over the tolerance")


if __name__ == "__main__":
    main()
