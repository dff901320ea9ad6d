"""The render command's analysis options give the same image as the API."""
import numpy as np
import pytest
from PIL import Image

import bezcore
from bezcore.adaptive import view_bounds
from bezcore.cli import main


def test_cli_analysis_options_match_the_api(tmp_path):
    out = tmp_path / "t.png"
    args = ["render", "example:teapot", "-o", str(out), "--size", "96x72", "--level", "4", "--no-ssao", "--no-shadows",
            "--view", "highlight", "--highlight-step", "12.5", "--highlight-line", "0,0,200,1,0.5,0",
            "--highlight-width", "0.3", "--clip", "1,0,0,10", "--clip", "0,1,0,40", "--flip-normals",
            "--control-net", "--wireframe", "--bounding-box"]
    assert main(args) == 0
    scene = bezcore.load(bezcore.examples.path("teapot"))
    mesh = bezcore.tessellate(scene, level=4)
    cam = bezcore.Camera.frame(view_bounds(scene), azimuth=-60.0, elevation=25.0, aspect=96 / 72)
    f = bezcore.render(scene, 96, 72, camera=cam, ssao=False, shadows=False, view="highlight", mesh=mesh,
                       highlight_step=12.5, highlight_line=((0, 0, 200), (1, 0.5, 0)), highlight_width=0.3,
                       clip=[(1, 0, 0, 10), (0, 1, 0, 40)], flip_normals=True, control_net=True, wireframe=True,
                       bounding_box=True)
    assert np.array_equal(np.asarray(Image.open(out).convert("RGB")), f.rgb)


@pytest.mark.parametrize("bad", [["--clip", "1,2"], ["--highlight-line", "0,0,1"]])
def test_cli_malformed_numbers_are_usage_errors(tmp_path, bad):
    with pytest.raises(SystemExit) as e:
        main(["render", "example:teapot", "-o", str(tmp_path / "x.png")] + bad)
    assert e.value.code == 2


def test_cli_zero_plane_is_an_error(tmp_path, capsys):
    assert main(["render", "example:teapot", "-o", str(tmp_path / "x.png"), "--size", "32x24", "--level", "2",
                 "--clip", "0,0,0,1"]) == 2
    assert "zero normal" in capsys.readouterr().err


@pytest.mark.parametrize("args, message", [
    (["--ssao-samples", "0"], "--ssao-samples must be between 1 and 256"),  # was taken as 16
    (["--ssao-samples", "8", "--no-ssao"], "--ssao-samples applies to SSAO"),
    (["--curvature-range=-1,1"], "--curvature-range applies to the curvature views"),
    (["--curvature-style", "bands", "--view", "depth"], "--curvature-style applies to the curvature views"),
    (["--no-legend"], "--no-legend applies to the curvature views"),
    (["--highlight-step", "0.1", "--view", "mean"], "--highlight-step applies to --view highlight or reflection"),
    (["--shadow-size", "512", "--no-shadows"], "--shadow-size applies to shadows"),
    (["--pcf", "5", "--no-shadows"], "--pcf applies to shadows"),
])
def test_cli_render_refuses_options_that_would_change_nothing(tmp_path, capsys, args, message):
    out = tmp_path / "x.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "16x12", "--level", "2", *args]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_cli_render_passes_the_pass_options_on(tmp_path):
    """--ssao-samples, --shadow-size and --pcf reach render (the images differ from the defaults')."""
    base = ["render", "example:teapot", "--size", "48x36", "--level", "3"]
    images = {}
    for name, extra in (("default", []), ("ssao", ["--ssao-samples", "2"]), ("shadow", ["--shadow-size", "64"]),
                        ("pcf", ["--pcf", "7"])):
        out = tmp_path / f"{name}.png"
        assert main(base + ["-o", str(out), *extra]) == 0
        images[name] = np.asarray(Image.open(out))
    for name in ("ssao", "shadow", "pcf"):
        assert (images[name] != images["default"]).any(), name


def test_cli_numbers_may_start_with_a_minus(tmp_path):
    """--camera -300,0,100,... was taken for an option ("expected one argument"); only the
    --opt=VALUE form worked."""
    imgs = []
    for form in (["--camera", "-30,0,10,0,0,1"], ["--camera=-30,0,10,0,0,1"]):
        out = tmp_path / f"{len(imgs)}.png"
        assert main(["render", "example:teapot", "-o", str(out), "--size", "32x24", "--level", "2", *form]) == 0
        imgs.append(np.asarray(Image.open(out)))
    np.testing.assert_array_equal(imgs[0], imgs[1])
    out = tmp_path / "clip.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "32x24", "--level", "2",
                 "--clip", "-1,0,0,0.5", "--curvature-range", "-1e-1,2", "--view", "mean"]) == 0
    with pytest.raises(SystemExit):  # an unknown option is still one
        main(["render", "example:teapot", "-o", str(out), "-x"])


def test_a_scene_with_no_points_goes_through_every_command(tmp_path, capsys):
    """A .bv of one polyhedron with no vertices loads (as an empty OFF would not): inspect,
    render and tessellate for a view said "an empty scene has no bounds"; render() framed it."""
    import json

    scene = tmp_path / "e.bv"
    scene.write_text("1 0 0\n")
    assert main(["inspect", str(scene), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["bounds"] is None
    # with the ground (under the box -1..1 render frames it in) the framing shows in the image
    assert main(["render", str(scene), "-o", str(tmp_path / "e.png"), "--size", "32x24", "--ground"]) == 0
    api = bezcore.render(bezcore.load(scene), 32, 24, ground=True)
    assert (api.patch_id == -2).sum() > 50
    assert np.array_equal(np.asarray(Image.open(tmp_path / "e.png")), api.rgb)
    assert main(["tessellate", str(scene), "-o", str(tmp_path / "e.obj"), "--azimuth", "10"]) == 0
    assert "0 vertices, 0 triangles" in capsys.readouterr().out
