"""Line overlays drawn over a rendered image: control nets, the mesh's wireframe, the bounding box.

Segments are given in world space, clipped in homogeneous clip space (Liang-Barsky against the
near plane and the view frustum's sides, so nothing behind the eye or far off screen is
sampled), then sampled every half pixel on screen with the perspective-correct depth. A sample
is drawn where it is no farther than the G-buffer's surface at that pixel (plus a tolerance of
the surface's own depth change to the neighbouring pixels, so lines on the surface stay
visible and lines behind it stay hidden). One pixel wide, no blending: the same input gives the
same pixels.
"""
from __future__ import annotations

import numpy as np

from .camera import mul

#: Line colours (sRGB 0..1).
CONTROL_NET_RGB = (0.85, 0.10, 0.10)
WIREFRAME_RGB = (0.08, 0.08, 0.10)
BOUNDING_BOX_RGB = (0.10, 0.35, 0.85)
#: Samples per pixel of screen length.
SAMPLES_PER_PIXEL = 2.0
#: Relative depth slack of the hidden-line test.
DEPTH_SLACK = 2e-3


def control_net_segments(scene):
    """(S, 2, 3) world-space segments of every patch's control polygon: tensor rows and
    columns, triangular nets (three directions), rational points projected (x/w, y/w, z/w)."""
    segs = []
    for b in scene.buckets:
        pts = np.asarray(b.points, np.float64)
        if b.rational:
            w = pts[..., 3:4]
            pts = pts[..., :3] / np.where(w == 0, 1, w)
        if b.triangular:
            d = int(b.degree)
            n = d + 1

            def idx(a, c):
                return a * n - a * (a - 1) // 2 + c

            pairs = []
            for a in range(d):
                for c in range(d - a):
                    pairs += [(idx(a, c), idx(a, c + 1)), (idx(a, c), idx(a + 1, c)), (idx(a, c + 1), idx(a + 1, c))]
            pairs = np.asarray(pairs, np.int64)
            segs.append(np.stack([pts[:, pairs[:, 0]], pts[:, pairs[:, 1]]], 2).reshape(-1, 2, 3))
        else:
            rows = np.stack([pts[:, :-1, :], pts[:, 1:, :]], 3)  # (P, m, n+1, 2, 3) along u
            cols = np.stack([pts[:, :, :-1], pts[:, :, 1:]], 3)  # (P, m+1, n, 2, 3) along v
            segs += [rows.reshape(-1, 2, 3), cols.reshape(-1, 2, 3)]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 3))


def wireframe_segments(mesh):
    """(S, 2, 3): each triangle edge of the mesh once."""
    tris = np.asarray(mesh.triangles, np.int64).reshape(-1, 3)
    edges = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    edges = np.unique(np.sort(edges, 1), axis=0)
    v = np.asarray(mesh.vertices, np.float64)
    return np.stack([v[edges[:, 0]], v[edges[:, 1]]], 1)


def box_segments(lo, hi):
    """(12, 2, 3): the edges of the axis-aligned box lo..hi."""
    lo, hi = np.asarray(lo, np.float64), np.asarray(hi, np.float64)
    corners = np.array([[(hi if (k >> a) & 1 else lo)[a] for a in range(3)] for k in range(8)])
    pairs = [(k, k | (1 << a)) for k in range(8) for a in range(3) if not (k >> a) & 1]
    return np.array([[corners[i], corners[j]] for i, j in pairs])


def _clip_segments(c0, c1, near):
    """Liang-Barsky in clip space: t range of each segment inside -w <= x, y <= w and w >= near."""
    d = c1 - c0
    t0 = np.zeros(len(c0))
    t1 = np.ones(len(c0))
    # each boundary as f(t) = f0 + t * df >= 0
    tests = [(c0[:, 3] + c0[:, 0], d[:, 3] + d[:, 0]), (c0[:, 3] - c0[:, 0], d[:, 3] - d[:, 0]),
             (c0[:, 3] + c0[:, 1], d[:, 3] + d[:, 1]), (c0[:, 3] - c0[:, 1], d[:, 3] - d[:, 1]),
             (c0[:, 3] - near, d[:, 3])]
    for f0, df in tests:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = -f0 / df
        enter = df > 0
        leave = df < 0
        t0 = np.where(enter, np.maximum(t0, t), t0)
        t1 = np.where(leave, np.minimum(t1, t), t1)
        outside = (df == 0) & (f0 < 0)
        t1 = np.where(outside, -1.0, t1)
    return t0, t1


def draw_segments(img, depth, segments, view, proj, near, color, drawn=None):
    """Draws world-space ``segments`` (S, 2, 3) into ``img`` (H, W, 3) uint8 in place, hidden
    where the G-buffer ``depth`` (H, W; view distance, inf on the background) is nearer;
    ``drawn`` (H, W) bool, if given, is set True where a line was drawn."""
    segs = np.asarray(segments, np.float64).reshape(-1, 2, 3)
    if len(segs) == 0:
        return img
    h, w = depth.shape
    clip_from_world = mul(proj, view)
    homog = np.concatenate([segs, np.ones(segs.shape[:2] + (1,))], 2)
    c = np.einsum("ij,skj->ski", clip_from_world, homog)
    c0, c1 = c[:, 0], c[:, 1]
    t0, t1 = _clip_segments(c0, c1, near)
    ok = t1 > t0
    c0, c1, t0, t1 = c0[ok], c1[ok], t0[ok], t1[ok]
    a = c0 + t0[:, None] * (c1 - c0)
    b = c0 + t1[:, None] * (c1 - c0)

    def screen(p):
        return np.stack([(p[:, 0] / p[:, 3] * 0.5 + 0.5) * w, (0.5 - p[:, 1] / p[:, 3] * 0.5) * h], 1)

    sa, sb = screen(a), screen(b)
    length = np.linalg.norm(sb - sa, axis=1)
    count = np.ceil(length * SAMPLES_PER_PIXEL).astype(np.int64) + 1
    seg_of = np.repeat(np.arange(len(count)), count)
    first = np.cumsum(count) - count
    k = np.arange(len(seg_of)) - first[seg_of]
    s = k / np.maximum(count[seg_of] - 1, 1)  # uniform on screen
    wa, wb = a[seg_of, 3], b[seg_of, 3]
    # screen parameter -> clip parameter: 1/w is linear on screen
    t = s * wa / ((1 - s) * wb + s * wa)
    p = a[seg_of] + t[:, None] * (b[seg_of] - a[seg_of])
    xy = screen(p)
    dist = p[:, 3]  # clip w = view distance along the axis (the G-buffer's depth)
    ix = np.floor(xy[:, 0]).astype(np.int64)
    iy = np.floor(xy[:, 1]).astype(np.int64)
    on = (ix >= 0) & (ix < w) & (iy >= 0) & (iy < h)
    ix, iy, dist = ix[on], iy[on], dist[on]
    surf = depth_with_slack(depth)[iy, ix]
    visible = dist <= surf
    img[iy[visible], ix[visible]] = (np.asarray(color, np.float64) * 255 + 0.5).astype(np.uint8)
    if drawn is not None:
        drawn[iy[visible], ix[visible]] = True
    return img


def depth_with_slack(depth):
    """The G-buffer depth plus the hidden-line tolerance: DEPTH_SLACK of the depth and the
    largest change of depth to a covered neighbouring pixel (a line on a steep surface may be
    sampled half a pixel from where the pixel's depth was)."""
    d = depth.astype(np.float64)
    finite = np.isfinite(d)
    change = np.zeros_like(d)
    for axis in (0, 1):
        lo = [slice(None)] * 2
        hi = [slice(None)] * 2
        lo[axis], hi[axis] = slice(None, -1), slice(1, None)
        lo, hi = tuple(lo), tuple(hi)
        both = finite[lo] & finite[hi]
        step = np.abs(np.where(both, d[hi], 0.0) - np.where(both, d[lo], 0.0))  # 0 next to the background
        change[lo] = np.maximum(change[lo], step)
        change[hi] = np.maximum(change[hi], step)
    return np.where(finite, d * (1 + DEPTH_SLACK) + change, np.inf)

__all__ = ["control_net_segments", "wireframe_segments", "box_segments", "draw_segments", "depth_with_slack"]
