"""Adaptive tessellation: only as many triangles as a view (or a world tolerance) needs, no
cracks, patches off-screen (and, when asked, facing away) culled. The C++ core does the work
(cpp/src/tess/); this module turns a Camera into the numbers it needs and gathers the buckets
into one Mesh. docs/TESSELLATION.md has the bounds and the stitching rule."""
from __future__ import annotations

import math
import numbers
import time
import warnings

import numpy as np

from . import _core
from .arguments import MAX_SEGMENTS, MAX_SIDE, switch, thread_count
from .camera import Camera, bounding_sphere, mul
from .errors import PrecisionWarning
from .vertex_rounding import WARN_SHARE, screen_rounding, world_rounding
from .point_bounds import point_bounds
from .scene import Scene, triangle_degree

#: Segments per edge or interior direction at most (a hull at the near plane would ask for more).
MAX_LEVEL = 256
_INT32_MAX = np.iinfo(np.int32).max
#: split="auto": patches are cut into 2 x 2 (then 4 x 4, ...) sub-patches while those not culled
#: average at least this many triangles (32 grid cells), as long as the triangle count falls
#: (docs/TESSELLATION.md, "Sub-patches": every cut from such sub-patches measured there saved
#: triangles; from coarser ones some added up to a quarter more, for several times the time).
AUTO_SPLIT_TRIANGLES = 64
#: split="auto" cuts a patch into at most this many sub-patches per side (split='s own limit).
AUTO_SPLIT_MAX = 64
#: ... and tries no k that makes more sub-patches than this over the scene's patches:
#: each is cut and tested for culling even where few are kept (the teapot's 32 patches at k = 32
#: make 32,768; at k = 64, 131,072 took 1.8 to 3.9 s from close by).
AUTO_SPLIT_SUB_PATCHES = 1 << 15
#: ... a cubic sub-triangle counting as this many, one of degree d as (d / 3)^2 times that (at
#: least 1): a sub-triangle's cut and bounds cost 3 to 12 times a bicubic sub-patch's at degree
#: 3, and 14 times at 6, 70 at 12, 330 at 32 (docs/TESSELLATION.md, "Sub-patches"), so the cap
#: holds a trial to about the same time.
AUTO_SPLIT_TRIANGLE_WEIGHT = 8


def auto_split_weight(bucket) -> int:
    """What one sub-patch of `bucket` counts against AUTO_SPLIT_SUB_PATCHES: 1 for a tensor
    patch, AUTO_SPLIT_TRIANGLE_WEIGHT (d / 3)^2 (rounded, at least 1) for a triangle of degree d."""
    if not bucket.triangular:
        return 1
    d = triangle_degree(bucket.points.shape[1])
    return max(1, round(AUTO_SPLIT_TRIANGLE_WEIGHT * (d / 3) ** 2))
#: Sides with the same end points whose control points (at one degree) lie within this fraction
#: of the lower degree's curve's size of each other are tessellated as one curve (join_sides):
#: a degree-elevated copy of a side, or one written with fewer digits (cubeg2.bv's 48 sides
#: between its cubic and quintic patches are up to 8.2e-7 apart, 9.5e-6 of their size).
JOIN_TOLERANCE = 1e-4
#: ... at most this (beyond it, sides that are not one curve could be taken for one).
JOIN_TOLERANCE_MAX = 1e-2
#: Samples per patch side for view_bounds: the grid of the uniform default level (16 segments).
BOUNDS_GRID = 17


def view_bounds(scene: Scene, threads=None):
    """Bounds (lo, hi) of the surface sampled on a 17 x 17 grid per patch (and the polyhedra's
    vertices): what render frames, lights and places the ground by. They do not depend on how
    the scene is tessellated or culled, so culling cannot change the image. `threads`: as for
    evaluate (the caller's count, so tessellate(threads=1) starts no other thread)."""
    from .evaluation import evaluate, evaluate_triangles

    pts = [p.vertices for p in scene.polyhedra if len(p.vertices)]
    for b in scene.buckets:
        fn = evaluate_triangles if b.triangular else evaluate
        pts.append(fn(b.control_points(np.float32), grid=BOUNDS_GRID, dtype=np.float32, threads=threads).points)
    if not pts:
        raise ValueError("an empty scene has no bounds")
    lo, hi = point_bounds(pts)
    return lo.astype(np.float64), hi.astype(np.float64)


def framed_bounds(scene: Scene, threads=None):
    """view_bounds, or for a scene with no points (a polyhedron of none, empty buckets) the box
    -1..1 that render frames then: the CLI frames such a scene as render does."""
    if not scene.has_points():
        return -np.ones(3), np.ones(3)
    return view_bounds(scene, threads)


def camera_view(camera: Camera, width: int, height: int, near: float, tolerance_px: float) -> dict:
    """What the core needs of a view: world->view and world->clip (Camera's own matrices), the
    near plane, the focal length in pixels and the tangents of the half angles, read off the
    projection (an error e at view depth z moves a projected point by at most
    e * f_px * sqrt(1 + (x/z)^2 + (y/z)^2) / z pixels)."""
    view = camera.view_matrix()
    proj = camera.projection(width / height, near)
    return {"world_to_view": np.ascontiguousarray(view), "world_to_clip": np.ascontiguousarray(mul(proj, view)),
            "near": float(near), "f_px": proj[1, 1] * height / 2, "tan_x": 1.0 / proj[0, 0],
            "tan_y": 1.0 / proj[1, 1], "tolerance_px": float(tolerance_px), "eye": camera.eye.tolist()}


#: The largest |coordinate| of a camera's eye and target in the adaptive mode: the view's
#: distances are squared in float64 (a camera 1e300 away overflowed them: the near plane became
#: infinite and the mesh 16 triangles, silently).
MAX_CAMERA_COORDINATE = 2.0**500


def tessellate_adaptive(scene: Scene, camera=None, width=1024, height=768, *, tolerance_px=0.5, tolerance=None,
                        cull=True, two_sided=True, off_view=None, max_level=MAX_LEVEL, split="auto", threads=None,
                        near=None, warn_rounding=True, dtype=np.float32, tight_bounds=True,
                        join_tolerance=JOIN_TOLERANCE):
    """Adaptive tessellation of `scene` for `camera` at `width` x `height` within `tolerance_px`
    pixels, or (camera None) within `tolerance` scene units, vertices and normals of `dtype`
    (float32 or float64). See bezcore.tessellate.
    `warn_rounding`: a PrecisionWarning where the stored vertices may move by a share of the
    tolerance (_rounding); False (render) measures the rounding in scene units only.
    `tight_bounds`: polynomial nets on screen bounded by the quotient rule's exact numerators
    too (fewer triangles, about twice the time; False: the quotient bound alone, render's; the
    interiors and strips of triangular patches take the numerators either way, so for them it
    changes the sides only).
    `join_tolerance`: sides shared with other control points are joined within this fraction of
    the curve's size (join_sides)."""
    from .mesh import Mesh, append_polyhedra

    t0 = time.perf_counter()
    nthreads = thread_count(threads)
    dtype = np.dtype(dtype)
    if dtype not in (np.float32, np.float64):
        raise ValueError(f"dtype must be float32 or float64, got {dtype}")
    if camera is not None:
        if not isinstance(camera, Camera):
            raise TypeError(f"camera must be a bezcore.Camera, got {type(camera).__name__}")
        far = max(float(np.max(np.abs(camera.eye))), float(np.max(np.abs(camera.target))))
        if not far <= MAX_CAMERA_COORDINATE:
            raise ValueError(f"the camera is at coordinates of {far:.3g}; an adaptive view takes at most "
                             f"{MAX_CAMERA_COORDINATE:.3g} (2^500: the view's distances are squared in float64)")
        for name, v in (("width", width), ("height", height)):
            if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not (1 <= v <= MAX_SIDE):
                raise ValueError(f"{name} must be an integer between 1 and {MAX_SIDE}, got {v!r}")
        if tolerance is not None:
            raise ValueError("give a camera (with tolerance_px) or a world tolerance=, not both")
        checked_tolerance_px(tolerance_px)
        if near is None:
            center, radius = bounding_sphere(*framed_bounds(scene, nthreads or None))
            near = camera.near_for(center, radius)
        cam = camera_view(camera, int(width), int(height), near, tolerance_px)
        tol = 0.0
    else:
        cam, tol = None, checked_world_tolerance(tolerance)
        for b in scene.buckets:  # an EvaluationError beyond float32's range, as view_bounds
            b.control_points(np.float32)  # raises with a camera (it evaluates that copy)
    off_view = checked_off_view(off_view, cull)
    switch(tight_bounds, "tight_bounds")
    if not (isinstance(max_level, (int, np.integer)) and 1 <= max_level <= MAX_SEGMENTS):
        raise ValueError(f"max_level must be an integer between 1 and {MAX_SEGMENTS}, got {max_level!r}")

    if split != "auto" and not (isinstance(split, (int, np.integer)) and not isinstance(split, bool)
                                and 1 <= split <= 64 and split & (split - 1) == 0):
        raise ValueError(f"split must be 'auto' or a power of two from 1 to 64, got {split!r}")
    coarse = cam is not None and off_view != "exact"
    off_tolerance = float(off_view) if coarse and off_view != "coarse" else math.inf
    joins = join_sides(scene, join_tolerance)

    def run(k, culling):
        return _buckets(scene, cam, tol, max_level, culling, culling and not two_sided, coarse, off_tolerance, k,
                        nthreads, dtype == np.float64, bool(tight_bounds), joins)

    if split == "auto":
        # With the parts off the view coarse, the choice is made with culling on: what lies off
        # the view costs next to nothing either way, and render's image must not depend on
        # culling. Held to a tolerance, the parts off the view cost in full, so they count.
        choose_culled = cull or (coarse and off_view == "coarse")
        k, parts = 1, run(1, choose_culled)
        tried = {1: parts["triangles"]}
        # (not while a patch is clamped at the near plane in a mesh kept whole and held to a
        # tolerance: its sub-patches there are capped again, none culled, so cutting multiplies
        # triangles; a patch capped in front of it, by a loose bound, is tried: cut, its bounds
        # tighten). Triangles dropped as facing away count: the grids they were cut from are
        # as fine, and the rule is about the sub-patches' size.
        patches = sum(b.count * auto_split_weight(b) for b in scene.buckets)
        while (k < AUTO_SPLIT_MAX and patches * (2 * k) ** 2 <= AUTO_SPLIT_SUB_PATCHES
               and (parts["triangles"] + parts["totals"]["back_faces_dropped"])
               >= AUTO_SPLIT_TRIANGLES * max(1, parts["totals"]["sub_patches_kept"])
               and (choose_culled or parts["totals"]["near_clamped"] == 0)):
            finer = run(2 * k, choose_culled)
            tried[2 * k] = finer["triangles"]
            if finer["triangles"] >= parts["triangles"]:
                break
            k, parts = 2 * k, finer
        if choose_culled and not cull:
            parts = run(k, False)
    else:
        k, tried = int(split), None
        parts = run(k, cull)
    verts, norms, tris, pids, uvs = parts["verts"], parts["norms"], parts["tris"], parts["pids"], parts["uvs"]
    edge_levels, interior_levels, uniform_levels = parts["edge_levels"], parts["interior_levels"], parts["uniform_levels"]
    kept_uniform, totals, nvert = parts["kept_uniform"], parts["totals"], parts["nvert"]
    npatch = sum(b.count for b in scene.buckets)
    nvert = append_polyhedra(scene, nvert, dtype, verts, norms, tris, pids, uvs)
    if nvert > _INT32_MAX:
        raise ValueError("the mesh would have more than 2^31 vertices; raise the tolerance")
    if verts:
        mesh = Mesh(_joined(verts), _joined(norms), _joined(tris).astype(np.int32, copy=False),
                    _joined(pids), uv=_joined(uvs))
    else:
        mesh = Mesh(np.zeros((0, 3), dtype), np.zeros((0, 3), dtype), np.zeros((0, 3), np.int32),
                    np.zeros(0, np.int32), uv=np.zeros((0, 2), np.float32))
    mesh.stats = {"mode": "adaptive", "vertices": int(len(mesh.vertices)), "triangles": int(len(mesh.triangles)),
                  "patches": int(npatch), "patches_culled": int(totals["culled_frustum"] + totals["culled_backface"]),
                  **{k: int(v) for k, v in totals.items()},
                  "tolerance_px": None if camera is None else float(tolerance_px),
                  "tolerance": None if camera is not None else tol,
                  "off_view": off_view if camera is not None else None,
                  "split": k, "split_tried": tried,
                  "sides_joined": joins["joined"], "corners_moved": len(joins["corner_moves"]),
                  "join_gap": joins["gap"], "join_gap_ratio": joins["gap_ratio"],
                  "edge_levels": edge_levels, "interior_levels": interior_levels,
                  "uniform_levels": uniform_levels, "uniform_level": _scene_uniform_level(kept_uniform),
                  **_rounding(mesh, cam, tol, off_tolerance, warn_rounding),
                  "total_ms": (time.perf_counter() - t0) * 1e3}
    return mesh


def _rounding(mesh, cam, tol, off_tolerance, warn):
    """The stats of the rounding of the mesh's stored vertices (vertex_rounding.py): in scene
    units, and (with a camera, and `warn`) in pixels; a PrecisionWarning where it reaches WARN_SHARE of a
    tolerance the mesh is held to (the bounds certify the vertices as evaluated, in float64,
    not their float32 copies)."""
    world = world_rounding(mesh)
    # (render asks for no warning, and so for no measure on screen: its image is rasterized in
    # float32 anyway)
    px = None if cam is None or not warn else screen_rounding(mesh, cam, world, enough=WARN_SHARE * cam["tolerance_px"])
    over = []
    if px is not None and px >= WARN_SHARE * cam["tolerance_px"]:
        over.append(f"{px:.3g} px against the tolerance of {cam['tolerance_px']:g} px")
    limit = tol if cam is None else off_tolerance  # scene units: the world tolerance, off_view=U
    if math.isfinite(limit) and limit > 0 and world >= WARN_SHARE * limit:
        over.append(f"{world:.3g} scene units against {limit:g}")
    if over and warn:
        wider = "ask for dtype=np.float64 (bezcore tessellate --dtype float64), " if mesh.vertices.dtype == np.float32 else ""
        warnings.warn(f"{mesh.vertices.dtype} vertices: rounding can move the mesh by up to " + " and ".join(over)
                      + f", beyond the error its bounds certify (docs/LIMITS.md); {wider}move the scene nearer the "
                      "origin or raise the tolerance", PrecisionWarning, stacklevel=4)  # (tessellate's caller)
    return {"vertex_rounding": float(world), "vertex_rounding_px": None if px is None else float(px)}


def checked_tolerance_px(tolerance_px, name="tolerance_px"):
    """`tolerance_px` as a float, or ValueError: a positive finite number (not a bool). `name`
    is what the message calls it (the CLI's flag there)."""
    if isinstance(tolerance_px, bool) or not (isinstance(tolerance_px, numbers.Real) and math.isfinite(tolerance_px)
                                              and tolerance_px > 0):
        raise ValueError(f"{name} must be a positive number, got {tolerance_px!r}")
    return float(tolerance_px)


def checked_world_tolerance(tolerance, name="tolerance"):
    """`tolerance` (scene units) as a float, or ValueError: a positive finite number."""
    if isinstance(tolerance, bool) or not (isinstance(tolerance, numbers.Real) and math.isfinite(tolerance)
                                           and tolerance > 0):
        raise ValueError(f"{name} must be a positive number of scene units, got {tolerance!r}")
    return float(tolerance)


def checked_off_view(off_view, cull=True):
    """`off_view` as tessellate takes it: "coarse", "exact", or a positive number of scene
    units (None: coarse with `cull`, else exact)."""
    if off_view is None:
        return "coarse" if cull else "exact"
    if isinstance(off_view, str):
        if off_view in ("coarse", "exact"):
            return off_view
    elif isinstance(off_view, numbers.Real) and not isinstance(off_view, bool):
        if math.isfinite(off_view) and off_view > 0:
            return float(off_view)
    raise ValueError(f"off_view must be 'coarse', 'exact' or a positive number of scene units, got {off_view!r}")


def checked_join_tolerance(join_tolerance, name="join_tolerance"):
    """`join_tolerance` as a float, or ValueError: a number from 0 to JOIN_TOLERANCE_MAX (not a bool)."""
    if isinstance(join_tolerance, bool) or not (isinstance(join_tolerance, numbers.Real)
                                                and 0 <= join_tolerance <= JOIN_TOLERANCE_MAX):
        raise ValueError(f"{name} must be a number from 0 to {JOIN_TOLERANCE_MAX:g} (a fraction of a "
                         f"side's size), got {join_tolerance!r}")
    return float(join_tolerance)


def join_sides(scene: Scene, join_tolerance=JOIN_TOLERANCE) -> dict:
    """The sides of `scene`'s patches that share their end points with another's and lie within
    `join_tolerance` times the size of its curve (the diagonal of its control points' box) of
    it, its degree raised, joined to one curve, the lowest degree's (the core's join_sides;
    docs/TESSELLATION.md, "Joined sides"): {"buckets": per bucket None or the core's (side curves, degrees, points), "joined":
    the sides that take another's curve, "gap": the widest distance between such a side's
    control points and the curve's, or a moved corner and where it moved, in scene units,
    "gap_ratio": the widest over the curve's size, "joins": (J, 7) rows (bucket, patch in it,
    side; the same of the side whose curve it takes; 1 where the two run in opposite
    directions), "corner_moves": (M, 2, 3) float64, each point where joined sides' end points
    differed and the point every patch corner there takes instead (sorted by the first)}.
    Sides whose end points differ are joined too, after the others, where every control point
    is within the tolerance (end points rounded apart, or a rational side of one weight whose
    x w / w is not x). 0 joins only sides that are exact degree raisings."""
    join_tolerance = checked_join_tolerance(join_tolerance)
    parts = []
    for b in scene.buckets:
        pts = b.points_scaled  # (the float64 points, weights far from 1 scaled: the same surface)
        degu, degv = ((triangle_degree(pts.shape[1]),) * 2 if b.triangular else (pts.shape[1] - 1, pts.shape[2] - 1))
        parts.append((np.ascontiguousarray(pts), bool(b.triangular), int(degu), int(degv)))
    buckets, joins, gap, ratio, moves = _core.join_sides(parts, float(join_tolerance))
    return {"buckets": buckets, "joined": len(joins), "gap": float(gap), "gap_ratio": float(ratio), "joins": joins,
            "corner_moves": moves}


def _buckets(scene, cam, tol, max_level, cull_frustum, cull_backface, coarse_off_view, off_tolerance, split,
             nthreads, float64=False, screen_numerators=False, joins=None):
    """Every bucket of `scene` through the core with these options: the mesh parts, per-patch
    levels and the summed counts (tessellate_adaptive puts them together); `joins`: join_sides'."""
    verts, norms, tris, pids, uvs = [], [], [], [], []
    ordinals = [int(np.max(b.patch_index)) for b in scene.buckets if b.count] + [p.patch_index for p in scene.polyhedra]
    # per patch ordinal (polyhedra keep zeros): the levels chosen, 0 for a culled patch
    edge_levels = np.zeros((max(ordinals, default=-1) + 1, 4), np.int32)
    interior_levels = np.zeros((len(edge_levels), 2), np.int32)
    uniform_levels = np.zeros(len(edge_levels), np.int32)
    kept_uniform = []  # per bucket, the uniform levels of the patches not culled
    totals = {"culled_frustum": 0, "culled_backface": 0, "near_clamped": 0, "capped": 0, "unbounded": 0,
              "strips_uncertified": 0, "max_level": 0, "sub_patches_kept": 0, "back_faces_dropped": 0}
    nvert = 0
    for bi, b in enumerate(scene.buckets):
        pts = b.points_scaled  # (the float64 points, weights far from 1 scaled: the same surface)
        if b.triangular:
            degu = degv = triangle_degree(pts.shape[1])
        else:
            degu, degv = pts.shape[1] - 1, pts.shape[2] - 1
        nctrl, ndu, ndv = None, 0, 0
        if b.normals is not None:
            nctrl = np.ascontiguousarray(b.normals, np.float64)
            if b.triangular:
                ndu = ndv = triangle_degree(nctrl.shape[1])
            else:
                ndu, ndv = nctrl.shape[1] - 1, nctrl.shape[2] - 1
        r = _core.tessellate_adaptive(np.ascontiguousarray(pts), bool(b.triangular), int(degu), int(degv), nctrl,
                                      int(ndu), int(ndv), cam, tol, int(max_level), bool(cull_frustum),
                                      bool(cull_backface), bool(coarse_off_view), float(off_tolerance),
                                      int(split),
                                      nthreads, bool(float64), bool(screen_numerators),
                                      joins["buckets"][bi] if joins else None,
                                      joins["corner_moves"] if joins and len(joins["corner_moves"]) else None)
        if nvert + len(r["vertices"]) > _INT32_MAX:
            raise ValueError("the mesh would have more than 2^31 vertices; raise the tolerance")
        verts.append(r["vertices"])
        norms.append(r["normals"])
        uvs.append(r["uv"])
        tris.append(r["triangles"] + np.int32(nvert))  # int32: the sum fits (checked above)
        pids.append(np.asarray(b.patch_index, np.int32)[r["patch"]])
        nvert += len(r["vertices"])
        edge_levels[b.patch_index] = r["edge_levels"]
        interior_levels[b.patch_index] = r["interior_levels"]
        uniform_levels[b.patch_index] = r["uniform_levels"]
        kept_uniform.append(r["uniform_levels"][r["interior_levels"][:, 0] > 0])
        for k in totals:
            totals[k] = max(totals[k], r[k]) if k == "max_level" else totals[k] + r[k]
    return {"verts": verts, "norms": norms, "tris": tris, "pids": pids, "uvs": uvs, "edge_levels": edge_levels,
            "interior_levels": interior_levels, "uniform_levels": uniform_levels, "kept_uniform": kept_uniform,
            "totals": totals, "nvert": nvert, "triangles": int(sum(len(t) for t in tris))}


def _joined(parts):
    """The parts end to end; a single part as it is (the core's arrays are the caller's own)."""
    return parts[0] if len(parts) == 1 else np.concatenate(parts)


def _scene_uniform_level(kept):
    """The least uniform level the bounds certify for every patch kept (tessellate(scene,
    level=L) then stays within the tolerance on them), or None: no patch kept, or one that no
    level up to max_level certifies."""
    levels = np.concatenate(kept) if kept else np.zeros(0, np.int32)
    if len(levels) == 0 or np.any(levels == 0):
        return None
    return int(levels.max())


__all__ = ["tessellate_adaptive", "join_sides", "checked_join_tolerance", "JOIN_TOLERANCE", "view_bounds", "framed_bounds", "camera_view", "checked_off_view", "checked_tolerance_px", "checked_world_tolerance",
           "MAX_LEVEL"]
