"""render(..., supersample=N): N x N samples a pixel, averaged as light.

References: an edge across the image, whose every sample is counted in float64 on its side of
the projected line, and the IEC 61966-2-1 formulas evaluated here; the pixel's area on each
side of the line, integrated on a fine grid."""
import numpy as np
import pytest

import bezcore
from bezcore import Camera
from bezcore.cli import main
from bezcore.mesh import Mesh
from bezcore.supersampling import MAX_SUPERSAMPLE

W, H = 48, 36
ALBEDO = (0.8, 0.3, 0.1)
FLAT = dict(ssao=False, shadows=False, view="albedo", albedo=ALBEDO)


def decode(code):
    s = np.asarray(code, np.float64) / 255
    return np.where(s <= 0.04045, s / 12.92, ((s + 0.055) / 1.055) ** 2.4)


def encode(c):
    c = np.clip(c, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


# A triangle in the plane z = 0, seen from above: only its edge from A to B crosses the view.
A, B, C = np.array([-3.0, -1.1, 0]), np.array([3.0, 0.9, 0]), np.array([0.0, -40.0, 0])
CAMERA = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=40)


def edge_mesh():
    v = np.array([A, B, C], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (3, 1))
    return Mesh(v, n, np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32))


def screen(p):
    """Pixel coordinates (x right, y down) of world points, in float64."""
    clip = CAMERA.projection(W / H, 1.0) @ CAMERA.view_matrix() @ np.append(p, 1.0)
    return np.array([(clip[0] / clip[3] * 0.5 + 0.5) * W, (0.5 - clip[1] / clip[3] * 0.5) * H])


def side(x, y):
    """Signed distance (pixels) of pixel-space points from the edge's line; > 0 on C's side."""
    a, b, c = screen(A), screen(B), screen(C)
    d = b - a
    n = np.array([-d[1], d[0]]) / np.hypot(*d)
    if np.dot(c - a, n) < 0:
        n = -n
    return (x - a[0]) * n[0] + (y - a[1]) * n[1]


def sample_fraction(n):
    """(H, W): the fraction of each pixel's n x n sample centres inside the triangle, and whether
    a sample lies within 0.01 px of the edge (its side is the rasterizer's rounding's to say)."""
    s = (np.arange(n * W) + 0.5) / n, (np.arange(n * H) + 0.5) / n
    d = side(s[0][None, :], s[1][:, None]).reshape(H, n, W, n)
    return (d > 0).mean(axis=(1, 3)), (np.abs(d) < 0.01).any(axis=(1, 3))


def area_fraction():
    f, _ = sample_fraction(64)  # the pixel's area inside, within 1/64
    return f


def test_each_pixel_is_the_mean_light_of_its_samples():
    mesh = edge_mesh()
    for n in (1, 2, 3, 4):
        frame = bezcore.render(mesh, W, H, camera=CAMERA, supersample=n, **FLAT)
        fraction, near_edge = sample_fraction(n)
        inside = frame.rgb[fraction == 1][0].astype(np.float64)
        assert np.all(frame.rgb[fraction == 1] == inside) and np.all(frame.rgb[fraction == 0] == 255)
        light = fraction[..., None] * decode(inside) + (1 - fraction[..., None]) * decode(255)
        expected = np.floor(255 * encode(light) + 0.5)
        ok = ~near_edge
        edge = ok & (fraction > 0) & (fraction < 1)
        if n > 1:
            assert edge.sum() >= W // 2  # the edge crosses the image: mixed pixels
        assert np.abs(frame.rgb[ok] - expected[ok]).max() <= 1, n  # (1: a pow's last bit at a tie)
        assert np.mean(frame.rgb[ok] == expected[ok]) > 0.99


def test_edge_pixels_approach_the_area_they_cover():
    mesh = edge_mesh()
    area = area_fraction()
    band = (area > 0) & (area < 1)
    errors = []
    for n in (1, 2, 4, 8):
        frame = bezcore.render(mesh, W, H, camera=CAMERA, supersample=n, **FLAT)
        inside = decode(frame.rgb[area == 1][0])
        # the covered fraction it shows, in blue (the channel farthest from the white background)
        shown = (decode(frame.rgb[..., 2]) - decode(255)) / (inside[2] - decode(255))
        err = np.abs(shown - area)[band]
        assert err.max() <= 1.0 / n + 1 / 64 + 0.02, (n, err.max())  # a line misses at most a row of samples
        errors.append(err.mean())
    assert errors[0] > 0.2 and errors[-1] < errors[0] / 6, errors


def test_one_sample_is_the_plain_render_and_the_buffers_keep_every_sample():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    plain = bezcore.render(scene, 64, 48, ground=True, shadow_size=256)
    one = bezcore.render(scene, 64, 48, ground=True, shadow_size=256, supersample=1)
    np.testing.assert_array_equal(one.rgb, plain.rgb)
    three = bezcore.render(scene, 64, 48, ground=True, shadow_size=256, supersample=3)
    assert three.rgb.shape == (48, 64, 3) and three.depth.shape == (144, 192) and three.ao.shape == (144, 192)
    assert three.normal.shape == (144, 192, 3) and three.patch_id.shape == (144, 192)
    assert three.stats["supersample"] == 3 and three.stats["pixels"] == 64 * 48
    assert three.stats["width"] == 64 and plain.stats["supersample"] == 1
    # a pixel is covered where any of its samples is
    on = (three.patch_id != -1).reshape(48, 3, 64, 3).any(axis=(1, 3))
    assert three.stats["covered_pixels"] == int(on.sum()) >= plain.stats["covered_pixels"] - 64
    # the same image as the plain one, up to the edges (mean difference well under a code)
    assert np.abs(three.rgb.astype(int) - plain.rgb).mean() < 3


def test_supersampled_images_are_the_same_bits_run_to_run_and_for_any_thread_count():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    kw = dict(ground=True, shadow_size=256, supersample=2)
    a = bezcore.render(scene, 60, 40, threads=1, **kw)
    b = bezcore.render(scene, 60, 40, threads=2, **kw)
    c = bezcore.render(scene, 60, 40, **kw)
    np.testing.assert_array_equal(a.rgb, b.rgb)
    np.testing.assert_array_equal(a.rgb, c.rgb)


def test_the_curvature_legend_is_drawn_in_the_image_pixels():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    kw = dict(ssao=False, shadows=False, view="mean", curvature_range=(-1.0, 1.0))
    one = bezcore.render(scene, 200, 120, **kw)
    two = bezcore.render(scene, 200, 120, supersample=2, **kw)
    box = one.stats["curvature"]["legend_box"]
    assert box is not None and two.stats["curvature"]["legend_box"] == box
    x0, y0, x1, y1 = box
    np.testing.assert_array_equal(two.rgb[y0:y1, x0:x1], one.rgb[y0:y1, x0:x1])
    assert two.curvature.shape == (240, 400)


def test_overlays_are_lines_of_the_image_pixels_hidden_by_the_nearest_sample():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    kw = dict(ssao=False, shadows=False, bounding_box=True, level=6)
    one = bezcore.render(scene, 120, 90, **kw)
    four = bezcore.render(scene, 120, 90, supersample=4, **kw)
    line = np.array(bezcore.overlays.BOUNDING_BOX_RGB) * 255 + 0.5
    drawn = [np.all(f.rgb == line.astype(np.uint8), axis=2) for f in (one, four)]
    # the same box, one pixel wide, not a line of a quarter pixel faded into the image
    assert drawn[0].sum() > 100 and abs(int(drawn[1].sum()) - int(drawn[0].sum())) < 0.1 * drawn[0].sum()


def test_anaglyph_and_line_views_take_samples_too():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    for kw in (dict(anaglyph=True), dict(view="highlight"), dict(view="normal")):
        f = bezcore.render(scene, 40, 30, ssao=False, shadows=False, level=4, supersample=2, **kw)
        assert f.rgb.shape == (30, 40, 3) and f.depth.shape == (60, 80), kw
        assert len(np.unique(f.rgb.reshape(-1, 3), axis=0)) > 20, kw  # edges mixed, not two colours


def test_bad_supersample_is_refused():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    for bad, err in ((0, ValueError), (MAX_SUPERSAMPLE + 1, ValueError), (2.0, TypeError), (True, TypeError),
                     ("2", TypeError)):
        with pytest.raises(err, match="supersample"):
            bezcore.render(scene, 16, 12, supersample=bad)
    with pytest.raises(ValueError, match="shadow_map"):
        bezcore.render(scene, 16, 12, view="shadow_map", supersample=2)
    with pytest.raises(TypeError, match="supersample"):  # (the type first, whatever the view)
        bezcore.render(scene, 16, 12, view="shadow_map", supersample=np.array([2, 2]))
    with pytest.raises(bezcore.rendering.RenderError, match="8x8 samples a pixel .*16384.*supersample less"):
        bezcore.render(scene, 4000, 3000, supersample=8)


def test_cli_supersample(tmp_path, capsys):
    out = tmp_path / "t.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "40x30", "--supersample", "2", "--json"]) == 0
    rec = __import__("json").loads(capsys.readouterr().out)["frames"][0]
    assert rec["supersample"] == 2 and rec["width"] == 40 and out.is_file()
    assert main(["render", "example:teapot", "-o", str(out), "--view", "shadow_map", "--supersample", "2"]) == 2
    assert "--supersample applies to the camera's views" in capsys.readouterr().err
    assert main(["render", "example:teapot", "-o", str(out), "--supersample", "9"]) == 2
    assert "--supersample must be between 1 and 8, got 9" in capsys.readouterr().err


def reference_resolve(big, n, as_light):
    """The resolve in float64 NumPy: each pixel the code of its samples' mean light, or their
    mean code (a half rounded up)."""
    h, w = big.shape[0] // n, big.shape[1] // n
    blocks = big.reshape(h, n, w, n, 3).astype(np.float64)
    if not as_light:
        return np.floor(blocks.mean(axis=(1, 3)) + 0.5)
    return np.floor(255 * encode(decode(blocks).mean(axis=(1, 3))) + 0.5)


@pytest.mark.parametrize("kw", [dict(view="composite", ground=True), dict(view="albedo"),
                                dict(view="normal", ssao=False), dict(view="shadow", ground=True),
                                dict(view="depth", ssao=False, shadows=False), dict(view="uv", ssao=False),
                                dict(view="highlight", shadows=False), dict(anaglyph=True, ssao=False)],
                         ids=lambda kw: kw.get("view", "anaglyph"))
def test_a_supersampled_frame_is_the_resolve_of_a_frame_of_its_samples(kw):
    # the same mesh and camera at twice the size, with the AO blur twice as wide: the buffers bit
    # for bit, and the image the resolve of that frame's (as light; the data views as codes)
    scene = bezcore.load(bezcore.examples.path("teapot"))
    mesh = bezcore.tessellate(scene, level=6)
    cam = Camera.frame(scene, aspect=4 / 3)
    common = dict(camera=cam, shadow_size=256, **kw)
    small = bezcore.render(mesh, 64, 48, supersample=2, blur_radius=3, **common)
    big = bezcore.render(mesh, 128, 96, blur_radius=6, **common)
    for name in ("depth", "normal", "ao", "shadow", "patch_id"):
        np.testing.assert_array_equal(getattr(small, name), getattr(big, name), err_msg=name)
    data = kw.get("view") in bezcore.rendering.DATA_VIEWS
    expected = reference_resolve(big.rgb, 2, as_light=not data)
    diff = np.abs(small.rgb - expected)
    assert diff.max() <= (0 if data else 1)  # (light: float64 sums in another order, a tie's last bit)
    assert np.mean(diff == 0) > 0.999
    assert (np.abs(reference_resolve(big.rgb, 2, as_light=data) - small.rgb) > 1).any()  # the other rule differs


def test_a_pixel_half_in_shadow_shows_half_the_visibility():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    f = bezcore.render(scene, 120, 90, view="shadow", supersample=4, ground=True, pcf=1, ssao=False, shadow_size=1024)
    vis = f.shadow.reshape(90, 4, 120, 4).mean(axis=(1, 3))
    covered = (f.patch_id != -1).reshape(90, 4, 120, 4).all(axis=(1, 3))
    mixed = covered & (vis > 0.2) & (vis < 0.8)
    assert mixed.sum() > 20
    assert np.abs(f.rgb[..., 0][mixed] - 255 * vis[mixed]).max() <= 1


def test_the_mesh_is_made_for_the_image_pixels():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    one = bezcore.render(scene, 80, 60, ssao=False, shadows=False)
    three = bezcore.render(scene, 80, 60, ssao=False, shadows=False, supersample=3)
    drop = ("total_ms", "ms")
    assert {k: v for k, v in three.stats["tessellation"].items() if k not in drop and "ms" not in k} == \
        {k: v for k, v in one.stats["tessellation"].items() if k not in drop and "ms" not in k}
    assert three.stats["triangles"] == one.stats["triangles"]


def test_overlays_are_hidden_by_each_pixel_s_nearest_sample():
    depth = np.array([[np.inf, 5.0, 2.0, np.inf], [7.0, np.inf, 3.0, 1.0]], np.float32)
    got = bezcore.supersampling.nearest_depth(depth, 2)
    assert got.tolist() == [[5.0, 1.0]]
    assert bezcore.supersampling.nearest_depth(depth, 1) is depth


def test_degenerate_pixels_are_counted_in_pixels():
    from test_curvature import cone_patch

    cone = bezcore.Scene.from_patches(cone_patch()[None])
    mesh = bezcore.tessellate(cone, level=4)
    uv = np.array(mesh.uv)
    uv[:, 0] = 0  # every pixel at the apex: curvature undefined
    apex = Mesh(mesh.vertices, mesh.normals, mesh.triangles, mesh.patch_ids, uv=uv)
    for n in (1, 3):
        f = bezcore.render(cone, 60, 45, mesh=apex, view="mean", supersample=n, ssao=False, shadows=False)
        st = f.stats["curvature"]["degenerate_pixels"]
        assert 0 < st == f.stats["covered_pixels"] <= 60 * 45, n


def test_resolve_takes_codes_only():
    with pytest.raises(TypeError, match="uint8"):
        bezcore.supersampling.resolve(np.ones((4, 4, 3)) / 2, 2)
    with pytest.raises(ValueError, match="uint8"):
        bezcore._core.resolve_samples(np.ones((4, 4, 3), bool), 2, True, 1)
    with pytest.raises(ValueError, match="multiples"):
        bezcore.supersampling.resolve(np.zeros((5, 4, 3), np.uint8), 2)


def test_transparent_alpha_is_the_covered_share_and_the_colour_that_of_the_covered_samples():
    mesh = edge_mesh()
    for n in (1, 2, 4):
        f = bezcore.render(mesh, W, H, camera=CAMERA, supersample=n, transparent=True, **FLAT)
        fraction, near_edge = sample_fraction(n)
        ok = ~near_edge
        assert f.alpha.shape == (H, W) and f.alpha.dtype == np.uint8
        np.testing.assert_array_equal(f.alpha[ok], np.floor(255 * fraction[ok] + 0.5))
        inside = f.rgb[fraction == 1][0]
        assert np.all(f.rgb[f.alpha > 0] == inside)  # no white fringe: the background is not mixed in
        assert np.all(f.rgb[f.alpha == 0] == 255)
        np.testing.assert_array_equal(f.rgba[..., :3], f.rgb)
        np.testing.assert_array_equal(f.rgba[..., 3], f.alpha)
    plain = bezcore.render(mesh, W, H, camera=CAMERA, **FLAT)
    assert plain.alpha is None and np.all(plain.rgba[..., 3] == 255)


def test_transparent_frames_save_as_rgba_and_refuse_formats_without_alpha(tmp_path):
    from PIL import Image

    scene = bezcore.load(bezcore.examples.path("teapot"))
    f = bezcore.render(scene, 40, 30, ssao=False, shadow_size=256, supersample=2, transparent=True)
    assert 0 < np.mean(f.alpha == 0) < 1 and np.any((f.alpha > 0) & (f.alpha < 255))
    for name in ("t.png", "t.tif", "t.tga"):
        f.save(tmp_path / name)
        back = np.asarray(Image.open(tmp_path / name).convert("RGBA"))
        np.testing.assert_array_equal(back, f.rgba, err_msg=name)
    f.save(tmp_path / "t.webp")  # lossy colour, but the alpha kept
    assert np.abs(np.asarray(Image.open(tmp_path / "t.webp").convert("RGBA"))[..., 3].astype(int) - f.alpha).max() <= 2
    for name in ("t.jpg", "t.gif", "t.bmp"):
        with pytest.raises(ValueError, match="transparent"):
            f.save(tmp_path / name)
        assert not (tmp_path / name).exists()
    out = tmp_path / "cli.jpg"
    assert main(["render", "example:teapot", "-o", str(out), "--transparent"]) == 2
    assert not out.exists()


def test_transparent_overlays_and_legend_are_opaque():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    f = bezcore.render(scene, 200, 120, ssao=False, shadows=False, view="mean", bounding_box=True, supersample=2,
                       transparent=True)
    line = (np.array(bezcore.overlays.BOUNDING_BOX_RGB) * 255 + 0.5).astype(np.uint8)
    drawn = np.all(f.rgb == line, axis=2)
    off_surface = drawn & ((f.patch_id != -1).reshape(120, 2, 200, 2).sum(axis=(1, 3)) == 0)
    assert off_surface.sum() > 50 and np.all(f.alpha[off_surface] == 255)  # box lines over the background
    x0, y0, x1, y1 = f.stats["curvature"]["legend_box"]
    assert np.all(f.alpha[y0:y1, x0:x1] == 255)


def test_bad_transparent_is_refused(tmp_path, capsys):
    scene = bezcore.load(bezcore.examples.path("teapot"))
    with pytest.raises(TypeError, match="transparent"):
        bezcore.render(scene, 16, 12, transparent="yes")
    with pytest.raises(ValueError, match="shadow_map"):
        bezcore.render(scene, 16, 12, view="shadow_map", transparent=True)
    with pytest.raises(ValueError, match="anaglyph"):  # (one alpha cannot hold both eyes)
        bezcore.render(scene, 16, 12, anaglyph=True, transparent=True)
    assert main(["render", "example:teapot", "-o", str(tmp_path / "a.png"), "--transparent", "--anaglyph"]) == 2
    assert "--transparent applies to one eye's image" in capsys.readouterr().err


@pytest.mark.parametrize("view", ["composite", "albedo", "mean", "highlight", "normal", "shadow", "depth"])
def test_a_transparent_frame_blended_over_a_colour_is_the_frame_rendered_over_it(view):
    # blended as the view was resolved: the colour views in linear light, the data views in codes
    scene = bezcore.load(bezcore.examples.path("teapot"))
    kw = dict(ssao=False, shadow_size=256, supersample=4, view=view, ground=view == "shadow")
    if view == "mean":
        kw["curvature_range"] = (-0.3, 0.05)
    colour = np.array([30, 90, 200])
    f = bezcore.render(scene, 100, 75, transparent=True, **kw)
    over = bezcore.render(scene, 100, 75, background=tuple(int(c) for c in colour), **kw)
    a = f.alpha[..., None] / 255.0
    if view in bezcore.rendering.DATA_VIEWS:
        blended = np.floor(a * f.rgb + (1 - a) * colour + 0.5)
    else:
        blended = np.floor(255 * encode(a * decode(f.rgb) + (1 - a) * decode(colour)) + 0.5)
    diff = np.abs(blended - over.rgb)
    edge = (f.alpha > 0) & (f.alpha < 255)
    assert edge.sum() > 50
    assert diff.max() <= 2, view  # (alpha in 8 bits: half a code of opacity)
    assert np.mean(diff <= 1) > 0.99


def test_the_legend_words_are_opaque_not_a_box_behind_them():
    from test_curvature import cone_patch

    cone = bezcore.Scene.from_patches(cone_patch()[None])
    mesh = bezcore.tessellate(cone, level=4)
    uv = np.array(mesh.uv)
    uv[::3, 0] = 0  # some pixels at the apex: the legend says "undefined"
    apex = Mesh(mesh.vertices, mesh.normals, mesh.triangles, mesh.patch_ids, uv=uv)
    f = bezcore.render(cone, 240, 180, mesh=apex, view="mean", ssao=False, shadows=False, supersample=2,
                       transparent=True, background=(128, 0, 128))
    assert f.stats["curvature"]["degenerate_pixels"] > 0
    x0, y0, x1, y1 = f.stats["curvature"]["legend_box"]
    rows, cols = slice(y1 + 4, y1 + 15), slice(0, x0 - 1)  # the row of "undefined", left of the bar
    off = ~(f.patch_id != -1).reshape(180, 2, 240, 2).any(axis=(1, 3))[rows, cols]  # no surface there
    background = off & (f.alpha[rows, cols] == 0)
    drawn = f.rgb[rows, cols][off & (f.alpha[rows, cols] > 0)]
    assert background.sum() > 0.5 * off.sum()  # the glyphs, not a box behind them
    assert len(drawn) > 20 and np.all(drawn == 0)  # black text, no purple in its edges
    # over the surface, where the image is opaque already, the word is drawn as without transparent
    plain = bezcore.render(cone, 240, 180, mesh=apex, view="mean", ssao=False, shadows=False, supersample=2,
                           background=(128, 0, 128))
    solid = (f.patch_id != -1).reshape(180, 2, 240, 2).all(axis=(1, 3))
    assert solid[rows, cols].sum() > 20
    np.testing.assert_array_equal(f.rgb[solid], plain.rgb[solid])


def test_srgb_codes_are_the_standard_s_rounded():
    # the composite's (and the albedo view's) codes against IEC 61966-2-1 in float64, off ties
    rng = np.random.default_rng(7)
    linear = np.concatenate([rng.random(19998), [0.0, 1.0, -0.5, 2.0, 0.0031308, 1e-9]]).reshape(2, -1, 3)
    got = bezcore._core.srgb_codes(linear)
    exact = 255 * encode(linear)
    off_ties = np.abs(exact - np.floor(exact) - 0.5) > 1e-9
    assert got.shape == linear.shape and got.dtype == np.uint8
    np.testing.assert_array_equal(got[off_ties], np.floor(exact + 0.5)[off_ties])
    assert bezcore._core.srgb_codes(np.array([np.nan]))[0] == 0
