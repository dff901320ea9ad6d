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
WARN_SHARE = 0.05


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
    """The most the rounding moves a point of the mesh on the image (pixels), over the triangles
    wholly beyond the near plane and not wholly outside one side of the view (`view`:
    adaptive.camera_view's numbers; `world`: world_rounding's). A world displacement of length
    r at view position p (depth z) moves its projection by at most f_px r |p| / (z (z - r)):
    the projection's derivative has norm sqrt(1 + (x/z)^2 + (y/z)^2) / z = |p| / z^2. So a
    triangle's points move by at most f_px R max(sec, |p_i| / z_i) / (z - R), R its vertices'
    largest rounding, z their least depth, sec the steepest ray on the image (a point of the
    world triangle on screen) and |p_i| / z_i its vertices' own (the screen-space interpolant of
    the projected vertices, which the bounds on screen hold to the tolerance). A triangle
    reaching the near plane belongs to a patch whose depth was clamped there, which no bound
    certifies, or lies off the view (stats["near_clamped"], "Parts off the view"). An upper
    bound: the near plane's where that is at most `enough`; else each triangle that could
    reach more one by one, and the others by their nearest vertex."""
    if len(mesh.triangles) == 0 or world == 0:
        return 0.0
    f, near = view["f_px"], view["near"]
    sec = math.sqrt(1 + view["tan_x"] ** 2 + view["tan_y"] ** 2)
    v = np.asarray(mesh.vertices)
    # every vertex lies within `reach` of the eye, so |p| / z <= reach / near beyond the near plane
    reach = math.sqrt(3.0) * float(np.abs(v).max()) + float(np.linalg.norm(view["eye"]))

    def bound(most, steep, least):  # triangles' bound from their largest rounding, |p| / z, least depth
        return f * most * np.maximum(steep, sec) / (least - most) if np.all(least > most) else math.inf

    coarse = bound(world, reach / near, near)
    if coarse <= enough:
        return float(coarse)
    m = view["world_to_view"]
    h = np.asarray(v, np.float64) @ m[:3, :3].T + m[:3, 3]
    d = -h[:, 2]  # the camera looks down -z
    slope = np.sqrt(h[:, 0] ** 2 + h[:, 1] ** 2 + d ** 2) / np.maximum(d, near)  # |p| / z beyond the near plane
    # A triangle of vertices all deeper than `close` and no steeper than `steep_cap` stays within
    # an eighth of `enough`: those together, by their nearest and steepest vertex (a figure well
    # under `enough`, not one at it), the others one by one.
    steep_cap = 4 * sec
    close = world + 8 * f * world * steep_cap / enough if enough > 0 else math.inf
    odd = (d < close) | (slope > steep_cap)
    calm = ~odd & (d >= near)
    total = float(bound(world, slope[calm].max(), d[calm].min())) if calm.any() else 0.0
    tri = mesh.triangles
    tri = tri[odd[tri[:, 0]] | odd[tri[:, 1]] | odd[tri[:, 2]]]
    if len(tri) == 0:
        return total
    t0, t1, t2 = tri[:, 0], tri[:, 1], tri[:, 2]
    least = np.minimum(np.minimum(d[t0], d[t1]), d[t2])
    seen = least >= near
    for axis, tan in ((0, view["tan_x"]), (1, view["tan_y"])):
        for out in (h[:, axis] > tan * d, h[:, axis] < -tan * d):
            seen &= ~(out[t0] & out[t1] & out[t2])
    if not seen.any():
        return total
    t0, t1, t2, least = t0[seen], t1[seen], t2[seen], least[seen]
    rv = vertex_rounding(v)
    most = np.maximum(np.maximum(rv[t0], rv[t1]), rv[t2])
    steep = np.maximum(np.maximum(slope[t0], slope[t1]), slope[t2])
    return max(total, float(np.max(bound(most, steep, least))))

__all__ = ["vertex_rounding", "world_rounding", "screen_rounding", "VERTEX_ROUNDING", "WARN_SHARE"]
