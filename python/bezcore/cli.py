"""The bezcore command line: `bezcore info`, `bezcore inspect SCENE`, `bezcore tessellate SCENE -o OUT`."""
from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from . import examples
from .errors import BezcoreError
from .info import info, set_num_threads
from .mesh import tessellate
from .scene import load


def scene_path(name: str) -> str:
    """A file path, or `example:NAME` for a scene shipped with bezcore."""
    return examples.path(name.split(":", 1)[1]) if name.startswith("example:") else name


def cmd_info(args) -> int:
    d = info()
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print(f"bezcore {d['version']}")
    print(f"  SIMD kernels: {d['simd']} (supported: {', '.join(d['simd_supported'])}; BEZCORE_SIMD overrides)")
    print(f"  threads: {d['threads']} (OpenMP: {'yes' if d['openmp'] else 'no'})")
    ocl = d["opencl"]
    if ocl["available"]:
        print("  OpenCL devices:")
        for dev in ocl["devices"]:
            print(f"    {dev}")
    else:
        print(f"  OpenCL: not available{' (' + ocl['reason'] + ')' if ocl.get('reason') else ''}; "
              "pip install 'bezcore[opencl]'")
    return 0


def cmd_inspect(args) -> int:
    t0 = time.perf_counter()
    scene = load(scene_path(args.scene), args.format)
    ms = (time.perf_counter() - t0) * 1e3
    lo, hi = scene.bounds()
    d = {
        "source": scene.source, "patches": len(scene), "load_ms": ms,
        "buckets": [{"kind": b.kind.name, "degree": b.degree, "count": b.count} for b in scene.buckets],
        "polyhedra": [{"vertices": len(p.vertices), "faces": p.face_count} for p in scene.polyhedra],
        "groups": [{"name": g.name, "color": g.color, "subdivision": g.subdivision} for g in scene.groups],
        "bounds": [lo.tolist(), hi.tolist()],
    }
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print(f"{scene.source}: {len(scene)} patches, loaded in {ms:.2f} ms")
    for b in d["buckets"]:
        print(f"  {b['count']:6d} x {b['kind']} degree {b['degree']}")
    for p in d["polyhedra"]:
        print(f"  polyhedron: {p['vertices']} vertices, {p['faces']} faces")
    for g in d["groups"]:
        print(f"  group '{g['name']}' colour {g['color']}" + (f" #{g['subdivision']}" if g["subdivision"] is not None else ""))
    print(f"  bounds: {np.round(lo, 4).tolist()} .. {np.round(hi, 4).tolist()}")
    return 0


def cmd_tessellate(args) -> int:
    if args.threads:
        set_num_threads(args.threads)
    t0 = time.perf_counter()
    scene = load(scene_path(args.scene), args.format)
    t1 = time.perf_counter()
    mesh = tessellate(scene, level=args.level)
    t2 = time.perf_counter()
    mesh.save(args.output)
    t3 = time.perf_counter()
    stats = {
        "scene": scene.source, "patches": len(scene), "output": args.output,
        "vertices": mesh.stats["vertices"], "triangles": mesh.stats["triangles"],
        "load_ms": (t1 - t0) * 1e3, "evaluate_ms": mesh.stats.get("evaluate_ms", 0.0),
        "tessellate_ms": (t2 - t1) * 1e3, "save_ms": (t3 - t2) * 1e3, "total_ms": (t3 - t0) * 1e3,
    }
    if args.json:
        print(json.dumps(stats, indent=2))
    else:
        print(f"wrote {args.output}: {stats['vertices']} vertices, {stats['triangles']} triangles from {len(scene)} patches")
        if args.stats:
            for k in ("load_ms", "evaluate_ms", "tessellate_ms", "save_ms", "total_ms"):
                print(f"  {k[:-3]:>10}: {stats[k]:8.2f} ms")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bezcore", description="Bezier-surface scenes: load, evaluate, tessellate.")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("info", help="version, SIMD kernels, threads, OpenCL devices")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_info)
    s = sub.add_parser("inspect", help="what a scene file holds")
    s.add_argument("scene", help="a .bv/.obj/.off file, or example:teapot")
    s.add_argument("--format", choices=["bv", "obj", "off"])
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_inspect)
    s = sub.add_parser("tessellate", help="write a triangle mesh (.obj or .ply)")
    s.add_argument("scene", help="a .bv/.obj/.off file, or example:teapot")
    s.add_argument("-o", "--output", required=True, help="mesh file: .obj or .ply")
    s.add_argument("--level", type=int, default=None, help="segments per patch side (default: group hints, else 16)")
    s.add_argument("--format", choices=["bv", "obj", "off"])
    s.add_argument("--threads", type=int, default=0)
    s.add_argument("--stats", action="store_true", help="print timings")
    s.add_argument("--json", action="store_true", help="print the statistics as JSON")
    s.set_defaults(func=cmd_tessellate)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (BezcoreError, OSError, ValueError) as exc:
        print(f"bezcore: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
