"""Economy of the adaptive tessellation, measured in one run (not a test).

For the teapot from near, mid and far (and at mid distance one-sided, two_sided=False: back faces
culled), and cubeg2, the torus and tri1 at mid distance (1024x768, tolerance 0.5 px), the
triangle count of:
  adaptive   bezcore.tessellate(scene, camera, ...) (per-edge and interior levels from bounds);
  (a)        one uniform level for the whole scene: the smallest level whose measured screen
             error (bezcore.bench.tess_error: jittered samples and each triangle's edge midpoints
             and centroid, against the mesh at the same parameters) is within the tolerance;
  (b)        the best uniform level per patch: for each patch the smallest level that is within
             the tolerance on that patch, measured the same way;
  (a')       the uniform level the same a-priori bounds certify for the whole scene
             (mesh.stats["uniform_level"]): what a uniform mesh needs without measuring.
Levels are scanned from 1 up (the error is not quite monotone in the level, so a bisection
could miss the least one). The baselines are measured, not bounded, so they are the least any
uniform scheme could do; adaptive uses a-priori bounds and is still measured with the same tool
(its error column). Also the time of the tessellation alone and of a whole frame (tessellation
included, shadows and SSAO on) with adaptive and with (a), best of 5, alternating; the frame's
adaptive mesh is render's own (one grid per patch, split=1, where tessellate's default may cut).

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


def scan_levels(errors_at, keys, hi=256):
    """Uniform levels 1, 2, ... measured in turn (errors_at(L) -> {patch: px}) until one is
    within the tolerance on every patch of `keys`: that level, (a), and for each patch the least
    level within it, (b). A scan, not a bisection: the measured error does not quite fall
    steadily as the level rises. (None, ...) if no level up to `hi` fits."""
    least = {}
    for L in range(1, hi + 1):
        e = errors_at(L)
        for k in keys:
            if k not in least and e.get(k, 0.0) <= TOL:
                least[k] = L
        if len(least) == len(keys) and all(e.get(k, 0.0) <= TOL for k in keys):
            return L, least
    return None, least


def triangles_per_patch(scene, level):
    return {int(o): (level * level if b.triangular else 2 * level * level)
            for b in scene.buckets for o in np.asarray(b.patch_index)}


def save_rows(path, width, height, rows):
    """The rows of a tessellation benchmark as JSON at `path`, with the machine and the view."""
    out = {"machine": platform.processor() or platform.machine(), "threads": bezcore.info()["threads"],
           "width": width, "height": height, "tolerance_px": TOL, "rows": rows}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(json.dumps(out, indent=2))


def best_ms(fns, repeat=5):
    """Best-of-`repeat` times (ms) of the callables, run in turn (alternating, so that a slow
    stretch of a shared machine hits all of them alike)."""
    best = [float("inf")] * len(fns)
    for _ in range(repeat):
        for i, fn in enumerate(fns):
            t = time.perf_counter()
            fn()
            best[i] = min(best[i], time.perf_counter() - t)
    return [b * 1e3 for b in best]


class UniformMeshes:
    """Uniform tessellations of one scene, made once per level."""

    def __init__(self, scene):
        self.scene, self.cache = scene, {}

    def __call__(self, level):
        if level not in self.cache:
            self.cache[level] = bezcore.tessellate(self.scene, level=level)
        return self.cache[level]


def case(name, scene, cam, samples, two_sided=True):
    ad = bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, two_sided=two_sided)
    visible = {int(o) for o in np.unique(ad.patch_ids)}
    if not visible:
        raise SystemExit(f"{name}: the view shows no patch; nothing to compare")
    ad_err = max_error(scene, ad, cam, samples)
    meshes = UniformMeshes(scene)
    uni, per_patch = scan_levels(
        lambda L: screen_error(scene, meshes(L), cam, W, H, samples=samples, patches=visible), visible)
    if uni is None:
        raise SystemExit(f"{name}: no uniform level up to 256 meets {TOL} px")
    tri_a = sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible)
    # (a'): the uniform level the adaptive mesh's own bounds certify for every visible patch
    cert = ad.stats["uniform_level"]
    tri_cert = sum(v for o, v in triangles_per_patch(scene, cert).items() if o in visible) if cert else None
    tri_b = sum(triangles_per_patch(scene, L)[o] for o, L in per_patch.items())
    # Tessellation alone (the uniform one made afresh each time), then whole frames.
    tess_ad, tess_uni = best_ms([lambda: bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, two_sided=two_sided),
                                 lambda: bezcore.tessellate(scene, level=uni)])
    frame_ad, frame_uni = best_ms([lambda: bezcore.render(scene, W, H, camera=cam, two_sided=two_sided),
                                   lambda: bezcore.render(scene, W, H, camera=cam, level=uni, two_sided=two_sided)])
    row = {"case": name, "two_sided": two_sided, "adaptive_triangles": int(len(ad.triangles)), "adaptive_error_px": ad_err,
           "patches_culled": ad.stats["patches_culled"],
           "uniform_level": uni, "uniform_triangles": int(tri_a), "per_patch_best_triangles": int(tri_b),
           "certified_uniform_level": cert, "certified_uniform_triangles": tri_cert,
           "ratio_vs_uniform": tri_a / len(ad.triangles), "ratio_vs_per_patch": len(ad.triangles) / tri_b,
           "tessellate_ms_adaptive": tess_ad, "tessellate_ms_uniform": tess_uni,
           "frame_ms_adaptive": frame_ad, "frame_ms_uniform": frame_uni}
    print(f"{name:14s} adaptive {row['adaptive_triangles']:7d} (err {ad_err:.3f} px)  (a) level {uni:3d} "
          f"{tri_a:7d} = {row['ratio_vs_uniform']:.2f}x  (b) {tri_b:7d} -> adaptive/(b) {row['ratio_vs_per_patch']:.2f}  "
          f"(a') certified level {cert} {f'{tri_cert} = {tri_cert / len(ad.triangles):.2f}x' if tri_cert else 'none'}  "
          f"tessellate {tess_ad:.1f} vs {tess_uni:.1f} ms  frame {frame_ad:.1f} vs {frame_uni:.1f} ms", flush=True)
    return row


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", default="benchmarks/results/tessellation.json")
    ap.add_argument("--samples", type=int, default=33, help="samples per patch side for the error (the "
                    "sets for different counts are not nested, so the levels found can differ by one)")
    args = ap.parse_args()
    rows = []
    teapot = bezcore.load(DATA / "teapot.bv")
    lo, hi = view_bounds(teapot)
    mid = bezcore.Camera.frame((lo, hi), aspect=W / H)
    for name, scale in (("teapot near", 0.5), ("teapot mid", 1.0), ("teapot far", 3.0)):
        c = mid.target + scale * (mid.eye - mid.target)
        rows.append(case(name, teapot, bezcore.Camera(c, mid.target, fov=mid.fov), args.samples))
    # one-sided: back faces culled (whole patches, and within patches the parts facing away);
    # (a) and (b) count the patches the adaptive mesh keeps, as in every row
    rows.append(case("teapot mid, one-sided", teapot, mid, args.samples, two_sided=False))
    for f in ("cubeg2", "tor", "tri1"):
        s = bezcore.load(DATA / f"{f}.bv")
        rows.append(case(f"{f} mid", s, bezcore.Camera.frame(view_bounds(s), aspect=W / H), args.samples))
    out = {"machine": platform.processor() or platform.machine(), "threads": bezcore.info()["threads"],
           "width": W, "height": H, "tolerance_px": TOL, "samples": args.samples,
           "triangle_points": True, "rows": rows}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
