"""Economy of the adaptive tessellation, measured in one run (not a test).

For the teapot from near, mid and far, and cubeg2 and the torus at mid distance (1024x768,
tolerance 0.5 px), the triangle count of:
  adaptive   bezcore.tessellate(scene, camera, ...) (per-edge and interior levels from bounds);
  (a)        one uniform level for the whole scene: the smallest level whose measured screen
             error (bezcore.bench.tess_error, dense samples against the mesh at the same
             parameters) is within the tolerance;
  (b)        the best uniform level per patch: for each patch the smallest level that is within
             the tolerance on that patch, measured the same way.
The baselines are measured, not bounded, so they are the least any uniform scheme could do;
adaptive uses a-priori bounds and is still measured with the same tool (its error column).
Also the time of a whole frame (tessellation included, shadows and SSAO on) with adaptive and
with (a).

    python benchmarks/tessellation.py [--json benchmarks/results/tessellation.json] [--samples 33]
"""
from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
W, H, TOL = 1024, 768, 0.5


def max_error(scene, mesh, cam, samples, patches=None):
    e = screen_error(scene, mesh, cam, W, H, samples=samples, patches=patches)
    return max(e.values()) if e else 0.0


def least_level(fits, hi=256):
    """Smallest level in 1..hi with fits(level) (errors fall as the level rises): doubling from
    8, then bisection."""
    lo, top = 1, 8
    while top < hi and not fits(top):
        lo, top = top + 1, top * 2
    hi = min(top, hi)
    if not fits(hi):
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        if fits(mid):
            hi = mid
        else:
            lo = mid + 1
    return lo


def triangles_per_patch(scene, level):
    return {int(o): (level * level if b.triangular else 2 * level * level)
            for b in scene.buckets for o in np.asarray(b.patch_index)}


def frame_ms(scene, cam, level=None, repeat=3):
    """Best-of-`repeat` time of a whole frame, its tessellation included (adaptive, or
    uniform at `level`)."""
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        bezcore.render(scene, W, H, camera=cam, level=level)
        best = min(best, time.perf_counter() - t)
    return best * 1e3


class UniformMeshes:
    """Uniform tessellations of one scene, made once per level."""

    def __init__(self, scene):
        self.scene, self.cache = scene, {}

    def __call__(self, level):
        if level not in self.cache:
            self.cache[level] = bezcore.tessellate(self.scene, level=level)
        return self.cache[level]


def case(name, scene, cam, samples):
    t = time.perf_counter()
    ad = bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL)
    ad_ms = (time.perf_counter() - t) * 1e3
    ad_err = max_error(scene, ad, cam, samples)
    visible = {int(o) for o in np.unique(ad.patch_ids)}
    meshes = UniformMeshes(scene)
    errors = {}  # level -> per-patch measured error of the uniform mesh

    def uniform_error(L):
        if L not in errors:
            errors[L] = screen_error(scene, meshes(L), cam, W, H, samples=samples, patches=visible)
        return errors[L]

    uni = least_level(lambda L: max(uniform_error(L).values()) <= TOL)
    per_patch = {o: least_level(lambda L: uniform_error(L).get(o, 0.0) <= TOL) for o in sorted(visible)}
    tri_a = sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible)
    tri_b = sum(triangles_per_patch(scene, L)[o] for o, L in per_patch.items())
    row = {"case": name, "adaptive_triangles": int(len(ad.triangles)), "adaptive_error_px": ad_err,
           "adaptive_tessellate_ms": ad_ms, "patches_culled": ad.stats["patches_culled"],
           "uniform_level": uni, "uniform_triangles": int(tri_a), "per_patch_best_triangles": int(tri_b),
           "ratio_vs_uniform": tri_a / len(ad.triangles), "ratio_vs_per_patch": len(ad.triangles) / tri_b,
           "frame_ms_adaptive": frame_ms(scene, cam), "frame_ms_uniform": frame_ms(scene, cam, level=uni)}
    print(f"{name:14s} adaptive {row['adaptive_triangles']:7d} (err {ad_err:.3f} px)  (a) level {uni:3d} "
          f"{tri_a:7d} = {row['ratio_vs_uniform']:.2f}x  (b) {tri_b:7d} -> adaptive/(b) {row['ratio_vs_per_patch']:.2f}  "
          f"frame {row['frame_ms_adaptive']:.0f} ms vs {row['frame_ms_uniform']:.0f} ms")
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", default="benchmarks/results/tessellation.json")
    ap.add_argument("--samples", type=int, default=33)
    args = ap.parse_args()
    rows = []
    teapot = bezcore.load(DATA / "teapot.bv")
    lo, hi = view_bounds(teapot)
    mid = bezcore.Camera.frame((lo, hi), aspect=W / H)
    for name, scale in (("teapot near", 0.5), ("teapot mid", 1.0), ("teapot far", 3.0)):
        c = mid.target + scale * (mid.eye - mid.target)
        rows.append(case(name, teapot, bezcore.Camera(c, mid.target, fov=mid.fov), args.samples))
    for f in ("cubeg2", "tor"):
        s = bezcore.load(DATA / f"{f}.bv")
        rows.append(case(f"{f} mid", s, bezcore.Camera.frame(view_bounds(s), aspect=W / H), args.samples))
    out = {"machine": platform.processor() or platform.machine(), "threads": bezcore.info()["threads"],
           "width": W, "height": H, "tolerance_px": TOL, "samples": args.samples, "rows": rows}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
