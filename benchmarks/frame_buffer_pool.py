"""Frames that reuse the last frame's buffers (a measurement, not a test).

`render` keeps freed frame buffers in a pool for the next frame, so that a turntable's frames
reuse the pages of the last one instead of faulting in fresh zeroed pages from the kernel. The
pool kept at most 512 MiB; a frame the same as the last now raises that to its own buffers
(bezcore.rendering._keep_buffers_for). This script renders runs of same-size frames, as the CLI's
--frames does, with the new rule and with the old fixed limit (the rule replaced by one that
always asks for the default), alternating runs in one process, and reports the median of each
run's frames after the first two (the pool's warm-up) and the ratio.

    PYTHONPATH=python python benchmarks/frame_buffer_pool.py [--runs 3] [--frames 6] [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import statistics
import time

import bezcore
from bezcore import _core, rendering

CASES = [  # (name, width, height, supersample)
    ("1920x1080", 1920, 1080, 1),
    ("3840x2160 (4K)", 3840, 2160, 1),
    ("1024x768, supersample=3", 1024, 768, 3),
    ("1024x768, supersample=4", 1024, 768, 4),
]


def _old_rule(key, need):  # the fixed limit: every frame asks for the default
    _core.render_pool_set_limit(0)


def run(scene, width, height, n, frames, keep):
    rendering._keep_buffers_for = KEEP if keep else _old_rule
    _core.render_pool_trim()
    times, pool, frame = [], 0, None
    for k in range(frames):
        t0 = time.perf_counter()
        cam = bezcore.Camera.frame(scene, azimuth=-60 + 30 * k, aspect=width / height)  # (a turntable)
        frame = bezcore.render(scene, width, height, camera=cam, supersample=n, ground=True)
        times.append(time.perf_counter() - t0)
        pool = max(pool, _core.render_pool_bytes())
    del frame
    rendering._keep_buffers_for = KEEP
    return times, pool


KEEP = rendering._keep_buffers_for


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    scene = bezcore.load(bezcore.examples.path("teapot"))
    rows = []
    for name, w, h, n in CASES:
        got = {True: [], False: []}
        pools = {True: 0, False: 0}
        for r in range(args.runs):
            for keep in ((True, False) if r % 2 == 0 else (False, True)):
                times, pool = run(scene, w, h, n, args.frames, keep)
                got[keep] += times[2:]
                pools[keep] = max(pools[keep], pool)
        kept, fixed = statistics.median(got[True]) * 1e3, statistics.median(got[False]) * 1e3
        rows.append({"case": name, "kept_ms": kept, "fixed_512MiB_ms": fixed, "speedup": fixed / kept,
                     "pool_MiB_kept": pools[True] / 2 ** 20, "pool_MiB_fixed": pools[False] / 2 ** 20,
                     "frames_measured": len(got[True])})
        print(f"{name:>26}: kept {kept:7.1f} ms, fixed 512 MiB {fixed:7.1f} ms, {fixed / kept:4.2f}x "
              f"(pool {pools[True] / 2**20:.0f} / {pools[False] / 2**20:.0f} MiB)", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"runs": args.runs, "frames": args.frames, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
