"""How few triangles a triangulation not bound to any parameter grid could use (a measurement,
not a test).

Issue 6 asks for 5x fewer triangles than (a), one uniform level for the whole scene
(benchmarks/tessellation.py). Grids of every kind measured so far stop short: per-patch grids
3.07x, a quadtree of sub-patch grids 4.14x, non-uniform knots in that quadtree 4.59x, all before
transition triangles (tessellation_subpatch.py, tessellation_nonuniform.py). This asks what a
free triangulation of each patch's parameter square could reach: vertices anywhere on a fine
lattice, triangles of any shape and orientation.

Method, per visible patch (tensor patches; the teapot's), float64:
  start   a uniform n0 x n0 grid (--start), vertices on the surface at their parameters;
  sides   each patch side is thinned alone, from its own four control points taken in one
          canonical direction (the end with the smaller coordinates first), so the two patches
          of a shared side keep the same points and the mesh stays crack-free: from each kept
          point, the farthest lattice point whose chord stays within the tolerance of the curve
          on screen (--side-samples points per lattice step);
  inside  greedy half-edge collapses, the collapse with the smallest resulting error first:
          a vertex merges into a neighbour when every triangle made stays positively oriented in
          the parameter square and within the tolerance at the patch's own jittered samples
          (--samples per side, the benchmark's measure: bezcore.bench.tess_error); sides' kept
          points and corners stay;
  rounds  then --rounds rounds of: edge flips (where a flip lowers the larger error of the two
          triangles), --relocations sweeps moving each inner vertex (not on a side) off the
          lattice to whichever candidate most lowers the largest error of its triangles (--fractions
          of the way to each neighbour, 15% and 35% by default, or its neighbours' centroid), and collapses again.
--search-tolerance below 0.5 px keeps a margin for what the search's samples miss.
The meshes are measured again with denser samples (--verify-samples) by
bezcore.bench.tess_error.screen_error, which locates samples by Mesh.uv.

Optimistic: the error is measured at samples, so the check can find a little over the tolerance
(reported). Pessimistic: greedy collapse is not the optimum. Either way this is a measurement of
what such a scheme reaches, as this tool measures; it is not bezcore's tessellator.

    PYTHONPATH=python python benchmarks/tessellation_decimation.py [--case teapot] [--start 36] \\
        [--samples 65] [--verify-samples 129] [--rounds 3] [--relocations 0] [--search-tolerance 0.5] \\
        [--json benchmarks/results/tessellation_decimation.json]
"""
from __future__ import annotations

import argparse
import heapq
import json
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

import bezcore
from bezcore.bench.tess_error import barycentric, project, sample_parameters, screen_error
from bezcore.evaluation import evaluate
from bezcore.mesh import Mesh

from tessellation import DATA, H, TOL, W, scan_levels, triangles_per_patch, UniformMeshes
from tessellation_subpatch import mid_camera

EPS_AREA = 1e-12  # as bezcore.bench.tess_error.barycentric: slivers below hold no sample


def bezier_curve(cps, t):
    """Points (len(t), 3) of the Bezier curve with control points cps (d + 1, 3), de Casteljau."""
    p = np.repeat(cps[None], len(t), 0).astype(np.float64)
    for r in range(len(cps) - 1, 0, -1):
        p = (1 - t)[:, None, None] * p[:, :r] + t[:, None, None] * p[:, 1:r + 1]
    return p[:, 0]


def thin_side(cps, n0, cam, side_samples, tol):
    """Which of the n0 + 1 lattice points i / n0 of a side to keep: greedy farthest chords on
    screen, computed in the canonical direction so a shared side gives the same answer from both
    patches. cps: the side's control points in the patch's own direction."""
    flip = tuple(cps[-1]) < tuple(cps[0])
    c = cps[::-1] if flip else cps
    t = np.arange(n0 * side_samples + 1) / (n0 * side_samples)
    pts, _ = project(bezier_curve(c, t), cam, W, H)
    node = pts[::side_samples]
    keep, i = [0], 0
    while i < n0:
        j = i + 1
        while j + 1 <= n0:
            a, b = node[i], node[j + 1]
            seg = pts[i * side_samples:(j + 1) * side_samples + 1]
            s = np.linspace(0, 1, len(seg))[:, None]
            if np.linalg.norm(seg - ((1 - s) * a + s * b), axis=1).max() > tol:
                break
            j += 1
        keep.append(j)
        i = j
    keep = np.array(keep)
    return (n0 - keep[::-1]) if flip else keep


class PatchDecimation:
    """One patch's triangulation of its parameter square, thinned by collapses and flips."""

    def __init__(self, ctrl, cam, n0, samples, side_samples, tol):
        self.ctrl, self.cam, self.tol = ctrl, cam, tol
        g = np.arange(n0 + 1) / n0
        u, v = np.meshgrid(g, g, indexing="ij")
        self.uv = np.stack([u.ravel(), v.ravel()], 1)
        world = evaluate(ctrl, uv=self.uv, dtype=np.float64).points.astype(np.float32).astype(np.float64)
        self.world = world
        self.px, _ = project(world, cam, W, H)
        idx = lambda i, j: i * (n0 + 1) + j
        tris = []
        for i in range(n0):
            for j in range(n0):
                a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
                tris += [[a, b, c], [a, c, d]]
        self.tris = [list(t) for t in tris]
        self.alive = [True] * len(tris)
        self.star = [set() for _ in range(len(self.uv))]
        for k, t in enumerate(self.tris):
            for x in t:
                self.star[x].add(k)
        # sides: vertex -> the side it lies on (corners are fixed)
        self.side = {}
        self.fixed = set()
        sides = [([idx(i, 0) for i in range(n0 + 1)], ctrl[:, 0]), ([idx(n0, j) for j in range(n0 + 1)], ctrl[-1, :]),
                 ([idx(i, n0) for i in range(n0 + 1)], ctrl[:, -1]), ([idx(0, j) for j in range(n0 + 1)], ctrl[0, :])]
        self.kept_side = []
        for s, (verts, cps) in enumerate(sides):
            keep = set(thin_side(np.asarray(cps, np.float64), n0, cam, side_samples, tol).tolist())
            self.kept_side.append(len(keep))
            for i, x in enumerate(verts):
                self.side.setdefault(x, set()).add(s)
                if i in keep:
                    self.fixed.add(x)
        for x in (idx(0, 0), idx(n0, 0), idx(0, n0), idx(n0, n0)):
            self.fixed.add(x)
        su, _ = sample_parameters(samples)
        S = evaluate(ctrl, uv=su, dtype=np.float64).points
        self.s_uv = su
        self.s_px, depth = project(S, cam, W, H)
        self.s_world = S
        on = (depth > 0) & (self.s_px[:, 0] >= 0) & (self.s_px[:, 0] <= W) & (self.s_px[:, 1] >= 0) & (self.s_px[:, 1] <= H)
        self.s_on = on

    # -- geometry ---------------------------------------------------------------------------
    def area(self, t):
        a, b, c = self.uv[t[:, 0]], self.uv[t[:, 1]], self.uv[t[:, 2]]
        return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])

    def errors(self, t):
        """Largest measured screen error of each triangle (m, 3) (vertex indices)."""
        t = np.asarray(t)
        return self.errors_of(self.uv[t], self.world[t], self.px[t])

    def errors_of(self, tuv, tworld, tpx):
        """Largest measured screen error of each triangle given by its corners' parameters
        (m, 3, 2), world points (m, 3, 3) and pixels (m, 3, 2): the measure of
        bezcore.bench.tess_error, the smaller of the projected 3-D interpolation's distance and
        the 2-D interpolation's, over the patch's samples inside the triangle."""
        lo, hi = tuv.min((0, 1)), tuv.max((0, 1))
        k = np.nonzero(np.all((self.s_uv >= lo - 1e-12) & (self.s_uv <= hi + 1e-12), 1) & self.s_on)[0]
        out = np.zeros(len(tuv))
        if len(k) == 0:
            return out
        l0, l1, l2 = barycentric(tuv, self.s_uv[k])
        inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
        ks, ts = np.nonzero(inside)
        if len(ks) == 0:
            return out
        w = np.stack([l0[ks, ts], l1[ks, ts], l2[ks, ts]], 1)
        l2d = np.einsum("kj,kjc->kc", w, tpx[ts])
        L, _ = project(np.einsum("kj,kjc->kc", w, tworld[ts]), self.cam, W, H)
        sp = self.s_px[k[ks]]
        e = np.minimum(np.linalg.norm(sp - l2d, axis=1), np.linalg.norm(sp - L, axis=1))
        np.maximum.at(out, ts, e)
        return out

    # -- relocation -------------------------------------------------------------------------
    def relocate(self, fractions=(0.15, 0.35)):
        """One sweep moving each free inner vertex (not on a side) to the candidate position that
        most lowers the largest error of its triangles: part of the way to each neighbour, or
        the centroid of its neighbours. Returns how many moved."""
        moved = 0
        for x in range(len(self.uv)):
            if x in self.fixed or x in self.side or not self.star[x]:
                continue
            ks = list(self.star[x])
            tri = np.array([self.tris[k] for k in ks])
            ring = np.array(sorted(self.neighbours(x)))
            here = self.uv[x]
            cands = [here + f * (self.uv[y] - here) for y in ring for f in fractions]
            cands.append(self.uv[ring].mean(0))
            cands = np.clip(np.array(cands), 0.0, 1.0)
            world = evaluate(self.ctrl, uv=cands, dtype=np.float64).points.astype(np.float32).astype(np.float64)
            px, _ = project(world, self.cam, W, H)
            m = len(tri)
            at_x = (tri == x)
            tuv = np.repeat(self.uv[tri][None], len(cands), 0)
            tw = np.repeat(self.world[tri][None], len(cands), 0)
            tp = np.repeat(self.px[tri][None], len(cands), 0)
            tuv[:, at_x] = cands[:, None]
            tw[:, at_x] = world[:, None]
            tp[:, at_x] = px[:, None]
            a, b, c = tuv[..., 0, :], tuv[..., 1, :], tuv[..., 2, :]
            area = (b[..., 0] - a[..., 0]) * (c[..., 1] - a[..., 1]) - (b[..., 1] - a[..., 1]) * (c[..., 0] - a[..., 0])
            ok = np.all(area > EPS_AREA, 1)
            if not ok.any():
                continue
            err = self.errors_of(tuv[ok].reshape(-1, 3, 2), tw[ok].reshape(-1, 3, 3), tp[ok].reshape(-1, 3, 2))
            worst = err.reshape(-1, m).max(1)
            now = self.errors(tri).max()
            i = int(np.argmin(worst))
            if worst[i] < now - 1e-6:
                j = np.nonzero(ok)[0][i]
                self.uv[x], self.world[x], self.px[x] = cands[j], world[j], px[j]
                moved += 1
        return moved

    def neighbours(self, x):
        return {y for k in self.star[x] for y in self.tris[k]} - {x}

    # -- collapses --------------------------------------------------------------------------
    def collapse_options(self, x):
        """(error, target) of the best legal collapse of x, or None."""
        if x in self.fixed or not self.star[x]:
            return None
        targets = [y for y in self.neighbours(x)
                   if x not in self.side or (self.side[x] & self.side.get(y, set()))]
        if not targets:
            return None
        tri = np.array([self.tris[k] for k in self.star[x]])
        cand, owner, valid = [], [], []
        for y in targets:
            rows = tri[~np.any(tri == y, 1)]
            new = np.where(rows == x, y, rows)
            if len(new) == 0 or np.any(self.area(new) <= EPS_AREA):
                continue
            cand.append(new)
            valid.append(y)
            owner += [len(cand) - 1] * len(new)
        if not cand:
            return None
        err = self.errors(np.concatenate(cand))
        worst = np.full(len(cand), -np.inf)
        np.maximum.at(worst, np.array(owner), err)
        i = int(np.argmin(worst))
        if worst[i] > self.tol:
            return None
        return float(worst[i]), valid[i]

    def collapse(self, x, y):
        for k in list(self.star[x]):
            t = self.tris[k]
            if y in t:
                self.alive[k] = False
                for z in t:
                    self.star[z].discard(k)
            else:
                self.tris[k] = [y if z == x else z for z in t]
                self.star[y].add(k)
        self.star[x] = set()

    def collapses(self):
        heap, stamp = [], [0] * len(self.uv)
        for x in range(len(self.uv)):
            o = self.collapse_options(x)
            if o:
                heap.append((o[0], x, 0, o[1]))
        heapq.heapify(heap)
        done = 0
        while heap:
            e, x, st, y = heapq.heappop(heap)
            if st != stamp[x] or not self.star[x]:
                continue
            ring = self.neighbours(x)
            self.collapse(x, y)
            done += 1
            for z in ring | self.neighbours(y):
                stamp[z] += 1
                o = self.collapse_options(z)
                if o:
                    heapq.heappush(heap, (o[0], z, stamp[z], o[1]))
        return done

    # -- flips ------------------------------------------------------------------------------
    def flips(self):
        """One sweep of edge flips where the larger error of the two triangles drops."""
        flipped = 0
        edges = {}
        for k, t in enumerate(self.tris):
            if not self.alive[k]:
                continue
            for i in range(3):
                a, b = t[i], t[(i + 1) % 3]
                edges.setdefault((min(a, b), max(a, b)), []).append(k)
        for (a, b), ks in edges.items():
            if len(ks) != 2:
                continue
            k1, k2 = ks
            if not (self.alive[k1] and self.alive[k2]):
                continue
            t1, t2 = self.tris[k1], self.tris[k2]
            if not (a in t1 and b in t1 and a in t2 and b in t2):
                continue
            c = [z for z in t1 if z not in (a, b)][0]
            d = [z for z in t2 if z not in (a, b)][0]
            # orient: t1 = (a, b, c) counter-clockwise
            i = t1.index(a)
            if t1[(i + 1) % 3] != b:
                a, b = b, a
            n1, n2 = [c, d, b], [d, c, a]
            new = np.array([n1, n2])
            if np.any(self.area(new) <= EPS_AREA):
                continue
            if any(k in self.star[c] and d in self.tris[k] for k in self.star[c]):
                continue  # c-d already an edge
            old = self.errors(np.array([t1, t2])).max()
            if self.errors(new).max() < old - 1e-9:
                for z in set(t1) | set(t2):
                    self.star[z].discard(k1)
                    self.star[z].discard(k2)
                self.tris[k1], self.tris[k2] = n1, n2
                for z in n1:
                    self.star[z].add(k1)
                for z in n2:
                    self.star[z].add(k2)
                flipped += 1
        return flipped

    def mesh_parts(self):
        tris = np.array([t for k, t in enumerate(self.tris) if self.alive[k]])
        used = np.unique(tris)
        remap = np.full(len(self.uv), -1)
        remap[used] = np.arange(len(used))
        return self.world[used], self.uv[used], remap[tris]


def decimate_patch(job):
    ordinal, ctrl, cam, n0, samples, side_samples, rounds, relocations, tol, fractions = job
    p = PatchDecimation(ctrl, cam, n0, samples, side_samples, tol)
    history = [p.collapses()]
    for _ in range(rounds):
        f = p.flips()
        m = sum(p.relocate(fractions) for _ in range(relocations))
        c = p.collapses()
        history.append((f, m, c))
        if c == 0 and f == 0:
            break
    world, uv, tris = p.mesh_parts()
    return ordinal, world, uv, tris, p.kept_side, history


def assemble(parts):
    verts, uvs, tris, pids, count = [], [], [], [], 0
    for ordinal, world, uv, t in parts:
        verts.append(world)
        uvs.append(uv)
        tris.append(t + count)
        pids.append(np.full(len(t), ordinal))
        count += len(world)
    return Mesh(np.concatenate(verts).astype(np.float32), None, np.concatenate(tris).astype(np.int32),
                np.concatenate(pids).astype(np.int32), uv=np.concatenate(uvs).astype(np.float32))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--case", default="teapot")
    ap.add_argument("--start", type=int, default=36)
    ap.add_argument("--samples", type=int, default=65)
    ap.add_argument("--side-samples", type=int, default=8)
    ap.add_argument("--verify-samples", type=int, default=129)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--relocations", type=int, default=0, help="relocation sweeps per round (0: none)")
    ap.add_argument("--fractions", default="0.15,0.35", help="relocation steps, as fractions of the way to a neighbour")
    ap.add_argument("--search-tolerance", type=float, default=TOL,
                    help="the tolerance the search keeps (px); below 0.5 leaves room for what its samples miss")
    ap.add_argument("--processes", type=int, default=2)
    ap.add_argument("--json", default="benchmarks/results/tessellation_decimation.json")
    args = ap.parse_args()
    t0 = time.time()
    scene = bezcore.load(DATA / f"{args.case}.bv")
    cam = mid_camera(args.case, scene)
    ad = bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, split=1)
    visible = sorted(int(o) for o in np.unique(ad.patch_ids))
    meshes = UniformMeshes(scene)
    uni, _ = scan_levels(lambda L: screen_error(scene, meshes(L), cam, W, H, samples=33, patches=set(visible)),
                         set(visible))
    tri_a = sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible)
    jobs = []
    for b in scene.buckets:
        if b.triangular:
            raise SystemExit("tensor patches only")
        for local, o in enumerate(np.asarray(b.patch_index)):
            if int(o) in visible:
                jobs.append((int(o), b.control_points(np.float64)[local], cam, args.start, args.samples,
                             args.side_samples, args.rounds, args.relocations, args.search_tolerance,
                             tuple(float(f) for f in args.fractions.split(","))))
    with Pool(args.processes) as pool:
        results = pool.map(decimate_patch, jobs)
    mesh = assemble([(o, w, uv, t) for o, w, uv, t, _, _ in results])
    err = screen_error(scene, mesh, cam, W, H, samples=args.verify_samples)
    err_search = screen_error(scene, mesh, cam, W, H, samples=33)
    n = len(mesh.triangles)
    over = sum(e > TOL for e in err.values())
    row = {"case": args.case, "start": args.start, "samples": args.samples, "rounds": args.rounds,
           "relocations": args.relocations, "fractions": args.fractions, "search_tolerance": args.search_tolerance,
           "uniform_level": uni, "uniform_triangles": tri_a, "adaptive_triangles": int(len(ad.triangles)),
           "decimated_triangles": n, "ratio_vs_uniform": tri_a / n, "target": tri_a / 5,
           "verify_samples": args.verify_samples, "verify_max_px": max(err.values()),
           "verify_patches_over": over, "max_px_at_33": max(err_search.values()),
           "history": {o: h for o, _, _, _, _, h in results}, "seconds": time.time() - t0}
    print(f"{args.case}: (a) level {uni} {tri_a}; adaptive {len(ad.triangles)}; decimated {n} "
          f"= {tri_a / n:.2f}x (target {tri_a / 5:.0f}); check at {args.verify_samples}: "
          f"{row['verify_max_px']:.3f} px, {over} patches over; at 33: {row['max_px_at_33']:.3f} px; "
          f"{row['seconds']:.0f} s", flush=True)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(row, indent=2, default=str))


if __name__ == "__main__":
    main()
