"""Shadow casters off the view: render's mesh with shadows holds the parts off the view to
tolerance_px texels of the finest shadow map (off_view=U, the default), against every part held
to the view's tolerance (off_view="exact", what render did before). A measurement, not a test
(tests/test_off_view_tolerance.py checks the rule).

For each scene and view (those of benchmarks/tessellation_split.py: Camera.frame's, from 0.5,
0.25 and 0.1 of its distance, and from inside along +x), render's defaults (shadows, SSAO, one
grid per patch): the triangles and patches capped of both meshes, the best of 3 whole frames of
each (alternating), and how far the images differ (PSNR, and the share of pixels that differ).
The held mesh is measured too (bezcore.bench.tess_error, 9 jittered samples per side and the
triangle points): on the view (screen_error, pixels) and off it (off_view_error: at most 1
meets the rule). With --anaglyph the frames are red-cyan stereo: "exact" is render as it was,
one exact mesh of the centre view for both eyes (made in the timed call, passed as mesh=),
against a mesh per eye (counts: both eyes' together); the errors are not measured.

    PYTHONPATH=python python benchmarks/shadow_casters_off_view.py [--size 1024x768] [--cases teapot,tor]
        [--anaglyph] [--json benchmarks/results/shadow_casters_off_view.json]
"""
from __future__ import annotations

import numpy as np

import bezcore
from bezcore.bench.tess_error import off_view_error, screen_error

from tessellation import TOL, best_ms, save_rows
from tessellation_split import view_cases


def psnr(a, b):
    """dB over 8-bit images; None where they are the same."""
    mse = np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2)
    return None if mse == 0 else float(10 * np.log10(255.0 ** 2 / mse))


def main():
    args, w, h, cases = view_cases("benchmarks/results/shadow_casters_off_view.json",
                                   [("--anaglyph", "red-cyan stereo frames (one mesh per eye; errors not measured)")])
    kw = {"anaglyph": True} if args.anaglyph else {}
    rows = []
    for name, scene, view, cam in cases:
        def before():
            """render as it was: with --anaglyph, one exact mesh of the centre view for both eyes"""
            if not args.anaglyph:
                return bezcore.render(scene, w, h, camera=cam, off_view="exact")
            shared = bezcore.tessellate(scene, cam, w, h, cull=False, off_view="exact", split=1)
            return bezcore.render(scene, w, h, camera=cam, mesh=shared, **kw)

        frames = {"exact": before(), None: bezcore.render(scene, w, h, camera=cam, **kw)}
        held = frames[None].stats["tessellation"]
        U = held["off_view"]
        row = {"scene": name, "view": view, "off_view": U}
        for label, f in (("exact", frames["exact"]), ("held", frames[None])):
            eyes = f.stats.get("tessellation_eyes", [f.stats["tessellation"]])  # a given mesh: its own stats
            row[f"triangles_{label}"] = int(sum(t["triangles"] for t in eyes))
            row[f"capped_{label}"] = int(sum(t.get("capped", 0) for t in eyes))
            row[f"tessellate_ms_{label}"] = float(f.stats["ms"]["tessellate"])
        row["psnr_db"] = psnr(frames["exact"].rgb, frames[None].rgb)
        row["pixels_differ"] = float(np.mean(np.any(frames["exact"].rgb != frames[None].rgb, axis=-1)))
        row["error_px_on_view"] = row["off_view_ratio"] = None
        if not args.anaglyph:
            mesh = bezcore.tessellate(scene, cam, w, h, cull=False, off_view=U, split=1)
            assert len(mesh.triangles) == row["triangles_held"]  # render's mesh
            on = screen_error(scene, mesh, cam, w, h, samples=9)
            off = off_view_error(scene, mesh, cam, w, h, TOL, U, samples=9)
            row["error_px_on_view"] = max(on.values()) if on else 0.0
            row["off_view_ratio"] = max(off.values()) if off else 0.0
        row["frame_ms_exact"], row["frame_ms_held"] = best_ms(
            [before, lambda: bezcore.render(scene, w, h, camera=cam, **kw)], repeat=3)
        rows.append(row)
        errors = "" if args.anaglyph else (f"  error on view {row['error_px_on_view']:.2f} px, "
                                           f"off {row['off_view_ratio']:.2f}")
        print(f"{name:8s} {view:11s} U {U:.3g}  triangles {row['triangles_exact']:9d} (capped "
              f"{row['capped_exact']}) -> {row['triangles_held']:8d} (capped {row['capped_held']})  "
              f"{row['triangles_exact'] / max(row['triangles_held'], 1):6.2f}x  frame {row['frame_ms_exact']:.0f}"
              f" -> {row['frame_ms_held']:.0f} ms  PSNR {row['psnr_db'] or float('inf'):.1f} dB, "
              f"{row['pixels_differ']:.3%} differ{errors}", flush=True)
    save_rows(args.json, w, h, rows)


if __name__ == "__main__":
    main()
