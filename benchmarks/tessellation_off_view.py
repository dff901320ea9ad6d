"""Parts of patches off the view: tessellate(..., off_view="coarse") against "exact" (every
part held to the tolerance) for views from inside the scenes and from close by, where parts of
patches lie beside the image or nearer than the near plane. A measurement, not a test
(tests/test_adaptive_tessellation.py checks two of these views).

For each view: both meshes' triangles and the patches capped at max_level or clamped at the
near plane; coarse's measured screen error (bezcore.bench.tess_error.screen_error: every sample
whose surface or mesh point is on screen, 25 per side and every triangle's edge midpoints and
centroid); the share of coarse's triangles wholly off the image; and the best of 3 tessellate
times, both modes alternating.

    PYTHONPATH=python python benchmarks/tessellation_off_view.py [--size 1024x768]
        [--json benchmarks/results/tessellation_off_view.json]
"""
from __future__ import annotations

import argparse

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import project, screen_error

from tessellation import DATA, best_ms, save_rows

SCENES = ("teapot", "cubeg2", "tor", "tri1", "hex", "tp_poly")


def views(scene):
    """(name, camera): from the centre of the sampled bounds along +x and along (0, 1, 0.3), and
    Camera.frame's view from 0.25 and 0.5 of its distance."""
    lo, hi = view_bounds(scene)
    c = (lo + hi) / 2
    yield "inside, +x", bezcore.Camera(c, c + np.array([1.0, 0, 0]))
    yield "inside, (0,1,0.3)", bezcore.Camera(c, c + np.array([0, 1.0, 0.3]))
    mid = bezcore.Camera.frame((lo, hi), azimuth=-60, elevation=25)
    for scale in (0.25, 0.5):
        yield f"{scale}x Camera.frame", bezcore.Camera(mid.target + scale * (mid.eye - mid.target), mid.target,
                                                      fov=mid.fov)


def off_image_share(mesh, cam, w, h):
    if len(mesh.triangles) == 0:
        return 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        xy, z = project(mesh.vertices, cam, w, h)
    t = mesh.triangles
    x, y, d = xy[t, 0], xy[t, 1], z[t]
    off = (x.max(1) < 0) | (x.min(1) > w) | (y.max(1) < 0) | (y.min(1) > h) | (d.max(1) <= 0)
    return float(off.mean())


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="1024x768")
    ap.add_argument("--json", default="benchmarks/results/tessellation_off_view.json")
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))
    rows = []
    for name in SCENES:
        scene = bezcore.load(DATA / f"{name}.bv")
        for view, cam in views(scene):
            meshes = {m: bezcore.tessellate(scene, cam, w, h, off_view=m, split=1) for m in ("exact", "coarse")}
            t_exact, t_coarse = best_ms([lambda: bezcore.tessellate(scene, cam, w, h, off_view="exact", split=1),
                                         lambda: bezcore.tessellate(scene, cam, w, h, off_view="coarse", split=1)], repeat=3)
            err = screen_error(scene, meshes["coarse"], cam, w, h, samples=25)
            row = {"scene": name, "view": view, "error_px_coarse": max(err.values()) if err else 0.0,
                   "off_image_share_coarse": off_image_share(meshes["coarse"], cam, w, h),
                   "off_image_share_exact": off_image_share(meshes["exact"], cam, w, h),
                   "tessellate_ms_exact": t_exact, "tessellate_ms_coarse": t_coarse}
            for m, mesh in meshes.items():
                row[f"triangles_{m}"] = int(len(mesh.triangles))
                for k in ("capped", "near_clamped", "strips_uncertified", "patches_culled"):
                    row[f"{k}_{m}"] = int(mesh.stats[k])
            rows.append(row)
            print(f"{name:8s} {view:18s} exact {row['triangles_exact']:8d} (capped {row['capped_exact']}, "
                  f"clamped {row['near_clamped_exact']}, {row['off_image_share_exact']:.0%} off)  coarse "
                  f"{row['triangles_coarse']:8d} (capped {row['capped_coarse']}, clamped {row['near_clamped_coarse']}, "
                  f"{row['off_image_share_coarse']:.0%} off, error {row['error_px_coarse']:.3f} px)  "
                  f"{row['triangles_exact'] / max(row['triangles_coarse'], 1):.2f}x  "
                  f"{t_exact:.1f} / {t_coarse:.1f} ms", flush=True)
    save_rows(args.json, w, h, rows)


if __name__ == "__main__":
    main()
