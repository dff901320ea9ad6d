"""split="auto" on a mesh kept whole and held to the tolerance everywhere (cull=False,
off_view="exact": render's mesh when lights cast shadows), where it stops cutting at a patch
clamped at the near plane. A measurement, not a test (tests/test_sub_patches.py checks the rule).

For each scene and view of benchmarks/tessellation_split.py: the k "auto" took, the counts it
tried, the patches capped and clamped at that k, the measured screen error, and the best of 3
tessellate times, against one grid per patch (split=1) side by side.

    PYTHONPATH=python python benchmarks/tessellation_split_whole.py [--size 1024x768] [--cases tri1]
        [--json benchmarks/results/tessellation_split_whole.json]
"""
from __future__ import annotations

import bezcore
from bezcore.bench.tess_error import screen_error

from tessellation import best_ms, save_rows
from tessellation_split import view_cases

WHOLE = dict(cull=False, off_view="exact")


def main():
    args, w, h, cases = view_cases("benchmarks/results/tessellation_split_whole.json")
    rows = []
    for name, scene, view, cam in cases:
        mesh = bezcore.tessellate(scene, cam, w, h, **WHOLE)
        one = bezcore.tessellate(scene, cam, w, h, split=1, **WHOLE)
        err = screen_error(scene, mesh, cam, w, h, samples=17)
        row = {"scene": name, "view": view, "split": mesh.stats["split"],
               "tried": {str(k): n for k, n in mesh.stats["split_tried"].items()},
               "triangles": int(len(mesh.triangles)), "capped": mesh.stats["capped"],
               "near_clamped": mesh.stats["near_clamped"], "error_px": max(err.values()) if err else 0.0,
               "triangles_1": int(len(one.triangles)), "capped_1": one.stats["capped"]}
        row["tessellate_ms_1"], row["tessellate_ms"] = best_ms(
            [lambda: bezcore.tessellate(scene, cam, w, h, split=1, **WHOLE),
             lambda: bezcore.tessellate(scene, cam, w, h, **WHOLE)], repeat=3)
        rows.append(row)
        print(f"{name:8s} {view:11s} k=1: {row['triangles_1']:8d} (capped {row['capped_1']})  auto {row['split']:2d}: "
              f"{row['triangles']:8d} (capped {row['capped']}, clamped {row['near_clamped']}, {row['error_px']:.2f} px)  "
              f"{row['triangles_1'] / max(row['triangles'], 1):5.2f}x fewer  tessellate {row['tessellate_ms_1']:.0f} / "
              f"{row['tessellate_ms']:.0f} ms  tried {row['tried']}", flush=True)
    save_rows(args.json, w, h, rows)


if __name__ == "__main__":
    main()
