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
#: The passes of the CPU frame that have no OpenCL kernels yet.
MISSING_PASSES = ("shadow", "lighting", "ssao", "blur", "composite")
_GROUP = 64
_TILE = (16, 4)


def missing_pipeline_error() -> BezcoreError:
    """What ``render(backend="opencl")`` raises until every pass runs on the device."""
    return BezcoreError(
        "render(backend='opencl') is not available yet: the OpenCL pipeline has the G-buffer pass only "
        "(bezcore.backends.opencl_render.gbuffer); the " + ", ".join(MISSING_PASSES) + " passes are missing. "
        "Use backend='cpu'.")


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


def gbuffer(mesh, camera, width, height, *, materials=None, tri_material=None, two_sided=True, backend=None):
    """The G-buffer of ``mesh`` (a :class:`bezcore.Mesh`) seen by ``camera`` at ``width`` x
    ``height``, computed on OpenCL; the same buffers as the CPU frame's (``render(mesh,
    camera=camera, ...)``: the projection's near plane from the mesh's bounding sphere, as there).

    ``materials`` (M, 5) and ``tri_material`` (T,): default the renderer's (one material for a
    Mesh). ``two_sided=False`` culls back faces. Returns a dict: ``depth`` (H, W), ``position``,
    ``normal``, ``albedo`` (H, W, 3), ``patch_id`` (H, W), ``uv`` (H, W, 2), ``material``,
    ``covered_pixels``, ``raster_triangles``, and ``stats``: ``ms`` with the pass time
    ``gbuffer`` and its parts ``gbuffer.setup``, ``gbuffer.raster``, ``gbuffer.resolve`` and
    ``gbuffer.transfer``, all from OpenCL profiling events.
    """
    from .. import rendering
    from ..camera import bounding_sphere

    be = _backend(backend)
    _check_device(be)
    cl = be._cl
    W, H = int(width), int(height)
    if not (1 <= W <= rendering.MAX_SIDE and 1 <= H <= rendering.MAX_SIDE):
        raise ValueError(f"width and height must be between 1 and {rendering.MAX_SIDE}")
    verts = np.ascontiguousarray(mesh.vertices, np.float32)
    norms = np.ascontiguousarray(mesh.normals, np.float32)
    tris = np.ascontiguousarray(mesh.triangles, np.int32)
    pids = np.ascontiguousarray(mesh.patch_ids, np.int32)
    uv = getattr(mesh, "uv", None)
    uv = np.zeros((len(verts), 2), np.float32) if uv is None else np.ascontiguousarray(uv, np.float32)
    if len(tris) and (tris.min() < 0 or tris.max() >= len(verts)):
        raise ValueError("a triangle indexes a missing vertex")
    if materials is None or tri_material is None:
        materials, tri_material = rendering._materials(None, mesh, rendering.QUALITY)
    materials = np.ascontiguousarray(materials, np.float32)
    tri_material = np.ascontiguousarray(tri_material, np.int32)
    if len(tri_material) != len(tris) or (len(tris) and not (0 <= tri_material.min() and
                                                             tri_material.max() < len(materials))):
        raise ValueError("tri_material must name a material for every triangle")
    if len(verts):
        lo, hi = verts.min(0).astype(np.float64), verts.max(0).astype(np.float64)
    else:
        lo, hi = -np.ones(3), np.ones(3)
    center, radius = bounding_sphere(lo, hi)
    view = np.ascontiguousarray(camera.view_matrix(), np.float64)
    proj = camera.projection(W / H, camera.near_for(center, radius))
    mvp = np.ascontiguousarray(_matmul_like_cpu(proj, view))

    n = W * H
    out = {"depth": np.empty((H, W), np.float32), "position": np.empty((H, W, 3), np.float32),
           "normal": np.empty((H, W, 3), np.float32), "albedo": np.empty((H, W, 3), np.float32),
           "patch_id": np.empty((H, W), np.int32), "uv": np.empty((H, W, 2), np.float32),
           "material": np.empty((H, W), np.int32)}
    events = {"setup": [], "raster": [], "resolve": [], "transfer": []}
    with be._state.lock:
        k = be._kernels({"GBUFFER": 1}, GBUFFER_FILE)
        try:
            ctx, queue = be.context, be.queue
            mf = cl.mem_flags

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
            cull = 0 if two_sided else 1
            if T:
                events["setup"].append(k["setup_count"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T),
                                                        b_mvp, np.int32(W), np.int32(H), np.int32(cull), b_counts))
                events["transfer"].append(cl.enqueue_copy(queue, counts, b_counts, is_blocking=True))
            offsets = np.zeros(max(T, 1), np.int32)
            if T > 1:
                np.cumsum(counts[:T - 1], out=offsets[1:T])
            nscreen = int(counts[:T].sum()) if T else 0
            b_off = upload(offsets)
            b_screen = cl.Buffer(ctx, mf.READ_WRITE, max(nscreen, 1) * int(size[0]))
            keys = np.zeros(n, np.uint64)
            b_keys = cl.Buffer(ctx, mf.READ_WRITE, keys.nbytes)
            events["transfer"].append(cl.enqueue_fill_buffer(queue, b_keys, np.uint64(0), 0, keys.nbytes))
            if nscreen:
                events["setup"].append(k["setup_write"](queue, (tgroups,), (_GROUP,), b_verts, b_tris, np.int32(T),
                                                        b_mvp, np.int32(W), np.int32(H), np.int32(cull), b_off,
                                                        b_screen))
                sgroups = -(-nscreen // _GROUP) * _GROUP
                events["raster"].append(k["raster"](queue, (sgroups,), (_GROUP,), b_screen, np.int32(nscreen),
                                                    np.int32(W), b_keys))
            bufs = {name: cl.Buffer(ctx, mf.WRITE_ONLY, a.nbytes) for name, a in out.items()}
            gx, gy = -(-W // _TILE[0]) * _TILE[0], -(-H // _TILE[1]) * _TILE[1]
            events["resolve"].append(k["resolve"](
                queue, (gx, gy), _TILE, b_keys, b_screen, b_verts, b_norms, b_tris, b_uv, b_mat, b_pid, b_mats, b_view,
                np.int32(W), np.int32(H), bufs["depth"], bufs["position"], bufs["normal"], bufs["albedo"],
                bufs["patch_id"], bufs["uv"], bufs["material"]))
            for name, a in out.items():
                events["transfer"].append(cl.enqueue_copy(queue, a, bufs[name], is_blocking=False))
            queue.finish()
        except cl.Error as e:
            raise BackendError(f"the OpenCL G-buffer pass on {be.device.name} failed: {e}") from e
    ms = {f"gbuffer.{name}": sum(e.profile.end - e.profile.start for e in ev) * 1e-6 for name, ev in events.items()}
    ms = {"gbuffer": sum(ms.values()), **ms}
    out["covered_pixels"] = int(np.count_nonzero(out["patch_id"] != -1))
    out["raster_triangles"] = nscreen
    out["stats"] = {"ms": ms, "device": be.device.name}
    return out


__all__ = ["gbuffer", "MISSING_PASSES", "missing_pipeline_error"]
