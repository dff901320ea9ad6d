"""`render`: a scene to a shaded image on the CPU (shadow maps, G-buffer, deferred Blinn-Phong,
SSAO with a depth-aware blur, composite, optional red-cyan anaglyph), every pass timed."""
from __future__ import annotations

import logging
import time

import numpy as np

from . import _core, curvature_view, frame_buffers, overlays
from .arguments import MAX_SEGMENTS, MAX_SIDE, colour, integer, real, switch, thread_count
from .backends import resolve_backend
from .camera import Camera, bounding_sphere, mul
from .clipping import check_planes, clip_mesh
from .errors import BezcoreError
from .frame import Frame
from .highlight_lines import (DEFAULT_STEP_FRACTION, LINE_VIEWS, check_light_line, check_step, default_light_line,
                              line_image)
from .lights import DirectionalLight, PointLight, default_lights
from .point_bounds import point_bounds
from .adaptive import JOIN_TOLERANCE, checked_join_tolerance, checked_off_view, checked_tolerance_px, framed_bounds, tessellate_adaptive, view_bounds
from .memory import available_memory
from .supersampling import checked_supersample, nearest_depth, pixels_with_any, resolve
from .mesh import Mesh, int32_indices, tessellate
from .scene import Scene
from .winding import wound_by_normals

log = logging.getLogger("bezcore")

VIEWS = ("composite", "albedo", "normal", "depth", "position", "ao", "shadow", "shadow_map", "uv",
         *curvature_view.CURVATURE_VIEWS) + LINE_VIEWS
#: Views whose codes are linear in the buffer they show: supersampled, their samples' codes are
#: averaged as numbers (a pixel half in shadow shows half the visibility), the others' as light.
DATA_VIEWS = ("normal", "depth", "position", "ao", "shadow", "uv")
#: At most this many pixels a frame (about 20 GiB of buffers), whatever memory is free.
MAX_PIXELS = 2 ** 27
#: Bytes per pixel the CPU passes hold at once (buffers in C++ plus the NumPy views of them).
BYTES_PER_PIXEL = 184
GROUND_PATCH_ID = -2

#: Linear albedo per group colour index (BezierView numbers its colours; 0 is the default).
PALETTE = np.array([
    (0.62, 0.66, 0.75),  # 0: neutral blue-grey
    (0.75, 0.12, 0.10),  # 1: red
    (0.15, 0.55, 0.15),  # 2: green
    (0.12, 0.25, 0.70),  # 3: blue
    (0.80, 0.65, 0.10),  # 4: yellow
    (0.60, 0.15, 0.55),  # 5: magenta
    (0.10, 0.55, 0.60),  # 6: cyan
    (0.85, 0.35, 0.05),  # 7: orange
], dtype=np.float32)
GROUND_ALBEDO = (0.7, 0.7, 0.7)

QUALITY = {
    "level": None,           # uniform tessellation level (None: adaptive for the view)
    "tolerance_px": 0.5,     # adaptive tessellation: screen error at most this many pixels
    "cull": True,            # adaptive: drop patches off-screen (and facing away, one-sided) when no shadows
    "split": 1,              # adaptive: sub-patches per patch side (a power of two) or "auto" (bezcore.tessellate);
                             # 1: the frames measured no faster with them (RESULTS, "Sub-patches")
    "tight_bounds": False,   # adaptive: bezcore.tessellate's tight_bounds (numerator bounds on screen); False:
                             # fewer triangles made no frame faster, for about twice the tessellation time
    "off_view": None,        # adaptive: parts off the view, as bezcore.tessellate's off_view; None: coarse, or
                             # tolerance_px shadow-map texels where lights cast shadows (an anaglyph: per eye)
    "join_tolerance": JOIN_TOLERANCE,  # adaptive and level=: bezcore.tessellate's join_tolerance (sides shared
                             # as other control points tessellated as one curve)
    "mesh": None,            # a tessellation of the scene to reuse (turntables)
    "supersample": 1,        # samples a side of each pixel (N x N, averaged as light, DATA_VIEWS as codes:
                             # bezcore.supersampling); 1: one sample, edges not antialiased
    "transparent": False,    # a transparent background: Frame.alpha, each pixel's covered share (the colour
                             # of its covered samples alone); saved as RGBA
    "shadow_size": 2048,     # shadow map texels a side
    "pcf": 3,                # PCF kernel width: 1, 3, 5 or 7
    "bias_constant": 1.5,    # shadow bias, texels
    "bias_slope": 1.0,       # slope-scaled bias factor
    "ssao_samples": 16,
    "ssao_radius": None,     # world units; None: 8% of the scene's bounding radius
    "ssao_bias": 0.0,        # world units; 0: 2.5% of the radius
    "ssao_half": True,       # sample AO at half resolution (4x fewer samples), fill in depth-aware
    "blur_radius": 4,        # pixels of the separable AO blur
    "ambient": 0.15,         # ambient light (scalar or RGB, linear)
    "background": (1.0, 1.0, 1.0),  # sRGB 0..1 (or 0..255 ints)
    "specular": 0.25,
    "shininess": 40.0,
    "albedo": None,          # one linear colour for every patch, instead of the group colours
    "two_sided": True,
    "ground": False,         # add a ground plane under the scene
    "eye_separation": None,  # anaglyph; None: 4% of the distance to the target
    "threads": 0,            # 0: bezcore.set_num_threads / OpenMP default
    "curvature_range": None,   # curvature views: (lo, hi); None: percentiles (curvature_view.PERCENTILES)
    "curvature_style": "color",  # "color" (smooth map), "bands" (iso-bands), "gray"
    "curvature_bands": 10,     # bands of the "bands" style
    "legend": True,            # curvature views: a colour bar with the range at the right edge
    # analysis (issue 7): highlight/reflection lines, section planes, overlays
    "highlight_step": None,  # world units between light lines; None: 0.2 x the bounding radius
    "highlight_line": None,  # (point, direction) in world space; None: 2 radii above the centre, along x
    "highlight_width": 0.25,  # stripe width, a fraction of the step
    "clip": None,            # [(a, b, c, d), ...]: keep a*x + b*y + c*z + d >= 0 for every plane
    "flip_normals": False,   # reverse every patch's orientation (normals and winding)
    "control_net": False,    # overlay each patch's control polygon
    "wireframe": False,      # overlay the mesh's triangle edges
    "bounding_box": False,   # overlay the scene's bounding box
}


class RenderError(BezcoreError, ValueError):
    """A frame that cannot be rendered as asked (e.g. more memory than is available)."""


def mesh_arrays(mesh):
    """The arrays both backends render from: vertices, normals (float32), triangles, patch ids
    (int32) and (u, v) per vertex (float32, zeros where the mesh has none), checked."""
    verts = np.ascontiguousarray(mesh.vertices, np.float32)
    tris = int32_indices(mesh.triangles, "mesh.triangles")
    if mesh.patch_ids is None:
        raise ValueError("render needs mesh.patch_ids, a patch ordinal per triangle (np.zeros(T, np.int32) for a "
                         "mesh of one part)")
    pids = int32_indices(mesh.patch_ids, "mesh.patch_ids")
    if pids.shape != (len(tris),):  # (the backends said "arrays disagree in length", or named a material)
        raise ValueError(f"mesh.patch_ids must be ({len(tris)},), one per triangle, got shape {pids.shape}")
    if len(pids) and pids.min() < 0:  # (Frame.patch_id's -1 is the background, -2 the ground: such triangles
        # were drawn but counted as background (transparent) or shaded as the ground)
        raise ValueError(f"mesh.patch_ids must be patch ordinals, 0 or more (in Frame.patch_id -1 is the "
                         f"background and -2 the ground); got {int(pids.min())}")
    uv = getattr(mesh, "uv", None)
    uv = np.zeros((len(verts), 2), np.float32) if uv is None else np.ascontiguousarray(uv, np.float32)
    if uv.shape != (len(verts), 2):
        raise ValueError(f"mesh.uv must be ({len(verts)}, 2), got {uv.shape}")
    if not np.all(np.isfinite(uv)):
        raise ValueError("mesh.uv has NaN or infinite values")
    if len(verts) and not np.all(np.isfinite(verts)):
        raise ValueError("the mesh has NaN or infinite vertices")
    if mesh.normals is None:
        return _flat(verts, tris, pids, uv)
    norms = np.ascontiguousarray(mesh.normals, np.float32)
    return verts, norms, tris, pids, uv


def _flat(verts, tris, pids, uv):
    """A mesh without normals, rendered flat as polyhedra are: every triangle its own three
    vertices with its geometric normal ((0, 0, 1) where it has no area)."""
    if tris.size and (tris.min() < 0 or tris.max() >= len(verts)):
        raise ValueError(f"mesh.triangles index vertices outside 0..{len(verts) - 1}")
    corners = verts[tris].astype(np.float64)  # (T, 3, 3)
    n = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 0, n / np.where(length > 0, length, 1), [0.0, 0.0, 1.0])
    count = 3 * len(tris)
    return (np.ascontiguousarray(corners.reshape(-1, 3), np.float32),
            np.ascontiguousarray(np.repeat(n, 3, axis=0), np.float32),
            np.arange(count, dtype=np.int32).reshape(-1, 3), pids, np.ascontiguousarray(uv[tris].reshape(-1, 2)))


#: Blinn-Phong's exponent at most this: the highlight is then a few thousandths of a degree
#: wide, and the power stays within float32 (1e300 overflowed in the shading).
MAX_SHININESS = 1e6

#: SSAO's samples a pixel at most (docs/LIMITS.md)
MAX_SSAO_SAMPLES = 256


def _check_numbers(q):
    """The numeric settings: integers in range and finite reals (NaN got through the old checks
    and filled the AO buffer with NaN), checked once, before any work; `q` gets the checked values."""
    q["threads"] = thread_count(q["threads"])
    q["ssao_samples"] = integer(q["ssao_samples"], "ssao_samples", 1, MAX_SSAO_SAMPLES)
    q["blur_radius"] = integer(q["blur_radius"], "blur_radius", 0, 32)
    for name in ("bias_constant", "bias_slope"):
        q[name] = real(q[name], name, non_negative=True)
    q["ssao_bias"] = real(q["ssao_bias"], "ssao_bias", non_negative=True)
    for name in ("ssao_radius", "eye_separation"):
        if q[name] is not None:
            q[name] = real(q[name], name, positive=True)
    if q["level"] is not None:
        q["level"] = integer(q["level"], "level", 1, MAX_SEGMENTS)
    colour(q["ambient"], "ambient")
    background_rgb(q["background"])
    if q["albedo"] is not None:
        colour(q["albedo"], "albedo")
    q["specular"] = real(q["specular"], "specular", non_negative=True)
    q["shininess"] = real(q["shininess"], "shininess", non_negative=True)
    if q["shininess"] > MAX_SHININESS:
        raise ValueError(f"shininess must be at most {MAX_SHININESS:g}, got {q['shininess']!r}")


#: Rendering works in float32 (like the GPU it mirrors): coordinates of the scene and the camera
#: must lie within 2^120 (about 1.3e36) in magnitude, and a scene must be at least 2^-120 (about
#: 7.5e-37) across. Within these the image does not depend on the scale (powers of two give the
#: same bits); past the upper one view-space values overflow, below the lower one the float32
#: coordinates lose their precision (docs/LIMITS.md).
MAX_COORDINATE = 2.0**120
MIN_EXTENT = 2.0**-120


def _control_extent(scene):
    """The largest side of the float64 control points' box (rational nets in Euclidean
    coordinates): what the float32 bounds cannot show once the scene rounds to zero there."""
    size = 0.0
    for b in scene.buckets:
        p = b.points.reshape(-1, b.points.shape[-1])
        if p.shape[1] == 4:
            with np.errstate(divide="ignore", invalid="ignore"):
                p = p[:, :3] / p[:, 3:]
            p = p[np.all(np.isfinite(p), axis=1)]
        if len(p):
            size = max(size, float(np.max(p.max(axis=0) - p.min(axis=0))))
    for poly in scene.polyhedra:
        v = np.asarray(poly.vertices, np.float64).reshape(-1, 3)
        if len(v):
            size = max(size, float(np.max(v.max(axis=0) - v.min(axis=0))))
    return size


def _check_scale(lo, hi, camera, scene=None, lights=()):
    """Refuses a scene, camera or point light whose float32 image would be garbage (see
    MAX_COORDINATE). `scene`: the Scene rendered, if any (its float64 extent is checked too)."""
    big = max(float(np.max(np.abs(lo))), float(np.max(np.abs(hi))))
    if not big <= MAX_COORDINATE:
        raise RenderError(f"the scene reaches coordinates of {big:.3g}; rendering (float32) takes at most "
                          f"{MAX_COORDINATE:.3g} (2^120): scale the scene down")
    size = float(np.max(np.asarray(hi, np.float64) - np.asarray(lo, np.float64)))
    if size == 0 and scene is not None:
        size = _control_extent(scene)  # float32 bounds of 0 (everything under 1e-45) hide a tiny scene
    if 0 < size < MIN_EXTENT:
        raise RenderError(f"the scene is {size:.3g} across; rendering (float32) needs at least {MIN_EXTENT:.3g} "
                          "(2^-120): scale the scene up")
    eye = max(float(np.max(np.abs(camera.eye))), float(np.max(np.abs(camera.target))))
    if not eye <= MAX_COORDINATE:
        raise RenderError(f"the camera is at coordinates of {eye:.3g}; rendering (float32) takes at most "
                          f"{MAX_COORDINATE:.3g} (2^120), Camera.frame included: scale the scene down")
    for light in lights:
        if isinstance(light, PointLight):
            far = float(np.max(np.abs(np.asarray(light.position, np.float64))))
            if not far <= MAX_COORDINATE:
                raise RenderError(f"a point light is at coordinates of {far:.3g}; rendering (float32) takes at most "
                                  f"{MAX_COORDINATE:.3g} (2^120)")


def _check_size(width, height, shadow_size, nlights, factor=1, reusable=0, eyes=1):
    """The image's sides, the shadow maps', and what the passes hold at `factor` x `factor`
    samples a pixel (their buffers have factor times the sides: those are bounded) for `eyes`
    eyes (an anaglyph's two are held at once), against the memory available and `reusable`
    bytes of kept buffers. Returns the bytes the frame's buffers take, about."""
    for name, v in (("width", width), ("height", height), ("shadow_size", shadow_size)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool):
            raise ValueError(f"{name} must be an integer, got {v!r}")
        if not (1 <= v <= MAX_SIDE):
            raise ValueError(f"{name} must be between 1 and {MAX_SIDE}, got {v}")
    sw, sh = int(width) * factor, int(height) * factor
    # (in words the API and the CLI share: no keyword, no flag)
    what = f"a {width}x{height} frame" + (f" at {factor}x{factor} samples a pixel ({sw}x{sh} samples)"
                                          if factor > 1 else "")
    if max(sw, sh) > MAX_SIDE:
        raise RenderError(f"{what} has a side over {MAX_SIDE} samples: supersample less")
    if sw * sh > MAX_PIXELS:
        raise RenderError(f"{what} has more than {MAX_PIXELS} " + ("samples" if factor > 1 else "pixels"))
    need = eyes * sw * sh * BYTES_PER_PIXEL + nlights * int(shadow_size) ** 2 * 8
    avail = available_memory()
    if avail is not None:
        avail += reusable  # (kept buffers this frame reuses or frees)
    if avail is not None and need > 0.8 * avail:
        raise RenderError(f"{what} needs about {need / 2**30:.1f} GiB; {avail / 2**30:.1f} GiB is available")
    return need


def background_rgb(value):
    """``background=`` as sRGB in 0..1 (3,): one number or three in 0..1, or whole codes in
    0..255 (any component above 1 makes them codes, so (1.5, 0.5, 0.5) is refused: neither)."""
    try:
        a = np.broadcast_to(np.asarray(value, dtype=np.float64), (3,)).copy()
    except (TypeError, ValueError):
        raise ValueError(f"background must be one number or three (R, G, B), got {value!r}") from None
    if not (np.all(np.isfinite(a)) and np.all(a >= 0) and np.all(a <= 255)):
        raise ValueError(f"background must be sRGB in 0..1 or codes in 0..255, got {a.tolist()}")
    if np.any(a > 1):
        if np.any(a != np.round(a)):
            raise ValueError(f"background {a.tolist()}: a component above 1 reads them as codes 0..255, "
                             "which are whole numbers (or give all three in 0..1)")
        a = a / 255.0
    return a


def ground_plane(lo, hi, scale=1.6):
    """Two triangles at the bottom of the bounds (z = lo.z), `scale` times the bounding radius
    from the centre: vertices, normals, triangles. (Its (u, v) in a render: the square's own
    parameters, (0, 0) at the -x -y corner, u along +x, v along +y.)"""
    c, r = bounding_sphere(lo, hi)
    s = scale * r
    z = lo[2]
    v = np.array([[c[0] - s, c[1] - s, z], [c[0] + s, c[1] - s, z], [c[0] + s, c[1] + s, z], [c[0] - s, c[1] + s, z]],
                 np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    t = np.array([[0, 1, 2], [0, 2, 3]], np.int32)
    return v, n, t


def _materials(scene, mesh, q):
    """Material table (M, 5) and one material per triangle: group colours, then the ground."""
    spec = real(q["specular"], "specular", non_negative=True)
    shin = real(q["shininess"], "shininess", non_negative=True)
    rows = [tuple(c) for c in PALETTE]
    if q["albedo"] is not None:
        rows = [tuple(colour(q["albedo"], "albedo"))]
    mats = np.array([(*c, spec, shin) for c in rows] + [(*GROUND_ALBEDO, 0.0, 1.0)], np.float32)
    pids = np.asarray(mesh.patch_ids, np.int64)
    tri_mat = np.zeros(len(pids), np.int32)
    if q["albedo"] is None and scene is not None and len(pids):
        # patch ordinal -> group -> colour index
        npatch = max(int(pids.max()) + 1, 1)
        palette_index = np.zeros(npatch, np.int32)
        groups = scene.groups
        for b in scene.buckets:
            g = np.asarray(b.group)
            ok = (g >= 0) & (np.asarray(b.patch_index) < npatch)
            idx = np.asarray(b.patch_index)[ok]
            palette_index[idx] = [groups[k].color % len(PALETTE) for k in g[ok]]
        for p in scene.polyhedra:
            if 0 <= p.group < len(groups) and p.patch_index < npatch:
                palette_index[p.patch_index] = groups[p.group].color % len(PALETTE)
        valid = pids >= 0
        tri_mat[valid] = palette_index[pids[valid]]
    tri_mat[pids == GROUND_PATCH_ID] = len(mats) - 1
    return mats, tri_mat


def rigid_inverse(m):
    """Inverse of a rotation + translation (no LAPACK call, whose threads would spin beside ours)."""
    inv = np.eye(4)
    inv[:3, :3] = m[:3, :3].T
    inv[:3, 3] = -mul(m[:3, :3].T, m[:3, 3])
    return inv


def _light_rows(lights, view, sphere, casters, shadows, q):
    """The lights as the passes take them, and their shadow maps' specs: a directional light's
    frame fitted to `sphere` (everything drawn), a point light's frustum to `casters` (the scene
    without the ground, which casts nothing: around the ground too, a light 1.6 radii above the
    scene was inside the sphere and cast no shadow). A receiver outside a frustum is lit."""
    rows, specs = [], []
    center, radius = sphere
    inv_view = rigid_inverse(view)
    for L in lights:
        color = (L.color * L.intensity).tolist()
        if isinstance(L, DirectionalLight):
            shadow = -1
            if shadows and L.shadows:
                w2c, texel, zpw = L.shadow_frame(center, radius, q["shadow_size"])
                shadow = len(specs)
                specs.append({"size": int(q["shadow_size"]), "world_to_clip": w2c, "view_to_clip": mul(w2c, inv_view),
                              "texel_world": texel, "z_per_world": zpw, "perspective": False, "near": 0.0,
                              "tan_half": 0.0})
            rows.append({"type": 0, "vec": mul(view[:3, :3], -L.direction).tolist(), "color": color, "shadow": shadow})
        elif isinstance(L, PointLight):
            shadow = -1
            frame = L.shadow_frame(*casters, q["shadow_size"]) if shadows and L.shadows else None
            if frame is not None:
                w2c, near, tan_half = frame
                shadow = len(specs)
                specs.append({"size": int(q["shadow_size"]), "world_to_clip": w2c, "view_to_clip": mul(w2c, inv_view),
                              "texel_world": 0.0, "z_per_world": 0.0, "perspective": True, "near": near,
                              "tan_half": tan_half})
            p = mul(view[:3, :3], L.position) + view[:3, 3]
            rows.append({"type": 1, "vec": p.tolist(), "color": color, "shadow": shadow})
        else:
            raise TypeError(f"lights must be DirectionalLight or PointLight, got {type(L).__name__}")
    return rows, specs


def _render_eye(mesh_arrays, camera, width, height, lights, shadows, ssao, q, sphere, casters, frame_fn=None):
    center, radius = sphere
    view = camera.view_matrix()
    proj = camera.projection(width / height, camera.near_for(center, radius))
    rows, specs = _light_rows(lights, view, sphere, casters, shadows, q)
    amb = colour(q["ambient"], "ambient")
    bg = background_rgb(q["background"])
    ao_radius = q["ssao_radius"] if q["ssao_radius"] is not None else 0.08 * mesh_arrays["radius"]
    opts = {"ambient": amb.tolist(), "background": bg.tolist(), "two_sided": bool(q["two_sided"]),
            "pcf": int(q["pcf"]), "bias_constant": float(q["bias_constant"]), "bias_slope": float(q["bias_slope"]),
            "ssao": bool(ssao), "ssao_samples": int(q["ssao_samples"]), "ssao_radius": float(ao_radius),
            "ssao_bias": float(q["ssao_bias"]), "blur_radius": int(q["blur_radius"]),
            "ssao_half": bool(q["ssao_half"]), "threads": int(q["threads"])}
    if not (1 <= opts["ssao_samples"] <= MAX_SSAO_SAMPLES) or opts["ssao_radius"] <= 0 or opts["blur_radius"] < 0:
        raise ValueError("ssao_samples must be 1..256, ssao_radius > 0, blur_radius >= 0")
    m = mesh_arrays
    return (frame_fn or _core.render_frame)(m["vertices"], m["normals"], m["triangles"], m["tri_material"], m["patch_ids"],
                              m["materials"], int(width), int(height), view, proj, rows, specs, opts, m["uv"]), bg


def _gray(x, bg, mask):
    g = np.clip(np.nan_to_num(x, nan=0.0), 0, 1)
    img = np.repeat((g * 255 + 0.5).astype(np.uint8)[..., None], 3, axis=2)
    img[~mask] = (bg * 255 + 0.5).astype(np.uint8)
    return img


def _view_image(view, r, bg):
    mask = r["patch_id"] != -1
    bg8 = (bg * 255 + 0.5).astype(np.uint8)
    if view == "composite":
        return r["rgb"]
    if view == "albedo":
        img = _core.srgb_codes(r["albedo"])  # (the composite's exact codes: kernels/shading.h)
    elif view == "normal":
        img = ((r["normal"] * 0.5 + 0.5).clip(0, 1) * 255 + 0.5).astype(np.uint8)
    elif view == "depth":
        d = r["depth"]
        if mask.any():
            lo, hi = float(d[mask].min()), float(d[mask].max())
            g = 1.0 - (d - lo) / (hi - lo) if hi > lo else np.ones_like(d)
        else:
            g = np.zeros_like(d)
        return _gray(np.where(mask, 0.15 + 0.85 * g, 0), bg, mask)
    elif view == "position":
        p = r["position"]
        if mask.any():
            lo, hi = point_bounds([p[mask]])
            g = (p - lo) / np.where(hi > lo, hi - lo, 1)
        else:
            g = np.zeros_like(p)
        img = (g.clip(0, 1) * 255 + 0.5).astype(np.uint8)
    elif view == "uv":
        # u in red, v in green (linear 0..1 to 8-bit codes), blue 0.
        uv = np.nan_to_num(r["uv"], nan=0.0).clip(0, 1)
        img = np.zeros(uv.shape[:2] + (3,), np.uint8)
        img[..., :2] = (uv * 255 + 0.5).astype(np.uint8)
    elif view == "ao":
        return _gray(r["ao"] if r["ao"] is not None else np.ones(mask.shape, np.float32), bg, mask)
    elif view == "shadow":
        if not r["shadow_maps"]:
            raise ValueError(NO_CASTER.format(view=view))
        return _gray(r["shadow"], bg, mask)
    elif view == "shadow_map":
        if not r["shadow_maps"]:
            raise ValueError(NO_CASTER.format(view=view))
        sm = r["shadow_maps"][0]
        g = np.where(np.isfinite(sm), sm, 0.0)
        return np.repeat((g.clip(0, 1) * 255 + 0.5).astype(np.uint8)[..., None], 3, axis=2)
    img[~mask] = bg8
    return img


def _eye_image(view, res, bg, cam, width, height, sphere, analysis, q, base=None, legend=None):
    """The view's image for one eye, resolved from its samples to width x height (`base`: one
    made already at the samples' size, e.g. a curvature view; `legend`: the curvature legend's
    (lo, hi, style, bands, degenerate pixels)), with the legend and the overlays drawn over it
    in its pixels. Returns (image, alpha or None: opacity with q["transparent"], legend box)."""
    factor = q["supersample"]
    if base is not None:
        img = base
    elif view in LINE_VIEWS:
        img = line_image(view, res["position"], res["normal"], cam.view_matrix(), analysis["line"], analysis["step"],
                         analysis["width"], bg, mask=res["patch_id"] != -1)
    else:
        img = _view_image(view, res, bg)
    alpha = None
    if view != "shadow_map":
        covered = res["patch_id"] != -1 if q["transparent"] else None
        img = resolve(img, factor, q["threads"], as_light=view not in DATA_VIEWS, covered=covered)
        if covered is not None:
            img, alpha = img
            alpha = np.array(alpha)
    box = None
    if legend is not None:
        img = np.array(img)
        box = curvature_view.draw_legend(img, *legend, alpha=alpha)  # (alpha: raised where it draws)
    if analysis["segments"]:
        if view == "shadow_map":
            raise ValueError("overlays are drawn on the camera's image, not on view='shadow_map'")
        img = np.array(img)
        near = cam.near_for(*sphere)
        vm, proj = cam.view_matrix(), cam.projection(width / height, near)
        depth = nearest_depth(res["depth"], factor)
        drawn = np.zeros(img.shape[:2], bool)
        for segs, color in analysis["segments"]:
            overlays.draw_segments(img, depth, segs, vm, proj, near, color, drawn=drawn)
        if alpha is not None:
            alpha[drawn] = 255
    return img, alpha, box


def _covered_pixels(res, factor):
    """Pixels of the image with a sample on the surface (or the ground)."""
    if factor == 1:
        return int(res["covered_pixels"])
    return pixels_with_any(res["patch_id"] != -1, factor)


def _mesh_bounds(mesh):
    v = np.asarray(mesh.vertices)
    if not len(v):
        return -np.ones(3), np.ones(3)
    lo, hi = (b.astype(np.float64) for b in point_bounds([v]))
    if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
        raise ValueError("the mesh has NaN or infinite vertices")
    return lo, hi


def _frame_arrays(mesh, src_scene, q, radius, ground):
    """What the passes take of a mesh: its arrays (and the ground plane's, `ground` = its
    vertices, normals and triangles, or None), each triangle's material, the scene's radius."""
    verts, norms, tris, pids, uv = mesh_arrays(mesh)
    if q["two_sided"]:
        tris = wound_by_normals(verts, norms, tris, q["threads"])
    if ground is not None:
        gv, gn, gt = ground
        tris = np.concatenate([tris, gt + len(verts)])
        verts, norms = np.concatenate([verts, gv]), np.concatenate([norms, gn])
        uv = np.concatenate([uv, np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)])
        pids = np.concatenate([pids, np.full(len(gt), GROUND_PATCH_ID, np.int32)])
    mats, tri_mat = _materials(src_scene, Mesh(verts, norms, tris, pids), q)
    return {"vertices": verts, "normals": norms, "triangles": tris, "patch_ids": pids, "tri_material": tri_mat,
            "materials": mats, "radius": radius, "uv": uv}


def _analysis(lo, hi, src_scene, camera, q):
    """Highlight-line settings (defaults from the frame's bounds, before any cut) and overlay segments."""
    center, radius = bounding_sphere(lo, hi)
    line = check_light_line(q["highlight_line"] if q["highlight_line"] is not None
                            else default_light_line(center, radius, camera.up))
    step = q["highlight_step"] if q["highlight_step"] is not None else DEFAULT_STEP_FRACTION * radius
    segments = []
    if q["bounding_box"]:
        segments.append((overlays.box_segments(lo, hi), overlays.BOUNDING_BOX_RGB))
    if q["control_net"]:
        if src_scene is None:
            raise ValueError("control_net=True needs a Scene (a Mesh has no control points)")
        segments.append((overlays.control_net_segments(src_scene), overlays.CONTROL_NET_RGB))
    return {"line": line, "step": step, "width": q["highlight_width"], "segments": segments}


#: what view="shadow" and "shadow_map" say where no light cast a shadow (their image was all lit)
NO_CASTER = ("view={view!r} needs a light that casts a shadow: one with shadows=True (the default lights' key "
             "light has it), not a point light inside the sphere about the scene's bounds, which casts none")


#: the quality settings that are True or False
SWITCHES = ("cull", "transparent", "ssao_half", "two_sided", "ground", "legend", "flip_normals", "control_net",
            "wireframe", "bounding_box")


def render(scene, width=1024, height=768, *, camera=None, lights=None, ssao=True, shadows=True, view="composite",
           anaglyph=False, backend="cpu", **quality) -> Frame:
    """Renders a Scene or a Mesh to a :class:`Frame`. A Scene is tessellated adaptively for the
    view (within ``tolerance_px`` pixels, default 0.5; see :func:`bezcore.tessellate`; one grid
    per patch unless ``split=`` says otherwise, as frames measured no faster with sub-patches),
    or uniformly with ``level=N``; ``Frame.stats["tessellation"]`` says what was made. Parts
    off the view are as coarse as the joins allow, or, where lights cast shadows, within
    ``tolerance_px`` texels of the finest shadow map (or the view's tolerance, whichever is
    coarser: ``off_view`` of :func:`bezcore.tessellate`); ``off_view=`` (a quality setting)
    chooses instead. Each eye of an ``anaglyph`` gets its own mesh, made for that eye
    (``stats["tessellation_eyes"]``; ``stats["tessellation"]`` is the left eye's).

    ``camera``: a :class:`Camera` (default: ``Camera.frame(scene)``). ``lights``: a list of
    :class:`DirectionalLight` / :class:`PointLight` (default: a shadowed key light and a fill).
    ``view``: which buffer ``Frame.rgb`` shows: composite, albedo, normal, depth, position, ao,
    shadow (visibility), shadow_map, uv (the patch parameters: u in red, v in green), and the
    curvature views gaussian, mean, max (k1), min (k2), evaluated exactly per pixel (a Scene
    only; ``Frame.curvature``, ``stats["curvature"]``; docs/CURVATURE.md),
    highlight / reflection (stripes: :mod:`bezcore.highlight_lines`; ``highlight_step``,
    ``highlight_line``, ``highlight_width``). ``clip=[(a, b, c, d), ...]`` keeps the part of the
    surface with a*x + b*y + c*z + d >= 0 for every plane (:mod:`bezcore.clipping`);
    ``flip_normals=True`` reverses every patch's orientation; ``control_net``, ``wireframe``,
    ``bounding_box`` draw lines over the image, hidden where the surface is nearer
    (:mod:`bezcore.overlays`).
    ``anaglyph``: red-cyan stereo from two eyes. ``supersample=N`` (a quality setting, 1 to 8):
    antialiasing, the passes at N times the size each way and each pixel the mean light of its
    N x N samples (the mean code in DATA_VIEWS; :mod:`bezcore.supersampling`); the buffers keep
    every sample. ``transparent=True`` (a quality setting, not with ``anaglyph``):
    ``Frame.alpha``, each pixel's share of samples on the surface (or the ground), the colour
    that of those samples alone; ``Frame.save`` writes RGBA. Quality settings (keywords): see
    ``bezcore.rendering.QUALITY`` for names and defaults. ``backend``: "cpu" (the C++ passes)
    or "opencl" / a ``bezcore.OpenCL``: the same passes on that device
    (:mod:`bezcore.backends.opencl_render`); "auto": ``BEZCORE_BACKEND``'s, as for evaluate.
    Settings that would change nothing are refused (``cull=False`` with ``level=`` or a mesh,
    ``view="ao"`` without SSAO, ``view="shadow"`` without a light that casts).
    """
    t_start = time.perf_counter()
    unknown = set(quality) - set(QUALITY)
    if unknown:
        raise TypeError(f"render() got unknown settings: {', '.join(sorted(unknown))}")
    q = {**QUALITY, **quality}
    ssao, shadows, anaglyph = switch(ssao, "ssao"), switch(shadows, "shadows"), switch(anaglyph, "anaglyph")
    for name in SWITCHES:  # ("no" was taken as true)
        q[name] = switch(q[name], name)
    q["supersample"] = checked_supersample(q["supersample"])  # (before the views' checks read it)
    if view not in VIEWS:
        raise ValueError(f"view must be one of {', '.join(VIEWS)}; got {view!r}")
    if view == "shadow_map" and anaglyph:
        raise ValueError("view='shadow_map' cannot be an anaglyph")
    if view == "ao" and not ssao:  # (an image of ones, said nothing of why)
        raise ValueError("view='ao' shows the SSAO pass, which ssao=False turns off")
    if view == "shadow" and not shadows:
        raise ValueError("view='shadow' shows the shadow lookup, which shadows=False turns off")
    if view == "shadow_map" and q["transparent"]:
        raise ValueError("transparent= applies to the camera's views, not to view='shadow_map'")
    if anaglyph and q["transparent"]:  # (red from one eye, green and blue from the other: one alpha cannot say both)
        raise ValueError("transparent= cannot be an anaglyph: its eyes cover different pixels, and one alpha "
                         "channel cannot hold both")
    if view == "shadow_map" and q["supersample"] != 1:
        raise ValueError("supersample= applies to the camera's views, not to view='shadow_map' (its size is "
                         "shadow_size)")
    curvature_view.check_settings(q)  # (in every view, as the highlight settings: a typo fails at once)
    if view in curvature_view.CURVATURE_VIEWS:
        if isinstance(scene, Mesh):
            raise ValueError(f"view={view!r} needs a Scene (curvature is evaluated on its patches), not a Mesh")
    if not (isinstance(q["pcf"], (int, np.integer)) and not isinstance(q["pcf"], bool) and q["pcf"] in (1, 3, 5, 7)):
        raise ValueError(f"pcf must be 1, 3, 5 or 7, got {q['pcf']!r}")
    _check_numbers(q)
    if (isinstance(scene, Mesh) or q["mesh"] is not None or q["level"] is not None) and not (
            isinstance(q["split"], (int, np.integer)) and not isinstance(q["split"], bool) and q["split"] == 1):
        raise ValueError("split= applies where render tessellates adaptively, not with level= or a given mesh "
                         f"(got split={q['split']!r})")
    if q["cull"] is not True and (isinstance(scene, Mesh) or q["mesh"] is not None or q["level"] is not None):
        raise ValueError("cull= applies where render tessellates adaptively, not with level= or a given mesh")
    if q["tight_bounds"] is not False and (isinstance(scene, Mesh) or q["mesh"] is not None or q["level"] is not None):
        raise ValueError("tight_bounds= applies where render tessellates adaptively, not with level= or a given mesh")
    if q["level"] is not None and (isinstance(scene, Mesh) or q["mesh"] is not None):
        raise ValueError("level= tessellates the scene, not with a given mesh (which is used as it is)")
    if q["tolerance_px"] != QUALITY["tolerance_px"] and (
            isinstance(scene, Mesh) or q["mesh"] is not None or q["level"] is not None):
        raise ValueError("tolerance_px= applies where render tessellates adaptively, not with level= or a given "
                         f"mesh (got tolerance_px={q['tolerance_px']!r})")
    if q["join_tolerance"] != JOIN_TOLERANCE and (isinstance(scene, Mesh) or q["mesh"] is not None):
        raise ValueError("join_tolerance= applies where render tessellates (adaptively or with level=), "
                         "not with a given mesh")
    q["join_tolerance"] = checked_join_tolerance(q["join_tolerance"])
    if q["off_view"] is not None:
        if isinstance(scene, Mesh) or q["mesh"] is not None or q["level"] is not None:
            raise ValueError("off_view= applies where render tessellates adaptively, not with level= or a given mesh")
        checked_off_view(q["off_view"])
    if camera is not None and not isinstance(camera, Camera):
        raise TypeError("camera must be a bezcore.Camera")
    planes = check_planes(q["clip"])  # bad planes fail before any work
    check_step(q["highlight_step"] if q["highlight_step"] is not None else 1.0, q["highlight_width"])
    light_list = None if lights is None else list(lights)
    for L in light_list or ():
        if not isinstance(L, (DirectionalLight, PointLight)):
            raise TypeError(f"lights must be DirectionalLight or PointLight, got {type(L).__name__}")
    n_shadow = 1 if light_list is None else sum(1 for L in light_list if L.shadows)
    # the backend once the arguments are checked (an OpenCL device is set up here), named as
    # evaluate names them: "auto" reads BEZCORE_BACKEND, "OpenCL" is "opencl"
    frame_fn = None  # the passes of one eye: _core.render_frame, or their OpenCL twin
    be = resolve_backend(backend)
    if getattr(be, "name", None) == "opencl":
        from functools import partial

        from .backends import opencl_render

        frame_fn = partial(opencl_render.render_frame, backend=be)
    elif getattr(be, "name", None) != "cpu":
        raise BezcoreError(f"render runs on backend='cpu' or 'opencl' (or a bezcore.OpenCL); got {backend!r}")
    # what the frame's buffers are (frame_buffers.py): the CPU passes' sizes; OpenCL's take none
    # from the pool
    buffers = None if frame_fn is not None else (width * q["supersample"], height * q["supersample"], anaglyph,
                                                int(q["shadow_size"]), n_shadow if shadows else 0)
    need = _check_size(width, height, q["shadow_size"], n_shadow if shadows else 0, q["supersample"],
                       reusable=frame_buffers.reusable_bytes(buffers), eyes=2 if anaglyph else 1)

    if not isinstance(scene, (Mesh, Scene)):
        raise TypeError(f"render() takes a bezcore.Scene or bezcore.Mesh, got {type(scene).__name__}")
    ms = {}
    src_scene = None if isinstance(scene, Mesh) else scene
    given = scene if isinstance(scene, Mesh) else q["mesh"]
    if given is not None and not isinstance(given, Mesh):
        raise TypeError(f"mesh= takes a bezcore.Mesh (a tessellation of the scene), got {type(given).__name__}")
    if view in curvature_view.CURVATURE_VIEWS and q["mesh"] is not None and q["mesh"].uv is None:
        # (each pixel's curvature is evaluated at its (u, v): without them every pixel would be
        # its patch's corner (0, 0))
        raise ValueError(f"view={view!r} evaluates the patches at each pixel's (u, v): mesh= needs its uv "
                         "(a mesh from bezcore.tessellate has them)")
    # What the frame is fitted to (camera, near plane, lights, ground, SSAO radius): a Mesh's
    # vertices, or a Scene's sampled surface, which no tessellation or culling can change.
    if src_scene is None:
        lo, hi = _mesh_bounds(given)
    else:
        lo, hi = framed_bounds(src_scene, q["threads"] or None)
    scene_sphere = all_sphere = bounding_sphere(lo, hi)
    if q["ground"]:
        gv, gn, gt = ground_plane(lo, hi)
        all_sphere = bounding_sphere(np.minimum(lo, gv.min(0)), np.maximum(hi, gv.max(0)))
    if camera is None:
        camera = Camera.frame((lo, hi), aspect=width / height)
    _check_scale(lo, hi, camera, src_scene, light_list or ())  # before anything derives from the camera
    if light_list is None:
        light_list = default_lights(camera)

    eyes = [camera]
    if anaglyph:
        dist = float(np.linalg.norm(camera.target - camera.eye))
        sep = q["eye_separation"] if q["eye_separation"] is not None else 0.04 * dist
        right = camera.view_matrix()[0, :3]
        eyes = [Camera(camera.eye + s * 0.5 * sep * right, camera.target, camera.up, camera.fov, camera.near, camera.far)
                for s in (-1, 1)]

    frame_buffers.keep_for(buffers, need)  # (every check passed: a frame will be made)
    t0 = time.perf_counter()
    if given is not None:
        meshes = [given]
    elif q["level"] is not None:
        meshes = [tessellate(scene, level=q["level"], join_tolerance=q["join_tolerance"])]
    else:
        # Culling may drop only what cannot reach the image: not shadow casters, not back faces
        # that a flip turns or whose wireframe would show.
        texels = [L.finest_texel(*(scene_sphere if isinstance(L, PointLight) else all_sphere), q["shadow_size"])
                  for L in light_list if shadows and L.shadows]  # (the spheres _light_rows fits them to)
        texels = [t for t in texels if t is not None]
        casts = bool(texels)
        # Parts off the view may be coarse under the same conditions, whether or not patches
        # are culled, so culling leaves the image as it is. Where they cast shadows they are
        # held to the tolerance in shadow-map texels: finer, no map can show it.
        if q["off_view"] is not None:
            off_view = q["off_view"]
        elif casts:
            off_view = checked_tolerance_px(q["tolerance_px"]) * min(texels)
        else:
            off_view = "coarse"
        # each eye of an anaglyph its own mesh: what one eye sees beside the other's view is
        # held to its tolerance, and what neither sees may be coarse
        meshes = [tessellate_adaptive(scene, eye, width, height, tolerance_px=q["tolerance_px"],
                                      cull=bool(q["cull"]) and not casts, off_view=off_view,
                                      two_sided=bool(q["two_sided"]) or bool(q["flip_normals"]) or bool(q["wireframe"]),
                                      split=q["split"], near=eye.near_for(*all_sphere), threads=q["threads"] or None,
                                      tight_bounds=q["tight_bounds"], join_tolerance=q["join_tolerance"],
                                      warn_rounding=False)  # (an image is rasterized in float32 anyway)
                  for eye in eyes]
    full_meshes = meshes  # before flip and cut: their stats go into Frame.stats
    if q["flip_normals"]:
        meshes = [m.flipped() for m in meshes]
    ms["tessellate"] = (time.perf_counter() - t0) * 1e3
    if len(planes):
        t0 = time.perf_counter()
        meshes = [clip_mesh(m, planes) for m in meshes]
        ms["clip"] = (time.perf_counter() - t0) * 1e3

    analysis = _analysis(lo, hi, src_scene, camera, q)
    per_mesh = [_frame_arrays(m, src_scene, q, scene_sphere[1], (gv, gn, gt) if q["ground"] else None)
                for m in meshes]
    analyses = [analysis]
    if q["wireframe"]:
        analyses = [{**analysis, "segments": analysis["segments"] + [(overlays.wireframe_segments(m),
                                                                        overlays.WIREFRAME_RGB)]} for m in meshes]
    # one mesh for both eyes, or each its own
    per_eye = [k if len(meshes) > 1 else 0 for k in range(len(eyes))]

    # The passes run at the samples' size (the mesh was made for the image's pixels: its
    # tolerance is theirs); the AO blur covers as much of the image as without supersampling.
    factor = q["supersample"]
    sample_w, sample_h = factor * int(width), factor * int(height)
    q_samples = {**q, "blur_radius": q["blur_radius"] * factor}
    results = []
    for cam, k in zip(eyes, per_eye):
        results.append(_render_eye(per_mesh[k], cam, sample_w, sample_h, light_list, shadows, ssao, q_samples,
                                   all_sphere, scene_sphere, frame_fn))
    r, bg = results[0]
    for res, _ in results:
        for name, t in res["timings"]:
            ms[name] = ms.get(name, 0.0) + t

    t0 = time.perf_counter()
    legend = None
    if view in curvature_view.CURVATURE_VIEWS:
        # (the legend is drawn after the resolve, in the image's pixels)
        bases, curvature_buffers, curvature_stats = curvature_view.shade(
            src_scene, view, [res for res, _ in results], bg, q, radius=scene_sphere[1])
        if q["legend"]:
            cs = curvature_stats
            legend = (*cs["range"], cs["style"], cs["bands"], cs["degenerate_pixels"])
    else:
        bases = [None] * len(results)
    images, alphas, boxes = zip(*[
        _eye_image(view, res, bg, cam, width, height, all_sphere, analyses[k if len(analyses) > 1 else 0], q, base,
                   legend)
        for (res, _), cam, base, k in zip(results, eyes, bases, per_eye)])
    if legend is not None:
        curvature_stats["legend_box"] = boxes[0]
    rgb = np.concatenate([images[0][..., :1], images[1][..., 1:]], axis=2) if anaglyph else images[0]
    alpha = alphas[0]  # (None unless transparent, which no anaglyph is)
    ms["view"] = (time.perf_counter() - t0) * 1e3

    ao = r["ao"] if r["ao"] is not None else np.ones((sample_h, sample_w), np.float32)
    buffers = {"depth": r["depth"], "position": r["position"], "normal": r["normal"], "albedo": r["albedo"], "ao": ao,
               "shadow": r["shadow"], "patch_id": r["patch_id"], "uv": r["uv"],
               "shadow_map": r["shadow_maps"][0] if r["shadow_maps"] else None}
    tess_stats = [{k: v for k, v in m.stats.items() if not isinstance(v, np.ndarray)} for m in full_meshes]
    stats = {"ms": ms, "total_ms": (time.perf_counter() - t_start) * 1e3,
             "triangles": int(len(per_mesh[0]["triangles"])), "tessellation": tess_stats[0],
             "raster_triangles": int(sum(res["raster_triangles"] for res, _ in results)),
             "pixels": int(width) * int(height), "covered_pixels": _covered_pixels(r, factor),
             "width": int(width), "height": int(height), "supersample": factor,
             "transparent": bool(q["transparent"]), "view": view,
             "anaglyph": bool(anaglyph),
             "lights": len(light_list), "shadow_maps": len(r["shadow_maps"]),  # (0: no light cast a shadow)
             "shadow_size": int(q["shadow_size"]) if r["shadow_maps"] else 0}
    if len(full_meshes) > 1:  # an anaglyph's eyes, left and right ("tessellation" is the left's)
        stats["tessellation_eyes"] = tess_stats
        stats["triangles_eyes"] = [int(len(a["triangles"])) for a in per_mesh]
    if view in curvature_view.CURVATURE_VIEWS:
        buffers.update(curvature_buffers)
        stats["curvature"] = curvature_stats
    log.debug("rendered %dx%d in %.1f ms", width, height, stats["total_ms"])
    return Frame(rgb, buffers, stats, view, alpha=alpha)


#: raster_coverage's coordinates at most this many pixels from the origin: the reach of render's
#: guard band at the largest image (32 half-widths of 16384 pixels), which keeps the fixed-point
#: edge functions within int64 (beyond about 4e6 pixels they overflowed and covered nothing).
MAX_RASTER_COORDINATE = 2.0**19


def raster_coverage(triangles, width, height, threads=0):
    """How many triangles cover each pixel: (T, 3, 2) pixel coordinates (x right, y down, pixel
    centres at +0.5; finite, within MAX_RASTER_COORDINATE) through the renderer's own
    fixed-point rasterizer. For fill-rule tests."""
    xy = np.ascontiguousarray(triangles, np.float64)
    if xy.size == 0:  # (an empty list: no triangle)
        xy = xy.reshape(0, 3, 2)
    w, h = integer(width, "width", 1, MAX_SIDE), integer(height, "height", 1, MAX_SIDE)
    if xy.ndim != 3 or xy.shape[1:] != (3, 2):
        raise ValueError(f"triangles must be (T, 3, 2) pixel coordinates, got shape {xy.shape}")
    bad = ~np.all(np.isfinite(xy) & (np.abs(xy) <= MAX_RASTER_COORDINATE), axis=(1, 2))
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"triangle {k} {xy[k].tolist()}: pixel coordinates must be finite and within "
                         f"{MAX_RASTER_COORDINATE:g} of the origin (render clips at its guard band)")
    return _core.raster_coverage(xy, w, h, thread_count(threads))


__all__ = ["render", "raster_coverage", "RenderError", "QUALITY", "VIEWS", "PALETTE", "ground_plane"]
