"""Highlight lines and reflection lines: stripes that show how smoothly a surface's normals vary.

Highlight lines (Beier and Chen, "Highlight-line algorithm for realtime surface-quality
assessment", CAD 26(4), 1994): a linear light L(lambda) = A + lambda B and, at a surface point P
with unit normal N, the normal line P + mu N. Their signed distance

    d(P) = (A - P) . (B x N) / |B x N|

taken modulo a step gives one stripe per light of the family of lines parallel to L, ``step``
apart. A tangent discontinuity of the surface shows as a break in the stripes, a curvature
discontinuity as a kink.

Reflection lines use the view ray reflected about N, r = v - 2 (v . N) N, in place of N: the
line P + mu r against the same light line. On a plane they are straight; with the light line
parallel to the plane, parallel to it.

Everything here works on the G-buffer's view-space positions and normals; the light line is
given in world space and brought into view space with the camera's view matrix. Where the two
lines are parallel (B x N = 0) the distance is that of parallel lines, |(A - P) x B| / |B|, so
no pixel is NaN.
"""
from __future__ import annotations

import numpy as np

from .camera import mul

#: The analysis views this module draws.
LINE_VIEWS = ("highlight", "reflection")
#: Default spacing of the lights, as a fraction of the scene's bounding radius.
DEFAULT_STEP_FRACTION = 0.2
#: Default height of the light line above the scene's centre, in bounding radii.
DEFAULT_HEIGHT = 2.0
#: Stripe and surface colours (sRGB 0..1): dark stripes on a light, softly shaded surface.
STRIPE_RGB = np.array([0.05, 0.05, 0.08])
SURFACE_RGB = np.array([0.95, 0.93, 0.85])


def default_light_line(center, radius, up=(0, 0, 1)):
    """A light line ``DEFAULT_HEIGHT`` bounding radii above the scene's centre (along ``up``),
    running along a fixed horizontal axis (x, or y when up is near x): fixed in the world, so
    the stripes stay on the surface as the camera turns."""
    up = np.asarray(up, np.float64)
    up = up / np.linalg.norm(up)
    ref = np.array([1.0, 0, 0]) if abs(up[0]) < 0.9 else np.array([0, 1.0, 0])
    direction = ref - up * float(np.sum(ref * up))
    return np.asarray(center, np.float64) + DEFAULT_HEIGHT * radius * up, direction / np.linalg.norm(direction)


def check_light_line(line, name="highlight_line"):
    """(point, direction) as two finite float64 3-vectors with a non-zero direction; `name` is
    what the messages call it (the CLI's flag there)."""
    try:
        point, direction = (np.asarray(v, np.float64).reshape(3) for v in line)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (point, direction), two 3-vectors; got {line!r}") from None
    if not (np.all(np.isfinite(point)) and np.all(np.isfinite(direction))):
        raise ValueError(f"{name} must be finite")
    scale = np.max(np.abs(direction))  # (so that the norm of 1e308s does not overflow)
    if scale == 0:
        raise ValueError(f"{name}'s direction must not be zero")
    direction = direction / scale
    return point, direction / np.linalg.norm(direction)


def checked_step(step, name="highlight_step"):
    """The distance between light lines: a positive finite number."""
    step = float(step)
    if not (np.isfinite(step) and step > 0):
        raise ValueError(f"{name} must be a positive number, got {step}")
    return step


def checked_width(width, name="highlight_width"):
    """A stripe's width, a fraction of the step strictly between 0 and 1."""
    width = float(width)
    if not (0 < width < 1):
        raise ValueError(f"{name} is a fraction of the step, between 0 and 1; got {width}")
    return width


def check_step(step, width):
    return checked_step(step), checked_width(width)


def _xyz(v):
    return v[..., 0], v[..., 1], v[..., 2]


def line_distance(points, dirs, a, b):
    """Signed distance between the lines points + mu dirs (per pixel, (..., 3)) and a + lambda b
    (b a unit vector): (a - p) . (b x d) / |b x d|, or |(a - p) x b| where the lines are parallel."""
    # written out per component: np.cross and einsum build large temporaries on full frames
    px, py, pz = _xyz(np.asarray(points, np.float64))
    dx, dy, dz = _xyz(np.asarray(dirs, np.float64))
    bx, by, bz = (float(c) for c in b)
    ax, ay, az = a[0] - px, a[1] - py, a[2] - pz
    cx, cy, cz = by * dz - bz * dy, bz * dx - bx * dz, bx * dy - by * dx  # b x d
    cn = np.sqrt(cx * cx + cy * cy + cz * cz)
    dn = np.sqrt(dx * dx + dy * dy + dz * dz)
    skew = cn > 1e-9 * np.maximum(dn, 1e-30)
    # parallel lines: |(a - p) x b|
    qx, qy, qz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    out = np.sqrt(qx * qx + qy * qy + qz * qz)
    np.divide(ax * cx + ay * cy + az * cz, cn, out=out, where=skew)
    return out


def reflect(view_dirs, normals):
    """The view ray reflected about the normal: v - 2 (v . n) n."""
    return view_dirs - 2.0 * np.sum(view_dirs * normals, axis=-1)[..., None] * normals


def line_field(view, position, normal, view_matrix, line, mask=None):
    """The signed distance d per pixel (float64, NaN off the surface: where ``mask`` is False
    or the buffers are not finite) for ``view`` ("highlight" or "reflection"), from view-space
    ``position``/``normal`` (H, W, 3) and a world-space ``line`` (point, direction)."""
    if view not in LINE_VIEWS:
        raise ValueError(f"unknown line view {view!r}; expected one of {LINE_VIEWS}")
    point, direction = check_light_line(line)
    rot = view_matrix[:3, :3]
    a = mul(rot, point) + view_matrix[:3, 3]
    b = mul(rot, direction)
    finite = np.isfinite(position).all(-1) & np.isfinite(normal).all(-1)
    mask = finite if mask is None else (finite & mask)
    # only the covered pixels, in float64
    p = position[mask].astype(np.float64)
    n = normal[mask].astype(np.float64)
    if view == "highlight":
        dirs = n
    else:
        # the eye is the view-space origin
        v = p / np.maximum(np.sqrt(np.sum(p * p, axis=-1)), 1e-300)[:, None]
        dirs = reflect(v, n)
    d = np.full(mask.shape, np.nan)
    d[mask] = line_distance(p, dirs, a, b)
    return d


def stripe_coverage(d, step, width):
    """How much of each pixel a stripe covers (0..1): stripes of ``width * step`` centred on
    d = k * step, their edges smoothed over one pixel's change of d (finite differences) so
    they do not alias."""
    t = d / step
    frac = np.abs(t - np.round(t))  # distance to the nearest stripe centre, in steps
    # one pixel's change of t: the smaller neighbour difference (fmin skips the NaN next to the
    # background, and a stripe's own jump of one step is not taken for a pixel's change)
    gx = np.abs(np.diff(t, axis=1, append=np.nan))
    gx = np.fmin(gx, np.abs(np.diff(t, axis=1, prepend=np.nan)))
    gy = np.abs(np.diff(t, axis=0, append=np.nan))
    gy = np.fmin(gy, np.abs(np.diff(t, axis=0, prepend=np.nan)))
    px = np.nan_to_num(np.fmax(gx, gy), nan=0.0)
    px = np.clip(px, 1e-6, 0.5)
    cov = np.clip((0.5 * width - frac) / px + 0.5, 0.0, 1.0)
    return np.where(np.isfinite(t), cov, 0.0)


def line_image(view, position, normal, view_matrix, line, step, width, bg, mask=None):
    """(H, W, 3) uint8: dark stripes on a light surface shaded by the normal's facing ratio,
    ``bg`` (sRGB 0..1) off the surface (where ``mask`` is False)."""
    step, width = check_step(step, width)
    d = line_field(view, position, normal, view_matrix, line, mask)
    mask = np.isfinite(d)
    cov = stripe_coverage(d, step, width)
    p = position[mask].astype(np.float64)
    n = normal[mask].astype(np.float64)
    facing = np.abs(np.sum(n * p, axis=-1)) / np.maximum(np.sqrt(np.sum(p * p, axis=-1)), 1e-300)
    c = cov[mask][:, None]
    rgb = ((0.55 + 0.45 * facing)[:, None] * SURFACE_RGB) * (1 - c) + STRIPE_RGB * c
    img = np.empty(mask.shape + (3,), np.uint8)
    img[...] = (np.clip(np.asarray(bg, np.float64), 0, 1) * 255 + 0.5).astype(np.uint8)
    img[mask] = (np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8)
    return img


__all__ = ["LINE_VIEWS", "default_light_line", "check_light_line", "line_distance", "reflect", "line_field",
           "stripe_coverage", "line_image"]
