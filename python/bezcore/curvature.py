"""Curvature of Bezier patches from exact first and second derivatives, with the limit rule at
degenerate parameters. The single source of the curvature math for every backend and caller
(``evaluate(..., curvature=True)``, :func:`mesh_curvature`, the curvature views); formulas and
rules in docs/CURVATURE.md.

Sign convention: ``n = S_u x S_v / |S_u x S_v|`` (the orientation of ``Evaluation.normals``; on
triangles S_s x S_t). ``mean`` (H), ``k1`` >= ``k2`` are taken with respect to n: a normal
curvature is positive where the surface bends towards n, so a sphere whose normals point
outwards has H = k1 = k2 = -1/R. ``gaussian`` (K) does not depend on the orientation.
"""
from __future__ import annotations

import numpy as np

#: A point whose |S_u x S_v| is at most this fraction of the patch's squared size (the diagonal of
#: its control points' bounding box) takes the limit rule: the direct formula divides by
#: |S_u x S_v|^2, and its relative error grows like eps/fraction^2 near a pole (measured on the
#: sphere: 5e-9 at the threshold, 1e-4 at a hundredth of it).
LIMIT_THRESHOLD = 1e-4
#: Parameter offsets of the limit rule: h0 * 2^k, k = 0..3 (the largest, 2^-7, stays close enough
#: for a cubic extrapolation to be accurate, the smallest far enough from the singular point for
#: the direct formula to keep about 10 digits).
LIMIT_H0 = 2.0 ** -10
LIMIT_STEPS = 4
#: Second approach direction: the first (towards the domain's centre) turned by this angle, small
#: enough to stay inside the domain at every corner of the unit square and of the triangle.
LIMIT_TURN = np.radians(10.0)
#: The limit estimates must agree within this fraction of the curvature scale
#: max(|H|, sqrt|K|, 1/size), or the point is degenerate (curvature undefined there).
LIMIT_AGREEMENT = 1e-3

#: On a collapsed edge every parameter leaves the singular point along its own meridian, so the
#: per-point checks see one direction only; the limits at EDGE_SAMPLES parameters along the edge
#: must also agree within this fraction of the curvature scale (c^2 for K and D). Measured: the
#: teapot's lid top, whose circles are cubic approximations, spreads by 0.013 (K) and 0.017 (H)
#: (K itself by 9%); poles of random bicubics that are only tangent-plane continuous by about 1.
LIMIT_SPREAD = 0.1
EDGE_SAMPLES = 9

NAMES = ("gaussian", "mean", "k1", "k2")


def curvature_from_derivatives(du, dv, duu, duv, dvv):
    """K, H, D = ((k1 - k2) / 2)^2 and |S_u x S_v| (float64, shape without the last axis) from the
    partials (..., 3).

    K = (LN - M^2) / |S_u x S_v|^2, H = (EN - 2FM + GL) / (2 |S_u x S_v|^2), with E, F, G the
    first fundamental form and L, M, N = S_uu.n, S_uv.n, S_vv.n. D from the shape operator
    I^-1 II = [[a, b], [c, d]] as ((a - d) / 2)^2 + bc, not as H^2 - K, whose cancellation at
    umbilics would cost half the digits of k1 and k2. Non-finite where S_u x S_v = 0.
    """
    du, dv, duu, duv, dvv = (np.asarray(x, np.float64) for x in (du, dv, duu, duv, dvv))
    cross = np.cross(du, dv)
    area = np.sqrt(np.einsum("...i,...i->...", cross, cross))
    with np.errstate(divide="ignore", invalid="ignore"):
        n = cross / area[..., None]
        E = np.einsum("...i,...i->...", du, du)
        F = np.einsum("...i,...i->...", du, dv)
        G = np.einsum("...i,...i->...", dv, dv)
        L = np.einsum("...i,...i->...", duu, n)
        M = np.einsum("...i,...i->...", duv, n)
        N = np.einsum("...i,...i->...", dvv, n)
        a2 = area * area  # = EG - F^2, without its cancellation
        K = (L * N - M * M) / a2
        H = (E * N - 2.0 * F * M + G * L) / (2.0 * a2)
        half_diff = (G * L - E * N) / (2.0 * a2)  # (a - d) / 2
        D = half_diff * half_diff + (G * M - F * N) * (E * M - F * L) / (a2 * a2)
    return K, H, D, area


def principal(H, D):
    """k1 >= k2 from H and D = ((k1 - k2) / 2)^2: H +- sqrt(max(D, 0)) (the clamp absorbs rounding)."""
    s = np.sqrt(np.maximum(D, 0.0))
    return H + s, H - s


def patch_sizes(ctrl):
    """The diagonal of each patch's control-point bounding box (projected for rational patches)."""
    c = np.asarray(ctrl, np.float64)
    pts = c.reshape(c.shape[0], -1, c.shape[-1])
    if c.shape[-1] == 4:
        w = pts[..., 3:4]
        pts = pts[..., :3] / np.where(w == 0, 1.0, w)
    return np.linalg.norm(pts.max(axis=1) - pts.min(axis=1), axis=-1)


def _lagrange_at_zero(nodes):
    """Weights w_i with sum w_i f(x_i) = the interpolating polynomial's value at 0."""
    x = np.asarray(nodes, np.float64)
    return np.array([np.prod([x[j] / (x[j] - x[i]) for j in range(len(x)) if j != i]) for i in range(len(x))])


_STEPS = LIMIT_H0 * 2.0 ** np.arange(LIMIT_STEPS)
_CUBIC = _lagrange_at_zero(_STEPS)
_QUADRATIC = _lagrange_at_zero(_STEPS[:3])


def _derivatives_per_point(ctrl, triangular, patch, params, backend, threads):
    """Second-order partials of patch ``ctrl[patch[i]]`` at ``params[i]`` ((s, t) on triangles),
    one evaluate call per distinct patch. Returns du, dv, duu, duv, dvv as (K, 3) float64."""
    from .evaluation import evaluate, evaluate_triangles

    out = {k: np.empty((len(patch), 3)) for k in ("du", "dv", "duu", "duv", "dvv")}
    if len(patch) == 0:
        return out
    order = np.argsort(patch, kind="stable")
    sorted_patch = patch[order]
    starts = np.flatnonzero(np.r_[True, sorted_patch[1:] != sorted_patch[:-1]])
    ends = np.r_[starts[1:], len(order)]
    for s, e in zip(starts, ends):
        idx = order[s:e]
        p = int(sorted_patch[s])
        if triangular:
            ev = evaluate_triangles(ctrl[p], bary=params[idx], derivatives=2, dtype=np.float64, backend=backend,
                                    threads=threads)
        else:
            ev = evaluate(ctrl[p], uv=params[idx], derivatives=2, dtype=np.float64, backend=backend, threads=threads)
        for k in out:
            out[k][idx] = getattr(ev, k)
    return out


def _clip_to_domain(q, triangular):
    q = np.clip(q, 0.0, 1.0)
    if triangular:
        excess = np.maximum(q.sum(-1) - 1.0, 0.0)
        q = q - excess[..., None] / 2.0
    return q


def _limit(ctrl, triangular, patch, params, size, backend, threads):
    """The limit rule at points where the parametrization degenerates: K and H at points nudged
    into the domain by h0 * 2^k along the direction towards its centre (K, H and D, all smooth
    where the surface is; k1 and k2 are not at umbilics), extrapolated to offset 0
    (cubic), checked against the quadratic through the three nearest offsets and against a second
    direction turned by LIMIT_TURN. Returns K, H, D and a mask of the points where they disagree (or
    are not finite): curvature undefined there."""
    centre = np.array([1 / 3, 1 / 3]) if triangular else np.array([0.5, 0.5])
    d = centre - params
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    d = np.where(norm > 0, d / np.where(norm > 0, norm, 1), np.array([1.0, 0.0]))  # at the centre: along +u
    c, s = np.cos(LIMIT_TURN), np.sin(LIMIT_TURN)
    d2 = np.stack([c * d[:, 0] - s * d[:, 1], s * d[:, 0] + c * d[:, 1]], -1)
    # 4 offsets along d, 3 along d2, for every point: (n, 7, 2)
    nudged = np.concatenate([params[:, None] + _STEPS[None, :, None] * d[:, None],
                             params[:, None] + _STEPS[None, :3, None] * d2[:, None]], axis=1)
    nudged = _clip_to_domain(nudged, triangular)
    n = len(params)
    der = _derivatives_per_point(ctrl, triangular, np.repeat(patch, 7), nudged.reshape(-1, 2), backend, threads)
    K, H, D, _ = curvature_from_derivatives(der["du"], der["dv"], der["duu"], der["duv"], der["dvv"])
    K, H, D = K.reshape(n, 7), H.reshape(n, 7), D.reshape(n, 7)
    est = {}
    for name, f in (("K", K), ("H", H), ("D", D)):
        est[name] = (f[:, :4] @ _CUBIC, f[:, :3] @ _QUADRATIC, f[:, 4:] @ _QUADRATIC)
    K0, H0, D0 = est["K"][0], est["H"][0], est["D"][0]
    with np.errstate(invalid="ignore", over="ignore"):
        scale = np.maximum(np.maximum(np.abs(H0), np.sqrt(np.abs(K0))), 1.0 / np.where(size > 0, size, np.inf))
        bad = ~(np.isfinite(K).all(1) & np.isfinite(H).all(1) & np.isfinite(D).all(1) & (scale > 0))
        for name, power in (("K", 2), ("H", 1), ("D", 2)):
            e0, e1, e2 = est[name]
            tol = LIMIT_AGREEMENT * scale ** power
            bad |= ~((np.abs(e0 - e1) <= tol) & (np.abs(e0 - e2) <= tol))
    return K0, H0, D0, bad


def _edge_points(triangular, edge, tau):
    """Parameters (len(tau), 2) along boundary ``edge`` of the domain (see _edge_distances)."""
    z = np.zeros_like(tau)
    if triangular:
        return np.stack([(z, tau), (tau, z), (1.0 - tau, tau)][edge], -1)
    return np.stack([(z, tau), (z + 1.0, tau), (tau, z), (tau, z + 1.0)][edge], -1)


def _edge_distances(triangular, params):
    """Each point's parameter distance to each domain edge (K, 4 | 3). Tensor: 0 u=0, 1 u=1,
    2 v=0, 3 v=1; triangles ((s, t)): 0 s=0, 1 t=0, 2 s+t=1."""
    s, t = params[:, 0], params[:, 1]
    return np.stack([s, t, 1.0 - s - t] if triangular else [s, 1.0 - s, t, 1.0 - t], -1)


def _collapsed_edge_disagrees(ctrl, triangular, patch, params, size, backend, threads):
    """For limit points on (or within LIMIT_H0 of) a collapsed boundary edge: True where the
    limits at EDGE_SAMPLES parameters along that edge, the meridians of the one singular point,
    spread by more than LIMIT_SPREAD of the curvature scale (or any is undefined)."""
    from .evaluation import evaluate, evaluate_triangles

    bad = np.zeros(len(patch), bool)
    near = _edge_distances(triangular, params) <= LIMIT_H0  # (K, edges): a corner is near two
    tau = np.linspace(0.0, 1.0, EDGE_SAMPLES)
    fn = evaluate_triangles if triangular else evaluate
    pairs = sorted({(int(patch[i]), int(e)) for i, e in zip(*np.nonzero(near))})
    for p, e in pairs:
        q = _edge_points(triangular, e, tau)
        kw = {"bary": q} if triangular else {"uv": q}
        pts = fn(ctrl[p], dtype=np.float64, backend=backend, threads=threads, **kw).points
        sz = size[patch == p][0]
        if np.ptp(pts, axis=0).max() > 1e-12 * sz:
            continue  # not a collapsed edge: an isolated singular point, checked per point
        K, H, D, edge_bad = _limit(ctrl, triangular, np.full(len(q), p), q, np.full(len(q), sz), backend, threads)
        with np.errstate(invalid="ignore", over="ignore"):
            scale = max(np.abs(H).max(), np.sqrt(np.abs(K)).max(), 1.0 / sz if sz > 0 else 0.0)
            spread_ok = all(np.ptp(f) <= LIMIT_SPREAD * scale ** power for f, power in ((K, 2), (H, 1), (D, 2)))
        if edge_bad.any() or not spread_ok:
            bad[near[:, e] & (patch == p)] = True
    return bad


def curvature_at(ctrl, triangular, patch, params, derivs, *, backend="cpu", threads=None):
    """Curvature of ``ctrl[patch[i]]`` at ``params[i]`` ((u, v), or (s, t) on triangles), given
    its float64 partials ``derivs`` (du, dv, duu, duv, dvv, each (K, 3)).

    Returns float64 ``gaussian``, ``mean``, ``k1``, ``k2`` (K,) and bool ``degenerate`` (K,): the
    direct formula where the parametrization is regular, the limit rule where |S_u x S_v| <=
    LIMIT_THRESHOLD * size^2, and 0 with ``degenerate`` True where curvature is undefined (the
    limit estimates disagree, or, on a collapsed edge, the limits along the edge spread by more
    than LIMIT_SPREAD).
    """
    ctrl = np.asarray(ctrl, np.float64)
    patch = np.asarray(patch, np.int64)
    params = np.asarray(params, np.float64)
    K, H, D, area = curvature_from_derivatives(derivs["du"], derivs["dv"], derivs["duu"], derivs["duv"], derivs["dvv"])
    size = patch_sizes(ctrl)[patch] if len(patch) else np.zeros(0)
    with np.errstate(invalid="ignore"):
        needs_limit = ~(area > LIMIT_THRESHOLD * size * size) | ~(np.isfinite(K) & np.isfinite(H) & np.isfinite(D))
    degenerate = np.zeros(len(patch), bool)
    idx = np.flatnonzero(needs_limit)
    if len(idx):
        K[idx], H[idx], D[idx], degenerate[idx] = _limit(ctrl, triangular, patch[idx], params[idx], size[idx], backend,
                                                         threads)
        degenerate[idx] |= _collapsed_edge_disagrees(ctrl, triangular, patch[idx], params[idx], size[idx], backend,
                                                     threads)
    degenerate |= ~(np.isfinite(K) & np.isfinite(H) & np.isfinite(D))
    K, H, D = (np.where(degenerate, 0.0, x) for x in (K, H, D))
    k1, k2 = principal(H, D)
    return {"gaussian": K, "mean": H, "k1": k1, "k2": k2, "degenerate": degenerate}


def grid_params(grid, triangular):
    """The parameters of ``evaluate(grid=N)`` in its sample order, float64: (N*N, 2) (u_i, v_j) =
    (i/(N-1), j/(N-1)); triangles (N(N+1)/2, 2) (s, t) in BezierView order."""
    step = 1.0 / (grid - 1) if grid > 1 else 0.0
    if triangular:
        a = np.concatenate([np.full(grid - k, k) for k in range(grid)])
        b = np.concatenate([np.arange(grid - k) for k in range(grid)])
        return np.stack([b * step, a * step], 1)
    u, v = np.meshgrid(np.arange(grid) * step, np.arange(grid) * step, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], 1)


def evaluation_curvature(ctrl, triangular, grid, params, *, dtype, backend="cpu", threads=None):
    """Curvature arrays for ``evaluate``/``evaluate_triangles``: ``ctrl`` (P, ...) on ``grid`` or at
    ``params`` ((K, 2) uv, or (K, 3) barycentric), computed from a float64 second-order evaluation.
    Returns ``gaussian``, ``mean``, ``k1``, ``k2`` in ``dtype`` and ``degenerate`` (bool), shaped
    like the evaluation's points without the last axis."""
    from .evaluation import evaluate, evaluate_triangles

    c64 = np.ascontiguousarray(ctrl, np.float64)
    P = c64.shape[0]
    fn = evaluate_triangles if triangular else evaluate
    kw = {"grid": grid} if grid is not None else ({"bary": params} if triangular else {"uv": params})
    ev = fn(c64, derivatives=2, dtype=np.float64, backend=backend, threads=threads, **kw)
    sample_shape = ev.du.shape[1:-1]
    if grid is not None:
        q = grid_params(grid, triangular)
    else:
        q = np.asarray(params, np.float64)
        q = q[:, 1:3] if triangular else q  # barycentric (u, v, w): the parameters are (s, t) = (v, w)
    count = int(np.prod(sample_shape))
    derivs = {k: getattr(ev, k).reshape(-1, 3) for k in ("du", "dv", "duu", "duv", "dvv")}
    res = curvature_at(c64, triangular, np.repeat(np.arange(P), count), np.tile(q, (P, 1)), derivs, backend=backend,
                       threads=threads)
    shape = (P,) + tuple(sample_shape)
    out = {k: res[k].reshape(shape).astype(dtype) for k in NAMES}
    out["degenerate"] = res["degenerate"].reshape(shape)
    return out


def scene_patch_lookup(scene):
    """Patch ordinal -> (bucket number, index in the bucket); -1 where the ordinal is a polyhedron
    (or unused). Two int arrays of length ``len(scene)``."""
    n = max(len(scene), max((int(b.patch_index.max()) + 1 for b in scene.buckets if b.count), default=0))
    bucket = np.full(n, -1, np.int64)
    local = np.full(n, -1, np.int64)
    for k, b in enumerate(scene.buckets):
        bucket[b.patch_index] = k
        local[b.patch_index] = np.arange(b.count)
    return bucket, local


def scene_curvature(scene, patch_ids, params, *, backend="cpu", threads=None):
    """Curvature at patch ordinals ``patch_ids`` (K,) and their parameters ``params`` (K, 2)
    ((u, v), or (s, t) on triangular patches), float64, plus ``degenerate`` (K,). Polyhedron
    ordinals get 0, not degenerate (flat faces). Unknown ordinals raise ValueError."""
    patch_ids = np.asarray(patch_ids, np.int64)
    params = np.asarray(params, np.float64)
    out = {k: np.zeros(len(patch_ids)) for k in NAMES}
    out["degenerate"] = np.zeros(len(patch_ids), bool)
    if not len(patch_ids):
        return out
    bucket, local = scene_patch_lookup(scene)
    poly = [p.patch_index for p in scene.polyhedra]
    inside = (patch_ids >= 0) & (patch_ids < len(bucket))
    on_patch = np.zeros(len(patch_ids), bool)
    on_patch[inside] = bucket[patch_ids[inside]] >= 0
    unknown = ~on_patch & ~np.isin(patch_ids, list(poly))
    if unknown.any():
        raise ValueError(f"patch ordinal {int(patch_ids[unknown][0])} is not a patch of this scene")
    if not np.all(np.isfinite(params[on_patch])):
        raise ValueError("parameters must be finite")
    for k, b in enumerate(scene.buckets):
        sel = np.flatnonzero(on_patch)
        sel = sel[bucket[patch_ids[sel]] == k]
        if not len(sel):
            continue
        lp = local[patch_ids[sel]]
        q = params[sel]
        der = _derivatives_per_point(b.points, b.triangular, lp, q, backend, threads)
        res = curvature_at(b.points, b.triangular, lp, q, der, backend=backend, threads=threads)
        for name in out:
            out[name][sel] = res[name]
    return out


def mesh_curvature(scene, mesh, *, backend="cpu", threads=None) -> dict:
    """Per-vertex curvature of a mesh tessellated from ``scene``: ``gaussian``, ``mean``, ``k1``,
    ``k2`` (V,) float32 and ``degenerate`` (V,) bool, from the exact derivatives of each vertex's
    patch at its ``mesh.uv`` (see :class:`~bezcore.Mesh`). A vertex's patch is that of the first
    triangle using it (on a welded mesh, the patch whose uv the vertex kept). Polyhedron vertices
    and vertices no triangle uses get 0, not degenerate. Sign convention: see this module."""
    if getattr(mesh, "uv", None) is None:
        raise ValueError("mesh_curvature needs a mesh with per-vertex uv (from bezcore.tessellate)")
    V = len(mesh.vertices)
    uv = np.asarray(mesh.uv, np.float64)
    if uv.shape != (V, 2):
        raise ValueError(f"mesh.uv must be ({V}, 2), got {uv.shape}")
    from .mesh import _triangle_rows, int32_indices

    if getattr(mesh, "patch_ids", None) is None:
        raise ValueError("mesh_curvature needs a mesh with patch_ids (from bezcore.tessellate): each triangle's patch")
    tris = _triangle_rows(mesh.triangles, V).astype(np.int64)  # (an index past the vertices: its row named)
    pids = int32_indices(mesh.patch_ids, "patch_ids").astype(np.int64)
    if pids.shape != (len(tris),):
        raise ValueError(f"patch_ids must be (T,) = ({len(tris)},), one per triangle, got shape {pids.shape}")
    vertex_patch = np.full(V, -1, np.int64)
    if len(tris):
        # the first triangle that uses a vertex names its patch
        first = np.full(V, len(tris), np.int64)
        np.minimum.at(first, tris.ravel(), np.repeat(np.arange(len(tris)), 3))
        hit = first < len(tris)
        vertex_patch[hit] = pids[first[hit]]
    used = vertex_patch >= 0
    res = scene_curvature(scene, vertex_patch[used], uv[used], backend=backend, threads=threads)
    out = {}
    for name in NAMES:
        a = np.zeros(V, np.float32)
        with np.errstate(over="ignore"):  # past float32 (a scene 2^-120 across): an infinity, as its size
            a[used] = res[name]
        out[name] = a
    deg = np.zeros(V, bool)
    deg[used] = res["degenerate"]
    out["degenerate"] = deg
    return out


__all__ = ["curvature_from_derivatives", "principal", "curvature_at", "evaluation_curvature", "scene_curvature",
           "mesh_curvature", "grid_params", "patch_sizes", "NAMES"]
