"""Rendering at any scale the float32 pipeline can hold: a scene scaled by a power of two gives
the same image bit for bit from 2^-128 to 2^111 (near both limits: the teapot is then just over
2^-120 across, and Camera.frame's eye just under 2^120 from the origin), and a scene or camera past
rendering.MAX_COORDINATE or under MIN_EXTENT is refused with a RenderError that says which and
what to do. Before, 1e36 gave a silently different image and 1e-42 crashed in the shadow
lookup; 1e38 was reported as "a non-finite control point"."""
import warnings

import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl
from bezcore.rendering import MAX_COORDINATE, MIN_EXTENT

W, H = 96, 72


@pytest.fixture
def teapot(data_dir):
    return bezcore.load(data_dir / "teapot.bv")


def scaled(scene, factor):
    return bezcore.Scene.from_patches(scene.buckets[0].control_points(np.float64) * factor)


@pytest.mark.parametrize("k", [-128, -100, -40, 40, 100, 111])
def test_power_of_two_scales_give_the_same_image(teapot, k):
    ref = bezcore.render(teapot, W, H)
    f = bezcore.render(scaled(teapot, 2.0**k), W, H)
    np.testing.assert_array_equal(f.rgb, ref.rgb)
    np.testing.assert_array_equal(f.patch_id, ref.patch_id)
    assert (ref.patch_id >= 0).sum() > 600  # the teapot covers a tenth of the frame and more


@pytest.mark.parametrize("k", [-100, 20, 40, 100])
@pytest.mark.parametrize("view", ["gaussian", "mean"])
def test_power_of_two_scales_give_the_same_curvature_image(teapot, k, view):
    """The automatic range's floor scales with the scene (curvature_view.MIN_SCENE_SPAN): with a
    fixed floor of 1e-12 the Gaussian view went one colour from 2^20, the mean view from 2^40."""
    kw = dict(view=view, ssao=False, shadows=False)
    ref = bezcore.render(teapot, W, H, **kw)
    f = bezcore.render(scaled(teapot, 2.0**k), W, H, **kw)
    np.testing.assert_array_equal(f.rgb, ref.rgb)
    on = ref.patch_id >= 0
    assert len(np.unique(ref.rgb[on], axis=0)) > 50  # a spread of colours, not one
    power = 2 if view == "gaussian" else 1
    assert f.stats["curvature"]["range"] == tuple(v * 2.0 ** (-k * power) for v in ref.stats["curvature"]["range"])


@pytest.mark.skipif(not ocl.opencl_devices(), reason=f"no OpenCL device ({ocl.INSTALL_HINT})")
@pytest.mark.parametrize("k", [-128, 111])
def test_opencl_renders_the_extreme_scales_as_the_cpu(teapot, k):
    s = scaled(teapot, 2.0**k)
    cpu = bezcore.render(s, W, H)
    gpu = bezcore.render(s, W, H, backend="opencl")
    np.testing.assert_array_equal(gpu.patch_id, cpu.patch_id)
    assert np.abs(gpu.rgb.astype(int) - cpu.rgb).max() <= 2


@pytest.mark.parametrize("factor, message", [
    (2.0**113, "scene reaches coordinates of 1.43e\\+36"),   # the teapot's 80 x 2^113
    (2.0**112, "camera is at coordinates"),                  # the scene fits, Camera.frame's eye does not
    (1e-42, "scene is .* across; .* scale the scene up"),     # crashed before
    (2.0**-129, "scene is 3.78e-37 across"),
    (1e-50, "scene is 2.61e-48 across"),  # all zeros in float32: told by the float64 control points
    (1e-300, "scene is 2.61e-298 across"),
])
def test_scales_past_the_limits_are_refused(teapot, factor, message):
    with pytest.raises(bezcore.RenderError, match=message):
        bezcore.render(scaled(teapot, factor), W, H)


def test_a_mesh_and_a_camera_are_checked_too(teapot):
    mesh = bezcore.tessellate(teapot, level=4)
    tiny = bezcore.Mesh(mesh.vertices * np.float32(1e-40), mesh.normals, mesh.triangles, mesh.patch_ids, uv=mesh.uv)
    with pytest.raises(bezcore.RenderError, match="across"):
        bezcore.render(tiny, W, H)
    far = bezcore.Camera((0.0, 0.0, 2 * MAX_COORDINATE), (0.0, 0.0, 0.0))
    with pytest.raises(bezcore.RenderError, match="camera is at"):
        bezcore.render(teapot, W, H, camera=far)
    assert MIN_EXTENT == 1 / MAX_COORDINATE
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # refused before any norm of 1e300 overflows (a RuntimeWarning)
        with pytest.raises(bezcore.RenderError, match="camera is at coordinates of 1e\\+300"):
            bezcore.render(teapot, W, H, camera=bezcore.Camera((1e300, 0.0, 0.0), (0.0, 0.0, 0.0)))
    with pytest.raises(bezcore.RenderError, match="point light is at"):
        bezcore.render(teapot, W, H, lights=[bezcore.PointLight((2 * MAX_COORDINATE, 0.0, 0.0))])


def test_float32_overflow_names_the_patch_not_a_non_finite_point(teapot):
    """A finite float64 control point beyond float32's range: the float32 copy (tessellation,
    rendering) refuses it by patch; float64 evaluation still takes it."""
    s = scaled(teapot, 1e38)
    with pytest.raises(bezcore.EvaluationError, match="patch 0: a control point coordinate of 8e\\+39 is beyond float32"):
        bezcore.tessellate(s, level=2)
    with pytest.raises(bezcore.EvaluationError, match="beyond float32"):
        bezcore.render(s, W, H)
    pts = bezcore.evaluate(s.buckets[0].control_points(np.float64)[:1], grid=3, dtype=np.float64).points
    assert np.isfinite(pts).all() and np.abs(pts).max() > 1e39


def test_an_empty_bucket_has_an_empty_float32_copy(teapot):
    from bezcore.scene import PatchBucket

    b = teapot.buckets[0]
    assert PatchBucket(b.kind, b.degree, b.points[:0]).points32.shape == (0, 4, 4, 3)
