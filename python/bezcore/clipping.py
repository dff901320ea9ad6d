"""Clipping planes: a tessellated mesh cut exactly against half-spaces, for section views.

A plane (a, b, c, d) keeps the points with a*x + b*y + c*z + d >= 0. Triangles wholly inside
stay, wholly outside go, and a triangle the plane crosses is split into the one or two
triangles of its inside part (winding kept), the new vertices on the crossed edges carrying
position, normal, (u, v) and per-vertex curvature linearly. Each new vertex is computed from its
edge's two endpoints in a canonical order (the endpoint with the lexicographically smaller
position first), so two patches that share an edge with bit-identical vertices get
bit-identical cut vertices: the section stays watertight.

Clipping the mesh, rather than pixels, means every pass (shadows, G-buffer, SSAO) sees the cut
surface; the inside of a cut closed surface shows its back faces (lit two-sided by default;
culled with two_sided=False).
"""
from __future__ import annotations

import numpy as np


def check_planes(planes):
    """A list of (a, b, c, d) float64 rows: finite, with a non-zero normal (a, b, c)."""
    if planes is None:
        return np.zeros((0, 4))
    try:
        arr = np.asarray(planes, dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"clip must be a list of (a, b, c, d) planes, got {planes!r}") from None
    if arr.ndim == 1 and arr.shape == (4,):
        arr = arr[None]
    if arr.size == 0:  # clip=[]: no plane
        arr = arr.reshape(0, 4)
    if arr.ndim != 2 or arr.shape[1] != 4:
        raise ValueError(f"clip must be a list of (a, b, c, d) planes, got shape {arr.shape}")
    for k, p in enumerate(arr):
        problem = plane_problem(p)
        if problem:
            raise ValueError(f"clip plane {k} {p.tolist()} {problem}")
    return arr


def plane_problem(plane) -> str:
    """What is wrong with one (a, b, c, d) plane, or "" (finite, with a non-zero normal)."""
    p = np.asarray(plane, dtype=np.float64)
    if not np.all(np.isfinite(p)):
        return "is not finite"
    if not np.any(p[:3] != 0):
        return "has a zero normal (a, b, c)"
    return ""


def _vertex_arrays(mesh):
    """Per-vertex float arrays to carry linearly: name -> (V, k) float64."""
    out = {"vertices": np.asarray(mesh.vertices, np.float64)}
    if mesh.normals is not None:
        out["normals"] = np.asarray(mesh.normals, np.float64)
    if getattr(mesh, "uv", None) is not None:
        out["uv"] = np.asarray(mesh.uv, np.float64)
    curv = getattr(mesh, "curvature", None)
    if curv is not None:
        for key, val in curv.items():
            out["curvature." + key] = np.asarray(val, np.float64).reshape(len(out["vertices"]), -1)
    return out


def _clip_once(arrays, tris, pids, plane):
    pos = arrays["vertices"]
    # The plane scaled by a power of two, its largest normal component in [0.5, 1): exact, so
    # every cut is the same bits, but (1e308, 1e308, 0, 0) no longer overflows into NaN
    plane = np.ldexp(plane, -np.frexp(np.max(np.abs(plane[:3])))[1])
    s = np.einsum("ij,j->i", pos, plane[:3]) + plane[3]  # no BLAS: its threads would spin beside ours
    inside = s >= 0
    ins = inside[tris]
    count = ins.sum(1)
    keep = tris[count == 3]
    keep_pid = pids[count == 3]

    # crossed: a vertex strictly inside and one outside (a triangle that only touches the
    # plane from outside has no inside area: it goes, rather than leaving a zero-area sliver)
    strictly = (s > 0)[tris].any(1)
    crossed = (count > 0) & (count < 3) & strictly
    # rotate each crossed triangle (keeping its winding) so that vertex 0 is the odd one out:
    # the lone inside vertex (one inside) or the lone outside vertex (two inside)
    ct, cins, ccount, cpid = tris[crossed], ins[crossed], count[crossed], pids[crossed]
    odd = np.where(ccount == 1, np.argmax(cins, 1), np.argmin(cins, 1))
    rot = (odd[:, None] + np.arange(3)[None, :]) % 3
    ct = np.take_along_axis(ct, rot, 1)

    # the crossed edges 0-1 and 2-0 of each rotated triangle, each cut once
    edges = np.concatenate([ct[:, [0, 1]], ct[:, [2, 0]]])
    key = np.sort(edges, 1)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.reshape(-1)
    i, j = uniq[:, 0], uniq[:, 1]
    # canonical order by position, so shared edges of different patches cut identically
    pi, pj = pos[i], pos[j]
    swap = np.zeros(len(i), bool)
    decided = np.zeros(len(i), bool)
    for c in range(3):
        lt, gt = pi[:, c] < pj[:, c], pi[:, c] > pj[:, c]
        swap |= ~decided & gt
        decided |= lt | gt
    a = np.where(swap, j, i)
    b = np.where(swap, i, j)
    t = s[a] / (s[a] - s[b])  # the endpoints lie on opposite sides: s[a] != s[b]
    new = {}
    at_b = (t == 1)[:, None]  # b on the plane: exactly b, so the cut meets b's other triangles
    for name, arr in arrays.items():
        new[name] = np.where(at_b, arr[b], arr[a] + t[:, None] * (arr[b] - arr[a]))
    if "normals" in new:
        n = new["normals"]
        ln = np.linalg.norm(n, axis=1, keepdims=True)
        n_first = arrays["normals"][a]
        new["normals"] = np.where(ln > 1e-12, n / np.where(ln > 0, ln, 1), n_first)
    for name in arrays:
        if name == "curvature.degenerate":
            new[name] = np.maximum(arrays[name][a], arrays[name][b])  # undefined at either end
    base = len(pos)
    e01 = base + inverse[:len(ct)]
    e20 = base + inverse[len(ct):]
    one = ccount == 1
    tri_one = np.stack([ct[one, 0], e01[one], e20[one]], 1)
    two = ~one
    # the inside quad (e01, v1, v2, e20) as two triangles; where v1 (or v2) lies on the plane,
    # e01 (or e20) is that vertex and its triangle has no area: left out
    two_a = two & (s[ct[:, 1]] != 0)
    two_b = two & (s[ct[:, 2]] != 0)
    tri_two_a = np.stack([e01[two_a], ct[two_a, 1], ct[two_a, 2]], 1)
    tri_two_b = np.stack([e01[two_b], ct[two_b, 2], e20[two_b]], 1)
    out_tris = np.concatenate([keep, tri_one, tri_two_a, tri_two_b]).astype(np.int64)
    out_pids = np.concatenate([keep_pid, cpid[one], cpid[two_a], cpid[two_b]])
    out_arrays = {name: np.concatenate([arr, new[name]]) for name, arr in arrays.items()}
    return out_arrays, out_tris, out_pids


def clip_mesh(mesh, planes):
    """The part of ``mesh`` on the kept side (a*x + b*y + c*z + d >= 0) of every plane, as a
    new Mesh with only the vertices its triangles use. ``planes``: (a, b, c, d) rows; a zero or
    non-finite plane raises ValueError."""
    from .mesh import Mesh

    planes = check_planes(planes)
    if len(planes) == 0:
        return mesh
    arrays = _vertex_arrays(mesh)
    tris = np.asarray(mesh.triangles, np.int64).reshape(-1, 3)
    pids = np.asarray(mesh.patch_ids, np.int32)
    for plane in planes:
        arrays, tris, pids = _clip_once(arrays, tris, pids, plane)
    used = np.unique(tris)
    remap = np.full(len(arrays["vertices"]), -1, np.int64)
    remap[used] = np.arange(len(used))
    dtype = np.asarray(mesh.vertices).dtype
    arrays = {name: arr[used] for name, arr in arrays.items()}
    curvature = None
    if getattr(mesh, "curvature", None) is not None:
        curvature = {key: arrays["curvature." + key].reshape(-1).astype(np.asarray(val).dtype)
                     for key, val in mesh.curvature.items()}
    out = Mesh(arrays["vertices"].astype(dtype),
               arrays["normals"].astype(dtype) if "normals" in arrays else None,
               remap[tris].astype(np.int32), pids.astype(np.int32),
               {**mesh.stats, "clip_planes": len(planes), "triangles": int(len(tris)), "vertices": int(len(used))},
               uv=arrays["uv"].astype(np.float32) if "uv" in arrays else None)
    if curvature is not None:
        out.curvature = curvature
    return out


__all__ = ["clip_mesh", "check_planes"]
