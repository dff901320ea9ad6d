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
    points moved by N(0, 0.08) in x and y and by N(0, a) in z, a from U(0.05, 0.6)."""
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


def random_view(rng, scene: Scene, aspect: float) -> Camera:
    """A camera about Camera.frame of the scene: azimuth U(-180, 180), elevation U(-70, 70),
    distance times 0.5, 1 or 2."""
    base = Camera.frame(view_bounds(scene), azimuth=rng.uniform(-180, 180), elevation=rng.uniform(-70, 70),
                        aspect=aspect)
    scale = float(rng.choice([0.5, 1.0, 2.0]))
    return Camera(base.target + scale * (base.eye - base.target), base.target, fov=base.fov)


__all__ = ["random_patch", "random_view"]
