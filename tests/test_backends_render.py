"""The OpenCL G-buffer pass (bezcore.backends.opencl_render) against the CPU frame's G-buffer.

The issue's bounds: identical coverage masks, depth within 1e-6. Both passes take their math
from kernels/raster.h and kernels/raster_setup.h, so on a device with fp64 (PoCL) every buffer is
expected to be the CPU's bit for bit, which is tested too. Skipped, never failed, where no
OpenCL device is present.
"""
from pathlib import Path

import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl
from bezcore.backends import opencl_render as ocr
from bezcore.camera import Camera, bounding_sphere
from bezcore.mesh import Mesh

DATA = Path(__file__).resolve().parents[2] / "shared" / "data"
HAVE_OPENCL = bool(ocl.opencl_devices())
pytestmark = pytest.mark.skipif(not HAVE_OPENCL, reason=f"no OpenCL device ({ocl.INSTALL_HINT})")
BUFFERS = ("depth", "position", "normal", "albedo", "patch_id", "uv")


@pytest.fixture(scope="module")
def backend():
    return ocl.OpenCL()


_meshes = {}


def scene_mesh(name):
    if name not in _meshes:
        path = DATA / f"{name}.bv"
        if not path.is_file():
            pytest.skip(f"no {path}")
        _meshes[name] = bezcore.tessellate(bezcore.load(path), level=8)
    return _meshes[name]


def compare(mesh, camera, width, height, backend, two_sided=True, exact=True):
    cpu = bezcore.render(mesh, width, height, camera=camera, ssao=False, shadows=False, two_sided=two_sided)
    got = ocr.gbuffer(mesh, camera, width, height, two_sided=two_sided, backend=backend)
    mask = cpu.patch_id != -1
    np.testing.assert_array_equal(got["patch_id"] != -1, mask, err_msg="coverage")
    np.testing.assert_array_equal(got["patch_id"], cpu.patch_id, err_msg="patch id")
    assert got["covered_pixels"] == cpu.stats["covered_pixels"]
    assert got["raster_triangles"] == cpu.stats["raster_triangles"]
    assert np.all(np.isinf(got["depth"][~mask])) and np.all(np.isnan(got["uv"][~mask]))
    assert float(np.abs(got["depth"][mask].astype(np.float64) - cpu.depth[mask]).max(initial=0)) <= 1e-6
    for name in ("position", "normal", "albedo", "uv"):
        err = float(np.abs(got[name][mask].astype(np.float64) - getattr(cpu, name)[mask]).max(initial=0))
        assert err <= 1e-6, f"{name}: {err:.3g}"
    if exact and backend.fp64:
        for name in BUFFERS:
            np.testing.assert_array_equal(got[name], getattr(cpu, name), err_msg=name)
    return cpu, got


@pytest.mark.parametrize("name", ["teapot", "tor", "tp_poly"])
def test_gbuffer_matches_cpu(backend, name):
    mesh = scene_mesh(name)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    for (w, h), az in (((160, 120), -60.0), ((97, 131), 150.0)):  # odd sizes: partial tiles, both sides
        cam = Camera.frame((lo, hi), azimuth=az, aspect=w / h)
        cpu, got = compare(mesh, cam, w, h, backend)
        assert got["covered_pixels"] > 0.1 * w * h
        ms = got["stats"]["ms"]
        assert ms["gbuffer"] > 0 and set(ms) >= {"gbuffer.setup", "gbuffer.raster", "gbuffer.resolve"}


def test_back_face_culling_matches_cpu(backend):
    mesh = scene_mesh("teapot")
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    cam = Camera.frame((lo, hi), azimuth=30.0, elevation=-20.0, aspect=4 / 3)
    compare(mesh, cam, 120, 90, backend, two_sided=False)


def test_near_plane_and_guard_band_clipping_match_cpu(backend):
    """The eye inside the torus's bounding sphere, close to its tube: triangles behind the eye
    and far outside the view are clipped into fans (clip-space Sutherland-Hodgman)."""
    mesh = scene_mesh("tor")
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    center, radius = bounding_sphere(lo, hi)
    eye = center + np.array([0.05, -0.2, 0.08]) * radius
    cam = Camera(eye, center + np.array([1.0, 0.3, 0.0]) * radius, fov=70.0)
    view = cam.view_matrix()
    zv = mesh.vertices @ view[:3, :3].T + view[:3, 3]
    assert np.any(zv[:, 2] > 0) and np.any(zv[:, 2] < 0)  # vertices on both sides of the eye
    cpu, got = compare(mesh, cam, 128, 96, backend)
    assert got["raster_triangles"] > 0


def test_depth_ties_go_to_the_earlier_triangle(backend):
    """The same two triangles twice (patch ids 0, 1, then 2, 3): equal depths everywhere, so the
    first copy wins on the CPU (strict depth test in submission order) and on OpenCL (atomic max
    of depth and reversed index)."""
    v = np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (4, 1))
    t = np.array([[0, 1, 2], [0, 2, 3], [0, 1, 2], [0, 2, 3]], np.int32)
    mesh = Mesh(v, n, t, np.array([0, 1, 2, 3], np.int32))
    cam = Camera((0.3, -0.4, 3.0), (0, 0, 0), up=(0, 1, 0))
    cpu, got = compare(mesh, cam, 64, 48, backend)
    ids = set(np.unique(got["patch_id"]).tolist())
    assert ids == {-1, 0, 1}


def test_render_on_opencl_names_the_missing_passes():
    mesh = scene_mesh("teapot")
    with pytest.raises(bezcore.BezcoreError, match="shadow, lighting, ssao, blur, composite"):
        bezcore.render(mesh, 32, 24, backend="opencl")
    with pytest.raises(bezcore.BezcoreError, match="G-buffer"):
        bezcore.render(mesh, 32, 24, backend=ocl.default_opencl())
