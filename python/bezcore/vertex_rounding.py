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


def vertex_rounding(vertices) -> np.ndarray:
    """Per vertex ((V, 3), float32 or float64): how far from its value as evaluated it can lie
    (half a unit in the last place per coordinate: 2^-24 or 2^-53 of its magnitude)."""
    half = np.finfo(np.asarray(vertices).dtype).eps / 2
    v = np.asarray(vertices, np.float64)
    if len(v) == 0:
        return np.zeros(0)
    # (the stored magnitude is within a relative `half` of the one it came from)
    return math.sqrt(3.0) * half * (1 + 2 * half) * np.max(np.abs(v), axis=1)


def world_rounding(mesh) -> float:
    """The most the rounding moves any point of the mesh (scene units)."""
    r = vertex_rounding(mesh.vertices)
    return float(r.max()) if len(r) else 0.0


def screen_rounding(mesh, view: dict) -> float:
    """The most the rounding moves the projection of a point of the mesh on the image
    (pixels): over the triangles wholly beyond the near plane and not wholly outside one side
    of the view, their vertices' largest rounding times f_px sqrt(1 + tan_x^2 + tan_y^2) (the
    steepest ray of the view) over their least depth (`view`: adaptive.camera_view's numbers).
    A triangle reaching the near plane belongs to a patch whose depth was clamped there, which
    no bound certifies (stats["near_clamped"])."""
    if len(mesh.triangles) == 0:
        return 0.0
    r = vertex_rounding(mesh.vertices)
    h = np.c_[np.asarray(mesh.vertices, np.float64), np.ones(len(mesh.vertices))] @ view["world_to_view"].T
    depth = -h[:, 2]  # the camera looks down -z
    tri = mesh.triangles
    d = depth[tri]
    seen = d.min(axis=1) >= view["near"]
    for axis, tan in ((0, view["tan_x"]), (1, view["tan_y"])):
        c = h[:, axis][tri]
        seen &= ~np.all(c > tan * d, axis=1) & ~np.all(c < -tan * d, axis=1)
    if not seen.any():
        return 0.0
    sec = math.sqrt(1 + view["tan_x"] ** 2 + view["tan_y"] ** 2)
    return float(np.max(r[tri[seen]].max(axis=1) * view["f_px"] * sec / d[seen].min(axis=1)))


__all__ = ["vertex_rounding", "world_rounding", "screen_rounding", "VERTEX_ROUNDING", "WARN_SHARE"]
