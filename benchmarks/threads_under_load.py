"""OpenMP's wait policy on a shared machine (a measurement, not a test).

After each parallel region libgomp's idle threads spin (about 300,000 rounds unless told
otherwise) before they sleep. On a machine whose cores are busy with other work that spinning
takes the CPU from the thread that has work left. This script times bezcore's adaptive
tessellation and a whole frame with OpenMP's default wait policy and with
OMP_WAIT_POLICY=PASSIVE (or other settings), side by side, on an idle machine and beside one busy process, each
setting in its own process (libgomp reads the variable when it loads), alternating rounds.

    PYTHONPATH=python python benchmarks/threads_under_load.py [--rounds 3] [--json OUT]
        [--settings OMP_WAIT_POLICY=PASSIVE,GOMP_SPINCOUNT=10000]
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

CHILD = r"""
import json, sys, time
sys.path.insert(0, {bench!r})
import bezcore
from bezcore.adaptive import view_bounds
scene = bezcore.load({data!r})
cam = bezcore.Camera.frame(view_bounds(scene), aspect=1024 / 768)
out = {{}}
for threads in (1, 0):
    t = []
    for _ in range(40):
        t0 = time.perf_counter()
        bezcore.tessellate(scene, cam, 1024, 768, split=1, threads=threads or None)  # the mesh measured
        t.append(time.perf_counter() - t0)
    out[f"tessellate {{threads or 'all'}} threads"] = sorted(t)[len(t) // 2] * 1e3
    t = []
    for _ in range(8):
        t0 = time.perf_counter()
        bezcore.render(scene, width=640, height=480, threads=threads)
        t.append(time.perf_counter() - t0)
    out[f"render {{threads or 'all'}} threads"] = sorted(t)[len(t) // 2] * 1e3
print(json.dumps(out))
"""


def run_child(setting):
    here = Path(__file__).resolve().parent
    data = here.parents[1] / "shared" / "data" / "teapot.bv"
    env = dict(os.environ)
    env.pop("GOMP_SPINCOUNT", None)
    env.pop("OMP_WAIT_POLICY", None)
    if setting:
        name, value = setting.split("=")
        env[name] = value
    code = CHILD.format(bench=str(here), data=str(data))
    res = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--settings", default="OMP_WAIT_POLICY=PASSIVE",
                    help="comma-separated VAR=VALUE settings to compare with OpenMP's default")
    ap.add_argument("--json", default="benchmarks/results/threads_under_load.json")
    args = ap.parse_args()
    settings = [x for x in args.settings.split(",") if x]
    rows = {}
    for load in (False, True):
        hog = subprocess.Popen([sys.executable, "-c", "while True: pass"]) if load else None
        try:
            time.sleep(0.3 if load else 0)
            for _ in range(args.rounds):
                for setting in [""] + settings:
                    for key, ms in run_child(setting).items():
                        rows.setdefault((load, key, setting or "default"), []).append(ms)
        finally:
            if hog is not None:
                hog.kill()
                hog.wait()
    out = []
    for load in (False, True):
        print("beside one busy process" if load else "idle machine")
        for key in sorted({k for (l, k, _) in rows if l == load}):
            d = statistics.median(rows[(load, key, "default")])
            line = f"  {key:24s} default {d:6.1f} ms"
            row = {"busy_process": load, "case": key, "default_ms": d, "rounds": {"default": rows[(load, key, "default")]}}
            for s in settings:
                m = statistics.median(rows[(load, key, s)])
                line += f" | {s} {m:6.1f} ms (default / it {d / m:4.2f})"
                row[s + " ms"] = m
                row["rounds"][s] = rows[(load, key, s)]
            print(line)
            out.append(row)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"cpus": os.cpu_count(), "rows": out}, indent=1))


if __name__ == "__main__":
    main()
