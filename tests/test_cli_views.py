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
