"""How few triangles any grid of k x k sub-patches per patch could use (a measurement, not a test).

Issue 6 asks for 5x fewer triangles than (a), one uniform level for the whole scene (see
benchmarks/tessellation.py). The best uniform level per patch, (b), is only 2.3x below (a) on the
teapot, so this asks whether finer granularity could get there: every patch is cut into k x k
sub-patches by exact de Casteljau subdivision at u, v = i/k (float64; rational nets in
homogeneous coordinates), and for k in 1, 2, 4, 8 each sub-patch gets, by measurement with the
benchmark's own tool (bezcore.bench.tess_error.screen_error, its samples taken in the
sub-patch's own parameters), the least uniform grid within the tolerance:
  square       the least n with an n x n grid (2 n^2 triangles), found as benchmarks/tessellation.py
               finds (b) (k = 1 is (b));
  anisotropic  the (nu, nv) grid with the fewest triangles 2 nu nv: for each smaller level a up to
               the square n, the least other level b >= a in both orientations (bisection; like
               the benchmark, it takes the error to fall as a level rises);
  quadtree     the pieces nest (k = 2 halves k = 1, and so on), so also the best quadtree of
               depth <= 3: each piece keeps its own grid or is split in four, whichever has fewer
               triangles, bottom-up from k = 8 (square and anisotropic leaves).
The sums ignore the triangles a crack-free scheme needs where neighbouring sub-patches have
different levels, so they are optimistic: no scheme of that granularity with uniform grids in
its pieces does better (as this tool measures the error).

    PYTHONPATH=python python benchmarks/tessellation_subpatch.py --samples 25 \
        [--json benchmarks/results/tessellation_subpatch.json] [--cases teapot,tor,cubeg2] [--k 1,2,4,8]
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.bench.tess_error import screen_error
from bezcore.evaluation import evaluate
from bezcore.mesh import Mesh

from tessellation import DATA, H, TOL, W, UniformMeshes, triangles_per_patch


def least_level(fits, hi=256):
    """Smallest level in 1..hi with fits(level), taking the error to fall as the level rises
    (it does not quite: see RESULTS.md): doubling from 8, then bisection."""
    lo, top = 1, 8
    while top < hi and not fits(top):
        lo, top = top + 1, top * 2
    hi = min(top, hi)
    if not fits(hi):
        return None
    while lo < hi:
        mid = (lo + hi) // 2
        if fits(mid):
            hi = mid
        else:
            lo = mid + 1
    return lo


def segment(net, a, b, axis):
    """The control points of the piece [a, b] of a Bezier net along `axis` (de Casteljau at b
    keeps [0, b], then at a / b inside it keeps [a, b])."""
    p = np.moveaxis(net, axis, 0).copy()
    n = len(p) - 1
    for t, keep_left in ((b, True), (a / b if b > 0 else 0.0, False)):
        if (keep_left and t == 1.0) or (not keep_left and t == 0.0):
            continue
        rows, cur = [], p
        for _ in range(n + 1):
            rows.append(cur[0] if keep_left else cur[-1])
            cur = (1 - t) * cur[:-1] + t * cur[1:]
        p = np.stack(rows if keep_left else rows[::-1])
    return np.moveaxis(p, 0, axis)


def subdivide(scene, k):
    """A scene whose patches are the k x k sub-patches of every patch, and each one's place
    (parent ordinal, i, j). Ordinals run bucket by bucket, parent by parent, then (i, j)."""
    arrays, places = [], []
    for b in scene.buckets:
        assert not b.triangular, "only tensor-product patches are split here"
        pieces = []
        for ordinal, net in zip(np.asarray(b.patch_index), b.points):
            for i in range(k):
                rows = segment(net, i / k, (i + 1) / k, 0)
                for j in range(k):
                    pieces.append(segment(rows, j / k, (j + 1) / k, 1))
                    places.append((int(ordinal), i, j))
        arrays.append(np.stack(pieces))
    return bezcore.Scene.from_patches(*arrays), places


def quadtree(costs, k, place):
    """The fewest triangles for the piece `place` = (parent, i, j) of the k x k split when every
    piece may either keep its own grid or be split in four, down to the finest k measured: the
    best quadtree of these pieces. costs: {k: {place: triangles}}."""
    own = costs[k][place]
    if 2 * k not in costs:
        return own
    p, i, j = place
    return min(own, sum(quadtree(costs, 2 * k, (p, 2 * i + di, 2 * j + dj)) for di in (0, 1) for dj in (0, 1)))


def grid_uv(us, vs):
    """The parameters (K, 2) of the grid of vertices (us[i], vs[j]) at i * len(vs) + j."""
    u, v = np.meshgrid(us, vs, indexing="ij")
    return np.stack([u.ravel(), v.ravel()], 1)


def grid_mesh(scene, nu, nv, ordinals, knots=None):
    """A uniform nu x nv grid on the given patches, made as tessellate(level=) makes its square
    grids (float32 control points and vertices, uv (i / nu, j / nv), the same diagonal).
    knots: None, or ordinal -> (us (nu + 1,), vs (nv + 1,)), each patch's own parameter lines
    (a non-uniform grid of the same topology, evaluated patch by patch)."""
    uv = grid_uv(np.arange(nu + 1) / nu, np.arange(nv + 1) / nv)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    v00 = (i * (nv + 1) + j).ravel()
    v10, v01, v11 = v00 + nv + 1, v00 + 1, v00 + nv + 2
    local = np.stack([np.stack([v00, v10, v11], 1), np.stack([v00, v11, v01], 1)], 1).reshape(-1, 3)
    verts, tris, pids, uvs, count = [], [], [], [], 0
    for b in scene.buckets:
        sel = np.nonzero(np.isin(b.patch_index, list(ordinals)))[0]
        if len(sel) == 0:
            continue
        ctrl = b.control_points(np.float32)[sel]
        if knots is None:
            puv = [uv] * len(sel)
            pts = evaluate(ctrl, uv=uv, dtype=np.float32).points
        else:
            puv = [grid_uv(*knots(int(o))) for o in np.asarray(b.patch_index)[sel]]
            pts = np.stack([evaluate(c, uv=g, dtype=np.float32).points for c, g in zip(ctrl, puv)])
        verts.append(pts.reshape(-1, 3))
        uvs += puv
        tris.append((local[None] + (count + len(uv) * np.arange(len(sel)))[:, None, None]).reshape(-1, 3))
        pids.append(np.repeat(b.patch_index[sel], len(local)))
        count += len(uv) * len(sel)
    return Mesh(np.concatenate(verts), None, np.concatenate(tris).astype(np.int32),
                np.concatenate(pids).astype(np.int32), uv=np.concatenate(uvs).astype(np.float32))


def least_pair(n):
    """Generator: the (nu, nv) with the fewest cells that fits, given that (n, n) fits. It yields
    the grids it wants measured and is sent whether each fits."""
    best = (n, n)
    for a in range(1, n + 1):
        for along_u in (True, False):
            pair = (lambda a, b: (a, b)) if along_u else (lambda a, b: (b, a))
            cap = (best[0] * best[1] - 1) // a  # the other level, for strictly fewer cells
            if cap < a or not (yield pair(a, cap)):
                continue
            lo, hi = a, cap
            while lo < hi:
                mid = (lo + hi) // 2
                if (yield pair(a, mid)):
                    hi = mid
                else:
                    lo = mid + 1
            best = pair(a, lo)
    return best


def run_batched(searches, fits_many):
    """Drives one search generator per patch; each round measures every patch that asks for the
    same grid in one mesh (fits_many(pair, ordinals) -> {ordinal: bool})."""
    results, pending = {}, {}

    def advance(o, value=None, first=False):
        try:
            pending[o] = next(searches[o]) if first else searches[o].send(value)
        except StopIteration as stop:
            results[o] = stop.value

    for o in searches:
        advance(o, first=True)
    while pending:
        groups = {}
        for o, pair in pending.items():
            groups.setdefault(pair, []).append(o)
        pending = {}
        for pair, ordinals in groups.items():
            ok = fits_many(pair, ordinals)
            for o in ordinals:
                advance(o, ok[o])
    return results


def measure(name, scene, cam, samples, ks):
    # The benchmark's (a) for the whole scene, at k = 1, on the patches the adaptive mesh keeps.
    visible = {int(o) for o in np.unique(bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, split=1).patch_ids)}
    meshes = UniformMeshes(scene)
    uni = least_level(lambda L: max(screen_error(scene, meshes(L), cam, W, H, samples=samples,
                                                 patches=visible).values()) <= TOL)
    tri_a = sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible)
    rows, costs = [], {"square": {}, "anisotropic": {}}
    for k in ks:
        t0 = time.perf_counter()
        sub, places = subdivide(scene, k)
        keep = {o for o, (p, _, _) in enumerate(places) if p in visible}
        # Square: exactly the benchmark's (b), on the sub-patch scene.
        meshes, errors = UniformMeshes(sub), {}

        def uniform_error(L):
            if L not in errors:
                errors[L] = screen_error(sub, meshes(L), cam, W, H, samples=samples, patches=keep)
            return errors[L]

        square = {o: least_level(lambda L: uniform_error(L).get(o, 0.0) <= TOL) for o in sorted(keep)}
        t1 = time.perf_counter()

        known = {}  # (ordinal, pair) -> fits: the two orientations of a == b ask twice

        def fits_many(pair, ordinals):
            todo = [o for o in ordinals if (o, pair) not in known]
            if todo:
                e = screen_error(sub, grid_mesh(sub, *pair, todo), cam, W, H, samples=samples, patches=set(todo))
                known.update({(o, pair): e.get(o, 0.0) <= TOL for o in todo})
            return {o: known[o, pair] for o in ordinals}

        aniso = run_batched({o: least_pair(n) for o, n in square.items()}, fits_many)
        t2 = time.perf_counter()
        tri_sq = sum(2 * n * n for n in square.values())
        tri_an = sum(2 * nu * nv for nu, nv in aniso.values())
        row = {"case": name, "k": k, "sub_patches": len(keep), "uniform_level": uni, "uniform_triangles": int(tri_a),
               "square_triangles": int(tri_sq), "anisotropic_triangles": int(tri_an),
               "ratio_square": tri_a / tri_sq, "ratio_anisotropic": tri_a / tri_an,
               "max_square_level": max(square.values()), "square_s": t1 - t0, "anisotropic_s": t2 - t1}
        print(f"{name:12s} k={k}  {len(keep):5d} sub-patches  (a) {tri_a:6d}  square {tri_sq:6d} "
              f"({row['ratio_square']:.2f}x)  anisotropic {tri_an:6d} ({row['ratio_anisotropic']:.2f}x)  "
              f"[{t1 - t0:.0f} s + {t2 - t1:.0f} s]", flush=True)
        rows.append(row)
        costs["square"][k] = {places[o]: 2 * n * n for o, n in square.items()}
        costs["anisotropic"][k] = {places[o]: 2 * nu * nv for o, (nu, nv) in aniso.items()}
    # Each piece of the coarsest split kept whole or split again, whichever has fewer triangles.
    if ks == [ks[0] * 2 ** e for e in range(len(ks))]:
        row = {"case": name, "k": f"quadtree {ks[0]}..{ks[-1]}", "uniform_level": uni, "uniform_triangles": int(tri_a)}
        for variant, c in costs.items():
            row[f"{variant}_triangles"] = int(sum(quadtree(c, ks[0], pl) for pl in c[ks[0]]))
            row[f"ratio_{variant}"] = tri_a / row[f"{variant}_triangles"]
        print(f"{name:12s} {row['k']}  square {row['square_triangles']:6d} ({row['ratio_square']:.2f}x)  "
              f"anisotropic {row['anisotropic_triangles']:6d} ({row['ratio_anisotropic']:.2f}x)", flush=True)
        rows.append(row)
    return rows


def mid_camera(case, scene):
    """The benchmark's mid-distance camera: Camera.frame of the sampled bounds (for the teapot
    rebuilt at scale 1 as the benchmark builds its three distances)."""
    cam = bezcore.Camera.frame(view_bounds(scene), aspect=W / H)
    if case == "teapot":
        cam = bezcore.Camera(cam.target + 1.0 * (cam.eye - cam.target), cam.target, fov=cam.fov)
    return cam


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", default="benchmarks/results/tessellation_subpatch.json")
    ap.add_argument("--samples", type=int, default=33)
    ap.add_argument("--cases", default="teapot,tor,cubeg2")
    ap.add_argument("--k", default="1,2,4,8")
    args = ap.parse_args()
    ks = [int(k) for k in args.k.split(",")]
    rows = []
    for f in args.cases.split(","):
        s = bezcore.load(DATA / f"{f}.bv")
        rows += measure(f"{f} mid", s, mid_camera(f, s), args.samples, ks)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps({"width": W, "height": H, "tolerance_px": TOL, "samples": args.samples,
                                           "rows": rows}, indent=2))


if __name__ == "__main__":
    main()
