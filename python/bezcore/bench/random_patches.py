"""Random wavy patches and random views, for measuring the adaptive tessellation beyond the
sample scenes (tests/test_adaptive_tessellation.py, benchmarks/tessellation_random_patches.py)."""
from __future__ import annotations

import numpy as np

from ..adaptive import view_bounds
from ..camera import Camera
from ..scene import Scene


def random_patch(rng, kind="tensor"):
    """Control points of one patch of degree 2 to 5 over the unit square ("tensor", "rational":
    homogeneous, weights e^U(-1.2, 1.2)) or triangle ("triangle", BezierView order): the lattice
    points moved by N(0, 0.08) in x and y and by N(0, a) in z, a from U(0.05, 0.6). "ruled" and
    "ruled_triangle": patches with one straight side (ruled_patch)."""
    if kind in ("ruled", "ruled_triangle"):
        return ruled_patch(rng, kind == "ruled_triangle")
    amp = rng.uniform(0.05, 0.6)
    if kind == "triangle":
        d = int(rng.integers(2, 6))
        net = np.zeros(((d + 1) * (d + 2) // 2, 3))
        for k in range(d + 1):
            for j in range(d + 1 - k):  # tri_index(j, k, d)
                net[k * (d + 1) - k * (k - 1) // 2 + j] = (j / d + rng.normal(0, 0.08), k / d + rng.normal(0, 0.08),
                                                          rng.normal(0, amp))
        return net
    m, n = int(rng.integers(2, 6)), int(rng.integers(2, 6))
    a, b = np.meshgrid(np.arange(m + 1) / m, np.arange(n + 1) / n, indexing="ij")
    net = np.stack([a + rng.normal(0, 0.08, a.shape), b + rng.normal(0, 0.08, a.shape), rng.normal(0, amp, a.shape)], -1)
    if kind == "rational":
        w = np.exp(rng.uniform(-1.2, 1.2, a.shape))
        net = np.concatenate([net * w[..., None], w[..., None]], -1)
    return net


def ruled_patch(rng, triangular=False):
    """A patch with one straight, evenly parametrised side from a to b (N(0, 1) points), whose
    other points leave it by N(0, 0.6) plus a drift N(0, 1) that grows across: tensor of degree
    1 or 2 across and 2 to 4 along (the straight side as u = 0, or as v = 0 half the time), or
    a triangle of degree 2 to 4 whose side w = 0 is straight. Such sides take level 1 while the
    surface's curvature along them grows away from them: the case the thin strips are for."""
    a, b = rng.normal(0, 1, 3), rng.normal(0, 1, 3)
    if triangular:
        d = int(rng.integers(2, 5))
        pts = []
        for k in range(d + 1):
            for j in range(d + 1 - k):  # tri_index(j, k, d): k = 0 is the side w = 0
                p = a + (b - a) * j / d
                pts.append(p if k == 0 else p + rng.normal(0, 1, 3) * k / d + rng.normal(0, 0.4, 3))
        return np.array(pts)
    along, across = int(rng.integers(2, 5)), int(rng.integers(1, 3))
    net = np.zeros((across + 1, along + 1, 3))
    net[0] = a + (b - a) * (np.arange(along + 1) / along)[:, None]
    for i in range(1, across + 1):
        net[i] = net[0] + rng.normal(0, 0.6, (along + 1, 3)) + rng.normal(0, 1, 3) * i / across
    return np.ascontiguousarray(net.transpose(1, 0, 2)) if rng.random() < 0.5 else net


def random_view(rng, scene: Scene, aspect: float) -> Camera:
    """A camera about Camera.frame of the scene: azimuth U(-180, 180), elevation U(-70, 70),
    distance times 0.5, 1 or 2."""
    base = Camera.frame(view_bounds(scene), azimuth=rng.uniform(-180, 180), elevation=rng.uniform(-70, 70),
                        aspect=aspect)
    scale = float(rng.choice([0.5, 1.0, 2.0]))
    return Camera(base.target + scale * (base.eye - base.target), base.target, fov=base.fov)


__all__ = ["random_patch", "random_view"]
