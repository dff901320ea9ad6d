"""Sub-patches (tessellate's split=): every tensor-product patch cut into k x k sub-patches (a
triangular one into the k^2 triangles of its lattice: tri1), each with levels of its own, against
one grid per patch (split=1). A measurement, not a test
(tests/test_sub_patches.py checks the tolerance, watertightness and the "auto" rule).

For each scene and view (Camera.frame's, from 1, 0.5, 0.25 and 0.1 of its distance, and from the
centre of the sampled bounds along +x): the triangles at split 1, 2, 4, 8 and 16 and with "auto"
(the default: which k it took, and the counts it tried); the measured screen error of each mesh
(bezcore.bench.tess_error.screen_error, 17 jittered samples per side and every triangle's edge
midpoints and centroid); the best of 3 tessellate times for 1 and "auto", and of 3 whole frames,
each pair alternating: with render's defaults (shadows and SSAO: the mesh is kept whole and
holds the parts off the view to the tolerance too, so "auto" chooses on that mesh) and without
shadows (culled, parts off the view coarse: the mesh tessellate makes by default).

    PYTHONPATH=python python benchmarks/tessellation_split.py [--size 1024x768] [--cases teapot,tor]
        [--json benchmarks/results/tessellation_split.json]
"""
from __future__ import annotations

import argparse

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error

from tessellation import DATA, best_ms, save_rows

SCENES = ("teapot", "tor", "cubeg2", "hex", "tp_poly", "tri1")
SPLITS = (1, 2, 4, 8, 16)


def views(scene, aspect):
    lo, hi = view_bounds(scene)
    mid = bezcore.Camera.frame((lo, hi), aspect=aspect)
    for scale in (1.0, 0.5, 0.25, 0.1):
        yield f"{scale}x", bezcore.Camera(mid.target + scale * (mid.eye - mid.target), mid.target, fov=mid.fov)
    c = (lo + hi) / 2
    yield "inside, +x", bezcore.Camera(c, c + np.array([1.0, 0, 0]), fov=mid.fov)


def view_cases(json_default, flags=()):
    """The command line (--size, --cases, --json and the on/off `flags`, (name, help) pairs)
    and the cases it names: the parsed arguments, the image size and (scene name, scene, view
    name, camera) for each scene's views."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", default="1024x768")
    ap.add_argument("--cases", default=",".join(SCENES))
    ap.add_argument("--json", default=json_default)
    for name, text in flags:
        ap.add_argument(name, action="store_true", help=text)
    args = ap.parse_args()
    w, h = (int(v) for v in args.size.split("x"))

    def cases():
        for name in args.cases.split(","):
            scene = bezcore.load(DATA / f"{name}.bv")
            for view, cam in views(scene, w / h):
                yield name, scene, view, cam

    return args, w, h, cases()


def main():
    args, w, h, cases = view_cases("benchmarks/results/tessellation_split.json")
    rows = []
    for name, scene, view, cam in cases:
        row = {"scene": name, "view": view}
        for k in SPLITS + ("auto",):
            mesh = bezcore.tessellate(scene, cam, w, h, split=k)
            err = screen_error(scene, mesh, cam, w, h, samples=17)
            row[f"triangles_{k}"] = int(len(mesh.triangles))
            row[f"sub_patches_kept_{k}"] = int(mesh.stats["sub_patches_kept"])  # what "auto" averages over
            row[f"error_px_{k}"] = max(err.values()) if err else 0.0
            row[f"uncertified_{k}"] = int(mesh.stats["capped"] + mesh.stats["near_clamped"]
                                          + mesh.stats["strips_uncertified"])
            if k == "auto":
                row["auto_split"] = mesh.stats["split"]
                row["auto_tried"] = {str(a): b for a, b in mesh.stats["split_tried"].items()}
        row["tessellate_ms_1"], row["tessellate_ms_auto"] = best_ms(
            [lambda: bezcore.tessellate(scene, cam, w, h, split=1), lambda: bezcore.tessellate(scene, cam, w, h)],
            repeat=3)
        for label, kw in (("", {}), ("_no_shadows", {"shadows": False})):
            frames = {k: bezcore.render(scene, w, h, camera=cam, split=k, **kw) for k in (1, "auto")}
            for k, f in frames.items():
                row[f"frame{label}_triangles_{k}"] = int(f.stats["tessellation"]["triangles"])
            row[f"frame{label}_split_auto"] = frames["auto"].stats["tessellation"]["split"]
            row[f"frame{label}_ms_1"], row[f"frame{label}_ms_auto"] = best_ms(
                [lambda: bezcore.render(scene, w, h, camera=cam, split=1, **kw),
                 lambda: bezcore.render(scene, w, h, camera=cam, split="auto", **kw)], repeat=3)
        rows.append(row)
        counts = "  ".join(f"{k}: {row[f'triangles_{k}']:7d} ({row[f'error_px_{k}']:.2f})" for k in SPLITS)
        print(f"{name:8s} {view:11s} {counts}  auto {row['auto_split']}: {row['triangles_auto']:7d}  "
              f"{row['triangles_1'] / max(row['triangles_auto'], 1):5.2f}x  tessellate "
              f"{row['tessellate_ms_1']:.1f} / {row['tessellate_ms_auto']:.1f} ms  frame (auto {row['frame_split_auto']}) "
              f"{row['frame_ms_1']:.1f} / {row['frame_ms_auto']:.1f} ms  no shadows (auto "
              f"{row['frame_no_shadows_split_auto']}: {row['frame_no_shadows_triangles_1']} -> "
              f"{row['frame_no_shadows_triangles_auto']}) {row['frame_no_shadows_ms_1']:.1f} / "
              f"{row['frame_no_shadows_ms_auto']:.1f} ms", flush=True)
    save_rows(args.json, w, h, rows)


if __name__ == "__main__":
    main()
