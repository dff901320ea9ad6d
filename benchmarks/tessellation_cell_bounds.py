"""How much the certified grid cells give away, and to what (a measurement, not a test).

The teapot at Camera.frame (1024x768, 0.5 px) is cut into k x k sub-patches (exact de Casteljau,
as benchmarks/tessellation_subpatch.py cuts it) and tessellated with split=1, so that each
sub-patch's certified inner grid (stats["interior_levels"]) can be set against:
  measured     the anisotropic grid nu x nv with the fewest cells whose measured screen error is
               within the tolerance (tessellation_subpatch.py's search, bezcore.bench.tess_error);
  exact sups   the least grid that each cell bound would certify if it knew the exact sups of
               the projected surface's second derivatives over every cell (finite differences of
               the projection on a G x G parameter grid, float64), instead of bounds over windows
               of pieces: the sum bound (1/8)(M_u + 2 M_uv + M_v); the edge-direction bound with
               the sup along the cell's diagonal (i, j) -> (i + 1, j + 1), the one the mesh uses;
               and the better of the two diagonals per sub-patch and per cell.
It also reports how far the certified grids are from the tolerance by measurement. The exact-sup
columns are not bounds (finite differences on samples): they say how much tighter sups could
still save, and what a per-patch or per-cell choice of diagonal would.

    PYTHONPATH=python python benchmarks/tessellation_cell_bounds.py [--k 2] [--grid 65]
"""
from __future__ import annotations

import argparse
import time
from math import comb

import numpy as np

import bezcore
from bezcore.bench.tess_error import project, screen_error

from tessellation import DATA, H, TOL, W
from tessellation_subpatch import grid_mesh, least_level, least_pair, mid_camera, run_batched, subdivide, UniformMeshes


def bernstein(n, t):
    return np.stack([comb(n, i) * t**i * (1 - t)**(n - i) for i in range(n + 1)], 1)


def projected(net, cam, t):
    """The polynomial patch `net` (degree (m, n), points in [..., :3]) on screen at the parameters
    t x t, float64: (G, G, 2) pixels."""
    S = np.einsum("ia,jb,abc->ijc", bernstein(net.shape[0] - 1, t), bernstein(net.shape[1] - 1, t), net[..., :3])
    return project(S.reshape(-1, 3), cam, W, H)[0].reshape(len(t), len(t), 2)


def cell_max(A, x, nu, nv):
    """The largest of A (values at the sorted parameters x along both axes) in each of nu x nv
    cells."""
    bu = np.flatnonzero(np.diff(np.minimum((x * nu).astype(int), nu - 1), prepend=-1))
    bv = np.flatnonzero(np.diff(np.minimum((x * nv).astype(int), nv - 1), prepend=-1))
    return np.maximum.reduceat(np.maximum.reduceat(A, bu, axis=0), bv, axis=1)


def edge_bound(M):
    """The edge-direction bound of triangles with sups M[..., 3] along their edges."""
    best = np.inf
    for k in range(3):
        A = np.maximum(M[..., (k + 1) % 3], M[..., (k + 2) % 3])
        B = M[..., k] / 4
        best = np.minimum(best, (A + 2 * B) ** 2 / (8 * (A + B) + 1e-300))
    return best


def least_cells(error, cap=64):
    """The (nu, nv) with the fewest cells whose error(nu, nv) is within the tolerance."""
    best = None
    for nu in range(1, cap + 1):
        for nv in range(1, cap + 1):
            if best and nu * nv >= best[0] * best[1]:
                break
            if error(nu, nv) <= TOL:
                best = (nu, nv)
                break
    return best


def exact_sup_grids(P, t):
    """The least grids of the exact-sup bounds for one sub-patch on screen: {name: cells}."""
    h = t[1] - t[0]
    x = t[1:-1]
    Puu = (P[2:, 1:-1] - 2 * P[1:-1, 1:-1] + P[:-2, 1:-1]) / h**2
    Pvv = (P[1:-1, 2:] - 2 * P[1:-1, 1:-1] + P[1:-1, :-2]) / h**2
    Puv = (P[2:, 2:] - P[2:, :-2] - P[:-2, 2:] + P[:-2, :-2]) / (4 * h**2)
    nuu, nvv, nuv = (np.linalg.norm(a, axis=-1) for a in (Puu, Pvv, Puv))

    def bounds(nu, nv, sign):
        Mu, Mv = cell_max(nuu, x, nu, nv) / nu**2, cell_max(nvv, x, nu, nv) / nv**2
        Muv = cell_max(nuv, x, nu, nv) / (nu * nv)
        Md = cell_max(np.linalg.norm(Puu / nu**2 + sign * 2 * Puv / (nu * nv) + Pvv / nv**2, axis=-1), x, nu, nv)
        total = (Mu + 2 * Muv + Mv) / 8
        return total, np.minimum(total, edge_bound(np.stack([Mu, Mv, Md], -1)))

    cases = {
        "sum": lambda a, b: bounds(a, b, 1)[0].max(),
        "edge": lambda a, b: bounds(a, b, 1)[1].max(),
        "edge, diagonal per sub-patch": lambda a, b: min(bounds(a, b, 1)[1].max(), bounds(a, b, -1)[1].max()),
        "edge, diagonal per cell": lambda a, b: np.minimum(bounds(a, b, 1)[1], bounds(a, b, -1)[1]).max(),
    }
    return {name: 2 * np.prod(least_cells(fn)) for name, fn in cases.items()}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--k", type=int, default=2)
    ap.add_argument("--grid", type=int, default=65)
    args = ap.parse_args()
    t0 = time.perf_counter()
    teapot = bezcore.load(DATA / "teapot.bv")
    cam = mid_camera("teapot", teapot)
    sub, _ = subdivide(teapot, args.k)
    mesh = bezcore.tessellate(sub, cam, W, H, tolerance_px=TOL, split=1)
    levels = np.asarray(mesh.stats["interior_levels"])
    keep = sorted(int(o) for o in np.unique(mesh.patch_ids))
    certified = {o: 2 * int(levels[o][0]) * int(levels[o][1]) for o in keep}
    measured_error = screen_error(sub, mesh, cam, W, H, patches=set(keep))
    # the least measured anisotropic grid per sub-patch (tessellation_subpatch.py's search)
    meshes, errors, known = UniformMeshes(sub), {}, {}

    def uniform_error(L):
        if L not in errors:
            errors[L] = screen_error(sub, meshes(L), cam, W, H, patches=set(keep))
        return errors[L]

    square = {o: least_level(lambda L: uniform_error(L).get(o, 0.0) <= TOL) for o in keep}

    def fits_many(pair, ordinals):
        todo = [o for o in ordinals if (o, pair) not in known]
        if todo:
            e = screen_error(sub, grid_mesh(sub, *pair, todo), cam, W, H, patches=set(todo))
            known.update({(o, pair): e.get(o, 0.0) <= TOL for o in todo})
        return {o: known[o, pair] for o in ordinals}

    aniso = run_batched({o: least_pair(n) for o, n in square.items()}, fits_many)
    measured = {o: 2 * nu * nv for o, (nu, nv) in aniso.items()}
    t = np.linspace(0, 1, args.grid)
    nets = {int(o): np.asarray(net, np.float64) for b in sub.buckets for o, net in zip(np.asarray(b.patch_index), b.points)}
    exact = [exact_sup_grids(projected(nets[o], cam, t), t) for o in keep]
    print(f"teapot at Camera.frame, k = {args.k}: {len(keep)} sub-patches, mesh {len(mesh.triangles)} triangles")
    print(f"  inner-grid triangles (2 nu nv): certified {sum(certified.values())}, measured {sum(measured.values())} "
          f"({sum(certified.values()) / sum(measured.values()):.2f}x)")
    for name in exact[0]:
        total = sum(e[name] for e in exact)
        print(f"  exact sups, {name}: {total} ({total / sum(measured.values()):.2f}x measured)")
    q = np.quantile([measured_error.get(o, 0.0) for o in keep], [0, 0.25, 0.5, 0.75, 1])
    print("  certified grids' measured error, px (min, quartiles, max):", " ".join(f"{v:.3f}" for v in q))
    print(f"  [{time.perf_counter() - t0:.0f} s]")


if __name__ == "__main__":
    main()
