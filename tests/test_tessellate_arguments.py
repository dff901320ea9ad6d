"""bezcore.tessellate's arguments: what a mode would ignore is refused, not dropped; flags are
booleans; a uniform mesh past the memory is refused before it is allocated."""
import numpy as np
import pytest

import bezcore
from bezcore.cli import main


@pytest.fixture(scope="module")
def teapot():
    return bezcore.load(bezcore.examples.path("teapot"))


@pytest.mark.parametrize("kw, name", [
    (dict(tolerance_px=0.01), "tolerance_px"),  # each gave the default level-16 mesh without a word
    (dict(off_view="exact"), "off_view"),
    (dict(max_level=2), "max_level"),
    (dict(cull=False), "cull"),
    (dict(two_sided=False), "two_sided"),
    (dict(level=4, max_level=8), "max_level"),
])
def test_what_the_uniform_mode_would_ignore_is_refused(teapot, kw, name):
    with pytest.raises(ValueError, match=f"{name} appl.* to the adaptive mode"):
        bezcore.tessellate(teapot, **kw)


def test_width_and_height_without_a_camera_are_refused(teapot):
    with pytest.raises(ValueError, match="width and height are the camera's image"):
        bezcore.tessellate(teapot, width=0)
    with pytest.raises(ValueError, match="width and height are the camera's image"):
        bezcore.tessellate(teapot, tolerance=0.01, width=640, height=480)


@pytest.mark.parametrize("kw, match", [
    (dict(cull="no"), "cull must be True or False"),  # "no" was taken as true
    (dict(two_sided=None), "two_sided must be True or False"),
    (dict(tolerance=True), "tolerance must be a number"),  # was 1.0
])
def test_flags_are_booleans_and_tolerances_numbers(teapot, kw, match):
    with pytest.raises(TypeError, match=match):
        bezcore.tessellate(teapot, **kw)


def test_the_modes_still_take_their_own_arguments(teapot):
    cam = bezcore.Camera.frame(teapot)
    assert bezcore.tessellate(teapot, cam, 64, 48, tolerance_px=2, cull=False, two_sided=False, off_view="exact",
                              max_level=8).stats["mode"] == "adaptive"
    assert bezcore.tessellate(teapot, tolerance=0.05, max_level=8).stats["mode"] == "adaptive"
    assert len(bezcore.tessellate(teapot, cam, level=3).triangles) == 32 * 18  # a camera with level=: uniform
    assert len(bezcore.tessellate(teapot, level=3, cull=np.True_, two_sided=np.True_).triangles) == 32 * 18


def test_a_uniform_mesh_past_the_memory_is_refused_before_it_is_made(teapot, monkeypatch, tmp_path, capsys):
    from bezcore import memory

    monkeypatch.setattr(memory, "available_memory", lambda: 64 << 20)  # 64 MiB
    with pytest.raises(ValueError, match=r"a uniform mesh of 2,163,200 vertices .* needs about .* GiB; 0.1 GiB is "
                                         "available; lower the level"):
        bezcore.tessellate(teapot, level=259)
    assert len(bezcore.tessellate(teapot, level=16).triangles) == 32 * 512  # small ones as before
    out = tmp_path / "big.ply"
    assert main(["tessellate", "example:teapot", "-o", str(out), "--level", "4096"]) == 2  # was a traceback
    assert "lower the level" in capsys.readouterr().err and not out.exists()


def test_mesh_save_writes_integer_vertices_as_doubles(tmp_path):
    """Only float16 and float32 vertices are written as floats: int64 16777217 was written as
    16777216."""
    v = np.array([[16777217, 0, 0], [0, 1, 0], [0, 0, 1]], np.int64)
    bezcore.Mesh(v, None, np.array([[0, 1, 2]]), None).save(tmp_path / "int.obj")
    assert (tmp_path / "int.obj").read_text().splitlines()[1] == "v 16777217 0 0"


def test_weld_takes_uv_as_a_list():
    m = bezcore.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 0]], None, [[0, 1, 2], [3, 1, 2]], None,
                     uv=[[0, 0], [1, 0], [0, 1], [0, 0]])
    w = m.weld()
    assert len(w.vertices) == 3 and w.uv.shape == (3, 2)


def test_an_evaluation_past_the_memory_is_refused_before_it_is_made(monkeypatch):
    """grid=32768 asks 25 GiB a patch and an output: NumPy's empty arrays promised it, and the
    OOM killer took it back when they were written."""
    from bezcore import memory

    monkeypatch.setattr(memory, "available_memory", lambda: 64 << 20)  # 64 MiB
    net = np.random.default_rng(0).uniform(size=(4, 4, 4, 3))
    with pytest.raises(ValueError, match=r"evaluating 4 patches at 4,000,000 points each needs about 0.4 GiB; "
                                         r"0.1 GiB is available; evaluate fewer patches or points a call"):
        bezcore.evaluate(net, grid=2000)
    with pytest.raises(ValueError, match="needs about 3.1 GiB"):  # (curvature's float64 evaluation behind it)
        bezcore.evaluate(net, grid=2000, curvature=True)
    given = {"points": np.empty((4, 2000, 2000, 3))}  # out= buffers are not made again
    assert bezcore.evaluate(net, grid=2000, out=given).points is given["points"]
    assert bezcore.evaluate(net, grid=100).points.shape == (4, 100, 100, 3)
