"""The curvature views of ``render``: "gaussian", "mean", "max" (k1), "min" (k2), exact per pixel.

Each visible pixel's patch ordinal and (u, v) come from the G-buffer; the pixels are grouped by
patch and each patch is evaluated at its pixels' parameters (bezcore/curvature.py: float64
second derivatives, the limit rule at degenerate parameters). Colours are BezierView's map, flat
(unlit), so equal curvature shows as equal colour. Rules in docs/CURVATURE.md.
"""
from __future__ import annotations

import numpy as np

from .curvature import scene_curvature
from .supersampling import pixels_with_any

#: view name -> the curvature array it shows
CURVATURE_VIEWS = {"gaussian": "gaussian", "mean": "mean", "max": "k1", "min": "k2"}
STYLES = ("color", "bands", "gray")
#: BezierView's colour map: blue, cyan, green, yellow, red at 0, .25, .5, .75, 1
COLOR_STOPS = np.array([0.0, 0.25, 0.5, 0.75, 1.0])
COLOR_MAP = np.array([(0, 0, 1), (0, 1, 1), (0, 1, 0), (1, 1, 0), (1, 0, 0)], np.float64)
#: where curvature is undefined: magenta, which the map never produces
DEGENERATE_RGB = (255, 0, 255)
#: the ground plane (patch id -2) is not part of the scene: a neutral grey, outside the range
GROUND_RGB = (200, 200, 200)
#: the automatic range: these percentiles of the visible, defined values (outliers near singular
#: points would otherwise squeeze everything else into one colour, as in BezierView)
PERCENTILES = (2.0, 98.0)
#: a range narrower than this fraction of its magnitude is widened to it (a sphere: one colour,
#: the middle of the map, rather than its rounding noise stretched over the whole map)
MIN_RELATIVE_SPAN = 1e-3
#: ... and one narrower than this fraction of a sphere's curvature, the sphere as large as the
#: scene (1 / R for mean, k1, k2; 1 / R^2 for Gaussian), to that: a plane is one colour, the
#: middle of the map, at any scale (a fixed floor turned a scene 2^20 across all one colour)
MIN_SCENE_SPAN = 1e-12


def checked_range(rng, name="curvature_range"):
    """(lo, hi) as floats, finite with lo < hi; `name` is what the messages call it."""
    try:
        lo, hi = (float(v) for v in rng)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be (lo, hi), got {rng!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise ValueError(f"{name} must be finite with lo < hi, got ({lo}, {hi})")
    return lo, hi


def check_settings(q):
    """Validates the curvature keywords of ``render``; returns (range or None, style, bands, legend)."""
    style = q["curvature_style"]
    if style not in STYLES:
        raise ValueError(f"curvature_style must be one of {', '.join(STYLES)}; got {style!r}")
    bands = q["curvature_bands"]
    if not isinstance(bands, (int, np.integer)) or isinstance(bands, bool) or not (2 <= bands <= 256):
        raise ValueError(f"curvature_bands must be an integer from 2 to 256, got {bands!r}")
    rng = q["curvature_range"]
    return None if rng is None else checked_range(rng), style, int(bands), bool(q["legend"])


#: with the normals flipped (render's flip_normals), the view shows -H, and k1, k2 become -k2, -k1
FLIPPED = {"gaussian": ("gaussian", 1.0), "mean": ("mean", -1.0), "max": ("k2", -1.0), "min": ("k1", -1.0)}


def pixel_curvature(scene, view, r, *, flip=False, backend="cpu", threads=None):
    """Per-pixel values of ``view`` (H, W) float64 (NaN on the background, 0 on the ground, on
    polyhedra and where undefined) and the degenerate mask (H, W), from the G-buffer ``r``.
    ``flip``: signs with respect to the reversed normals (-S_u x S_v)."""
    pid = r["patch_id"]
    values = np.full(pid.shape, np.nan)
    degenerate = np.zeros(pid.shape, bool)
    values[pid == -2] = 0.0
    on = pid >= 0
    if on.any():
        res = scene_curvature(scene, pid[on], np.asarray(r["uv"], np.float64)[on], backend=backend, threads=threads)
        name, sign = FLIPPED[view] if flip else (CURVATURE_VIEWS[view], 1.0)
        values[on] = sign * res[name] + 0.0  # + 0.0: no negative zeros
        degenerate[on] = res["degenerate"]
    return values, degenerate


def auto_range(values, sphere_curvature):
    """The PERCENTILES of ``values`` (finite, defined, visible), widened to MIN_RELATIVE_SPAN of
    their magnitude and to MIN_SCENE_SPAN of ``sphere_curvature`` (the value of the view on a
    sphere as large as the scene)."""
    if len(values) == 0:
        return -1.0, 1.0
    lo, hi = (float(v) for v in np.percentile(values, PERCENTILES))
    need = max(MIN_RELATIVE_SPAN * max(abs(lo), abs(hi)), MIN_SCENE_SPAN * sphere_curvature)
    if hi - lo < need:
        mid = 0.5 * (lo + hi)
        lo, hi = mid - 0.5 * need, mid + 0.5 * need
    return lo, hi


def colorize(t, style, bands):
    """RGB codes (..., 3) uint8 for normalised values t in [0, 1] (clipped)."""
    t = np.clip(t, 0.0, 1.0)
    if style == "bands":
        # iso-bands: each band one colour, that of its centre
        t = (np.minimum(np.floor(t * bands), bands - 1) + 0.5) / bands
    if style == "gray":
        rgb = np.repeat(t[..., None], 3, axis=-1)
    else:
        rgb = np.stack([np.interp(t, COLOR_STOPS, COLOR_MAP[:, c]) for c in range(3)], -1)
    return (rgb * 255 + 0.5).astype(np.uint8)


def _label(v):
    return f"{v:.4g}"


def draw_legend(img, lo, hi, style, bands, degenerate_pixels, alpha=None):
    """Draws a colour bar (top: hi, bottom: lo) at the right edge, with its labels where the image
    is large enough for text; returns the bar's box (x0, y0, x1, y1), pixel bounds, exclusive.
    ``alpha`` (H, W) uint8, if given (an image over a transparent background), is raised to the
    opacity of what it draws: 255 over the bar, its frame and the label boxes; the word
    "undefined" has no box, so where it lies over pixels not already opaque they become the
    text's black at the glyphs' coverage (Pillow's, which blends in codes)."""
    from PIL import Image, ImageDraw

    H, W = img.shape[:2]
    bar_w = max(3, W // 40)
    bar_h = max(4, H // 2)
    margin = max(2, W // 64)
    x1, y0 = W - margin, (H - bar_h) // 2
    x0, y1 = x1 - bar_w, y0 + bar_h
    if x0 < 0 or y0 < 0:
        return None
    t = 1.0 - (np.arange(bar_h) + 0.5) / bar_h
    img[y0:y1, x0:x1] = colorize(t, style, bands)[:, None, :]
    rects = [(x0, y0, x1 - 1, y1 - 1)]  # (inclusive corners, as PIL draws them)
    if H >= 96 and W >= 160:  # room for the labels beside the object
        pil = Image.fromarray(img)
        draw = ImageDraw.Draw(pil)
        draw.rectangle([x0 - 1, y0 - 1, x1, y1], outline=(0, 0, 0))
        rects.append((x0 - 1, y0 - 1, x1, y1))
        for text, y in ((_label(hi), y0), (_label(lo), y1 - 10)):
            tw = draw.textlength(text)
            bx = max(0, x0 - 4 - tw)
            draw.rectangle([bx - 1, y - 1, x0 - 3, y + 10], fill=(255, 255, 255))
            draw.text((bx, y), text, fill=(0, 0, 0))
            rects.append((bx - 1, y - 1, x0 - 3, y + 10))
        if degenerate_pixels:
            draw.rectangle([x0, y1 + 4, x1 - 1, y1 + 4 + bar_w], fill=DEGENERATE_RGB, outline=(0, 0, 0))
            tx = max(0, x0 - 4 - draw.textlength("undefined"))
            draw.text((tx, y1 + 4), "undefined", fill=(0, 0, 0))
            rects.append((x0, y1 + 4, x1 - 1, y1 + 4 + bar_w))
        img[...] = np.asarray(pil)
        if degenerate_pixels and alpha is not None:  # the word over what is not opaque: black, as its glyphs
            glyphs = Image.new("L", (W, H), 0)
            ImageDraw.Draw(glyphs).text((tx, y1 + 4), "undefined", fill=255)
            cover = np.asarray(glyphs)
            see_through = (cover > 0) & (alpha < 255)
            img[see_through] = 0
            alpha[see_through] = np.maximum(alpha[see_through], cover[see_through])
    if alpha is not None:
        for a, b, c, d in rects:
            alpha[max(int(b), 0):int(d) + 1, max(int(a), 0):int(c) + 1] = 255
    return (int(x0), int(y0), int(x1), int(y1))


def shade(scene, view, eyes, bg, q, *, radius, backend="cpu"):
    """The images of a curvature view, one per eye's G-buffer in ``eyes`` (one range for all,
    from the first), with the first eye's per-pixel buffers and the ``stats["curvature"]`` entry;
    ``radius``: the scene's bounding sphere's (the automatic range's floor).

    Range: ``curvature_range`` if given, else the PERCENTILES of the first eye's visible defined
    values (not the ground). Background pixels keep ``bg``; degenerate pixels are DEGENERATE_RGB.
    No legend: render draws it (:func:`draw_legend`) after the resolve of supersampled images,
    in the image's pixels; ``stats["legend_box"]`` is None until then.
    With ``q["flip_normals"]`` (where render has it) the signs follow the flipped normals.
    """
    if scene is None:
        raise ValueError(f"view={view!r} needs a Scene (curvature is evaluated on the patches); a Mesh has none")
    rng, style, bands, _ = check_settings(q)
    threads = int(q.get("threads") or 0) or None
    flip = bool(q.get("flip_normals", False))
    computed = [pixel_curvature(scene, view, r, flip=flip, backend=backend, threads=threads) for r in eyes]
    values, degenerate = computed[0]
    defined = (eyes[0]["patch_id"] >= 0) & ~degenerate
    sphere = 1.0 / (radius * radius) if view == "gaussian" else 1.0 / radius
    if not (np.isfinite(sphere) and sphere > 0):  # (a radius 0 or beyond float64's square)
        sphere = 0.0
    lo, hi = rng if rng is not None else auto_range(values[defined], sphere)
    bg8 = (np.asarray(bg) * 255 + 0.5).astype(np.uint8)
    images = []
    for (vals, deg), r in zip(computed, eyes):
        pid = r["patch_id"]
        img = np.empty(pid.shape + (3,), np.uint8)
        img[...] = bg8
        on = pid >= 0
        img[on] = colorize((vals[on] - lo) / (hi - lo), style, bands)
        img[deg] = DEGENERATE_RGB
        img[pid == -2] = GROUND_RGB
        images.append(img)
    ndeg = pixels_with_any(degenerate, int(q.get("supersample", 1)))  # (pixels, not samples)
    quantity = CURVATURE_VIEWS[view]
    if q.get("flip_normals") and view in ("mean", "max", "min"):
        quantity = {"mean": "-H", "max": "-k2", "min": "-k1"}[view]  # the flipped surface's own value
    stats = {"quantity": quantity, "range": (float(lo), float(hi)),
             "range_rule": "explicit" if rng is not None else f"percentiles {PERCENTILES[0]:g}-{PERCENTILES[1]:g}",
             "style": style, "bands": int(bands), "degenerate_pixels": ndeg, "legend_box": None}
    with np.errstate(over="ignore"):  # past float32 (a scene 2^-100 across): an infinity, as mesh_curvature
        shown = values.astype(np.float32)
    buffers = {"curvature": shown, "curvature_degenerate": degenerate}
    return images, buffers, stats


__all__ = ["CURVATURE_VIEWS", "STYLES", "COLOR_MAP", "COLOR_STOPS", "DEGENERATE_RGB", "PERCENTILES", "shade",
           "check_settings", "pixel_curvature", "auto_range", "colorize", "draw_legend"]
