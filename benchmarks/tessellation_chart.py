"""Triangles against tolerance for the teapot at mid distance (Camera.frame, 1024x768): the
adaptive mesh, (a) one measured uniform level for the whole scene, (b) the best measured uniform
level per patch, and the issue's target (a) / 5; and the adaptive mesh's measured error as a
share of the tolerance. A measurement, not a test: the same measure and baselines as
benchmarks/tessellation.py, over tolerances from 1/8 to 4 px.

    PYTHONPATH=python python benchmarks/tessellation_chart.py [-o benchmarks/results/tessellation.png]
        [--json benchmarks/results/tessellation_chart.json] [--samples 33]
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error

from tessellation import DATA, H, W, UniformMeshes, triangles_per_patch

TOLERANCES = (0.125, 0.25, 0.5, 1.0, 2.0, 4.0)


def measure(samples):
    scene = bezcore.load(DATA / "teapot.bv")
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=W / H)
    rows = []
    for tol in TOLERANCES:
        mesh = bezcore.tessellate(scene, cam, W, H, tolerance_px=tol, split=1)
        err = screen_error(scene, mesh, cam, W, H, samples=samples)
        rows.append({"tolerance_px": tol, "adaptive_triangles": int(len(mesh.triangles)),
                     "adaptive_error_px": max(err.values())})
    visible = {int(o) for o in np.unique(bezcore.tessellate(scene, cam, W, H, tolerance_px=min(TOLERANCES), split=1).patch_ids)}
    meshes = UniformMeshes(scene)
    # Levels scanned from 1 until one meets the finest tolerance everywhere; every coarser
    # tolerance's (a) and (b) come from the same per-patch errors.
    errors, level = {}, 0
    while not errors or max(errors[level].values()) > min(TOLERANCES):
        level += 1
        if level > 256:
            raise SystemExit("no uniform level up to 256 meets the finest tolerance")
        errors[level] = screen_error(scene, meshes(level), cam, W, H, samples=samples, patches=visible)
    for row in rows:
        tol = row["tolerance_px"]
        uni = min(L for L, e in errors.items() if max(e.values()) <= tol)
        row["uniform_level"] = uni
        row["uniform_triangles"] = int(sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible))
        row["per_patch_best_triangles"] = int(sum(
            triangles_per_patch(scene, min(L for L, e in errors.items() if e[o] <= tol))[o] for o in visible))
    return rows


def chart(rows, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    tol = [r["tolerance_px"] for r in rows]
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.5))
    ax.loglog(tol, [r["uniform_triangles"] for r in rows], "o-", label="(a) one uniform level, measured")
    ax.loglog(tol, [r["per_patch_best_triangles"] for r in rows], "s-", label="(b) best uniform level per patch, measured")
    ax.loglog(tol, [r["adaptive_triangles"] for r in rows], "^-", label="adaptive (a-priori bounds)")
    ax.loglog(tol, [r["uniform_triangles"] / 5 for r in rows], "k--", label="(a) / 5 (the issue's target)")
    ax.set_xlabel("tolerance (px)")
    ax.set_ylabel("triangles")
    ax.set_title("Teapot, Camera.frame, 1024x768")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    bx.semilogx(tol, [r["adaptive_error_px"] / r["tolerance_px"] for r in rows], "^-")
    bx.axhline(1.0, color="k", ls="--", lw=1)
    bx.set_ylim(0, 1.1)
    bx.set_xlabel("tolerance (px)")
    bx.set_ylabel("adaptive: measured error / tolerance")
    bx.set_title("How much of the tolerance the bounds use")
    bx.grid(True, which="both", alpha=0.3)
    for axis in (ax, bx):  # the tolerances themselves as ticks, no crowded minor labels
        axis.set_xticks(tol)
        axis.set_xticklabels([f"{t:g}" for t in tol])
        axis.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("-o", "--output", default="benchmarks/results/tessellation.png")
    ap.add_argument("--json", default="benchmarks/results/tessellation_chart.json")
    ap.add_argument("--samples", type=int, default=33)
    args = ap.parse_args()
    rows = measure(args.samples)
    for r in rows:
        print(f"{r['tolerance_px']:6.3f} px: adaptive {r['adaptive_triangles']:6d} (error {r['adaptive_error_px']:.3f} px), "
              f"(a) level {r['uniform_level']} {r['uniform_triangles']:6d} = {r['uniform_triangles'] / r['adaptive_triangles']:.2f}x, "
              f"(b) {r['per_patch_best_triangles']:6d}", flush=True)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"width": W, "height": H, "samples": args.samples, "rows": rows}, indent=2))
    chart(rows, args.output)


if __name__ == "__main__":
    main()
