"""Time of the adaptive tessellation alone, at Camera.frame of each scene (1024x768, 0.5 px),
on 1 and 2 threads, best of 15 (a measurement, not a test).

To compare two builds (e.g. before and after a change), put each package on its own path and
run this with each in turn, a few rounds alternating (this VM's speed drifts between processes):

    for i in 1 2 3; do for p in /tmp/before /tmp/after; do
        PYTHONPATH=$p python benchmarks/tessellation_time.py; done; done
"""
from __future__ import annotations

import time
from pathlib import Path

import bezcore
from bezcore.adaptive import view_bounds

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def main():
    rows = []
    for name in ("teapot", "cubeg2", "tor", "tri1"):
        scene = bezcore.load(DATA / f"{name}.bv")
        cam = bezcore.Camera.frame(view_bounds(scene), aspect=4 / 3)
        for threads in (1, 2):
            best = float("inf")
            for _ in range(15):
                t = time.perf_counter()
                mesh = bezcore.tessellate(scene, cam, 1024, 768, tolerance_px=0.5, split=1, threads=threads)
                best = min(best, time.perf_counter() - t)
            rows.append(f"{name} {threads}t {best * 1e3:.2f} ms {len(mesh.triangles)} triangles")
    print(f"{bezcore.__file__}: " + " | ".join(rows))


if __name__ == "__main__":
    main()
