"""The render passes on OpenCL: ``render(..., backend="opencl")`` runs the whole frame on the device.

:func:`render_frame` is the twin of ``bezcore._core.render_frame`` (same arguments, same result;
``rendering.render`` calls one or the other per eye): shadow maps (depth only, from the light),
the G-buffer (transform, near-plane and guard-band clipping, the fixed-point rasterization with
the top-left rule, the depth test -- nearer wins, ties to the earlier triangle -- and the
resolve with perspective-correct weights), lighting (Blinn-Phong, PCF shadow lookup), SSAO
(half resolution filled in depth-aware), the separable blur and the sRGB composite. Kernels:
``kernels/gbuffer.cl``, ``shading.cl``, ``ssao.cl``; their math comes from ``kernels/raster.h``,
``raster_setup.h``, ``shading.h`` and ``ssao.h``, which the C++ passes include too. On PoCL every
buffer is the CPU's bit for bit (``tests/test_backends_render.py``); on other devices the
transcendental functions (pow, cos, sin) may round differently, which moves colours and AO by
rounding. Each pass is timed from OpenCL profiling events, under the CPU's pass names in
``Frame.stats["ms"]``, plus ``opencl_transfer`` (uploads and downloads).

:func:`gbuffer` runs the G-buffer pass alone and returns its buffers.

Needs a device with fp64 and 64-bit atomics (PoCL has both); otherwise BackendError.

>>> import bezcore
>>> frame = bezcore.render(bezcore.load(bezcore.examples.path("teapot")), 640, 480, backend="opencl")  # doctest: +SKIP
>>> frame.stats["ms"]  # doctest: +SKIP
"""
from __future__ import annotations

import numpy as np

from ..errors import BackendError
from ..arguments import MAX_SIDE
from ..point_bounds import point_bounds
from ..winding import wound_by_normals

GBUFFER_FILE = "gbuffer.cl"
SHADING_FILE = "shading.cl"
SSAO_FILE = "ssao.cl"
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
        raise BackendError(f"the OpenCL render passes need {' and '.join(missing)}, which {be.device.name} lacks: "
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


def _upload(be, a, events):
    cl = be._cl
    buf = cl.Buffer(be.context, cl.mem_flags.READ_ONLY, max(a.nbytes, 1))
    if a.nbytes:
        events["transfer"].append(cl.enqueue_copy(be.queue, buf, np.ascontiguousarray(a), is_blocking=False))
    return buf


def _setup(be, k, b_verts, b_tris, T, matrix, W, H, cull, events, key):
    """Queues the triangle setup under the clip matrix (setup_count, the prefix sum of the
    counts on the host, setup_write); returns the screen triangles' buffer and count."""
    cl = be._cl
    ctx, queue = be.context, be.queue
    mf = cl.mem_flags
    size = np.zeros(1, np.int32)
    size_buf = cl.Buffer(ctx, mf.WRITE_ONLY, 4)
    k["sizeof_tri"](queue, (1,), None, size_buf)
    cl.enqueue_copy(queue, size, size_buf, is_blocking=True)
    b_mvp = _upload(be, np.ascontiguousarray(matrix, np.float64), events)
    counts = np.zeros(max(T, 1), np.int32)
    b_counts = cl.Buffer(ctx, mf.READ_WRITE, counts.nbytes)
    tgroups = -(-max(T, 1) // _GROUP) * _GROUP
    cull = np.int32(cull)
    if T:
        events[key].append(k["setup_count"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T), b_mvp,
                                            np.int32(W), np.int32(H), cull, b_counts))
        events["transfer"].append(cl.enqueue_copy(queue, counts, b_counts, is_blocking=True))
    offsets = np.zeros(max(T, 1), np.int32)
    if T > 1:
        np.cumsum(counts[:T - 1], out=offsets[1:T])
    nscreen = int(counts[:T].sum()) if T else 0
    b_off = _upload(be, offsets, events)
    b_screen = cl.Buffer(ctx, mf.READ_WRITE, max(nscreen, 1) * int(size[0]))
    if nscreen:
        events[key].append(k["setup_write"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T), b_mvp,
                                            np.int32(W), np.int32(H), cull, b_off, b_screen))
    return b_screen, nscreen


def _mesh_buffers(be, verts, norms, tris, tri_material, pids, materials, uv, events):
    return {name: _upload(be, a, events) for name, a in (
        ("verts", verts), ("norms", norms), ("tris", tris), ("tri_material", tri_material), ("pids", pids),
        ("materials", materials), ("uv", uv))}


def _run_gbuffer(be, mb, T, W, H, view, proj, two_sided, events):
    """Queues the G-buffer pass on the mesh buffers mb (_mesh_buffers); returns its device
    buffers (names of _GBUFFER_OUT) and the number of screen triangles. Call under
    be._state.lock."""
    cl = be._cl
    k = be._kernels({"GBUFFER": 1}, GBUFFER_FILE)
    ctx, queue = be.context, be.queue
    mf = cl.mem_flags
    b_view = _upload(be, np.ascontiguousarray(view, np.float64), events)
    b_screen, nscreen = _setup(be, k, mb["verts"], mb["tris"], T, _matmul_like_cpu(proj, view), W, H,
                               0 if two_sided else 1, events, "gbuffer.setup")
    b_keys = cl.Buffer(ctx, mf.READ_WRITE, W * H * 8)
    events["gbuffer.raster"].append(cl.enqueue_fill_buffer(queue, b_keys, np.uint64(0), 0, W * H * 8))
    if nscreen:
        bands = _raster_bands(be)
        sgroups = -(-nscreen // _GROUP) * _GROUP
        events["gbuffer.raster"].append(k["raster"](queue, (sgroups, bands), (_GROUP, 1), b_screen, np.int32(nscreen),
                                                    np.int32(W), np.int32(bands), b_keys))
    bufs = {name: cl.Buffer(ctx, mf.READ_WRITE, W * H * int(np.prod(shape, dtype=np.int64)) * np.dtype(dt).itemsize)
            for name, dt, shape in _GBUFFER_OUT}
    nverts = int(mb["verts"].size // 12)  # float32 x, y, z per vertex (an empty mesh: a 1-byte buffer)
    b_vpos = cl.Buffer(ctx, mf.READ_WRITE, max(nverts, 1) * 24)
    b_vnrm = cl.Buffer(ctx, mf.READ_WRITE, max(nverts, 1) * 24)
    if nverts:
        events["gbuffer.resolve"].append(k["view_vertices"](
            queue, (-(-nverts // _GROUP) * _GROUP,), (_GROUP,), mb["verts"], mb["norms"], np.int32(nverts), b_view,
            b_vpos, b_vnrm))
    gx, gy = -(-W // _TILE[0]) * _TILE[0], -(-H // _TILE[1]) * _TILE[1]
    events["gbuffer.resolve"].append(k["resolve"](
        queue, (gx, gy), _TILE, b_keys, b_screen, b_vpos, b_vnrm, mb["tris"], mb["uv"], mb["tri_material"],
        mb["pids"], mb["materials"], np.int32(W), np.int32(H), *[bufs[name] for name, _, _ in _GBUFFER_OUT]))
    return bufs, nscreen


def _raster_bands(be) -> int:
    """Work-items per screen triangle in the raster kernels (each takes every bands-th row): enough
    that a triangle covering much of the image (a ground plane) is shared by the device's compute
    units, few enough that the many small triangles of a dense mesh cost little in idle items."""
    try:
        units = int(be.device.max_compute_units)
    except Exception:
        units = 1
    return max(1, min(64, 4 * units))


def _run_shadow_map(be, mb, T, spec, events):
    """Queues one shadow map (depth only, both faces, cleared to -inf); returns its buffer."""
    cl = be._cl
    k = be._kernels({"GBUFFER": 1}, GBUFFER_FILE)
    S = int(spec["size"])
    b_screen, nscreen = _setup(be, k, mb["verts"], mb["tris"], T, np.asarray(spec["world_to_clip"], np.float64), S, S,
                               0, events, "shadow")
    b_map = cl.Buffer(be.context, cl.mem_flags.READ_WRITE, S * S * 4)
    events["shadow"].append(cl.enqueue_fill_buffer(be.queue, b_map, np.uint32(0x007FFFFF), 0, S * S * 4))  # -inf
    if nscreen:
        bands = _raster_bands(be)
        events["shadow"].append(k["raster_depth"](be.queue, (-(-nscreen // _GROUP) * _GROUP, bands), (_GROUP, 1),
                                                  b_screen, np.int32(nscreen), np.int32(S), np.int32(bands), b_map))
    events["shadow"].append(k["decode_depth"](be.queue, (-(-S * S // _GROUP) * _GROUP,), (_GROUP,), b_map,
                                              np.int32(S * S)))
    return b_map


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

    verts, norms, tris, pids, uv = rendering.mesh_arrays(mesh)
    if materials is None or tri_material is None:
        materials, tri_material = rendering._materials(None, mesh, rendering.QUALITY)
    materials = np.ascontiguousarray(materials, np.float32)
    tri_material = np.ascontiguousarray(tri_material, np.int32)
    _check_mesh(verts, tris, tri_material, materials)
    return verts, norms, tris, pids, uv, materials, tri_material


def _check_size(W, H):
    from .. import rendering

    if not (1 <= W <= MAX_SIDE and 1 <= H <= MAX_SIDE):
        raise ValueError(f"width and height must be between 1 and {MAX_SIDE}")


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
    if two_sided:  # as render: lit two-sided, the normals say which side is the front
        tris = wound_by_normals(verts, norms, tris)
    if len(verts):
        lo, hi = (b.astype(np.float64) for b in point_bounds([verts]))
    else:
        lo, hi = -np.ones(3), np.ones(3)
    center, radius = bounding_sphere(lo, hi)
    view = camera.view_matrix()
    proj = camera.projection(W / H, camera.near_for(center, radius))
    events = {"gbuffer.setup": [], "gbuffer.raster": [], "gbuffer.resolve": [], "transfer": []}
    cl = be._cl
    with be._state.lock:
        try:
            mb = _mesh_buffers(be, verts, norms, tris, tri_material, pids, materials, uv, events)
            bufs, nscreen = _run_gbuffer(be, mb, len(tris), W, H, view, proj, two_sided, events)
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


def _run_ssao(be, bufs, W, H, proj, opts, events):
    """Queues SSAO (sample, half-resolution fill) and the separable blur; returns the AO buffer."""
    cl = be._cl
    k = be._kernels({"SSAO": 1}, SSAO_FILE)
    K = max(1, int(opts["ssao_samples"]))
    R = float(opts["ssao_radius"])
    bias = float(opts["ssao_bias"]) if float(opts["ssao_bias"]) > 0 else 0.025 * R
    half = bool(opts["ssao_half"])
    mf = cl.mem_flags
    kern = cl.Buffer(be.context, mf.READ_WRITE, 16 * K * 3 * 8)
    events["ssao"].append(k["ssao_offsets"](be.queue, (-(-16 * K // _GROUP) * _GROUP,), (_GROUP,), kern, np.int32(K),
                                            np.float64(R)))
    b_proj = _upload(be, np.ascontiguousarray(proj, np.float64), events)
    ao = cl.Buffer(be.context, mf.READ_WRITE, W * H * 4)
    tmp = cl.Buffer(be.context, mf.READ_WRITE, W * H * 4)
    gx, gy = -(-W // _TILE[0]) * _TILE[0], -(-H // _TILE[1]) * _TILE[1]
    common = (bufs["position"], bufs["normal"], bufs["material"], kern, b_proj, np.int32(W), np.int32(H), np.int32(K),
              np.float64(R), np.float64(bias))
    events["ssao"].append(k["ssao_sample"](be.queue, (gx, gy), _TILE, *common, np.int32(2 if half else 1), ao))
    if half:
        events["ssao"].append(k["ssao_fill"](be.queue, (gx, gy), _TILE, *common, bufs["depth"], np.float64(0.5 * R),
                                             ao))
    r = int(opts["blur_radius"])
    if r > 0:
        dmax = np.float32(0.5 * float(opts["ssao_radius"]))
        for src, dst, p in ((ao, tmp, 0), (tmp, ao, 1)):
            events["blur"].append(k["blur"](be.queue, (gx, gy), _TILE, src, bufs["depth"], np.int32(W), np.int32(H),
                                            np.int32(r), dmax, np.int32(p), dst))
    return ao


def render_frame(vertices, normals, triangles, tri_material, patch_ids, materials, width, height, view, proj, lights,
                 shadows, opts, uv, backend=None):
    """``bezcore._core.render_frame`` on OpenCL, same arguments and result (rendering.py's
    per-eye call): shadow maps, G-buffer, lighting (with the PCF shadow lookup), SSAO, blur and
    composite on the device, each pass timed from profiling events (``timings``: the CPU's pass
    names, then ``opencl_transfer``, the uploads and downloads)."""
    be = _backend(backend)
    _check_device(be)
    cl = be._cl
    W, H = int(width), int(height)
    _check_size(W, H)
    pcf = int(opts["pcf"])
    if pcf not in (1, 3, 5, 7):
        raise ValueError("pcf must be 1, 3, 5 or 7")
    verts = np.ascontiguousarray(vertices, np.float32)
    norms = np.ascontiguousarray(normals, np.float32)
    tris = np.ascontiguousarray(triangles, np.int32).reshape(-1, 3)
    tri_material = np.ascontiguousarray(tri_material, np.int32)
    pids = np.ascontiguousarray(patch_ids, np.int32)
    materials = np.ascontiguousarray(materials, np.float32)
    uv = np.zeros((len(verts), 2), np.float32) if uv is None else np.ascontiguousarray(uv, np.float32)
    _check_mesh(verts, tris, tri_material, materials)
    for L in lights:
        if not (-1 <= int(L["shadow"]) < len(shadows)):
            raise ValueError("light names a missing shadow map")
    for spec in shadows:
        if not (1 <= int(spec["size"]) <= MAX_SIDE):
            raise ValueError(f"shadow map size must be between 1 and {MAX_SIDE}")
    light_rows = np.array([[float(L["type"]), *L["vec"], *L["color"], float(L["shadow"])] for L in lights],
                          np.float64).reshape(-1, 8)
    first_shadowed = next((i for i, L in enumerate(lights) if int(L["shadow"]) >= 0), -1)
    spec_rows = np.array([[*np.asarray(sp["view_to_clip"], np.float64).reshape(16), float(sp["size"]),
                           float(bool(sp["perspective"])), float(sp["near"]), float(sp["tan_half"]),
                           float(sp["texel_world"]), float(sp["z_per_world"])] for sp in shadows],
                         np.float64).reshape(-1, 22)
    sizes = [int(sp["size"]) ** 2 for sp in shadows]
    map_offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    amb = [float(x) for x in opts["ambient"]]
    bg = [float(x) for x in opts["background"]]
    n = W * H
    events = {"shadow": [], "gbuffer.setup": [], "gbuffer.raster": [], "gbuffer.resolve": [], "lighting": [],
              "ssao": [], "blur": [], "composite": [], "transfer": []}
    ssao = bool(opts["ssao"])
    with be._state.lock:
        try:
            mf = cl.mem_flags
            mb = _mesh_buffers(be, verts, norms, tris, tri_material, pids, materials, uv, events)
            T = len(tris)
            maps = [_run_shadow_map(be, mb, T, spec, events) for spec in shadows]
            b_maps = cl.Buffer(be.context, mf.READ_WRITE, max(int(map_offsets[-1]) * 4, 4))
            for b_map, off, size in zip(maps, map_offsets, sizes):  # one buffer for the lighting kernel
                events["shadow"].append(cl.enqueue_copy(be.queue, b_maps, b_map, dst_offset=int(off) * 4,
                                                        byte_count=size * 4))
            bufs, nscreen = _run_gbuffer(be, mb, T, W, H, view, proj, bool(opts["two_sided"]), events)
            k = be._kernels({"SHADING": 1}, SHADING_FILE)
            steps = _srgb_steps(be)
            b_lights = _upload(be, light_rows, events)
            b_specs = _upload(be, spec_rows, events)
            b_offsets = _upload(be, map_offsets, events)
            bufs["lit"] = cl.Buffer(be.context, mf.READ_WRITE, n * 12)
            bufs["shadow"] = cl.Buffer(be.context, mf.READ_WRITE, n * 4)
            bufs["rgb"] = cl.Buffer(be.context, mf.READ_WRITE, n * 3)
            items = -(-n // _GROUP) * _GROUP
            events["lighting"].append(k["lighting"](
                be.queue, (items,), (_GROUP,), bufs["position"], bufs["normal"], bufs["albedo"], bufs["material"],
                mb["materials"], b_lights, np.int32(len(light_rows)), np.float64(amb[0]), np.float64(amb[1]),
                np.float64(amb[2]), b_specs, b_maps, b_offsets, np.int32(pcf), np.float64(opts["bias_constant"]),
                np.float64(opts["bias_slope"]), np.int32(first_shadowed), np.int32(n), bufs["lit"], bufs["shadow"]))
            if ssao:
                bufs["ao"] = _run_ssao(be, bufs, W, H, proj, opts, events)
            events["composite"].append(k["composite"](
                be.queue, (items,), (_GROUP,), bufs["lit"], bufs["material"], bufs["ao"] if ssao else bufs["lit"],
                np.int32(ssao), steps, np.float64(bg[0]), np.float64(bg[1]), np.float64(bg[2]), np.int32(n),
                bufs["rgb"]))
            names = _GBUFFER_OUT + (("lit", np.float32, (3,)), ("shadow", np.float32, ()), ("rgb", np.uint8, (3,)))
            if ssao:
                names += (("ao", np.float32, ()),)
            out = _download(be, bufs, names, W, H, events)
            out["shadow_maps"] = []
            for spec, off, size in zip(shadows, map_offsets, sizes):
                S = int(spec["size"])
                m = np.empty((S, S), np.float32)
                events["transfer"].append(cl.enqueue_copy(be.queue, m, b_maps, src_offset=int(off) * 4,
                                                          is_blocking=False))
                out["shadow_maps"].append(m)
            be.queue.finish()
        except cl.Error as e:
            raise BackendError(f"the OpenCL render passes on {be.device.name} failed: {e}") from e
    ms = _profile_ms(events)
    if not ssao:
        out["ao"] = None
    # the CPU's pass names, in its order, then the transfers
    out["timings"] = [("shadow", ms["shadow"]),
                      ("gbuffer", ms["gbuffer.setup"] + ms["gbuffer.raster"] + ms["gbuffer.resolve"]),
                      ("lighting", ms["lighting"])]
    if ssao:
        out["timings"] += [("ssao", ms["ssao"]), ("blur", ms["blur"])]
    out["timings"] += [("composite", ms["composite"]), ("opencl_transfer", ms["transfer"])]
    out["raster_triangles"] = nscreen
    out["covered_pixels"] = int(np.count_nonzero(out["patch_id"] != -1))
    return out


__all__ = ["gbuffer", "render_frame"]
