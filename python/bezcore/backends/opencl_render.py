"""The OpenCL render passes (``kernels/gbuffer.cl``): so far the G-buffer pass only.

:func:`gbuffer` runs the CPU's G-buffer pass on an OpenCL device: transform, near-plane and
guard-band clipping, the fixed-point rasterization with the top-left rule, the depth test
(nearer wins, ties to the earlier triangle), perspective-correct weights and the resolve to
view-space position, normal, depth, albedo, patch id and (u, v). All its math comes from
``kernels/raster.h`` and ``kernels/raster_setup.h``, which the C++ passes include too, so on a
device with fp64 and 64-bit atomics (PoCL has both) every buffer is the CPU's, bit for bit
(``tests/test_backends_render.py``).

Missing: the shadow, lighting, SSAO, blur and composite passes. ``render(..., backend="opencl")``
therefore raises :class:`bezcore.BezcoreError` naming them (:data:`MISSING_PASSES`) rather than
returning a frame that is partly CPU work.

>>> from bezcore.backends import opencl_render
>>> g = opencl_render.gbuffer(mesh, camera, 640, 480)  # doctest: +SKIP
>>> g["depth"].shape, g["stats"]["ms"]  # doctest: +SKIP
"""
from __future__ import annotations

import numpy as np

from ..errors import BackendError, BezcoreError

GBUFFER_FILE = "gbuffer.cl"
SHADING_FILE = "shading.cl"
#: The passes of the CPU frame that have no OpenCL kernels yet.
MISSING_PASSES = ("shadow", "ssao", "blur")
_GROUP = 64
_TILE = (16, 4)


def _matmul_like_cpu(a, b):
    """a @ b (4x4) summed in the order of cpp/src/render/render_frame.cpp (k = 0..3, from 0),
    in Python floats (IEEE double, no fused multiply-add): the CPU's clip matrix, bit for bit."""
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    out = np.empty((4, 4))
    for i in range(4):
        for j in range(4):
            s = 0.0
            for k in range(4):
                s += float(a[i, k]) * float(b[k, j])
            out[i, j] = s
    return out


def _backend(backend):
    from .opencl import OpenCL, default_opencl

    if backend is None or backend == "opencl":
        return default_opencl()
    if isinstance(backend, OpenCL):
        return backend
    raise ValueError(f"backend must be 'opencl' or a bezcore.backends.opencl.OpenCL, got {backend!r}")


def _check_device(be):
    ext = be.device.extensions
    missing = [e for e in ("cl_khr_fp64", "cl_khr_int64_extended_atomics") if e not in ext]
    if missing:
        raise BackendError(f"the OpenCL G-buffer pass needs {' and '.join(missing)}, which {be.device.name} lacks: "
                           "use backend='cpu'")


def _check_mesh(verts, tris, tri_material, materials):
    if len(tris) and (tris.min() < 0 or tris.max() >= len(verts)):
        raise ValueError("a triangle indexes a missing vertex")
    if len(tri_material) != len(tris) or (len(tris) and not (0 <= tri_material.min() and
                                                             tri_material.max() < len(materials))):
        raise ValueError("tri_material must name a material for every triangle")


def _profile_ms(events):
    return {name: sum(e.profile.end - e.profile.start for e in ev) * 1e-6 for name, ev in events.items()}


_GBUFFER_OUT = (("depth", np.float32, ()), ("position", np.float32, (3,)), ("normal", np.float32, (3,)),
                ("albedo", np.float32, (3,)), ("patch_id", np.int32, ()), ("uv", np.float32, (2,)),
                ("material", np.int32, ()))


def _run_gbuffer(be, verts, norms, tris, tri_material, pids, materials, uv, W, H, view, proj, two_sided, events):
    """Queues the G-buffer pass; returns its device buffers (names of _GBUFFER_OUT), the
    materials' buffer and the number of screen triangles. Call under be._state.lock."""
    cl = be._cl
    k = be._kernels({"GBUFFER": 1}, GBUFFER_FILE)
    ctx, queue = be.context, be.queue
    mf = cl.mem_flags
    mvp = np.ascontiguousarray(_matmul_like_cpu(proj, view))
    view = np.ascontiguousarray(view, np.float64)

    def upload(a):
        buf = cl.Buffer(ctx, mf.READ_ONLY, max(a.nbytes, 1))
        if a.nbytes:
            events["transfer"].append(cl.enqueue_copy(queue, buf, a, is_blocking=False))
        return buf

    size = np.zeros(1, np.int32)
    size_buf = cl.Buffer(ctx, mf.WRITE_ONLY, 4)
    k["sizeof_tri"](queue, (1,), None, size_buf)
    cl.enqueue_copy(queue, size, size_buf, is_blocking=True)
    T = len(tris)
    b_verts, b_norms, b_tris, b_uv = upload(verts), upload(norms), upload(tris), upload(uv)
    b_mat, b_pid, b_mats = upload(tri_material), upload(pids), upload(materials)
    b_mvp, b_view = upload(mvp), upload(view)
    counts = np.zeros(max(T, 1), np.int32)
    b_counts = cl.Buffer(ctx, mf.READ_WRITE, counts.nbytes)
    tgroups = -(-max(T, 1) // _GROUP) * _GROUP
    cull = np.int32(0 if two_sided else 1)
    if T:
        events["gbuffer.setup"].append(k["setup_count"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T),
                                                        b_mvp, np.int32(W), np.int32(H), cull, b_counts))
        events["transfer"].append(cl.enqueue_copy(queue, counts, b_counts, is_blocking=True))
    offsets = np.zeros(max(T, 1), np.int32)
    if T > 1:
        np.cumsum(counts[:T - 1], out=offsets[1:T])
    nscreen = int(counts[:T].sum()) if T else 0
    b_off = upload(offsets)
    b_screen = cl.Buffer(ctx, mf.READ_WRITE, max(nscreen, 1) * int(size[0]))
    b_keys = cl.Buffer(ctx, mf.READ_WRITE, W * H * 8)
    events["gbuffer.raster"].append(cl.enqueue_fill_buffer(queue, b_keys, np.uint64(0), 0, W * H * 8))
    if nscreen:
        events["gbuffer.setup"].append(k["setup_write"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T),
                                                        b_mvp, np.int32(W), np.int32(H), cull, b_off, b_screen))
        sgroups = -(-nscreen // _GROUP) * _GROUP
        events["gbuffer.raster"].append(k["raster"](queue, (sgroups,), (_GROUP,), b_screen, np.int32(nscreen),
                                                    np.int32(W), b_keys))
    bufs = {name: cl.Buffer(ctx, mf.READ_WRITE, W * H * int(np.prod(shape, dtype=np.int64)) * np.dtype(dt).itemsize)
            for name, dt, shape in _GBUFFER_OUT}
    gx, gy = -(-W // _TILE[0]) * _TILE[0], -(-H // _TILE[1]) * _TILE[1]
    events["gbuffer.resolve"].append(k["resolve"](
        queue, (gx, gy), _TILE, b_keys, b_screen, b_verts, b_norms, b_tris, b_uv, b_mat, b_pid, b_mats, b_view,
        np.int32(W), np.int32(H), *[bufs[name] for name, _, _ in _GBUFFER_OUT]))
    return bufs, b_mats, nscreen


def _download(be, bufs, names_shapes, W, H, events):
    cl = be._cl
    out = {}
    for name, dt, shape in names_shapes:
        a = np.empty((H, W) + shape, dt)
        events["transfer"].append(cl.enqueue_copy(be.queue, a, bufs[name], is_blocking=False))
        out[name] = a
    return out


def _mesh_arrays(mesh, materials, tri_material):
    from .. import rendering

    verts = np.ascontiguousarray(mesh.vertices, np.float32)
    norms = np.ascontiguousarray(mesh.normals, np.float32)
    tris = np.ascontiguousarray(mesh.triangles, np.int32)
    pids = np.ascontiguousarray(mesh.patch_ids, np.int32)
    uv = getattr(mesh, "uv", None)
    uv = np.zeros((len(verts), 2), np.float32) if uv is None else np.ascontiguousarray(uv, np.float32)
    if materials is None or tri_material is None:
        materials, tri_material = rendering._materials(None, mesh, rendering.QUALITY)
    materials = np.ascontiguousarray(materials, np.float32)
    tri_material = np.ascontiguousarray(tri_material, np.int32)
    _check_mesh(verts, tris, tri_material, materials)
    return verts, norms, tris, pids, uv, materials, tri_material


def _check_size(W, H):
    from .. import rendering

    if not (1 <= W <= rendering.MAX_SIDE and 1 <= H <= rendering.MAX_SIDE):
        raise ValueError(f"width and height must be between 1 and {rendering.MAX_SIDE}")


def gbuffer(mesh, camera, width, height, *, materials=None, tri_material=None, two_sided=True, backend=None):
    """The G-buffer of ``mesh`` (a :class:`bezcore.Mesh`) seen by ``camera`` at ``width`` x
    ``height``, computed on OpenCL; the same buffers as the CPU frame's (``render(mesh,
    camera=camera, ...)``: the projection's near plane from the mesh's bounding sphere, as there).

    ``materials`` (M, 5) and ``tri_material`` (T,): default the renderer's (one material for a
    Mesh). ``two_sided=False`` culls back faces. Returns a dict: ``depth`` (H, W), ``position``,
    ``normal``, ``albedo`` (H, W, 3), ``patch_id`` (H, W), ``uv`` (H, W, 2), ``material``,
    ``covered_pixels``, ``raster_triangles``, and ``stats``: ``ms`` with the pass time
    ``gbuffer`` and its parts ``gbuffer.setup``, ``gbuffer.raster``, ``gbuffer.resolve`` and
    ``transfer``, all from OpenCL profiling events.
    """
    from ..camera import bounding_sphere

    be = _backend(backend)
    _check_device(be)
    W, H = int(width), int(height)
    _check_size(W, H)
    verts, norms, tris, pids, uv, materials, tri_material = _mesh_arrays(mesh, materials, tri_material)
    if len(verts):
        lo, hi = verts.min(0).astype(np.float64), verts.max(0).astype(np.float64)
    else:
        lo, hi = -np.ones(3), np.ones(3)
    center, radius = bounding_sphere(lo, hi)
    view = camera.view_matrix()
    proj = camera.projection(W / H, camera.near_for(center, radius))
    events = {"gbuffer.setup": [], "gbuffer.raster": [], "gbuffer.resolve": [], "transfer": []}
    cl = be._cl
    with be._state.lock:
        try:
            bufs, _, nscreen = _run_gbuffer(be, verts, norms, tris, tri_material, pids, materials, uv, W, H, view,
                                            proj, two_sided, events)
            out = _download(be, bufs, _GBUFFER_OUT, W, H, events)
            be.queue.finish()
        except cl.Error as e:
            raise BackendError(f"the OpenCL G-buffer pass on {be.device.name} failed: {e}") from e
    ms = _profile_ms(events)
    ms = {"gbuffer": ms["gbuffer.setup"] + ms["gbuffer.raster"] + ms["gbuffer.resolve"], **ms}
    out["covered_pixels"] = int(np.count_nonzero(out["patch_id"] != -1))
    out["raster_triangles"] = nscreen
    out["stats"] = {"ms": ms, "device": be.device.name}
    return out


def _srgb_steps(be):
    """The 255 sRGB code thresholds on the device, computed once per device (shading.cl)."""
    buf = getattr(be._state, "srgb_steps", None)
    if buf is None:
        cl = be._cl
        k = be._kernels({"SHADING": 1}, SHADING_FILE)
        buf = cl.Buffer(be.context, cl.mem_flags.READ_WRITE, 255 * 8)
        k["srgb_steps"](be.queue, (256,), None, buf)
        be._state.srgb_steps = buf
    return buf


def _missing_error(missing):
    return BezcoreError(
        f"render(backend='opencl') has no {', '.join(missing)} pass yet (the OpenCL pipeline runs the G-buffer, "
        "lighting and composite passes): pass " + " and ".join(
            [s for s, m in (("shadows=False", "shadow"), ("ssao=False", "ssao")) if m in missing])
        + ", or use backend='cpu'")


def check_request(ssao, shadows, lights):
    """Raises BezcoreError naming the missing passes a render(backend="opencl") call would need:
    "shadow" when shadows=True with a shadowed light (the default lights have one), "ssao" and
    "blur" when ssao=True."""
    missing = []
    if shadows and (lights is None or any(getattr(L, "shadows", False) for L in lights)):
        missing.append("shadow")
    if ssao:
        missing += ["ssao", "blur"]
    if missing:
        raise _missing_error(missing)


def render_frame(vertices, normals, triangles, tri_material, patch_ids, materials, width, height, view, proj, lights,
                 shadows, opts, uv, backend=None):
    """``bezcore._core.render_frame`` on OpenCL, same arguments and result (rendering.py's
    per-eye call): G-buffer, lighting and composite on the device, each pass timed from
    profiling events. Shadow maps (``shadows`` non-empty) and SSAO (``opts["ssao"]``) have no
    kernels yet: asking for them raises :class:`bezcore.BezcoreError` naming the missing passes."""
    missing = []
    if len(shadows) or any(int(L["shadow"]) >= 0 for L in lights):
        missing.append("shadow")
    if opts["ssao"]:
        missing += ["ssao", "blur"]
    if missing:
        raise _missing_error(missing)
    be = _backend(backend)
    _check_device(be)
    cl = be._cl
    W, H = int(width), int(height)
    _check_size(W, H)
    verts = np.ascontiguousarray(vertices, np.float32)
    norms = np.ascontiguousarray(normals, np.float32)
    tris = np.ascontiguousarray(triangles, np.int32).reshape(-1, 3)
    tri_material = np.ascontiguousarray(tri_material, np.int32)
    pids = np.ascontiguousarray(patch_ids, np.int32)
    materials = np.ascontiguousarray(materials, np.float32)
    uv = np.zeros((len(verts), 2), np.float32) if uv is None else np.ascontiguousarray(uv, np.float32)
    _check_mesh(verts, tris, tri_material, materials)
    light_rows = np.array([[float(L["type"]), *L["vec"], *L["color"]] for L in lights], np.float64).reshape(-1, 7)
    amb = [float(x) for x in opts["ambient"]]
    bg = [float(x) for x in opts["background"]]
    n = W * H
    events = {"gbuffer.setup": [], "gbuffer.raster": [], "gbuffer.resolve": [], "lighting": [], "composite": [],
              "transfer": []}
    with be._state.lock:
        try:
            bufs, b_mats, nscreen = _run_gbuffer(be, verts, norms, tris, tri_material, pids, materials, uv, W, H,
                                                 view, proj, bool(opts["two_sided"]), events)
            k = be._kernels({"SHADING": 1}, SHADING_FILE)
            steps = _srgb_steps(be)
            mf = cl.mem_flags
            b_lights = cl.Buffer(be.context, mf.READ_ONLY, max(light_rows.nbytes, 8))
            if light_rows.nbytes:
                events["transfer"].append(cl.enqueue_copy(be.queue, b_lights, light_rows, is_blocking=False))
            bufs["lit"] = cl.Buffer(be.context, mf.READ_WRITE, n * 12)
            bufs["rgb"] = cl.Buffer(be.context, mf.READ_WRITE, n * 3)
            items = -(-n // _GROUP) * _GROUP
            events["lighting"].append(k["lighting"](
                be.queue, (items,), (_GROUP,), bufs["position"], bufs["normal"], bufs["albedo"], bufs["material"],
                b_mats, b_lights, np.int32(len(light_rows)), np.float64(amb[0]), np.float64(amb[1]),
                np.float64(amb[2]), np.int32(n), bufs["lit"]))
            events["composite"].append(k["composite"](
                be.queue, (items,), (_GROUP,), bufs["lit"], bufs["material"], bufs["lit"], np.int32(0), steps,
                np.float64(bg[0]), np.float64(bg[1]), np.float64(bg[2]), np.int32(n), bufs["rgb"]))
            out = _download(be, bufs, _GBUFFER_OUT + (("lit", np.float32, (3,)), ("rgb", np.uint8, (3,))), W, H,
                            events)
            be.queue.finish()
        except cl.Error as e:
            raise BackendError(f"the OpenCL render passes on {be.device.name} failed: {e}") from e
    ms = _profile_ms(events)
    out["ao"] = None
    out["shadow"] = np.ones((H, W), np.float32)  # no shadowed light: everything visible, as on the CPU
    out["shadow_maps"] = []
    # the CPU's pass names, in its order; "shadow": no shadow maps were asked for
    out["timings"] = [("shadow", 0.0),
                      ("gbuffer", ms["gbuffer.setup"] + ms["gbuffer.raster"] + ms["gbuffer.resolve"]),
                      ("lighting", ms["lighting"]), ("composite", ms["composite"]), ("opencl_transfer", ms["transfer"])]
    out["raster_triangles"] = nscreen
    out["covered_pixels"] = int(np.count_nonzero(out["patch_id"] != -1))
    return out


__all__ = ["gbuffer", "render_frame", "check_request", "MISSING_PASSES"]
