"""bezcore.render: the Frame, views, anaglyph, cameras and lights, bad input, and the CLI."""
import io
import json

import numpy as np
import pytest

import bezcore
from bezcore import Camera, DirectionalLight, PointLight
from bezcore.cli import main
from trickle import Trickle

VIEWS = ["composite", "albedo", "normal", "depth", "position", "ao", "shadow", "shadow_map"]


@pytest.fixture(scope="module")
def teapot():
    return bezcore.load(bezcore.examples.path("teapot"))


@pytest.fixture(scope="module")
def frame(teapot):
    return bezcore.render(teapot, 80, 60, level=6, shadow_size=256, ground=True)


def test_frame_buffers(frame):
    assert frame.rgb.shape == (60, 80, 3) and frame.rgb.dtype == np.uint8
    for name, shape in (("depth", (60, 80)), ("normal", (60, 80, 3)), ("albedo", (60, 80, 3)), ("ao", (60, 80)),
                        ("shadow", (60, 80)), ("position", (60, 80, 3))):
        a = getattr(frame, name)
        assert a.shape == shape and a.dtype == np.float32, name
    covered = frame.patch_id != -1
    assert 0.2 < covered.mean() < 1.0
    assert np.all(np.isinf(frame.depth[~covered])) and np.all(frame.depth[covered] > 0)
    assert np.allclose(np.linalg.norm(frame.normal[covered], axis=-1), 1, atol=1e-5)
    assert frame.normal[covered][:, 2].mean() > 0.3  # facing the camera (two-sided)
    assert np.all((frame.ao >= 0) & (frame.ao <= 1))
    assert (frame.shadow[covered] < 0.5).any()  # the teapot shades the ground
    assert frame.shadow_map.shape == (256, 256)
    assert np.all(frame.rgb[~covered] == 255)  # white background
    st = frame.stats
    assert list(st["ms"]) == ["tessellate", "shadow", "gbuffer", "lighting", "ssao", "blur", "composite", "view"]
    assert st["pixels"] == 80 * 60 and st["triangles"] > 0 and st["total_ms"] > 0


def test_save_and_repr_png(frame, tmp_path):
    from PIL import Image

    out = frame.save(tmp_path / "f.png")
    assert np.array_equal(np.asarray(Image.open(out).convert("RGB")), frame.rgb)
    assert frame._repr_png_()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("view", VIEWS)
def test_views(teapot, view):
    f = bezcore.render(teapot, 48, 32, level=4, shadow_size=128, view=view)
    assert f.rgb.dtype == np.uint8 and f.rgb.ndim == 3
    assert f.rgb.shape == ((128, 128, 3) if view == "shadow_map" else (32, 48, 3))
    assert f.rgb.std() > 0


def test_anaglyph(teapot):
    f = bezcore.render(teapot, 64, 48, level=4, shadow_size=128, anaglyph=True, ssao=False)
    left = bezcore.render(teapot, 64, 48, level=4, shadow_size=128, ssao=False)
    assert f.rgb.shape == (48, 64, 3)
    assert not np.array_equal(f.rgb, left.rgb)
    assert f.stats["anaglyph"]


def test_lights_and_options(teapot):
    cam = Camera.frame(teapot, azimuth=10, elevation=40, aspect=1.0)
    f = bezcore.render(teapot, 40, 40, camera=cam, level=4, shadows=False,
                       lights=[PointLight((300, -300, 300), intensity=0.7), DirectionalLight((0, 0, -1), shadows=False)],
                       background=(0, 0, 0), pcf=1, ssao_samples=8)
    assert f.shadow_map is None and np.all(f.shadow == 1)
    assert np.all(f.rgb[f.patch_id == -1] == 0)
    # a point light inside the scene's bounds casts no shadows (logged), it still lights
    f = bezcore.render(teapot, 40, 40, camera=cam, level=4, lights=[PointLight((0, 0, 60))], ssao=False)
    assert f.shadow_map is None and f.rgb.std() > 0


def test_group_colours():
    ctrl = np.zeros((2, 2, 2, 3))
    ctrl[:, :, :, 0] = [[-1, -1], [1, 1]]
    ctrl[:, :, :, 1] = [[-1, 1], [-1, 1]]
    ctrl[1, :, :, 0] += 2.5
    scene = bezcore.Scene.from_patches(ctrl[:1], ctrl[1:], groups=[bezcore.Group("a", 1), bezcore.Group("b", 3)])
    f = bezcore.render(scene, 64, 32, camera=Camera((1.25, 0, 6), (1.25, 0, 0), up=(0, 1, 0)), ssao=False,
                       view="albedo")
    red = f.albedo[f.patch_id == 0]
    blue = f.albedo[f.patch_id == 1]
    assert len(red) and len(blue)
    assert np.allclose(red, bezcore.rendering.PALETTE[1]) and np.allclose(blue, bezcore.rendering.PALETTE[3])


@pytest.mark.parametrize("size", [(0, 10), (10, 0), (-5, 10), (100000, 10), (2.5, 10), (16384, 16384)])
def test_bad_sizes(teapot, size):
    with pytest.raises((ValueError, bezcore.BezcoreError)):
        bezcore.render(teapot, *size, level=2)


def test_bad_arguments(teapot):
    with pytest.raises(ValueError):
        Camera((np.nan, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError):
        Camera((0, 0, 0), (0, 0, 0))
    with pytest.raises(ValueError):
        Camera((1, 0, 0), (0, 0, 0), fov=0)
    with pytest.raises(ValueError):
        DirectionalLight((0, 0, 0))
    with pytest.raises(ValueError):
        bezcore.render(teapot, 8, 8, view="nope")
    with pytest.raises(ValueError):
        bezcore.render(teapot, 8, 8, pcf=4)
    with pytest.raises(TypeError):
        bezcore.render(teapot, 8, 8, no_such_setting=1)
    with pytest.raises(TypeError):
        bezcore.render("teapot.bv", 8, 8)
    with pytest.raises(bezcore.BezcoreError):
        bezcore.render(teapot, 8, 8, backend="vulkan")  # backend="opencl": tests/test_backends_render.py
    with pytest.raises(ValueError):
        bezcore.render(teapot, 8, 8, shadow_size=0)


def test_camera_inside_and_nothing_in_view(data_dir):
    scene = bezcore.load(data_dir / "cube.bv")
    inside = bezcore.render(scene, 32, 32, camera=Camera((0, 0, 0), (1, 0.2, 0.1)), shadow_size=64)
    assert (inside.patch_id >= 0).all()  # the inside of the cube fills the view
    assert np.isfinite(inside.rgb.astype(float)).all()
    away = bezcore.render(scene, 32, 32, camera=Camera((0, 0, 10), (0, 0, 20)), shadow_size=64)
    assert (away.patch_id == -1).all() and np.all(away.rgb == 255) and np.all(away.ao == 1)
    empty = bezcore.render(bezcore.Mesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32),
                                        np.zeros((0, 3), np.int32), np.zeros(0, np.int32)), 16, 16)
    assert np.all(empty.rgb == 255)


def test_cli_render(tmp_path, capsys):
    out = tmp_path / "t.png"
    assert main(["render", "example:tor", "-o", str(out), "--size", "64x48", "--ground", "--level", "4",
                 "--shadow-size", "256", "--stats"]) == 0
    assert out.is_file() and "shadow" in capsys.readouterr().out
    assert main(["render", "example:tor", "-o", str(tmp_path / "s.png"), "--size", "32x24", "--frames", "2",
                 "--level", "2", "--shadow-size", "64", "--json", "--view", "depth", "--no-ssao"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["frames"]) == 2 and (tmp_path / "s_0000.png").is_file() and (tmp_path / "s_0001.png").is_file()
    with pytest.raises(SystemExit) as e:  # (argparse's own refusal: exit code 2)
        main(["render", "example:tor", "-o", str(tmp_path / "x.png"), "--size", "0x10"])
    assert e.value.code == 2 and "each side from 1 to" in capsys.readouterr().err


def test_a_mesh_without_normals_renders_flat(teapot):
    """normals=None (a mesh read from elsewhere, or made by hand) is rendered as polyhedra are:
    each triangle flat with its own geometric normal. Before, it failed with "normals has the
    wrong shape or type". The image equals the one of the same triangles given their normals."""
    m = bezcore.tessellate(teapot, level=5)
    bare = bezcore.Mesh(m.vertices, None, m.triangles, m.patch_ids, uv=m.uv)
    corners = m.vertices[m.triangles].astype(np.float64)
    n = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    length = np.linalg.norm(n, axis=1, keepdims=True)
    n = np.where(length > 0, n / np.maximum(length, 1e-300), [0.0, 0.0, 1.0])  # the teapot's collapsed edges
    flat = bezcore.Mesh(corners.reshape(-1, 3).astype(np.float32), np.repeat(n, 3, axis=0).astype(np.float32),
                        np.arange(3 * len(m.triangles), dtype=np.int32).reshape(-1, 3), m.patch_ids,
                        uv=m.uv[m.triangles].reshape(-1, 2))
    a, b = bezcore.render(bare, 96, 72), bezcore.render(flat, 96, 72)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    np.testing.assert_array_equal(a.normal, b.normal)
    smooth = bezcore.render(m, 96, 72)
    assert (a.patch_id >= 0).sum() == (smooth.patch_id >= 0).sum() > 500
    assert np.abs(a.rgb.astype(int) - smooth.rgb).max() > 10  # faceted, not the smooth normals


@pytest.mark.parametrize("kw, error, match", [
    (dict(background=(300, 0, 0)), ValueError, "0..255"),      # was 44 in some views, 255 in others
    (dict(background=(-1, 0, 0)), ValueError, "0..255"),
    (dict(background=(1.5, 0.5, 0.5)), ValueError, "whole numbers"),  # was almost black
    (dict(background="white"), ValueError, "background"),
    (dict(ambient=-0.1), ValueError, "ambient must be finite and non-negative"),
    (dict(albedo=(0.5, -0.1, 0.5)), ValueError, "albedo must be finite and non-negative"),
    (dict(specular=-1.0), ValueError, "specular"),
    (dict(shininess=1e300), ValueError, "shininess must be at most"),  # overflowed float32
    (dict(curvature_bands=1), ValueError, "curvature_bands"),  # checked in every view now
    (dict(mesh="abc"), TypeError, "mesh= takes a bezcore.Mesh"),  # was AttributeError
])
def test_settings_out_of_range_are_refused_before_any_work(teapot, kw, error, match):
    with pytest.raises(error, match=match):
        bezcore.render(teapot, 8, 8, **({} if "mesh" in kw else {"level": 2}), **kw)


def test_background_codes_and_fractions_are_one_colour_in_every_view(teapot):
    """(0..255 whole codes, or 0..1): every view shows the same background pixel."""
    for bg in [(0.2, 0.4, 0.6), (51, 102, 153)]:
        for view in ("composite", "albedo", "depth", "highlight", "mean"):
            f = bezcore.render(teapot, 16, 12, level=2, background=bg, view=view, ssao=False, shadows=False)
            assert f.rgb[0, 0].tolist() == [51, 102, 153], (bg, view)


def test_lights_and_cameras_refuse_what_they_cannot_mean():
    with pytest.raises(ValueError, match="color must be finite and non-negative"):
        DirectionalLight((0, 0, -1), color=(1, -1, 1))
    with pytest.raises(ValueError, match="color must be finite and non-negative"):
        PointLight((0, 0, 9), color=-2)
    with pytest.raises(TypeError, match="fov must be a number"):
        Camera((3, 0, 0), (0, 0, 0), fov="40")  # was taken as 40
    assert Camera((3, 0, 0), (0, 0, 0), fov=np.array(40.0)).fov == 40.0
    with pytest.raises(ValueError, match="up must be a finite, non-zero vector"):
        with np.errstate(all="raise"):  # no NumPy warning first (it had a 0/0 and named the eye)
            Camera.frame(((0, 0, 0), (1, 1, 1)), up=(0, 0, 0))


def test_an_empty_list_of_clip_planes_clips_nothing(teapot):
    ref = bezcore.render(teapot, 24, 18, level=2, ssao=False)
    for empty in ([], (), np.zeros((0, 4))):
        np.testing.assert_array_equal(bezcore.render(teapot, 24, 18, level=2, ssao=False, clip=empty).rgb, ref.rgb)


def test_curvature_views_of_a_mesh_without_uv_are_refused(teapot):
    """Each pixel's curvature is evaluated at its (u, v): without them, every pixel was its
    patch's corner (one colour per patch, no error)."""
    m = bezcore.tessellate(teapot, level=4)
    bare = bezcore.Mesh(m.vertices, m.normals, m.triangles, m.patch_ids)
    with pytest.raises(ValueError, match="needs its uv"):
        bezcore.render(teapot, 16, 12, mesh=bare, view="mean")
    f = bezcore.render(teapot, 16, 12, mesh=m, view="mean")  # with them, as before
    assert f.stats["curvature"]["quantity"] == "mean"


def test_raster_coverage_refuses_coordinates_past_the_guard_band():
    from bezcore.rendering import MAX_RASTER_COORDINATE, raster_coverage

    c = MAX_RASTER_COORDINATE
    assert raster_coverage([], 4, 4).sum() == 0  # no triangle
    assert raster_coverage(np.array([[[-c, -c], [c, -c], [0, c]]]), 16, 16).sum() == 256  # covers all
    for bad in ([[np.nan, 0], [10, 0], [0, 10]], [[-6e6, -6e6], [6e6, -6e6], [0, 6e6]]):  # 0 pixels before
        with pytest.raises(ValueError, match="triangle 0 .* must be finite and within"):
            raster_coverage(np.array([bad], float), 16, 16)


@pytest.mark.parametrize("name", ["out.xbm", "out.palm", "out.h5"])
def test_image_names_pillow_cannot_write_rgb_to_are_refused_before_the_work(name):
    from bezcore.frame import image_format

    with pytest.raises(ValueError, match="Pillow cannot write it as"):
        image_format(name)
    assert image_format("out.png") == "PNG"


def test_image_formats_that_change_the_size_are_refused(tmp_path, frame):
    # ICNS writes its own icon sizes (1024 x 1024 for any frame); ICO none for a wide frame
    from bezcore.frame import image_format

    with pytest.raises(ValueError, match="would not keep its size"):
        image_format("out.icns")
    with pytest.raises(ValueError, match="ICO"):
        frame.save(tmp_path / "out.ico")
    assert not (tmp_path / "out.ico").exists()
    for ok in ("out.png", "out.tif", "out.jpg", "out.bmp", "out.pdf"):  # (PDF: written, not read back)
        assert image_format(ok)


def test_save_takes_a_format_and_a_file_object(tmp_path, frame, teapot):
    """Frame.save("name") without a suffix raised with no way round it, and no frame could be
    written to memory; format= names the format, for a path or a binary file object."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    assert frame.save(buf, format="png") is buf
    back = Image.open(io.BytesIO(buf.getvalue()))
    assert back.format == "PNG" and np.array_equal(np.asarray(back.convert("RGB")), frame.rgb)
    assert frame.save(tmp_path / "figure", format="tif") == str(tmp_path / "figure")
    back = Image.open(tmp_path / "figure")
    assert back.format == "TIFF" and np.array_equal(np.asarray(back.convert("RGB")), frame.rgb)
    frame.save(tmp_path / "named.png", format="JPEG")  # (format= overrides the suffix)
    assert Image.open(tmp_path / "named.png").format == "JPEG"
    with pytest.raises(ValueError, match="a file object needs format="):
        frame.save(io.BytesIO())
    with pytest.raises(ValueError, match="no image format is called 'nope'"):
        frame.save(tmp_path / "x.png", format="nope")
    with pytest.raises(TypeError, match="format must be a str"):
        frame.save(tmp_path / "x.png", format=3)
    with pytest.raises(ValueError, match="the name has no suffix .*or format="):
        frame.save(tmp_path / "x")
    clear = bezcore.render(teapot, 16, 12, level=2, transparent=True)
    with pytest.raises(ValueError, match="do not keep its alpha"):
        clear.save(io.BytesIO(), format="jpeg")
    buf = io.BytesIO()
    clear.save(buf, format="png")
    back = np.asarray(Image.open(io.BytesIO(buf.getvalue())))
    assert back.shape == (12, 16, 4) and np.array_equal(back, clear.rgba)
    with open(tmp_path / "text.png", "w") as text:
        with pytest.raises(TypeError, match="binary mode"):
            frame.save(text, format="png")
    # nothing but the files written (no temporary .NAME.HEX.tmp.SUFFIX left)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure", "named.png", "text.png"]


def test_save_to_a_stream_that_cannot_seek(frame):
    """TIFF seeks back to write its directory (Pillow failed on a pipe): an image for a stream
    that cannot seek is made in memory first, and has the bytes a seekable one gets, whole where
    each write takes part of them."""
    from PIL import Image

    for fmt, most in (("tiff", None), ("png", 1000), ("jpeg", 7)):
        pipe, buf = Trickle(most), io.BytesIO()
        assert not pipe.seekable() and frame.save(pipe, format=fmt) is pipe
        frame.save(buf, format=fmt)
        assert bytes(pipe.data) == buf.getvalue()
        back = Image.open(io.BytesIO(bytes(pipe.data)))
        assert back.format == fmt.upper() and back.size == (frame.width, frame.height)
        if fmt != "jpeg":  # (lossless)
            assert np.array_equal(np.asarray(back.convert("RGB")), frame.rgb)


def test_switches_are_true_or_false(teapot):
    """render's switches and a light's shadows take True or False: "no" was taken as true (SSAO,
    shadows, the ground and the overlays came on), and intensity=None failed inside float()."""
    from bezcore.rendering import SWITCHES

    for name in ("ssao", "shadows", "anaglyph") + SWITCHES:
        for bad in ("no", 0, None):
            with pytest.raises(TypeError, match=f"^{name} must be True or False, got {bad!r}"):
                bezcore.render(teapot, 16, 12, level=2, **{name: bad})
    assert "ssao" not in bezcore.render(teapot, 16, 12, level=2, ssao=np.bool_(False)).stats["ms"]  # (NumPy's bool taken)
    for light in (DirectionalLight, lambda *a, **k: PointLight((0, 0, 300), *a[1:], **k)):
        with pytest.raises(TypeError, match="shadows must be True or False, got 'no'"):
            light((0, 0, -1), shadows="no")
        with pytest.raises(TypeError, match="intensity must be a number, got None"):
            light((0, 0, -1), intensity=None)


def test_a_light_direction_of_any_finite_size(teapot):
    """The norm of (1e200, 0, -1e200) overflowed (the direction came out zero, and render said
    "target - eye" was zero); of (1e-200, 1e-200, 0) it was 0 ("must not be zero")."""
    for scale in (1e200, 1e-200, 1e-320, 1.0):
        d = DirectionalLight((scale, 0, -scale)).direction
        assert np.allclose(d, [2 ** -0.5, 0, -(2 ** -0.5)], rtol=0, atol=1e-15)
    big = bezcore.render(teapot, 32, 24, level=2, lights=[DirectionalLight((1e200, 0, -1e200))])
    unit = bezcore.render(teapot, 32, 24, level=2, lights=[DirectionalLight((1, 0, -1))])
    assert np.array_equal(big.rgb, unit.rgb)
    with pytest.raises(ValueError, match="direction must not be zero"):
        DirectionalLight((0, 0, 0))


def test_a_camera_a_subnormal_distance_from_its_target():
    """The power of two that brings 1e-320 into range, 2^1062, is itself beyond float64: the
    scaling overflowed (Camera and DirectionalLight share it)."""
    view = Camera((1e-320, 0, 0), (0, 0, 0)).view_matrix()
    assert np.all(np.isfinite(view))
    np.testing.assert_array_equal(view[:3, :3], Camera((1, 0, 0), (0, 0, 0)).view_matrix()[:3, :3])


def test_camera_frame_takes_numbers_as_camera_does(teapot):
    """Camera.frame took fov="40", aspect="2" and azimuth="30" (and said a ValueError of "40"),
    where Camera() refuses a string fov with a TypeError."""
    for kw, err, message in ((dict(fov="40"), TypeError, "fov must be a number of degrees, got '40'"),
                             (dict(aspect="2"), TypeError, "aspect must be a number, got '2'"),
                             (dict(azimuth="30"), TypeError, "azimuth must be a number, got '30'"),
                             (dict(elevation=float("nan")), ValueError, "elevation must be a finite number"),
                             (dict(aspect=0), ValueError, "aspect must be a positive number"),
                             (dict(fov=200), ValueError, "fov must be between 0.1 and 179 degrees")):
        with pytest.raises(err, match=message):
            Camera.frame(teapot, **kw)
    with pytest.raises(TypeError, match="fov must be a number of degrees, got '40'"):
        Camera((1, 0, 0), (0, 0, 0), fov="40")
    a, b = Camera.frame(teapot, np.float32(30), 20, fov=np.int64(40)), Camera.frame(teapot, 30.0, 20.0, fov=40.0)
    assert np.array_equal(a.eye, b.eye) and a.fov == b.fov == 40.0


def test_the_cli_reports_the_shadow_map_views_size(teapot, tmp_path, capsys):
    """view="shadow_map" is shadow_size a side: the CLI's report gave the camera's size (stats
    keep the camera's, which the other buffers have)."""
    f = bezcore.render(teapot, 64, 48, view="shadow_map", shadow_size=128)
    assert f.rgb.shape[:2] == (128, 128) and f.patch_id.shape == (48, 64) and f.stats["width"] == 64
    assert main(["render", "example:teapot", "-o", str(tmp_path / "m.png"), "--size", "64x48", "--view", "shadow_map",
                 "--shadow-size", "128"]) == 0
    assert ": 128x128, " in capsys.readouterr().out


def test_cull_applies_where_render_tessellates_adaptively(teapot):
    """cull=False with level= or a mesh changed nothing (as off_view= and split= there, refused)."""
    mesh = bezcore.tessellate(teapot, level=2)
    for kw in (dict(level=2), dict(mesh=mesh)):
        with pytest.raises(ValueError, match="cull= applies where render tessellates adaptively"):
            bezcore.render(teapot, 16, 12, cull=False, **kw)
    with pytest.raises(ValueError, match="cull= applies"):
        bezcore.render(mesh, 16, 12, cull=False)
    assert bezcore.render(teapot, 16, 12, level=2, cull=True).rgb.shape == (12, 16, 3)


def test_a_meshs_patch_ids_are_checked(teapot):
    """Frame.patch_id's -1 is the background and -2 the ground: a mesh's triangles with those ids
    were drawn but counted as background (a transparent frame's alpha 0 over them) or shaded as
    the ground; too few ids were named by the backends as arrays of other lengths."""
    for ids, message in ((None, "render needs mesh.patch_ids"), (np.full(256, -1), "must be patch ordinals, 0 or more"),
                         (np.full(256, -2), "got -2"), (np.zeros(5, int), r"must be \(256,\), one per triangle")):
        mesh = bezcore.tessellate(teapot, level=2)
        mesh.patch_ids = ids
        for backend in ("cpu", "opencl") if bezcore.opencl_devices() else ("cpu",):
            with pytest.raises(ValueError, match=message):
                bezcore.render(mesh, 16, 12, backend=backend)


def test_a_view_of_a_pass_turned_off_is_refused(teapot):
    """view="ao" without SSAO and view="shadow" without shadows, or without a light that casts
    one, were images of ones."""
    with pytest.raises(ValueError, match="view='ao' shows the SSAO pass, which ssao=False turns off"):
        bezcore.render(teapot, 16, 12, level=2, view="ao", ssao=False)
    with pytest.raises(ValueError, match="view='shadow' shows the shadow lookup, which shadows=False turns off"):
        bezcore.render(teapot, 16, 12, level=2, view="shadow", shadows=False)
    for view in ("shadow", "shadow_map"):
        for lights in ([DirectionalLight((0, 0, -1), shadows=False)], [PointLight((10, 0, 50))]):  # (inside)
            with pytest.raises(ValueError, match=f"view='{view}' needs a light that casts a shadow"):
                bezcore.render(teapot, 16, 12, level=2, view=view, lights=lights)
