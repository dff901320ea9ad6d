"""How far storing an adaptive mesh's vertices (float32 by default, or float64) can move it,
on top of the error its bounds certify (those hold for the vertices as evaluated, in float64).

Rounding to nearest moves each coordinate by at most half a unit in the last place, at most
2^-24 (float32) or 2^-53 (float64) of its magnitude, so a vertex moves by at most sqrt(3) times
that of its largest |coordinate|, and any point of a triangle by at most the most any of its
vertices moved. In float32 far from the origin that is not small: at 1e5 scene units it is
0.01, where a tolerance of 1e-3 asks for ten times less (docs/LIMITS.md).
"""
from __future__ import annotations

import math

import numpy as np

#: Per float32 vertex: at most this times its largest |coordinate| (float64: 2^-53 for 2^-24).
VERTEX_ROUNDING = math.sqrt(3.0) * 2.0 ** -24
#: tessellate warns where the rounding reaches this share of the tolerance.
WARN_SHARE = 0.01


def _factor(vertices) -> float:
    """Per vertex of this array's dtype: at most this times its largest |coordinate| (half a
    unit in the last place per coordinate, sqrt(3) for three; the stored magnitude is within a
    relative `half` of the one it came from)."""
    half = float(np.finfo(np.asarray(vertices).dtype).eps) / 2
    return math.sqrt(3.0) * half * (1 + 2 * half)


def vertex_rounding(vertices) -> np.ndarray:
    """Per vertex ((V, 3), float32 or float64): how far from its value as evaluated it can lie."""
    a = np.abs(np.asarray(vertices))
    if len(a) == 0:
        return np.zeros(0)
    # (column by column: NumPy's reduction along rows of 3 is many times slower)
    return _factor(vertices) * np.maximum(np.maximum(a[:, 0], a[:, 1]), a[:, 2]).astype(np.float64)


def world_rounding(mesh) -> float:
    """The most the rounding moves any point of the mesh (scene units)."""
    v = np.asarray(mesh.vertices)
    return _factor(v) * float(np.abs(v).max()) if len(v) else 0.0


def screen_rounding(mesh, view: dict, world: float, enough=0.0) -> float:
    """The most the rounding moves the projection of a point of the mesh on the image (pixels):
    over the triangles wholly beyond the near plane and not wholly outside one side of the
    view, their vertices' largest rounding times f_px sqrt(1 + tan_x^2 + tan_y^2) (the
    steepest ray of the view) over their least depth (`view`: adaptive.camera_view's numbers;
    `world`: world_rounding's). A triangle reaching the near plane belongs to a patch whose
    depth was clamped there, which no bound certifies (stats["near_clamped"]). An upper bound:
    the near plane's where that is at most `enough`; else each triangle that could reach more
    one by one, and the others by their nearest vertex."""
    if len(mesh.triangles) == 0:
        return 0.0
    scale = view["f_px"] * math.sqrt(1 + view["tan_x"] ** 2 + view["tan_y"] ** 2)
    bound = world * scale / view["near"]  # every counted point lies beyond the near plane
    if bound <= enough:
        return bound
    m = view["world_to_view"]
    v = np.asarray(mesh.vertices)
    depth = -(v @ m[2, :3] + m[2, 3])  # the camera looks down -z
    close = world * scale / enough if enough > 0 else math.inf
    near_one = depth < close
    rest = depth[~near_one & (depth >= view["near"])]
    bound = world * scale / float(rest.min()) if len(rest) else 0.0
    tri = mesh.triangles
    tri = tri[near_one[tri[:, 0]] | near_one[tri[:, 1]] | near_one[tri[:, 2]]]
    if len(tri) == 0:
        return bound
    ids, local = np.unique(tri, return_inverse=True)
    local = local.reshape(tri.shape)
    h = np.asarray(v[ids], np.float64) @ m[:3, :3].T + m[:3, 3]
    d, r = -h[:, 2], vertex_rounding(v[ids])
    t0, t1, t2 = local[:, 0], local[:, 1], local[:, 2]
    least = np.minimum(np.minimum(d[t0], d[t1]), d[t2])
    seen = least >= view["near"]
    for axis, tan in ((0, view["tan_x"]), (1, view["tan_y"])):
        for out in (h[:, axis] > tan * d, h[:, axis] < -tan * d):
            seen &= ~(out[t0] & out[t1] & out[t2])
    if seen.any():
        most = np.maximum(np.maximum(r[t0], r[t1]), r[t2])
        bound = max(bound, float(np.max(most[seen] / least[seen]) * scale))
    return bound

__all__ = ["vertex_rounding", "world_rounding", "screen_rounding", "VERTEX_ROUNDING", "WARN_SHARE"]
