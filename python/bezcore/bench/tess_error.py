"""How far a tessellation is from its surface on screen, measured (not bounded): dense samples
of each patch (jittered over the domain, and a few points of every triangle) against the mesh
triangle that holds the same parameters, on screen.

The triangle is found by locating (u, v) among the patch's triangles in the parameter plane
(Mesh.uv), with barycentric weights l. Two points of the projected triangle stand in for the
nearest one: the projection of the 3-D point sum l_k V_k, and the 2-D point sum l_k pi(V_k). The
smaller of their distances to the projected sample is at least the distance from the projected
surface point to the projected mesh, so a mesh that passes this test is within the tolerance of
its surface on screen (at every sample)."""
from __future__ import annotations

import numpy as np

from ..camera import mul
from ..evaluation import evaluate, evaluate_triangles


def project(points, camera, width, height):
    """World points (K, 3) to pixel coordinates (K, 2) (x right, y down) and view depth (K,),
    through the camera's own view and projection matrices."""
    v = camera.view_matrix()
    p = mul(v[:3, :3], np.asarray(points, np.float64).T).T + v[:3, 3]
    depth = -p[:, 2]
    proj = camera.projection(width / height, 1.0)  # x and y do not depend on the near plane
    x = width / 2 * (1 + proj[0, 0] * p[:, 0] / depth)
    y = height / 2 * (1 - proj[1, 1] * p[:, 1] / depth)
    return np.stack([x, y], 1), depth


def barycentric(uv_tri, samples):
    """Barycentric weights (l0, l1, l2), each (K, T), of samples (K, 2) in the parameter
    triangles (T, 3, 2); NaN for slivers (no parameter area), which hold no sample."""
    a, b, c = uv_tri[:, 0], uv_tri[:, 1], uv_tri[:, 2]
    det = (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0])
    det = np.where(np.abs(det) > 1e-12, det, np.nan)
    dx = samples[:, None, 0] - a[None, :, 0]
    dy = samples[:, None, 1] - a[None, :, 1]
    l1 = (dx * (c[None, :, 1] - a[None, :, 1]) - dy * (c[None, :, 0] - a[None, :, 0])) / det
    l2 = ((b[None, :, 0] - a[None, :, 0]) * dy - (b[None, :, 1] - a[None, :, 1]) * dx) / det
    return 1 - l1 - l2, l1, l2


def _locate(uv_tri, samples):
    """For each sample (K, 2), the index of a parameter triangle (T, 3, 2) containing it and its
    barycentric weights (K, 3); -1 where none does (outside the patch's covered domain)."""
    K = len(samples)
    found = np.full(K, -1)
    weights = np.zeros((K, 3))
    step = max(1, min(256, 2**21 // max(len(uv_tri), 1)))  # samples x triangles per block: ~2M (16 MB an array)
    for k0 in range(0, K, step):
        s = samples[k0:k0 + step]
        l0, l1, l2 = barycentric(uv_tri, s)
        inside = (l0 >= -1e-9) & (l1 >= -1e-9) & (l2 >= -1e-9)
        any_in = inside.any(1)
        t = np.argmax(inside, 1)
        rows = np.arange(len(s))
        found[k0:k0 + step] = np.where(any_in, t, -1)
        weights[k0:k0 + step] = np.stack([l0[rows, t], l1[rows, t], l2[rows, t]], 1)
    return found, weights


def sample_parameters(samples, seed=20261213):
    """Jittered samples: one random point in each of samples x samples cells of the unit square,
    and `4 samples` random points on its sides (tensor), and the same restricted to s + t <= 1
    with points on the diagonal side (triangles). Random positions never line up with a mesh's
    vertices, where the error is zero (a regular sample grid would at some levels)."""
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(samples), np.arange(samples), indexing="ij")
    cells = (np.stack([i.ravel(), j.ravel()], 1) + rng.random((samples * samples, 2))) / samples
    t = rng.random((4, 4 * samples))
    sides = np.concatenate([np.stack([t[0], np.zeros_like(t[0])], 1), np.stack([np.ones_like(t[1]), t[1]], 1),
                            np.stack([t[2], np.ones_like(t[2])], 1), np.stack([np.zeros_like(t[3]), t[3]], 1)])
    tensor_uv = np.concatenate([cells, sides, [[0, 0], [1, 0], [0, 1], [1, 1]]])
    inner = cells[cells.sum(1) <= 1]
    tri_sides = np.concatenate([sides[sides[:, 1] == 0], sides[sides[:, 0] == 0],
                                np.stack([t[1], 1 - t[1]], 1), [[0, 0], [1, 0], [0, 1]]])
    return tensor_uv, np.concatenate([inner, tri_sides])


#: Barycentric points of every mesh triangle that screen_error samples besides the jittered
#: ones: the edge midpoints and the centroid, where a linear interpolant's error peaks on a
#: quadratic surface (the midpoint of the edge along which it curves most, or the centroid),
#: so that the samples keep up with the mesh however fine it is.
TRIANGLE_POINTS = np.array([[0.5, 0.5, 0.0], [0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [1 / 3, 1 / 3, 1 / 3]])


def _patch_samples(scene, mesh, samples, patches, triangle_points):
    """Per patch of the mesh: (ordinal, S, L, V, w): the surface at the samples (K, 3) float64,
    the mesh point at the same parameters (K, 3), the vertices of its triangle (K, 3, 3) and
    their weights (K, 3). See screen_error for the samples."""
    tensor_uv, tri_uv = sample_parameters(samples)
    for b in scene.buckets:
        for local, ordinal in enumerate(np.asarray(b.patch_index)):
            if patches is not None and int(ordinal) not in patches:
                continue
            sel = np.nonzero(mesh.patch_ids == ordinal)[0]
            if len(sel) == 0:
                continue
            tri = mesh.triangles[sel]
            uvt = mesh.uv[tri].astype(np.float64)
            t, w = _locate(uvt, tri_uv if b.triangular else tensor_uv)
            ok = t >= 0
            t, w = t[ok], w[ok]
            ps = (tri_uv if b.triangular else tensor_uv)[ok]
            if triangle_points:  # each triangle's own points: their triangle and weights are known
                k = len(TRIANGLE_POINTS)
                t = np.concatenate([t, np.repeat(np.arange(len(tri)), k)])
                wt = np.tile(TRIANGLE_POINTS, (len(tri), 1))
                w = np.concatenate([w, wt])
                ps = np.concatenate([ps, np.einsum("kj,kjc->kc", wt, np.repeat(uvt, k, axis=0))])
            ctrl = b.control_points(np.float64)[local]
            if b.triangular:
                S = evaluate_triangles(ctrl, bary=ps, dtype=np.float64).points
            else:
                S = evaluate(ctrl, uv=ps, dtype=np.float64).points
            V = mesh.vertices[tri[t]].astype(np.float64)
            yield int(ordinal), S, np.einsum("kj,kjc->kc", w, V), V, w


def _on_screen(px, depth, width, height, near):
    return (px[:, 0] >= 0) & (px[:, 0] <= width) & (px[:, 1] >= 0) & (px[:, 1] <= height) & (depth >= near)


def screen_error(scene, mesh, camera, width, height, samples=33, patches=None, triangle_points=True, near=None):
    """Largest screen distance (pixels) between surface samples and the mesh at the same
    parameters, per patch ordinal: a dict {ordinal: max px}. The samples: `samples` x `samples`
    jittered ones over the domain (sample_parameters) and, with `triangle_points`, the
    TRIANGLE_POINTS of every triangle of the patch (jittered samples alone fall short of the
    error once the mesh has more cells than samples: a bicubic-by-quintic at level 128 measured
    0.80 of the tolerance with 49 per side and 1.88 with 385). A sample counts where its surface
    point or its mesh point is on screen: inside the image and no nearer than the near plane
    (`near`; default tessellate's, from the scene's sampled bounds), all of them in front of the
    eye. What lies off the view on both sides does not show, so a mesh may be coarse there
    (tessellate's off_view="coarse"). `patches` limits the ordinals measured. Culled patches are
    skipped."""
    if near is None:
        from ..adaptive import view_bounds
        from ..camera import bounding_sphere

        near = camera.near_for(*bounding_sphere(*view_bounds(scene)))
    out = {}
    for ordinal, S, L, V, w in _patch_samples(scene, mesh, samples, patches, triangle_points):
        err, on, _, _ = _on_screen_error(S, L, V, w, camera, width, height, near)
        out[ordinal] = float(err[on].max()) if on.any() else 0.0
    return out


def _on_screen_error(S, L, V, w, camera, width, height, near):
    """Per sample: the screen distance (pixels; NaN or inf where a point is not in front of
    the eye), whether screen_error counts it, whether all its points are in front of the eye,
    and the surface point's depth."""
    with np.errstate(divide="ignore", invalid="ignore"):  # points at the eye's depth: not counted
        ps_px, d1 = project(S, camera, width, height)
        pl_px, d2 = project(L, camera, width, height)
        vk_px, d3 = project(V.reshape(-1, 3), camera, width, height)
        l2d = np.einsum("kj,kjc->kc", w, vk_px.reshape(-1, 3, 2))
        front = (d1 > 0) & (d2 > 0) & np.all(d3.reshape(-1, 3) > 0, axis=1)
        on = front & (_on_screen(ps_px, d1, width, height, near) | _on_screen(pl_px, d2, width, height, near) |
                      _on_screen(l2d, d3.reshape(-1, 3).max(axis=1), width, height, near))
        err = np.minimum(np.linalg.norm(ps_px - pl_px, axis=1), np.linalg.norm(ps_px - l2d, axis=1))
    return err, on, front, d1


def off_view_error(scene, mesh, camera, width, height, tolerance_px, off_tolerance, samples=33, patches=None,
                   near=None):
    """What tessellate(off_view=U) holds the parts off the view to, measured: per patch ordinal,
    the largest over the samples screen_error leaves out (off the view) of the least of three
    ratios, any of them at most 1 meeting it: the world distance over U; the world distance over
    the world tolerance of the view at the surface point, tolerance_px z / (f_px sqrt(1 + a^2 +
    b^2)) (z its depth, (a, b) its direction (x/z, y/z) held to the frustum's tangents, f_px
    the focal length in pixels), which bounds tessellate's world tolerance of any hull holding
    it; and the screen distance over tolerance_px (its screen bound, which counts no error along
    the line of sight). Behind the eye only the first counts. 0 for a patch with no sample off
    the view."""
    if near is None:
        from ..adaptive import view_bounds
        from ..camera import bounding_sphere

        near = camera.near_for(*bounding_sphere(*view_bounds(scene)))
    proj = camera.projection(width / height, 1.0)
    f_px, tan_x, tan_y = proj[1, 1] * height / 2, 1 / proj[0, 0], 1 / proj[1, 1]
    view = camera.view_matrix()
    out = {}
    for ordinal, S, L, V, w in _patch_samples(scene, mesh, samples, patches, True):
        err_px, on, front, depth = _on_screen_error(S, L, V, w, camera, width, height, near)
        world = np.linalg.norm(S - L, axis=1)
        p = mul(view[:3, :3], S.T).T + view[:3, 3]
        with np.errstate(divide="ignore", invalid="ignore"):
            a = np.minimum(np.abs(p[:, 0] / depth), tan_x)
            b = np.minimum(np.abs(p[:, 1] / depth), tan_y)
            view_world = tolerance_px * depth / (f_px * np.sqrt(1 + a * a + b * b))
            ratio = world / off_tolerance
            ratio = np.where(front, np.minimum(ratio, np.minimum(world / view_world, err_px / tolerance_px)), ratio)
        off = ratio[~on]
        out[ordinal] = float(off.max()) if len(off) else 0.0
    return out


def world_error(scene, mesh, samples=33, patches=None, triangle_points=True):
    """Largest distance (scene units) between surface samples and the mesh at the same
    parameters, per patch ordinal, with screen_error's samples: what tessellate(tolerance=)
    bounds."""
    return {ordinal: float(np.linalg.norm(S - L, axis=1).max()) if len(S) else 0.0
            for ordinal, S, L, _, _ in _patch_samples(scene, mesh, samples, patches, triangle_points)}


__all__ = ["screen_error", "world_error", "off_view_error", "project", "sample_parameters", "barycentric",
           "TRIANGLE_POINTS"]
