"""The OpenCL render passes (bezcore.backends.opencl_render) against the CPU's.

The issue's bounds: identical coverage masks, depth within 1e-6, colour within 2/255 on 99.9% of
the pixels, PSNR >= 45 dB. The G-buffer passes take their math from kernels/raster.h and
kernels/raster_setup.h (shared with the C++ core), so on a device with fp64 (PoCL) its buffers
are expected to be the CPU's bit for bit, which is tested too (the shading passes' pow, cos
and sin happen to round as glibc's on PoCL). Skipped, never failed, where no OpenCL device is
present.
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


def test_triangles_wound_against_their_normals_match_cpu(backend):
    """Half the teapot's triangles wound the other way: lit two-sided, both backends take the
    normals' side as the front (bezcore.winding), so the buffers agree as for the mesh as made;
    one-sided, the winding culls on both alike."""
    mesh = scene_mesh("teapot")
    tris = mesh.triangles.copy()
    tris[::2] = tris[::2, ::-1]
    rewound = Mesh(mesh.vertices, mesh.normals, tris, mesh.patch_ids, uv=mesh.uv)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    cam = Camera.frame((lo, hi), azimuth=30.0, elevation=-20.0, aspect=4 / 3)
    cpu, got = compare(rewound, cam, 120, 90, backend)
    made, _ = compare(mesh, cam, 120, 90, backend)
    np.testing.assert_allclose(cpu.normal, made.normal, rtol=0, atol=1e-6)
    compare(rewound, cam, 120, 90, backend, two_sided=False)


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


def psnr(a, b):
    mse = float(np.mean((a.astype(np.float64) - b.astype(np.float64)) ** 2))
    return float("inf") if mse == 0 else 10 * np.log10(255.0 ** 2 / mse)


def compare_frames(cpu, got):
    """The issue's bounds for a whole frame."""
    mask = cpu.patch_id != -1
    np.testing.assert_array_equal(got.patch_id != -1, mask, err_msg="coverage")
    assert float(np.abs(got.depth[mask].astype(np.float64) - cpu.depth[mask]).max(initial=0)) <= 1e-6
    bad = np.abs(cpu.rgb.astype(np.int32) - got.rgb.astype(np.int32)).max(axis=-1) > 2
    assert bad.mean() <= 0.001, f"{bad.mean():.4%} of the pixels differ by more than 2/255"
    assert psnr(cpu.rgb, got.rgb) >= 45.0
    assert got.stats["covered_pixels"] == cpu.stats["covered_pixels"]
    for name in ("gbuffer", "lighting", "composite"):
        assert got.stats["ms"][name] > 0


@pytest.mark.parametrize("name", ["teapot", "tor", "tp_poly"])
def test_render_matches_cpu(backend, name):
    """render(backend="opencl") without SSAO: shadow maps, G-buffer, lighting and composite on
    the device (SSAO: test_default_render_with_ssao_matches_cpu). The default lights (a shadowed key light), without shadows, and a shadowed point
    light + an unshadowed directional light over a ground plane with a specular material."""
    scene = bezcore.load(DATA / f"{name}.bv")
    for kw in (dict(ssao=False, level=8), dict(ssao=False, shadows=False, level=8)):
        cpu = bezcore.render(scene, 160, 120, **kw)
        got = bezcore.render(scene, 160, 120, backend=backend, **kw)
        compare_frames(cpu, got)
    lo, hi = scene.bounds()
    c, r = bounding_sphere(np.asarray(lo, float), np.asarray(hi, float))
    lights = [bezcore.PointLight(c + np.array([2.0, -1.5, 2.5]) * r, color=(1.0, 0.9, 0.8)),
              bezcore.DirectionalLight((0.3, 0.5, -1.0), intensity=0.4, shadows=False)]
    kw = dict(ssao=False, lights=lights, albedo=(0.2, 0.5, 0.8), specular=0.6, shininess=12.0, ground=True,
              background=(20, 30, 40), level=8, shadow_size=300, pcf=5)
    cpu = bezcore.render(scene, 131, 97, **kw)
    got = bezcore.render(scene, 131, 97, backend="opencl", **kw)
    compare_frames(cpu, got)
    assert got.stats["ms"]["shadow"] > 0
    assert float(np.abs(got.shadow - cpu.shadow).max()) <= 1e-6 and cpu.shadow.min() < 1  # some shadow
    if backend.fp64:  # the shared math: the same bits
        np.testing.assert_array_equal(got.shadow_map, cpu.shadow_map)
        np.testing.assert_array_equal(got.shadow, cpu.shadow)


def test_light_straight_down_shadow_matches_cpu(backend):
    """The teapot over a ground plane under a directional light straight down: the shadow it
    casts on the ground (visibility buffer) agrees with the CPU's."""
    scene = bezcore.load(DATA / "teapot.bv")
    kw = dict(ssao=False, level=6, ground=True, lights=[bezcore.DirectionalLight((0, 0, -1))], shadow_size=512)
    cpu = bezcore.render(scene, 120, 90, **kw)
    got = bezcore.render(scene, 120, 90, backend=backend, **kw)
    compare_frames(cpu, got)
    assert float(np.abs(got.shadow - cpu.shadow).max()) <= 1e-6


def test_render_views_and_anaglyph_on_opencl(backend):
    """Views computed from the G-buffer (normal, uv, a curvature view) and the anaglyph's two eyes."""
    scene = bezcore.load(DATA / "teapot.bv")
    for kw in (dict(view="normal"), dict(view="uv"), dict(view="mean"), dict(anaglyph=True)):
        kw.update(ssao=False, shadows=False, level=6)
        cpu = bezcore.render(scene, 96, 72, **kw)
        got = bezcore.render(scene, 96, 72, backend=backend, **kw)
        np.testing.assert_array_equal(got.patch_id, cpu.patch_id)
        assert psnr(cpu.rgb, got.rgb) >= 45.0, kw


def test_default_render_with_ssao_matches_cpu(backend):
    """The whole default frame (shadowed key light, SSAO at half resolution, blur) and SSAO at
    full resolution with another blur radius, over a ground plane."""
    scene = bezcore.load(DATA / "teapot.bv")
    for kw in (dict(level=8), dict(level=8, ground=True, ssao_half=False, blur_radius=2, ssao_samples=8)):
        cpu = bezcore.render(scene, 160, 120, **kw)
        got = bezcore.render(scene, 160, 120, backend=backend, **kw)
        compare_frames(cpu, got)
        mask = cpu.patch_id != -1
        assert float(np.abs(got.ao - cpu.ao)[mask].max()) <= 1 / 16  # one sample of 16 at most
        assert cpu.ao[mask].min() < 0.95  # some occlusion to compare
        assert got.stats["ms"]["ssao"] > 0 and "blur" in got.stats["ms"]
        if backend.fp64:
            np.testing.assert_array_equal(got.ao, cpu.ao)
            np.testing.assert_array_equal(got.rgb, cpu.rgb)


def test_supersampled_render_matches_cpu(backend):
    """supersample=2 over a transparent background: the passes at twice the size each way (the
    AO blur twice as wide), the image and its alpha resolved from them; the same resolve on both
    backends."""
    scene = bezcore.load(DATA / "teapot.bv")
    kw = dict(level=8, ground=True, supersample=2, shadow_size=512, transparent=True)
    cpu = bezcore.render(scene, 80, 60, **kw)
    got = bezcore.render(scene, 80, 60, backend=backend, **kw)
    assert got.rgb.shape == (60, 80, 3) and got.depth.shape == (120, 160)
    compare_frames(cpu, got)
    np.testing.assert_array_equal(got.alpha, cpu.alpha)  # (from the coverage, the same on both)
    if backend.fp64:
        np.testing.assert_array_equal(got.ao, cpu.ao)
        np.testing.assert_array_equal(got.rgb, cpu.rgb)


def test_render_programs_are_built_once(backend):
    mesh = scene_mesh("tp_poly")
    bezcore.render(mesh, 40, 30, backend=backend)
    programs = dict(backend._state.programs)
    bezcore.render(mesh, 50, 20, backend=backend, ground=True)
    assert backend._state.programs.keys() == programs.keys()
    assert all(backend._state.programs[k] is programs[k] for k in programs)
    assert {k[1] for k in programs} >= {"gbuffer.cl", "shading.cl", "ssao.cl"}


def test_device_without_int64_atomics_is_refused(monkeypatch):
    class Device:
        name = "a device without them"
        extensions = "cl_khr_fp64"

    class Fake:
        device = Device()

    with pytest.raises(bezcore.BackendError, match="cl_khr_int64_extended_atomics"):
        ocr._check_device(Fake())


def test_render_names_backends_as_evaluate_does(monkeypatch):
    """backend="auto" reads BEZCORE_BACKEND, and names are any case, as evaluate has them (render
    ran the CPU for "auto" whatever the variable said, and called "OpenCL" not available)."""
    scene = bezcore.load(bezcore.examples.path("teapot"))
    monkeypatch.setenv("BEZCORE_BACKEND", "opencl")
    auto = bezcore.render(scene, 32, 24, level=2, backend="auto")
    assert "opencl_transfer" in auto.stats["ms"] and "opencl_transfer" in \
        bezcore.render(scene, 32, 24, level=2, backend="OpenCL").stats["ms"]
    assert np.array_equal(auto.rgb, bezcore.render(scene, 32, 24, level=2).rgb)
    monkeypatch.delenv("BEZCORE_BACKEND")
    assert "opencl_transfer" not in bezcore.render(scene, 32, 24, level=2, backend="auto").stats["ms"]
    with pytest.raises(bezcore.BackendError, match="unknown backend 'gpu'"):
        bezcore.render(scene, 32, 24, level=2, backend="gpu")
    monkeypatch.setenv("BEZCORE_BACKEND", "bogus")  # (the message named 'auto', not the variable)
    with pytest.raises(bezcore.BackendError, match="BEZCORE_BACKEND='bogus' names no backend"):
        bezcore.render(scene, 32, 24, level=2, backend="auto")
