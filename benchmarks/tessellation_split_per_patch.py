"""Would a k of its own per patch pay? (A measurement, not a test.)

split="auto" takes one k for the whole scene, so that the sub-patch sides along every shared
side are the same curves from both patches (docs/TESSELLATION.md, "Sub-patches"). A k per
patch would need joins between patches cut differently. Before building them: for each scene
and view of benchmarks/tessellation_split.py, the patches' triangles at k = 1, 2, 4 and 8 (the
same meshes), and the sum over the patches of each patch's least count, as if every patch took
its own best k. That sum leaves out what the joins would cost, so it is optimistic: no k per
patch can do better than it with these sub-patches.

    PYTHONPATH=python python benchmarks/tessellation_split_per_patch.py [--size 1024x768]
        [--cases teapot,tor] [--json benchmarks/results/tessellation_split_per_patch.json]
"""
from __future__ import annotations

import numpy as np

import bezcore

from tessellation import save_rows
from tessellation_split import SPLITS, view_cases


def main():
    args, w, h, cases = view_cases("benchmarks/results/tessellation_split_per_patch.json")
    rows = []
    for name, scene, view, cam in cases:
        patches = len(scene)
        per_patch = {}
        for k in SPLITS:
            m = bezcore.tessellate(scene, cam, w, h, split=k)
            # per patch ordinal (a polyhedron's triangles, not cut, are the same at every k)
            per_patch[k] = np.bincount(m.patch_ids, minlength=patches)
        totals = {k: int(v.sum()) for k, v in per_patch.items()}
        best_k = min(totals, key=totals.get)
        own = np.min(np.stack([per_patch[k] for k in SPLITS]), axis=0)
        auto = bezcore.tessellate(scene, cam, w, h)
        row = {"scene": name, "view": view, **{f"triangles_{k}": totals[k] for k in SPLITS},
               "best_k": best_k, "auto_split": auto.stats["split"],
               "triangles_auto": int(len(auto.triangles)),
               "own_k_triangles": int(own.sum()),
               "own_k_counts": {str(k): int(np.sum(own == per_patch[k])) for k in SPLITS}}
        row["best_k_over_own"] = totals[best_k] / max(row["own_k_triangles"], 1)
        rows.append(row)
        print(f"{name:8s} {view:11s} " + "  ".join(f"{k}: {totals[k]:7d}" for k in SPLITS)
              + f"  auto {row['auto_split']}: {row['triangles_auto']:7d}  own k per patch {row['own_k_triangles']:7d}"
              f"  best k / own {row['best_k_over_own']:.3f}", flush=True)
    save_rows(args.json, w, h, rows)


if __name__ == "__main__":
    main()
