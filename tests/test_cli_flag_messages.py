"""The CLI's numeric flags are checked before any work by the checks render and tessellate
make, and their messages name the flag (they said tolerance_px, join_tolerance, ssao_samples:
render's keywords, which mean nothing on a command line)."""
import numpy as np
import pytest

import bezcore
from bezcore.cli import main

#: (flag and value, what the message says); the scene does not exist, so a message about the flag
#: shows it was checked before the scene was read. The flags both commands have, tried on each:
SHARED_CASES = [
    (["--tolerance", "0"], "--tolerance must be a positive number"),
    (["--tolerance", "nan"], "--tolerance must be a positive number"),
    (["--join-tolerance", "-1"], "--join-tolerance must be a number from 0 to 0.01"),
    (["--join-tolerance", "nan"], "--join-tolerance must be a number from 0 to 0.01"),
    (["--level", "0"], "--level must be between 1 and 4096"),
    (["--level", "5000"], "--level must be between 1 and 4096"),
    (["--azimuth", "nan"], "--azimuth must be a finite number"),
    (["--elevation", "inf"], "--elevation must be a finite number"),
    (["--threads", "5000"], "--threads must be at most 1024"),
    (["--camera", "1,2,3,0,0,0,500"], "--camera: fov must be between 0.1 and 179 degrees"),
    (["--camera", "1,1,1,1,1,1"], "--camera: eye and target must differ"),
    (["--camera", "1,2"], "--camera wants EX,EY,EZ,TX,TY,TZ[,FOV], got 2 numbers"),
    # a fixed view with a direction to frame from (the direction was ignored)
    (["--camera", "300,-300,200,0,0,0", "--azimuth", "90"], "--azimuth and --elevation frame the scene from a "
     "direction; --camera is a view of its own"),
    (["--camera", "300,-300,200,0,0,0", "--elevation", "-40"], "--camera is a view of its own"),
]

RENDER_CASES = SHARED_CASES + [
    (["--supersample", "9"], "--supersample must be between 1 and 8"),
    (["--shadow-size", "0"], "--shadow-size must be between 1 and 16384"),
    (["--ssao-samples", "257"], "--ssao-samples must be between 1 and 256"),
    (["--view", "highlight", "--highlight-step", "-1"], "--highlight-step must be a positive number"),
    (["--view", "highlight", "--highlight-width", "1"], "--highlight-width is a fraction of the step"),
    (["--view", "highlight", "--highlight-line", "0,0,0,0,0,0"], "--highlight-line's direction must not be zero"),
    (["--view", "highlight", "--highlight-line", "0,0,nan,1,0,0"], "--highlight-line must be finite"),
    (["--view", "mean", "--curvature-range", "2,1"], "--curvature-range must be finite with lo < hi"),
    (["--frames", "0"], "--frames must be at least 1"),
    (["--clip", "1,0,0,0", "--clip", "0,0,0,1"], "--clip 0,0,0,1: the plane has a zero normal"),
    (["--clip", "nan,0,0,0"], "--clip nan,0,0,0: the plane is not finite"),
    # adaptive-only flags with a uniform level (render's messages said tolerance_px=, split=, ...)
    (["--level", "2", "--tolerance", "0.5"], "--tolerance applies to adaptive tessellation (not with --level)"),
    (["--level", "2", "--split", "2"], "--split applies to adaptive tessellation (not with --level)"),
    (["--level", "2", "--off-view", "exact"], "--off-view applies to adaptive tessellation (not with --level)"),
    (["--level", "2", "--tight-bounds"], "--[no-]tight-bounds applies to adaptive tessellation"),
    # the shadow map's view with options of the camera's (render said view='shadow_map', shadows=True)
    (["--view", "shadow_map", "--anaglyph"], "--anaglyph applies to the camera's views"),
    (["--view", "shadow_map", "--wireframe"], "--wireframe applies to the camera's views"),
    (["--view", "shadow_map", "--no-shadows"], "--no-shadows applies to the camera's views"),
    # a view of a pass turned off (an image of ones)
    (["--view", "ao", "--no-ssao"], "--view ao shows the SSAO pass, which --no-ssao turns off"),
    (["--view", "shadow", "--no-shadows"], "--view shadow shows the shadow lookup, which --no-shadows turns off"),
]

TESSELLATE_CASES = SHARED_CASES + [
    (["--world-tolerance", "0"], "--world-tolerance must be a positive number of scene units"),
    (["--level", "2", "--split", "2"], "--split 2 applies to adaptive tessellation (not with --level)"),
    (["--split", "4"], "--split 4 applies to adaptive tessellation: give a view"),
    # the uniform mode's own split changes nothing either (render refused it; tessellate took it)
    (["--level", "2", "--split", "1"], "--split 1 applies to adaptive tessellation (not with --level)"),
    (["--level", "2", "--split", "auto"], "--split auto applies to adaptive tessellation (not with --level)"),
    (["--split", "1"], "--split 1 applies to adaptive tessellation: give a view"),
]

API_NAMES = ("tolerance_px", "join_tolerance", "ssao_samples", "shadow_size", "highlight_", "curvature_range",
             "the thread count", "azimuth and elevation", "clip plane", "split=", "off_view", "tight_bounds", "level=",
             "view=", "shadows=", "format=")


def _check(capsys, argv, message):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err
    assert not any(name in err for name in API_NAMES), err
    assert "no-such-scene" not in err  # (checked before the scene was read)


@pytest.mark.parametrize("args, message", RENDER_CASES)
def test_render_flags_are_named_as_flags(tmp_path, capsys, args, message):
    out = tmp_path / "x.png"
    _check(capsys, ["render", str(tmp_path / "no-such-scene.bv"), "-o", str(out), "--size", "16x12", *args], message)
    assert not out.exists()


@pytest.mark.parametrize("args, message", TESSELLATE_CASES)
def test_tessellate_flags_are_named_as_flags(tmp_path, capsys, args, message):
    out = tmp_path / "x.obj"
    _check(capsys, ["tessellate", str(tmp_path / "no-such-scene.bv"), "-o", str(out), *args], message)
    assert not out.exists()


def test_size_beyond_the_limit_is_a_usage_error(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["render", "example:teapot", "-o", str(tmp_path / "x.png"), "--size", "20000x10"])
    assert e.value.code == 2
    assert f"--size wants each side from 1 to {bezcore.rendering.MAX_SIDE} pixels" in capsys.readouterr().err


def test_the_api_keeps_its_own_names():
    """The same checks, called by the API, name its keywords."""
    scene = bezcore.load(bezcore.examples.path("teapot"))
    with pytest.raises(ValueError, match="^join_tolerance must be"):
        bezcore.tessellate(scene, level=2, join_tolerance=-1)
    with pytest.raises(ValueError, match="^tolerance must be a positive number of scene units"):
        bezcore.tessellate(scene, tolerance=0.0)
    with pytest.raises(ValueError, match="^highlight_step must be"):
        bezcore.render(scene, 16, 12, view="highlight", highlight_step=-1.0, level=2)
    with pytest.raises(ValueError, match="^curvature_range must be"):
        bezcore.render(scene, 16, 12, view="mean", curvature_range=(2, 1), level=2)


def test_valid_flags_still_render(tmp_path):
    out = tmp_path / "ok.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "24x18", "--threads", "0",
                 "--tolerance", "0.75", "--join-tolerance", "0", "--azimuth", "-10", "--elevation", "5",
                 "--clip", "1,0,0,0"]) == 0
    assert out.exists()
    assert main(["render", "example:teapot", "-o", str(out), "--size", "24x18", "--camera", "-300,0,100,0,0,30,35"]) == 0


def test_what_the_api_takes_the_cli_takes(tmp_path):
    """--threads 0 or less is the default, as set_num_threads has it."""
    for threads in ("-1", "0"):
        assert main(["render", "example:teapot", "-o", str(tmp_path / f"t{threads}.png"), "--size", "16x12",
                     "--level", "2", "--threads", threads]) == 0


def test_a_highlight_line_of_huge_numbers_keeps_its_direction(tmp_path):
    """The norm of (1e308, 1e308, 0) overflowed: the direction came out zero, refused past the
    CLI's check under render's name."""
    from bezcore.highlight_lines import check_light_line

    _, d = check_light_line(((0, 0, 0), (1e308, 1e308, 0)))
    assert np.allclose(d, [2 ** -0.5, 2 ** -0.5, 0])
    assert main(["render", "example:teapot", "-o", str(tmp_path / "h.png"), "--size", "16x12", "--level", "2",
                 "--view", "highlight", "--highlight-line", "0,0,0,1e308,1e308,0"]) == 0


def test_messages_after_the_load_name_no_keyword(tmp_path, capsys, data_dir):
    """What render and tessellate find once the scene is read (the frame's samples against the
    limits, the vertices' rounding against the tolerance) is said in words both the API and the
    CLI share (they said supersample=8 and tolerance_px=0.5)."""
    assert main(["render", "example:teapot", "-o", str(tmp_path / "big.png"), "--size", "4000x3000",
                 "--supersample", "8", "--level", "2"]) == 2
    err = capsys.readouterr().err
    assert "8x8 samples a pixel (32000x24000 samples) has a side over 16384 samples: supersample less" in err
    assert "supersample=" not in err and not any(name in err for name in API_NAMES), err
    far = bezcore.Scene.from_patches(bezcore.load(data_dir / "teapot.bv").buckets[0].points[:1] + 1e5)
    far.save(tmp_path / "far.bv")
    with pytest.warns(bezcore.PrecisionWarning) as caught:
        assert main(["tessellate", str(tmp_path / "far.bv"), "-o", str(tmp_path / "far.obj"), "--tolerance", "0.5",
                     "--azimuth", "30", "--elevation", "40"]) == 0
    said = " ".join(str(w.message) for w in caught)
    assert "px against the tolerance of 0.5 px" in said and "--dtype float64" in said
    assert not any(name in said for name in API_NAMES), said
