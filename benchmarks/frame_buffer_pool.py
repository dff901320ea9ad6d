"""Frames that reuse the last frame's buffers (a measurement, not a test).

`render` keeps freed frame buffers in a pool for the next frame, so that a turntable's frames
reuse the pages of the last one instead of faulting in fresh zeroed pages from the kernel. The
pool kept at most 512 MiB; a frame the same as the last now raises that to its own buffers
(bezcore/frame_buffers.py). This script renders runs of same-size frames, as the CLI's
--frames does, with the new rule and with the old fixed limit (the rule replaced by one that
always asks for the default), alternating runs in one process, and reports the median of each
run's frames after the first two (the pool's warm-up) and the ratio, and the memory each such
frame faults in (minor page faults: the mechanism, which the machine's noise does not move). Then each rule's peak
resident memory over one run, each in a process of its own (VmHWM, reset at its start: a
child's high-water mark starts at its parent's).

    PYTHONPATH=python python benchmarks/frame_buffer_pool.py [--runs 3] [--frames 6] [--cases 4K,...]
        [--json OUT]
"""
from __future__ import annotations

import argparse
import json
import resource
import statistics
import subprocess
import sys
import time

import bezcore
from bezcore import _core, frame_buffers

CASES = [  # (name, width, height, supersample)
    ("1920x1080", 1920, 1080, 1),
    ("3840x2160 (4K)", 3840, 2160, 1),
    ("1024x768, supersample=3", 1024, 768, 3),
    ("1024x768, supersample=4", 1024, 768, 4),
]


def _old_rule(key, need):  # the fixed limit: every frame asks for the default
    _core.render_pool_set_limit(0)


def run(scene, width, height, n, frames, keep):
    frame_buffers.keep_for = KEEP if keep else _old_rule
    bezcore.free_frame_buffers()  # (each run from an empty pool, its first frame a first)
    times, faults, pool, frame = [], [], 0, None
    for k in range(frames):
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        t0 = time.perf_counter()
        cam = bezcore.Camera.frame(scene, azimuth=-60 + 30 * k, aspect=width / height)  # (a turntable)
        frame = bezcore.render(scene, width, height, camera=cam, supersample=n, ground=True)
        times.append(time.perf_counter() - t0)
        faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)  # (pages faulted in, 4 KiB)
        pool = max(pool, _core.render_pool_bytes())
    del frame
    frame_buffers.keep_for = KEEP
    return times, faults, pool


KEEP = frame_buffers.keep_for


def peak_rss_child(name, keep, frames):
    """Peak resident MiB of one run of `frames` frames of case `name`, in a process of its own."""
    out = subprocess.run([sys.executable, __file__, "--child", name, "--keep", str(int(keep)), "--frames", str(frames)],
                         capture_output=True, text=True, check=True)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--frames", type=int, default=6)
    ap.add_argument("--json", default=None)
    ap.add_argument("--cases", default=None, help="only the cases whose names hold one of these (comma-separated)")
    ap.add_argument("--child", default=None, help=argparse.SUPPRESS)
    ap.add_argument("--keep", type=int, default=1, help=argparse.SUPPRESS)
    args = ap.parse_args()
    scene = bezcore.load(bezcore.examples.path("teapot"))
    if args.child:  # one run, then its peak resident size
        _, w, h, n = next(c for c in CASES if c[0] == args.child)
        with open("/proc/self/clear_refs", "w") as f:  # (the peak inherited from the parent at fork: reset)
            f.write("5")
        run(scene, w, h, n, args.frames, bool(args.keep))
        with open("/proc/self/status") as f:
            print(next(int(line.split()[1]) for line in f if line.startswith("VmHWM:")) / 1024)
        return
    rows = []
    for name, w, h, n in CASES:
        if args.cases and not any(c in name for c in args.cases.split(",")):
            continue
        got = {True: [], False: []}
        faulted = {True: [], False: []}
        pools = {True: 0, False: 0}
        for r in range(args.runs):
            for keep in ((True, False) if r % 2 == 0 else (False, True)):
                times, faults, pool = run(scene, w, h, n, args.frames, keep)
                got[keep] += times[2:]
                faulted[keep] += faults[2:]
                pools[keep] = max(pools[keep], pool)
        kept, fixed = statistics.median(got[True]) * 1e3, statistics.median(got[False]) * 1e3
        mib = {keep: statistics.median(faulted[keep]) * resource.getpagesize() / 2 ** 20 for keep in (True, False)}
        rss = {keep: peak_rss_child(name, keep, args.frames) for keep in (True, False)}
        rows.append({"case": name, "kept_ms": kept, "fixed_512MiB_ms": fixed, "speedup": fixed / kept,
                     "pool_MiB_kept": pools[True] / 2 ** 20, "pool_MiB_fixed": pools[False] / 2 ** 20,
                     "peak_rss_MiB_kept": rss[True], "peak_rss_MiB_fixed": rss[False],
                     "faulted_MiB_a_frame_kept": mib[True], "faulted_MiB_a_frame_fixed": mib[False],
                     "frames_measured": len(got[True])})
        print(f"{name:>26}: kept {kept:7.1f} ms, fixed 512 MiB {fixed:7.1f} ms, {fixed / kept:4.2f}x "
              f"(faulted in a frame {mib[True]:.0f} / {mib[False]:.0f} MiB; "
              f"pool {pools[True] / 2**20:.0f} / {pools[False] / 2**20:.0f} MiB, "
              f"peak RSS {rss[True]:.0f} / {rss[False]:.0f} MiB)", flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"runs": args.runs, "frames": args.frames, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
