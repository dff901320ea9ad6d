"""Time of the adaptive tessellation alone, at Camera.frame of each scene (1024x768, 0.5 px),
on 1 and 2 threads, best of 15 (a measurement, not a test). `--split auto` times tessellate's
default (the sub-patch trials included); the default here, 1, keeps one grid per patch.
`--clock cpu` takes the process's CPU time instead of the wall clock: steadier where other
work shares the machine, and on 2 threads the two threads' sum.

To compare two builds (e.g. before and after a change), put each package on its own path and
run this with each in turn, a few rounds alternating (this VM's speed drifts between processes):

    for i in 1 2 3; do for p in /tmp/before /tmp/after; do
        PYTHONPATH=$p python benchmarks/tessellation_time.py; done; done
"""
from __future__ import annotations

import argparse
import time
from pathlib import Path

import bezcore
from bezcore.adaptive import view_bounds

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--split", default="1", choices=["auto"] + [str(2**i) for i in range(7)],
                    help="1, 2, 4, ... 64 or auto (tessellate's default)")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall")
    args = ap.parse_args()
    clock = time.perf_counter if args.clock == "wall" else time.process_time
    split = args.split if args.split == "auto" else int(args.split)
    rows = []
    for name in ("teapot", "cubeg2", "tor", "tri1"):
        scene = bezcore.load(DATA / f"{name}.bv")
        cam = bezcore.Camera.frame(view_bounds(scene), aspect=4 / 3)
        for threads in (1, 2):
            best = float("inf")
            for _ in range(15):
                t = clock()
                mesh = bezcore.tessellate(scene, cam, 1024, 768, tolerance_px=0.5, split=split, threads=threads)
                best = min(best, clock() - t)
            rows.append(f"{name} {threads}t {best * 1e3:.2f} ms {len(mesh.triangles)} triangles")
    print(f"{bezcore.__file__} (split={split}, {args.clock} clock): " + " | ".join(rows))


if __name__ == "__main__":
    main()
