"""The bezcore command line: `bezcore info`, `bezcore inspect SCENE`, `bezcore tessellate SCENE -o OUT`,
`bezcore render SCENE -o OUT.png`."""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
import warnings

import numpy as np

from . import examples
from .adaptive import checked_join_tolerance, checked_tolerance_px, checked_world_tolerance
from .arguments import MAX_SEGMENTS, MAX_SIDE, MAX_THREADS, integer, real
from .camera import DEFAULT_AZIMUTH, DEFAULT_ELEVATION, Camera
from .cli_streams import STREAM, is_terminal, output_aside, stdin_path
from .clipping import plane_problem
from .curvature_view import checked_range
from .errors import BezcoreError, ParseError
from .atomic_write import written_in_place
from .frame import image_format
from .info import info, set_num_threads
from .mesh import Mesh, tessellate
from .scene import load
from .highlight_lines import check_light_line, checked_step, checked_width
from .rendering import MAX_SSAO_SAMPLES
from .supersampling import MAX_SUPERSAMPLE


def scene_path(name: str) -> str:
    """A file path, or `example:NAME` for a scene shipped with bezcore."""
    return examples.path(name.split(":", 1)[1]) if name.startswith("example:") else name


SCENE_HELP = "a .bv/.obj/.off file or pipe, example:teapot, or - for standard input (with --format)"

#: what load expects of a name when no format is given (the start of its ParseError's `expected`)
_NAMED_FORMATS = "a .bv, .obj or .off file"


def _load_scene(args):
    """The scene argument: a file (a pipe too: a shell's <(...), a named FIFO), example:NAME, or
    - for standard input, which has no name to tell its format by: --format is needed."""
    path = scene_path(args.scene)
    if args.scene == "-":
        if args.format is None:
            raise ValueError("- reads the scene from standard input, which has no file name to tell its format: "
                             "give --format bv, obj or off")
        path = stdin_path()
    try:
        return load(path, args.format)
    except ParseError as exc:  # (load's message names its keyword, format=)
        if args.format is None and exc.line == 0 and exc.expected.startswith(_NAMED_FORMATS):
            raise ValueError(f"{exc.path}: expected {_NAMED_FORMATS} (or --format bv, obj or off), "
                             f"found {exc.found}") from None
        raise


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
    scene = _load_scene(args)
    ms = (time.perf_counter() - t0) * 1e3
    has_points = scene.has_points()
    lo, hi = scene.bounds() if has_points else (None, None)  # (a polyhedron of no vertices loads: it has none)
    d = {
        "source": scene.source, "patches": len(scene), "load_ms": ms,
        "buckets": [{"kind": b.kind.name, "degree": b.degree, "count": b.count} for b in scene.buckets],
        "polyhedra": [{"vertices": len(p.vertices), "faces": p.face_count} for p in scene.polyhedra],
        "groups": [{"name": g.name, "color": g.color, "subdivision": g.subdivision} for g in scene.groups],
        "bounds": [lo.tolist(), hi.tolist()] if has_points else None,
    }
    if args.json:
        print(json.dumps(d, indent=2))
        return 0
    print(f"{scene.source}: {len(scene)} patch{'' if len(scene) == 1 else 'es'}, loaded in {ms:.2f} ms")
    for b in d["buckets"]:
        print(f"  {b['count']:6d} x {b['kind']} degree {b['degree']}")
    for p in d["polyhedra"]:
        print(f"  polyhedron: {p['vertices']} vertices, {p['faces']} faces")
    for g in d["groups"]:
        print(f"  group '{g['name']}' colour {g['color']}" + (f" #{g['subdivision']}" if g["subdivision"] is not None else ""))
    print(f"  bounds: {np.round(lo, 4).tolist()} .. {np.round(hi, 4).tolist()}" if has_points
          else "  bounds: none (no points)")
    return 0


def _written(args, output):
    """The output's name in a report."""
    return "standard output" if args.stream is not None else output


def _check_folder(path, example):
    """ValueError where `path` names a folder (it ends in a separator, or is one: the image would
    have been written beside it, as FOLDER.png) or the folder it would be written in does not
    exist: found before the work, not after it. `example` is a file name to suggest."""
    name = os.fsdecode(path)
    if os.path.isdir(name):
        raise ValueError(f"cannot write {name!r}: it is a folder; give a file name, such as "
                         f"{os.path.join(name, example)!r}")
    if name.endswith(tuple(filter(None, (os.sep, os.altsep)))):
        raise ValueError(f"cannot write {name!r}: no folder {os.path.abspath(name)!r}, and a file name has no "
                         "separator at its end")
    folder = os.path.dirname(os.path.abspath(name))
    if not os.path.isdir(folder):
        raise ValueError(f"cannot write {name!r}: no folder {folder!r}")


def _unnamed(args) -> bool:
    """-o is standard output (-, /dev/stdout), or a device or a pipe (/dev/null, a FIFO), which
    is written into as it is: --output-format names the format there, else the name's suffix
    (a FIFO view.jpg), else the default. A terminal is refused, as standard output on one is."""
    if args.stream is None and is_terminal(args.output):
        raise ValueError(f"-o {args.output} is a terminal, which would show the bytes as text: give a file name, "
                         "or - and redirect or pipe standard output")
    return args.stream is not None or written_in_place(args.output)


def _suffix(args) -> str:
    """The output name's suffix without its dot, lower case ("" for - and names without one)."""
    return "" if args.output == STREAM else os.path.splitext(os.fsdecode(args.output))[1][1:].lower()


def _mesh_format(args):
    """The format of tessellate's output: for standard output, a device or a pipe,
    --output-format, the suffix's or obj; else the file name's suffix (None); checked before the
    work, not after it."""
    if _unnamed(args):
        fmt = args.output_format or _suffix(args) or "obj"
        if fmt not in ("obj", "ply"):
            raise ValueError(f"cannot save {args.output!r}: a .{fmt} name; give --output-format obj or ply")
        return fmt
    if args.output_format is not None:
        raise ValueError("--output-format applies to -o - and to devices and pipes (a file's suffix, .obj or .ply, "
                         "names its format)")
    _check_folder(args.output, "mesh.obj")
    if os.path.splitext(os.fsdecode(args.output))[1].lower() not in (".obj", ".ply"):  # (as Mesh.save reads it)
        raise ValueError(f"cannot save {args.output!r}: expected a .obj or .ply file name (or - for standard output)")
    return None


def cmd_tessellate(args) -> int:
    mesh_format = _mesh_format(args)
    _check_numbers(args)
    if args.threads:
        set_num_threads(args.threads)
    view_given = args.tolerance is not None or args.camera is not None or args.azimuth is not None \
        or args.elevation is not None
    if sum([args.level is not None, view_given, args.world_tolerance is not None]) > 1:
        raise ValueError("give one of --level, a view (--tolerance/--camera/--azimuth/--elevation) and "
                         "--world-tolerance")
    view_only = [flag for flag, given in (("--size", args.size is not None), ("--no-cull", args.no_cull),
                                          ("--off-view", args.off_view is not None),
                                          ("--[no-]tight-bounds", args.tight_bounds is not None)) if given]
    if view_only and not view_given:
        raise ValueError(f"{', '.join(view_only)} appl{'y' if len(view_only) > 1 else 'ies'} to a view: give "
                         "--tolerance, --camera, --azimuth or --elevation too")
    if args.split is not None and not (view_given or args.world_tolerance is not None):
        raise ValueError(f"--split {args.split} applies to adaptive tessellation" + (
            " (not with --level)" if args.level is not None else ": give a view (--tolerance, --camera, --azimuth "
            "or --elevation) or --world-tolerance too"))
    split = "auto" if args.split is None else args.split
    t0 = time.perf_counter()
    scene = _load_scene(args)
    t1 = time.perf_counter()
    if view_given:
        width, height = args.size or (1024, 768)
        mesh = tessellate(scene, _camera(args, scene, width, height), width, height,
                          tolerance_px=0.5 if args.tolerance is None else args.tolerance, cull=not args.no_cull,
                          off_view=args.off_view, split=split,
                          tight_bounds=True if args.tight_bounds is None else args.tight_bounds,
                          join_tolerance=args.join_tolerance, dtype=args.dtype)
    elif args.world_tolerance is not None:
        mesh = tessellate(scene, tolerance=args.world_tolerance, split=split, join_tolerance=args.join_tolerance,
                          dtype=args.dtype)
    else:
        mesh = tessellate(scene, level=args.level, join_tolerance=args.join_tolerance, dtype=args.dtype)
    t2 = time.perf_counter()
    if args.weld:
        mesh = mesh.weld()
        _, uses = mesh.edge_uses()
    tw = time.perf_counter()
    if args.stream is not None:
        mesh.save(args.stream, format=mesh_format)
        args.stream.flush()
    else:
        mesh.save(args.output, format=mesh_format)
    t3 = time.perf_counter()
    stats = {
        "scene": scene.source, "patches": len(scene), "output": args.output,
        "vertices": len(mesh.vertices), "triangles": len(mesh.triangles),
        "load_ms": (t1 - t0) * 1e3, "evaluate_ms": mesh.stats.get("evaluate_ms", 0.0),
        "tessellate_ms": (t2 - t1) * 1e3, "save_ms": (t3 - tw) * 1e3, "total_ms": (t3 - t0) * 1e3,
        "mode": mesh.stats.get("mode"), "sides_joined": mesh.stats.get("sides_joined", 0),
        "corners_moved": mesh.stats.get("corners_moved", 0), "join_gap": mesh.stats.get("join_gap", 0.0),
    }
    if args.weld:
        w = mesh.stats["weld"]
        stats.update({"welded_from": w["from_vertices"], "dropped_triangles": w["dropped_triangles"],
                      "creases": w["creases"], "open_edges": int(np.sum(uses == 1)),
                      "edges_over_two": int(np.sum(uses > 2)), "weld_ms": (tw - t2) * 1e3})
    if mesh.stats.get("mode") == "adaptive":
        stats.update({k: mesh.stats[k] for k in ("patches_culled", "max_level", "uniform_level", "tolerance_px",
                                                  "tolerance", "off_view", "split", "capped", "near_clamped", "unbounded",
                                                  "strips_uncertified", "vertex_rounding", "vertex_rounding_px")})
    if args.json:
        print(json.dumps(stats, indent=2))
    else:
        certified = (f"uniform level the bounds certify: {stats['uniform_level']}" if stats.get("uniform_level")
                     else "no uniform level certified: a patch's level capped, or no patch kept")
        print(f"wrote {_written(args, args.output)}: {stats['vertices']} vertices, {stats['triangles']} triangles from {len(scene)} "
              f"patch{'' if len(scene) == 1 else 'es'}"
              + (f" (adaptive, {stats['patches_culled']} culled, levels up to {stats['max_level']}; {certified})"
                 if stats["mode"] == "adaptive" else ""))
        if args.weld:
            print(f"  welded from {stats['welded_from']} vertices (equal positions merged"
                  + (f"; {stats['dropped_triangles']} triangles of no area dropped" if stats["dropped_triangles"] else "")
                  + "): " + (f"{stats['open_edges']} edges of one triangle (the surface's boundary, or cracks)"
                             + (f", {stats['edges_over_two']} of more than two (surfaces that touch along a curve)"
                                if stats["edges_over_two"] else "") if stats["triangles"] else "an empty mesh"))
            if stats["creases"]:
                print(f"  {stats['creases']} welded positions joined normals more than {Mesh.CREASE_DEGREES:g} degree "
                      "apart (a crease): each takes one patch's normal; write the mesh unwelded to keep both")
        if stats["sides_joined"] or stats["corners_moved"]:  # (grids of other levels copy no row, but move)
            moved = stats["corners_moved"]
            print(f"  {stats['sides_joined']} sides shared as other control points joined to one curve"
                  + (f", {moved} corner point{'s' if moved != 1 else ''} moved onto a neighbour's" if moved else "")
                  + f" (at most {stats['join_gap']:.3g} scene units apart)")
        uncertified = ("capped", "near_clamped", "unbounded", "strips_uncertified")
        if stats["mode"] == "adaptive" and sum(stats[k] for k in uncertified):
            print(f"  not certified within the tolerance: {stats['capped']} patches capped at max_level, "
                  f"{stats['near_clamped']} reaching the near plane, {stats['unbounded']} without a bound, "
                  f"{stats['strips_uncertified']} with a strip its bound does not certify (docs/LIMITS.md)")
        if args.stats:
            for k in ("load_ms", "evaluate_ms", "tessellate_ms", "weld_ms", "save_ms", "total_ms"):
                if k == "weld_ms" and not args.weld:
                    continue
                if k == "evaluate_ms" and stats["mode"] == "adaptive":
                    continue  # evaluation is inside the adaptive tessellation's time
                print(f"  {k[:-3]:>10}: {stats[k]:8.2f} ms")
    return 0


#: The numeric flags (argparse's dest) and the API's check of each: `check(value, flag)` raises
#: with the flag's name in the message, before any work.
_NUMBER_CHECKS = (
    ("level", lambda v, flag: integer(v, flag, 1, MAX_SEGMENTS)),
    ("tolerance", checked_tolerance_px),
    ("world_tolerance", checked_world_tolerance),
    ("join_tolerance", checked_join_tolerance),
    ("supersample", lambda v, flag: integer(v, flag, 1, MAX_SUPERSAMPLE)),
    ("shadow_size", lambda v, flag: integer(v, flag, 1, MAX_SIDE)),
    ("ssao_samples", lambda v, flag: integer(v, flag, 1, MAX_SSAO_SAMPLES)),
    ("highlight_step", checked_step),
    ("highlight_width", checked_width),
    ("highlight_line", lambda v, flag: check_light_line((v[:3], v[3:]), flag)),
    ("curvature_range", checked_range),
    ("azimuth", real),
    ("elevation", real),
    ("frames", lambda v, flag: _at_least_one(v, flag)),
    ("threads", lambda v, flag: _at_most_max_threads(v, flag)),
)


def _at_most_max_threads(value, flag):  # (set_num_threads' rule: 0 or less is the default)
    if value > MAX_THREADS:
        raise ValueError(f"{flag} must be at most {MAX_THREADS} (0 or less: the default), got {value}")


def _at_least_one(value, flag):
    if value < 1:
        raise ValueError(f"{flag} must be at least 1, got {value}")


def _check_numbers(args):
    """Every numeric flag the command has, by the checks render and tessellate make, but named
    as the flag (their messages said tolerance_px, join_tolerance, ...); --camera and --clip are
    checked whole, their messages led by the flag."""
    for dest, check in _NUMBER_CHECKS:
        value = getattr(args, dest, None)
        if value is not None:
            check(value, "--" + dest.replace("_", "-"))
    if getattr(args, "camera", None) is not None and (args.azimuth is not None or args.elevation is not None):
        raise ValueError("--azimuth and --elevation frame the scene from a direction; --camera is a view of its "
                         "own: give one or the other")
    if getattr(args, "camera", None) is not None:
        _fixed_camera(args.camera)
    for plane in getattr(args, "clip", None) or ():
        if plane_problem(plane):
            raise ValueError(f"--clip {','.join(f'{v:g}' for v in plane)}: the plane {plane_problem(plane)}")


def _fixed_camera(numbers):
    """The Camera of --camera EX,EY,EZ,TX,TY,TZ[,FOV] (its messages led by the flag)."""
    if len(numbers) not in (6, 7):
        raise ValueError(f"--camera wants EX,EY,EZ,TX,TY,TZ[,FOV], got {len(numbers)} "
                         f"number{'' if len(numbers) == 1 else 's'}")
    try:
        return Camera(numbers[:3], numbers[3:6], fov=numbers[6] if len(numbers) == 7 else 40.0)
    except ValueError as exc:
        raise ValueError(f"--camera: {exc}") from None


def _camera(args, scene, width, height, azimuth=None):
    """The view of --camera EX,EY,EZ,TX,TY,TZ[,FOV], or the scene framed from --azimuth/--elevation."""
    from .adaptive import framed_bounds

    if args.camera is not None:
        return _fixed_camera(args.camera)
    az = azimuth if azimuth is not None else (args.azimuth if args.azimuth is not None else DEFAULT_AZIMUTH)
    el = args.elevation if args.elevation is not None else DEFAULT_ELEVATION
    return Camera.frame(framed_bounds(scene), azimuth=az, elevation=el, aspect=width / height)


def _numbers(text):
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"wants comma-separated numbers, got {text!r}") from None


def _size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--size wants WxH, e.g. 1024x768; got {text!r}") from None
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise argparse.ArgumentTypeError(f"--size wants each side from 1 to {MAX_SIDE} pixels, got {text!r}")
    return w, h


def _split(text):
    if text == "auto":
        return text
    try:
        k = int(text)
    except ValueError:
        k = 0
    if not (1 <= k <= 64 and k & (k - 1) == 0):
        raise argparse.ArgumentTypeError(f"--split wants auto or a power of two from 1 to 64; got {text!r}")
    return k


def _off_view(text):
    if text in ("coarse", "exact"):
        return text
    try:
        u = float(text)
    except ValueError:
        u = math.nan
    if not (math.isfinite(u) and u > 0):
        raise argparse.ArgumentTypeError(f"--off-view wants coarse, exact or a positive number of scene units; "
                                         f"got {text!r}")
    return u


def _range(text):
    try:
        lo, hi = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--curvature-range wants LO,HI, e.g. -1,0.5; got {text!r}") from None
    return lo, hi


def _numbered(path, k, n):
    """OUT.png -> OUT_0007.png for frame k of a turntable of n; a name without a suffix is PNG
    (OUT -> OUT.png, or OUT_0007.png)."""
    stem, ext = os.path.splitext(path)
    if n == 1:
        return path if ext else path + ".png"  # (a dot in a directory's name is not the suffix)
    return f"{stem}_{k:0{max(4, len(str(n - 1)))}d}{ext or '.png'}"


def _image_format(args):
    """The format of render's output: --output-format (PNG by default) for one image to -o - or a
    device or pipe; else each numbered file name's suffix (None); checked before the work, not
    after it."""
    if _unnamed(args):
        where = "standard output" if args.stream is not None else repr(os.fsdecode(args.output))
        if args.frames > 1:
            raise ValueError(f"-o {args.output} writes one image to {where}: --frames needs a file name to number")
        return image_format(None, alpha=args.transparent, format=args.output_format or _suffix(args) or "png",
                            name=where)
    if args.output_format is not None:
        raise ValueError("--output-format applies to -o - and to devices and pipes (a file's suffix names its format: "
                         ".png, .jpg, .tif, ...)")
    _check_folder(args.output, "image.png")
    for k in {0, args.frames - 1}:
        image_format(_numbered(args.output, k, args.frames), alpha=args.transparent)
    return None


def cmd_render(args) -> int:
    from .rendering import render

    _check_numbers(args)
    if args.threads:
        set_num_threads(args.threads)
    if args.frames > 1 and args.camera is not None:
        raise ValueError("--frames turns the view about the scene from --azimuth; --camera is one fixed view")
    image_fmt = _image_format(args)
    _check_render_options(args)
    t0 = time.perf_counter()
    scene = _load_scene(args)
    load_ms = (time.perf_counter() - t0) * 1e3
    width, height = args.size
    # a uniform level: one mesh for every frame; otherwise each frame is tessellated for its view
    mesh = tessellate(scene, level=args.level, join_tolerance=args.join_tolerance) if args.level is not None else None
    quality = {"ground": args.ground, "mesh": mesh, "transparent": args.transparent}
    for name, value in (("tolerance_px", args.tolerance), ("split", args.split), ("off_view", args.off_view),
                        ("tight_bounds", args.tight_bounds)):  # (None: render's default)
        if value is not None:
            quality[name] = value
    if mesh is None:  # (with --level the mesh above took it)
        quality["join_tolerance"] = args.join_tolerance
    for name in ("supersample", "shadow_size", "pcf", "ssao_samples"):  # (None: render's default)
        if getattr(args, name) is not None:
            quality[name] = getattr(args, name)
    quality.update(curvature_range=args.curvature_range, curvature_style=args.curvature_style or "color",
                   legend=not args.no_legend)
    quality.update(_analysis_settings(args))
    records = []
    for k in range(args.frames):
        az = (DEFAULT_AZIMUTH if args.azimuth is None else args.azimuth) + 360.0 * k / args.frames
        cam = _camera(args, scene, width, height, azimuth=az)
        frame = render(scene, width, height, camera=cam, ssao=not args.no_ssao, shadows=not args.no_shadows,
                       view=args.view, anaglyph=args.anaglyph, **quality)
        if args.stream is not None:
            out = args.output
            frame.save(args.stream, format=image_fmt)
            args.stream.flush()
        elif image_fmt is not None:  # (a device or a pipe, as it is named)
            out = args.output
            frame.save(out, format=image_fmt)
        else:
            out = _numbered(args.output, k, args.frames)
            frame.save(out)
        records.append({"output": out, "azimuth": az if args.camera is None else None, **frame.stats})
        image_size = frame.rgb.shape[1], frame.rgb.shape[0]  # (the shadow map's view is shadow_size a side)
        if args.frames > 1 and not args.json:
            done = (k + 1) * 30 // args.frames
            print(f"\rrendering [{'#' * done}{'.' * (30 - done)}] {k + 1}/{args.frames}", end="", file=sys.stderr,
                  flush=True)
    if args.frames > 1 and not args.json:
        print(file=sys.stderr)
    total_ms = (time.perf_counter() - t0) * 1e3
    stats = {"scene": scene.source, "patches": len(scene), "triangles": records[-1]["triangles"],
             "load_ms": load_ms, "tessellate_ms": mesh.stats.get("total_ms", 0.0) if mesh is not None
             else records[-1]["ms"]["tessellate"], "total_ms": total_ms, "frames": records}
    if args.json:
        print(json.dumps(stats, indent=2))
        return 0
    last = records[-1]
    print(f"wrote {_written(args, last['output']) if args.frames == 1 else str(args.frames) + ' frames'}: "
          f"{image_size[0]}x{image_size[1]}, "
          f"{stats['triangles']} triangles, {total_ms:.1f} ms")
    if args.stats:
        print(f"  {'load':>10}: {load_ms:8.2f} ms")
        print(f"  {'tessellate':>10}: {stats['tessellate_ms']:8.2f} ms")
        for name, ms in last["ms"].items():
            if name != "tessellate":
                print(f"  {name:>10}: {ms:8.2f} ms" + ("  (last frame)" if args.frames > 1 else ""))
    return 0


def _check_render_options(args):
    """Options given where they change nothing are refused, as tessellate's are: a user who
    asked for them expects an effect (--ssao-samples 0 was taken as the default, 16)."""
    curvature = args.view in ("gaussian", "mean", "max", "min")
    lines = args.view in ("highlight", "reflection")
    unused = [(flag, why) for flag, given, why in (
        ("--curvature-range", args.curvature_range is not None and not curvature, "the curvature views"),
        ("--curvature-style", args.curvature_style is not None and not curvature, "the curvature views"),
        ("--no-legend", args.no_legend and not curvature, "the curvature views"),
        ("--highlight-step", args.highlight_step is not None and not lines, "--view highlight or reflection"),
        ("--highlight-line", args.highlight_line is not None and not lines, "--view highlight or reflection"),
        ("--highlight-width", args.highlight_width is not None and not lines, "--view highlight or reflection"),
        ("--supersample", args.supersample is not None and args.view == "shadow_map",
         "the camera's views (not --view shadow_map, whose size is --shadow-size)"),
        ("--transparent", args.transparent and args.view == "shadow_map", "the camera's views (not --view shadow_map)"),
        *((flag, given and args.view == "shadow_map", "the camera's views (not --view shadow_map)")
          for flag, given in (("--anaglyph", args.anaglyph), ("--wireframe", args.wireframe),
                              ("--control-net", args.control_net), ("--bounding-box", args.bounding_box))),
        ("--no-shadows", args.no_shadows and args.view == "shadow_map",
         "the camera's views (--view shadow_map shows the shadow map itself)"),
        ("--transparent", args.transparent and args.anaglyph, "one eye's image (not --anaglyph: one alpha cannot "
         "hold both eyes)"),
        ("--shadow-size", args.shadow_size is not None and args.no_shadows, "shadows (not with --no-shadows)"),
        ("--pcf", args.pcf is not None and args.no_shadows, "shadows (not with --no-shadows)"),
        ("--ssao-samples", args.ssao_samples is not None and args.no_ssao, "SSAO (not with --no-ssao)"),
        *((flag, given and args.level is not None, "adaptive tessellation (not with --level)")
          for flag, given in (("--tolerance", args.tolerance is not None), ("--split", args.split is not None),
                              ("--off-view", args.off_view is not None),
                              ("--[no-]tight-bounds", args.tight_bounds is not None))),
    ) if given]
    if unused:
        raise ValueError("; ".join(f"{flag} applies to {why}" for flag, why in unused))
    for view, off, what in (("ao", args.no_ssao, "--no-ssao"), ("shadow", args.no_shadows, "--no-shadows")):
        if args.view == view and off:
            raise ValueError(f"--view {view} shows the {'SSAO pass' if view == 'ao' else 'shadow lookup'}, which "
                             f"{what} turns off")


def _floats(n, what):
    def parse(text):
        try:
            vals = [float(v) for v in text.split(",")]
        except ValueError:
            vals = []
        if len(vals) != n:
            raise argparse.ArgumentTypeError(f"{what} wants {n} comma-separated numbers, got {text!r}")
        return vals
    return parse


def _analysis_settings(args):
    """render() keywords of the analysis options (highlight lines, clipping, overlays)."""
    q = {"flip_normals": args.flip_normals, "control_net": args.control_net, "wireframe": args.wireframe,
         "bounding_box": args.bounding_box}
    if args.clip:
        q["clip"] = args.clip
    if args.highlight_step is not None:
        q["highlight_step"] = args.highlight_step
    if args.highlight_line is not None:
        q["highlight_line"] = (args.highlight_line[:3], args.highlight_line[3:])
    if args.highlight_width is not None:
        q["highlight_width"] = args.highlight_width
    return q


def _csv(kind):
    def parse(text):
        try:
            return [kind(v) for v in text.split(",") if v]
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a comma-separated list, got {text!r}") from None
    return parse


def cmd_bench_accuracy(args) -> int:
    from .bench import accuracy

    if not args.precision or any(p not in ("float32", "float64") for p in args.precision):
        raise ValueError(f"--precision takes float32 and/or float64, got {','.join(args.precision)!r}")
    if args.repeat < 1:
        raise ValueError(f"--repeat must be at least 1, got {args.repeat}")
    if args.json and not os.path.isdir(os.path.dirname(os.path.abspath(args.json))):
        raise ValueError(f"cannot write {args.json!r}: no folder {os.path.dirname(os.path.abspath(args.json))!r}")
    accuracy.check_chart_path(args.output)
    if not args.degrees or min(args.degrees) < 1 or max(args.degrees) > 56:
        raise ValueError("--degrees must be between 1 and 56")

    def progress(msg):
        if not args.quiet:
            print(f"  {msg}", file=sys.stderr, flush=True)

    if args.points < 1024:
        raise ValueError("--points must be at least 1024")
    res = accuracy.run(args.degrees, args.precision, args.output, args.json, repeat=args.repeat, progress=progress,
                       points=args.points)
    print(f"wrote {', '.join(res['charts'])}" + (f" and {args.json}" if args.json else ""))
    for r in res["throughput"]:
        print(f"  degree {r['degree']:2d} {r['method']:>12} {r['precision']}: {r['points_per_s'] / 1e6:9.2f} M points/s,"
              f" max error {r['max_rel_error']:.2e} x max|b|")
    for k, v in res["targets"].items():
        print(f"  {k}: {v}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="bezcore", description="Bezier-surface scenes: load, evaluate, tessellate.")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("info", help="version, SIMD kernels, threads, OpenCL devices")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_info)
    s = sub.add_parser("inspect", help="what a scene file holds")
    s.add_argument("scene", help=SCENE_HELP)
    s.add_argument("--format", choices=["bv", "obj", "off"])
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_inspect)
    s = sub.add_parser("tessellate", help="write a triangle mesh (.obj or .ply)")
    s.add_argument("scene", help=SCENE_HELP)
    s.add_argument("-o", "--output", required=True,
                   help="mesh file: .obj or .ply; - for standard output (then the report goes to standard error)")
    s.add_argument("--output-format", choices=["obj", "ply"], default=None,
                   help="the format written to -o - (standard output), a device or a named pipe (default: the "
                        "name's suffix, else obj)")
    s.add_argument("--level", type=int, default=None,
                   help="uniform: segments per patch side (default without a view: group hints, else 16)")
    s.add_argument("--tolerance", type=float, default=None, metavar="PX",
                   help="adaptive for a view: at most PX pixels from the surface on screen (default 0.5 with a view)")
    s.add_argument("--camera", type=_numbers, default=None, metavar="EX,EY,EZ,TX,TY,TZ[,FOV]",
                   help="the view for --tolerance: eye, target (and vertical field of view, default 40)")
    s.add_argument("--azimuth", type=float, default=None, help="the view for --tolerance: the scene framed from here")
    s.add_argument("--elevation", type=float, default=None)
    s.add_argument("--size", type=_size, default=None, help="the view's WxH pixels (default 1024x768)")
    s.add_argument("--no-cull", action="store_true", help="keep patches off-screen")
    s.add_argument("--off-view", type=_off_view, default=None, metavar="coarse|exact|U",
                   help="parts of patches outside the view: as coarse as the joins allow, held to the "
                        "tolerance too, or to the tolerance or U scene units, whichever is coarser "
                        "(default: coarse, exact with --no-cull)")
    s.add_argument("--split", type=_split, default=None, metavar="K",
                   help="adaptive: cut every patch into KxK sub-patches (K a power of two; a triangular "
                        "patch into the K^2 triangles of its lattice of step 1/K), "
                        "or auto (default): K doubled up to 64 while the sub-patches average 64 triangles or more "
                        "and the count falls")
    s.add_argument("--tight-bounds", action=argparse.BooleanOptionalAction, default=None,
                   help="adaptive with a view: bound polynomial patches on screen by the exact numerators too "
                        "(default on: fewer triangles for about twice the time)")
    s.add_argument("--world-tolerance", type=float, default=None, metavar="U",
                   help="adaptive without a view: at most U scene units from the surface")
    s.add_argument("--join-tolerance", type=float, default=1e-4, metavar="R",
                   help="sides shared as other control points (a degree-raised copy, fewer digits) are one curve "
                        "where they lie within R times its size (default 1e-4, at most 1e-2; 0: exact raisings only)")
    s.add_argument("--dtype", choices=["float32", "float64"], default="float32",
                   help="the mesh's vertices and normals, and the vertices written (default float32; float64 "
                        "keeps far-off scenes within the tolerance: OBJ with 17 digits, PLY double)")
    s.add_argument("--weld", action="store_true",
                   help="merge vertices of equal position (the patches' shared sides; Mesh.weld: normals and uv "
                        "the first patch's, triangles left with a repeated vertex dropped) and report the edges of "
                        "one triangle, where the surface is open, and the creases")
    s.add_argument("--format", choices=["bv", "obj", "off"])
    s.add_argument("--threads", type=int, default=0, metavar="N",
                   help=f"CPU threads, at most {MAX_THREADS} (default 0, or less: OpenMP's default, OMP_NUM_THREADS or every core)")
    s.add_argument("--stats", action="store_true", help="print timings")
    s.add_argument("--json", action="store_true", help="print the statistics as JSON")
    s.set_defaults(func=cmd_tessellate, stream_what="the mesh")
    s = sub.add_parser("render", help="render a shaded image (.png): shadows, SSAO, any buffer")
    s.add_argument("scene", help=SCENE_HELP)
    s.add_argument("-o", "--output", required=True, help="image file: .png, or any format Pillow infers from the suffix (.jpg, .tif, ...); a name without a suffix is PNG; with --frames, numbered; - for standard output (then the report goes to standard error)")
    s.add_argument("--output-format", default=None, metavar="FORMAT",
                   help="the image format written to -o - (standard output), a device or a named pipe: png, "
                        "jpeg, tiff, ... (Pillow's names; default: the name's suffix, else png)")
    s.add_argument("--size", type=_size, default=(1024, 768), help="WxH pixels (default 1024x768)")
    s.add_argument("--supersample", type=int, default=None, metavar="N",
                   help="antialiasing: N x N samples a pixel, averaged as light, 1 to 8 (default 1; the passes' "
                        "time and memory grow as N^2 or faster)")
    s.add_argument("--transparent", action="store_true",
                   help="a transparent background: an RGBA image (.png or .tif; also .webp, lossy, .tga, ...), each "
                        "pixel's opacity the share of it the surface or the ground covers, opaque under overlay "
                        "lines and the legend (with --supersample, edges partly opaque); not with --anaglyph")
    s.add_argument("--view", default="composite",
                   choices=["composite", "albedo", "normal", "depth", "position", "ao", "shadow", "shadow_map", "uv",
                            "gaussian", "mean", "max", "min", "highlight", "reflection"],
                   help="which buffer to show (uv: the patch parameters, u red, v green; gaussian, mean, max, min: "
                        "curvature, exact per pixel; highlight, reflection: stripes of light lines)")
    s.add_argument("--curvature-range", type=_range, default=None, metavar="LO,HI",
                   help="curvature views: the values at the ends of the colour map (default: 2nd-98th percentiles); "
                        "e.g. -1,0.5")
    s.add_argument("--curvature-style", choices=["color", "bands", "gray"], default=None,
                   help="curvature views: smooth colours (default), iso-bands or gray")
    s.add_argument("--no-legend", action="store_true", help="curvature views: no colour bar")
    s.add_argument("--anaglyph", action="store_true", help="red-cyan stereo")
    s.add_argument("--no-ssao", action="store_true")
    s.add_argument("--no-shadows", action="store_true")
    s.add_argument("--azimuth", type=float, default=None, help="degrees about the up axis (z), default -60; not with "
                   "--camera")
    s.add_argument("--elevation", type=float, default=None, help="degrees above the horizontal, default 25; not with "
                   "--camera")
    s.add_argument("--frames", type=int, default=1, help="a turntable of N frames")
    s.add_argument("--ground", action="store_true", help="add a ground plane for the shadows")
    s.add_argument("--level", type=int, default=None, help="uniform tessellation level (default: adaptive for the view)")
    s.add_argument("--tolerance", type=float, default=None, metavar="PX",
                   help="adaptive tessellation: at most PX pixels from the surface (default 0.5)")
    s.add_argument("--split", type=_split, default=None, metavar="K",
                   help="adaptive: cut every patch into KxK sub-patches (K a power of two, default 1; a "
                        "triangular patch into the K^2 triangles of its lattice of step 1/K), or auto: K doubled up to 64 while the sub-patches average 64 triangles or more "
                        "and the count falls")
    s.add_argument("--tight-bounds", action=argparse.BooleanOptionalAction, default=None,
                   help="adaptive: bound polynomial patches on screen by the exact numerators too (fewer "
                        "triangles, up to twice the tessellation time; default off)")
    s.add_argument("--off-view", type=_off_view, default=None, metavar="coarse|exact|U",
                   help="adaptive: parts of patches outside the view (default: coarse, or with shadows the "
                        "tolerance in shadow-map texels; with --anaglyph, each eye's own mesh; tessellate --off-view)")
    s.add_argument("--join-tolerance", type=float, default=1e-4, metavar="R",
                   help="sides shared as other control points (a degree-raised copy, fewer digits) are one curve "
                        "where they lie within R times its size (default 1e-4, at most 1e-2; 0: exact raisings only)")
    s.add_argument("--camera", type=_numbers, default=None, metavar="EX,EY,EZ,TX,TY,TZ[,FOV]",
                   help="eye, target (and vertical field of view); default: framed from --azimuth/--elevation")
    s.add_argument("--shadow-size", type=int, default=None, metavar="S",
                   help="shadow map S x S texels (default 2048)")
    s.add_argument("--pcf", type=int, default=None, choices=[1, 3, 5, 7],
                   help="shadow filter: PCF over N x N texels (default 3)")
    s.add_argument("--ssao-samples", type=int, default=None, metavar="N",
                   help="ambient occlusion samples per pixel, 1 to 256 (default 16)")
    s.add_argument("--highlight-step", type=float, default=None,
                   help="world units between highlight/reflection light lines (default 0.2 x the bounding radius)")
    s.add_argument("--highlight-line", type=_floats(6, "--highlight-line"), default=None, metavar="PX,PY,PZ,DX,DY,DZ",
                   help="the light line: a point and a direction in world space (default: above the scene, along x)")
    s.add_argument("--highlight-width", type=float, default=None, help="stripe width, a fraction of the step (0.25)")
    s.add_argument("--clip", type=_floats(4, "--clip"), action="append", default=[], metavar="A,B,C,D",
                   help="keep a*x + b*y + c*z + d >= 0 (a section view); repeatable")
    s.add_argument("--flip-normals", action="store_true", help="reverse every patch's orientation")
    s.add_argument("--control-net", action="store_true", help="draw each patch's control polygon")
    s.add_argument("--wireframe", action="store_true", help="draw the mesh's triangle edges")
    s.add_argument("--bounding-box", action="store_true", help="draw the scene's bounding box")
    s.add_argument("--format", choices=["bv", "obj", "off"])
    s.add_argument("--threads", type=int, default=0, metavar="N",
                   help=f"CPU threads, at most {MAX_THREADS} (default 0, or less: OpenMP's default, OMP_NUM_THREADS or every core)")
    s.add_argument("--stats", action="store_true", help="print the time of every pass")
    s.add_argument("--json", action="store_true", help="print the statistics as JSON")
    s.set_defaults(func=cmd_render, stream_what="the image")
    s = sub.add_parser("bench", help="benchmarks: speed against accuracy")
    bsub = s.add_subparsers(dest="bench", required=True)
    b = bsub.add_parser("accuracy", help="every evaluation method: throughput vs error, error vs condition (PNG + JSON)")
    b.add_argument("--degrees", type=_csv(int), default=[3, 5, 10, 20], help="patch degrees, e.g. 3,5,10,20")
    b.add_argument("--precision", type=_csv(str), default=["float32", "float64"], help="float32,float64")
    b.add_argument("-o", "--output", default="accuracy.png",
                   help="chart PNG (the condition chart goes to NAME_condition.png)")
    b.add_argument("--json", default=None, help="write every measured row as JSON")
    b.add_argument("--repeat", type=int, default=5, help="timing runs per row (best is kept)")
    b.add_argument("--points", type=int, default=1_000_000, help="grid points per row at degree 3 (fewer at higher degrees)")
    b.add_argument("--quiet", action="store_true", help="no progress lines")
    b.set_defaults(func=cmd_bench_accuracy)
    _negative_numbers_are_values(p)
    return p


#: an argument that starts with "-" and is numbers: a value, not an option (argparse's own rule
#: takes "-300" but not "-300,0,0", so --camera -300,0,0,0,0,0 failed with "expected one argument")
_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_NEGATIVE_NUMBERS = re.compile(rf"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?(?:,{_NUMBER})*$")


def _negative_numbers_are_values(parser):
    """`parser` and its subcommands' parsers read "-1,2,3" as a value (argparse's private
    matcher, which it asks before taking an argument for an option; no option of ours looks
    like a number)."""
    parser._negative_number_matcher = _NEGATIVE_NUMBERS
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                _negative_numbers_are_values(sub)


def _warning_line(message, category, filename, lineno, line=None):
    """Warnings as one line, "bezcore: warning: ...", not Python's file, line and source."""
    return f"bezcore: warning: {message}\n"


def _drop_stdout():
    """Standard output pointed at the null device: Python flushes it at exit, and would report a
    broken or full one again ("Exception ignored", status 120)."""
    try:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    except (OSError, ValueError):  # (a stdout without a file descriptor: nothing to flush)
        pass


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    shown, warnings.formatwarning = warnings.formatwarning, _warning_line
    try:
        with output_aside(args):
            return args.func(args)
    except BrokenPipeError as exc:
        if exc.filename is not None:  # (a named pipe given to -o, whose reader closed it early: said)
            print(f"bezcore: error: {exc}", file=sys.stderr)
            return 2
        # (bezcore inspect ... | head): the reader has all it wanted
        _drop_stdout()
        return 141  # as a process ended by SIGPIPE
    except MemoryError:
        print("bezcore: error: out of memory (a lower --level, a larger --tolerance or a smaller --size "
              "needs less)", file=sys.stderr)
        return 2
    except (BezcoreError, OSError, ValueError) as exc:
        if getattr(args, "stream", None) is not None:  # (what stdout's buffer still holds would fail again at exit)
            _drop_stdout()
        print(f"bezcore: error: {exc}", file=sys.stderr)
        return 2
    finally:
        warnings.formatwarning = shown  # (main called from Python leaves the process's own)


if __name__ == "__main__":
    sys.exit(main())
