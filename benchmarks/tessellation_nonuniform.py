"""How few triangles a non-uniform tensor grid per patch could use (a measurement, not a test).

Issue 6 asks for 5x fewer triangles than (a), one uniform level for the whole scene (see
benchmarks/tessellation.py). Uniform nu x nv grids per patch reach 3.07x on the teapot, a quadtree
of them 4.14x (benchmarks/tessellation_subpatch.py). This asks whether a grid whose parameter
lines follow the curvature inside each patch does better: per patch, a tensor product of a
non-uniform u partition and a non-uniform v partition.

Knots: the visible patch (as the adaptive mesh keeps it) is evaluated in float64 on a fine
grid (--fine, 129 x 129), projected to the screen (bezcore.bench.tess_error.project) and its
screen-space second derivatives |F_uu|, |F_vv| (and, for the record, |F_uv|) are estimated by
finite differences. The densities rho_u(u) = (max over v of |F_uu|)^(1/2), rho_v likewise,
and the nu + 1 u knots split the integral of rho_u^alpha into equal parts (likewise v). alpha = 0
is the uniform grid, alpha = 1 equidistributes the 1-D interpolation error h^2 |F''| / 8.

Search, for each alpha and patch, by measurement with the benchmark's own tool
(bezcore.bench.tess_error.screen_error, which locates each sample's triangle by Mesh.uv, so it
takes any parameter triangulation): the least square n x n (a scan of n from 1, as the
benchmark finds (b); at alpha = 0 it is (b), and the scan's whole-scene level is (a)), then the
(nu, nv) with the fewest triangles 2 nu nv below it (tessellation_subpatch.least_pair, bisection,
both orientations). Then the best alpha per patch. The grids chosen are measured again with
--verify-samples (65) jittered samples: non-uniform grids have small cells that the search's
samples could miss.

With --quadtree 1,2,4,8 it does the same search on the k x k sub-patches of every patch
(tessellation_subpatch.subdivide) and reports the best quadtree of those pieces
(tessellation_subpatch.quadtree), with uniform and with non-uniform grids in the pieces.

The sums are optimistic in one way: they leave out what a crack-free mesh needs where
neighbouring patches put different knots on a shared edge (transition triangles or shared edge
knots). They are pessimistic in another: the knot placement is a heuristic (one 1-D density per
direction, max over the other parameter), not the optimum, so they are an upper bound on the
best non-uniform tensor grid per patch (as this tool measures the error).

    PYTHONPATH=python python benchmarks/tessellation_nonuniform.py --samples 25 \\
        [--json benchmarks/results/tessellation_nonuniform.json] [--cases teapot,cubeg2,tor] \\
        [--alphas 0,0.25,0.5,0.75,1,1.5] [--verify-samples 65] [--quadtree 1,2,4,8 --cases teapot]
"""
from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import bezcore
from bezcore.bench.tess_error import project, screen_error
from bezcore.evaluation import evaluate

from tessellation import DATA, H, TOL, W, UniformMeshes, scan_levels, triangles_per_patch
from tessellation_subpatch import grid_mesh, least_pair, mid_camera, quadtree, run_batched, subdivide


def second_derivatives(ctrl, cam, fine):
    """|F_uu| (fine-2, fine), |F_vv| (fine, fine-2), |F_uv| (fine-2, fine-2) in pixels: finite
    differences of the patch projected to the screen on a fine x fine parameter grid (float64)."""
    F, _ = project(evaluate(ctrl, grid=fine, dtype=np.float64).points.reshape(-1, 3), cam, W, H)
    F = F.reshape(fine, fine, 2)
    h2 = (1.0 / (fine - 1)) ** 2
    fuu = np.linalg.norm(F[2:] - 2 * F[1:-1] + F[:-2], axis=-1) / h2
    fvv = np.linalg.norm(F[:, 2:] - 2 * F[:, 1:-1] + F[:, :-2], axis=-1) / h2
    fuv = np.linalg.norm(F[2:, 2:] - F[2:, :-2] - F[:-2, 2:] + F[:-2, :-2], axis=-1) / (4 * h2)
    return fuu, fvv, fuv


class Knots:
    """Each patch's u and v knots for a given alpha and count: nodes that split the integral of
    rho^alpha over [0, 1] into equal parts (piecewise-linear rho on the fine grid)."""

    def __init__(self, scene, cam, ordinals, fine):
        self.rho, self.fine = {}, np.linspace(0, 1, fine)
        self.curvature = {}
        for b in scene.buckets:
            for local, o in enumerate(np.asarray(b.patch_index)):
                if int(o) not in ordinals:
                    continue
                fuu, fvv, fuv = second_derivatives(b.control_points(np.float64)[local], cam, fine)
                # one density per direction: max over the other parameter, the ends padded
                rho_u = np.sqrt(np.pad(fuu.max(1), 1, mode="edge"))
                rho_v = np.sqrt(np.pad(fvv.max(0), 1, mode="edge"))
                self.curvature[int(o)] = {"max_fuu_px": float(fuu.max()), "max_fvv_px": float(fvv.max()),
                                          "max_fuv_px": float(fuv.max())}
                self.rho[int(o)] = (rho_u, rho_v)

    def nodes(self, rho, alpha, n):
        uniform = np.arange(n + 1) / n
        if alpha == 0 or rho.max() <= 0:
            return uniform
        d = np.maximum(rho ** alpha, 1e-6 * rho.max() ** alpha)  # a floor: c rises strictly, interp inverts it
        c = np.concatenate([[0.0], np.cumsum((d[1:] + d[:-1]) / 2)])
        t = np.interp(uniform * c[-1], c, self.fine)
        t[0], t[-1] = 0.0, 1.0
        return t

    def __call__(self, alpha, nu, nv):
        """ordinal -> (us, vs) for grid_mesh(knots=)."""
        return lambda o: (self.nodes(self.rho[o][0], alpha, nu), self.nodes(self.rho[o][1], alpha, nv))


def chosen_error(scene, cam, knots, chosen, samples):
    """Measured error of each patch's chosen grid {o: (alpha, nu, nv)} with `samples`, batched by grid."""
    groups, out = {}, {}
    for o, g in chosen.items():
        groups.setdefault(g, []).append(o)
    for (alpha, nu, nv), os_ in groups.items():
        out.update(screen_error(scene, grid_mesh(scene, nu, nv, os_, knots(alpha, nu, nv)), cam, W, H,
                                samples=samples, patches=set(os_)))
    return out


def least_grids(name, scene, cam, pieces, samples, alphas, knots):
    """For each alpha, each piece's least square level (a scan from 1, all pieces at once) and
    then its cheapest nu x nv within the tolerance: ({alpha: {piece: (nu, nv)}}, a row per alpha,
    and the least uniform level for all the pieces at once, (a))."""
    uniform = UniformMeshes(scene)
    rows, per_alpha, uni = [], {}, None
    for alpha in alphas:
        t1 = time.perf_counter()

        def mesh(nu, nv, ordinals):
            if alpha == 0 and nu == nv:
                return uniform(nu)  # exactly the benchmark's uniform meshes
            return grid_mesh(scene, nu, nv, ordinals, knots(alpha, nu, nv))

        level, square = scan_levels(lambda L: screen_error(scene, mesh(L, L, pieces), cam, W, H, samples=samples,
                                                           patches=pieces), pieces)
        if alpha == 0:  # the benchmark's (a): one uniform level for the whole scene
            uni = level
        known = {}

        def fits_many(pair, ordinals):
            todo = [o for o in ordinals if (o, pair) not in known]
            if todo:
                e = screen_error(scene, mesh(*pair, todo), cam, W, H, samples=samples, patches=set(todo))
                known.update({(o, pair): e.get(o, 0.0) <= TOL for o in todo})
            return {o: known[o, pair] for o in ordinals}

        aniso = run_batched({o: least_pair(n) for o, n in square.items()}, fits_many)
        per_alpha[alpha] = aniso
        tri_sq = sum(2 * n * n for n in square.values())
        tri_an = sum(2 * nu * nv for nu, nv in aniso.values())
        row = {"case": name, "alpha": alpha, "patches": len(pieces), "square_triangles": int(tri_sq),
               "anisotropic_triangles": int(tri_an), "seconds": time.perf_counter() - t1}
        rows.append(row)
        print(f"{name:12s} alpha={alpha:<4g} square {tri_sq:6d}  anisotropic {tri_an:6d}  "
              f"[{row['seconds']:.0f} s]", flush=True)
    return per_alpha, rows, uni


def measure(name, scene, cam, samples, alphas, verify_samples, fine):
    visible = {int(o) for o in np.unique(bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, split=1).patch_ids)}
    t0 = time.perf_counter()
    knots = Knots(scene, cam, visible, fine)
    per_alpha, rows, uni = least_grids(name, scene, cam, visible, samples, alphas, knots)
    tri_a = sum(v for o, v in triangles_per_patch(scene, uni).items() if o in visible)
    # Best alpha per patch (fewest triangles; the smaller alpha on a tie).
    best = {o: min(((a, *per_alpha[a][o]) for a in alphas), key=lambda g: (2 * g[1] * g[2], g[0]))
            for o in visible}
    tri_best = sum(2 * nu * nv for _, nu, nv in best.values())
    # The chosen grids measured again, with the search's samples and with denser ones.
    verify = {}
    for label, chosen in [(f"alpha={a:g}", {o: (a, *per_alpha[a][o]) for o in visible}) for a in alphas] + \
            [("best", best)]:
        e_s = chosen_error(scene, cam, knots, chosen, samples)
        e_v = chosen_error(scene, cam, knots, chosen, verify_samples)
        over = sorted(o for o in chosen if e_v.get(o, 0.0) > TOL)
        verify[label] = {"triangles": int(sum(2 * nu * nv for _, nu, nv in chosen.values())),
                         "max_error_px": max(e_s.values()), "max_error_px_verify": max(e_v.values()),
                         "patches_over_verify": len(over),
                         "worst_verify": {str(o): e_v[o] for o in over}}
        print(f"{name:12s} {label:10s} {verify[label]['triangles']:6d} triangles  max error {max(e_s.values()):.3f} px "
              f"({samples} samples), {max(e_v.values()):.3f} px ({verify_samples} samples; {len(over)} patches over "
              f"{TOL})", flush=True)
    summary = {"case": name, "uniform_level": uni, "uniform_triangles": int(tri_a), "target_triangles": tri_a // 5,
               "best_triangles": int(tri_best), "ratio_best": tri_a / tri_best,
               "alpha_counts": {f"{a:g}": sum(1 for g in best.values() if g[0] == a) for a in alphas},
               "by_alpha": {f"{r['alpha']:g}": r["anisotropic_triangles"] for r in rows},
               "ratio_by_alpha": {f"{r['alpha']:g}": tri_a / r["anisotropic_triangles"] for r in rows},
               "verify_samples": verify_samples, "verify": verify,
               "best_of_0_0.5_1": int(sum(min(2 * per_alpha[a][o][0] * per_alpha[a][o][1]
                                              for a in alphas if a in (0, 0.5, 1)) for o in visible)),
               "grids": {str(o): {"alpha": g[0], "nu": g[1], "nv": g[2], **knots.curvature[o],
                                  "by_alpha": {f"{a:g}": list(per_alpha[a][o]) for a in alphas}}
                         for o, g in sorted(best.items())},
               "seconds": time.perf_counter() - t0}
    print(f"{name:12s} (a) level {uni} {tri_a} triangles, target <= {tri_a // 5}; best alpha per patch {tri_best} "
          f"({summary['ratio_best']:.2f}x; alphas used {summary['alpha_counts']}; best of alpha 0, 0.5, 1 only "
          f"{summary['best_of_0_0.5_1']})  [{summary['seconds']:.0f} s]",
          flush=True)
    return rows, summary


def quadtree_measure(name, scene, cam, samples, alphas, fine, ks):
    """The same search on the k x k sub-patches of every visible patch (tessellation_subpatch's
    exact subdivision, samples in each piece's own parameters), then the best quadtree of the
    pieces (tessellation_subpatch.quadtree), with uniform nu x nv pieces (alpha 0) and with the
    best alpha per piece."""
    visible = {int(o) for o in np.unique(bezcore.tessellate(scene, cam, W, H, tolerance_px=TOL, split=1).patch_ids)}
    t0 = time.perf_counter()
    costs, rows = {"uniform": {}, "best": {}}, []
    for k in ks:
        sub, places = subdivide(scene, k)
        keep = {o for o, (p, _, _) in enumerate(places) if p in visible}
        per_alpha, r, _ = least_grids(f"{name} {k}x{k}", sub, cam, keep, samples, alphas, Knots(sub, cam, keep, fine))
        cells = {a: {o: 2 * nu * nv for o, (nu, nv) in g.items()} for a, g in per_alpha.items()}
        costs["uniform"][k] = {places[o]: c for o, c in cells[0].items()}
        costs["best"][k] = {places[o]: min(cells[a][o] for a in alphas) for o in keep}
        rows.append({"k": k, "pieces": len(keep), "by_alpha": {f"{x['alpha']:g}": x["anisotropic_triangles"] for x in r},
                     "best_triangles": int(sum(costs["best"][k].values()))})
        print(f"{name:12s} {k}x{k}  best alpha per piece {rows[-1]['best_triangles']:6d}", flush=True)
    out = {"case": name, "ks": ks, "rows": rows}
    for variant, c in costs.items():
        out[f"quadtree_{variant}_triangles"] = int(sum(quadtree(c, ks[0], pl) for pl in c[ks[0]]))
    out["seconds"] = time.perf_counter() - t0
    print(f"{name:12s} best quadtree {ks[0]}..{ks[-1]}: uniform nu x nv pieces {out['quadtree_uniform_triangles']}, "
          f"best alpha per piece {out['quadtree_best_triangles']}  [{out['seconds']:.0f} s]", flush=True)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", default="benchmarks/results/tessellation_nonuniform.json")
    ap.add_argument("--samples", type=int, default=25, help="samples per patch side in the search")
    ap.add_argument("--verify-samples", type=int, default=65, help="samples per side to check the chosen grids")
    ap.add_argument("--cases", default="teapot,cubeg2,tor")
    ap.add_argument("--alphas", default="0,0.25,0.5,0.75,1,1.5")
    ap.add_argument("--fine", type=int, default=129, help="parameter grid for the second derivatives")
    ap.add_argument("--quadtree", default="", help="e.g. 1,2,4,8: instead, the best quadtree of k x k pieces "
                    "with non-uniform knots in each (tessellation_subpatch's split and quadtree)")
    args = ap.parse_args()
    alphas = [float(a) for a in args.alphas.split(",")]
    assert alphas[0] == 0, "alpha 0 (uniform) comes first: it gives (a)"
    rows, summaries, t0 = [], [], time.perf_counter()
    for f in args.cases.split(","):
        s = bezcore.load(DATA / f"{f}.bv")
        if args.quadtree:
            summaries.append(quadtree_measure(f"{f} mid", s, mid_camera(f, s), args.samples, alphas, args.fine,
                                              [int(k) for k in args.quadtree.split(",")]))
        else:
            r, summary = measure(f"{f} mid", s, mid_camera(f, s), args.samples, alphas, args.verify_samples,
                                 args.fine)
            rows += r
            summaries.append(summary)
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"width": W, "height": H, "tolerance_px": TOL, "samples": args.samples,
                                               "verify_samples": args.verify_samples, "alphas": alphas,
                                               "fine": args.fine, "rows": rows, "summaries": summaries,
                                               "seconds": time.perf_counter() - t0}, indent=2))


if __name__ == "__main__":
    main()
