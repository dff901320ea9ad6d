"""Uniform tessellation, mesh export and the command line."""
import json
import re
import subprocess
import sys

import numpy as np
import pytest

import bezcore
from bezcore.cli import main
from test_adaptive_tessellation import welded_edge_uses
from test_joined_sides import three_at_a_corner
from test_sub_patches import half_rational_hex


def test_tessellate_teapot(data_dir, tmp_path):
    s = bezcore.load(data_dir / "teapot.bv")
    m = bezcore.tessellate(s, level=8)
    assert m.vertices.shape == (32 * 81, 3) and m.triangles.shape == (32 * 128, 3)
    assert m.patch_ids.min() == 0 and m.patch_ids.max() == 31
    assert np.isfinite(m.normals).all()
    # triangles wind counter-clockwise about the vertex normals
    v = m.vertices[m.triangles]
    face_n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    big = np.linalg.norm(face_n, axis=1) > 1e-6
    assert (np.sum(face_n * m.normals[m.triangles[:, 0]], 1)[big] > 0).mean() > 0.99
    for ext in ("obj", "ply"):
        path = tmp_path / f"teapot.{ext}"
        m.save(path)
        assert path.stat().st_size > 0
    back = bezcore.load(tmp_path / "teapot.obj")
    assert len(back.polyhedra[0].vertices) == len(m.vertices)
    assert np.allclose(back.polyhedra[0].vertices, m.vertices, atol=1e-6)
    assert back.polyhedra[0].face_count == len(m.triangles)
    header = (tmp_path / "teapot.ply").read_bytes()[:300]
    assert b"element face 4096" in header and b"property int patch_id" in header


def test_welded_torus_is_closed(data_dir):
    m = bezcore.tessellate(bezcore.load(data_dir / "tor.bv"), level=12).weld()
    edges = np.sort(np.concatenate([m.triangles[:, [0, 1]], m.triangles[:, [1, 2]], m.triangles[:, [2, 0]]]), 1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all()


@pytest.mark.parametrize("backend", ["cpu", "opencl"])
def test_uniform_grids_close_between_polynomial_and_rational_patches(data_dir, rng, backend):
    """A rational grid's rows along a side of one weight come from the polynomial net of its
    Euclidean points, as the polynomial neighbour's do: closed after welding in float64 too
    (dividing by the rational grid's weight sum left up to 384 edges open at 30 of these levels)."""
    if backend == "opencl" and not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    mixed = half_rational_hex(data_dir, rng)
    for level in (5, 7, 14, 19, 31):
        for dtype in (np.float32, np.float64):
            m = bezcore.tessellate(mixed, level=level, dtype=dtype, backend=backend)
            assert np.all(welded_edge_uses(m) == 2), (level, dtype)
    # the rows replaced lie on the rational surface: its own evaluation there, to rounding
    b = next(b for b in mixed.buckets if b.points.shape[-1] == 4)
    m = bezcore.tessellate(bezcore.Scene.from_patches(b.points), level=9, dtype=np.float64, backend=backend)
    ref = bezcore.evaluate(b.control_points(np.float64), grid=10, dtype=np.float64)  # (a float64 mesh: the float64 net)
    assert np.max(np.abs(m.vertices - ref.points.reshape(-1, 3))) < 1e-12


@pytest.mark.parametrize("backend", ["cpu", "opencl"])
@pytest.mark.parametrize("weight", [3.0, 0.1])
def test_uniform_grids_close_beside_a_side_of_one_weight_that_is_not_a_power_of_two(rng, backend, weight):
    """A bicubic beside a rational one whose shared side has one weight, 3 or 0.1, where x w / w
    is x in float64 (the documented condition, docs/LIMITS.md): closed after welding in float32
    as in float64. Divided in float32 the Euclidean side points missed the neighbour's float32
    points in every such case here."""
    if backend == "opencl" and not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    grid = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    cases = 0
    while cases < 6:
        a = np.concatenate([grid * [1, -1], rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
        a[..., :2] += rng.uniform(-0.05, 0.05, (4, 4, 2))
        a[:, 0, 1] = 0  # the shared side on y = 0
        if not np.array_equal(a[:, 0] * weight / weight, a[:, 0]):
            continue
        cases += 1
        b = np.concatenate([grid, rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
        b[..., :2] += rng.uniform(-0.05, 0.05, (4, 4, 2))
        b[:, 0] = a[:, 0]
        w = rng.uniform(0.5, 2.0, (4, 4))
        w[:, 0] = weight
        scene = bezcore.Scene.from_patches(a[None], np.concatenate([b * w[..., None], w[..., None]], -1)[None])
        for level in (3, 7, 10):
            for dtype in (np.float32, np.float64):
                m = bezcore.tessellate(scene, level=level, dtype=dtype, backend=backend).weld()
                edges, uses = m.edge_uses()
                on = (m.vertices[edges[:, 0], 1] == 0) & (m.vertices[edges[:, 1], 1] == 0)
                assert on.sum() == level and np.all(uses[on] == 2), (level, dtype)


@pytest.mark.parametrize("backend", ["cpu", "opencl"])
def test_uniform_grids_close_where_a_rational_corner_has_three_patches(backend):
    """Rational A's side v = 0 has weight 3 and meets polynomial C; its side u = 0 has weights
    that vary and meets rational B. Their common corner: A's row along C is its Euclidean
    points' (divided in float64), B's grid corner was divided in float32, an ulp apart (a
    review's case). Every rational grid corner is now the float64 division, rounded."""
    if backend == "opencl" and not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    scene = three_at_a_corner(np.array([0.0, 0.0, 0.123456789]))
    ha = next(b for b in scene.buckets if b.points.shape[-1] == 4).points[0]
    c = next(b for b in scene.buckets if b.points.shape[-1] == 3).points[0]
    assert np.array_equal(ha[:, 0, :3] / ha[:, 0, 3:], c[:, -1])  # x w / w is x along A's side
    for level in (2, 4, 7):
        for dtype in (np.float32, np.float64):
            m = bezcore.tessellate(scene, level=level, dtype=dtype, backend=backend).weld()
            _, uses = m.edge_uses()
            assert np.sum(uses == 1) == 8 * level, (level, dtype)  # the outline of the three, nothing inside


def test_uniform_grid_rows_keep_their_sides_beside_points_beyond_float32():
    """A rational net whose inner Euclidean point lies beyond float32's range (x w = 1e31, w =
    1e-8): its float32 rows along a side of weight 3 are still its side points' polynomial curve
    (the whole net had to be finite before, and the side stayed open)."""
    rng = np.random.default_rng(4)
    grid = np.stack(np.meshgrid(np.arange(4) / 3, np.arange(4) / 3, indexing="ij"), -1)
    while True:
        a = np.concatenate([grid * [1, -1], rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
        a[:, 0, 1] = 0  # the shared side on y = 0
        if np.array_equal(a[:, 0] * 3 / 3, a[:, 0]):
            break
    b = np.concatenate([grid, rng.uniform(-0.2, 0.2, (4, 4, 1))], -1)
    b[:, 0] = a[:, 0]
    w = np.full((4, 4), 1.0)
    w[:, 0] = 3.0
    hb = np.concatenate([b * w[..., None], w[..., None]], -1)
    hb[2, 2] = (1e31, 1e31, 1e31, 1e-8)  # Euclidean 1e39
    scene = bezcore.Scene.from_patches(a[None], hb[None])
    for level in (3, 5, 6, 7):
        m = bezcore.tessellate(scene, level=level).weld()
        edges, uses = m.edge_uses()
        on = (m.vertices[edges[:, 0], 1] == 0) & (m.vertices[edges[:, 1], 1] == 0)
        assert on.sum() == level and np.all(uses[on] == 2), level


def test_mixed_scene_and_group_hints(data_dir):
    m = bezcore.tessellate(bezcore.load(data_dir / "tp_poly.bv"), level=4)
    # one (2,2) patch: 32 triangles; two polyhedra with 3 quads each: 12 triangles
    assert len(m.triangles) == 32 + 12
    s = bezcore.loads("group 1 fine #3\n4 1\n0 0 0 1 0 0 0 1 0 1 1 0\n")
    assert len(bezcore.tessellate(s).triangles) == 2 * 8 * 8
    # #0 is one segment a side (2^0; it was taken as no hint, 16), #12 is capped at 2^10
    for hint, segments in ((0, 1), (12, 1024)):
        s = bezcore.loads(f"group 1 g #{hint}\n4 1\n0 0 0 1 0 0 0 1 0 1 1 0\n")
        assert len(bezcore.tessellate(s).triangles) == 2 * segments * segments, hint
    tri = bezcore.tessellate(bezcore.load(data_dir / "tri1.bv"), level=4)
    assert len(tri.triangles) == 3 * 16


def test_cli_tessellate_and_info(tmp_path, capsys):
    out = tmp_path / "teapot.ply"
    assert main(["tessellate", "example:teapot", "-o", str(out), "--level", "6", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["triangles"] == 32 * 72 and out.exists()
    assert main(["info", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["simd"] in d["simd_supported"] and "opencl" in d
    assert main(["inspect", "example:tp_poly", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["patches"] == 3


def test_cli_tessellate_weld(data_dir, tmp_path, capsys):
    # the torus welded from a view is closed (every edge twice: the file's mesh has the torus's
    # Euler characteristic, V = T / 2); the teapot keeps its open rims
    out = tmp_path / "tor.obj"
    assert main(["tessellate", str(data_dir / "tor.bv"), "-o", str(out), "--azimuth", "30", "--elevation", "20",
                 "--weld", "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert stats["open_edges"] == 0 and stats["edges_over_two"] == 0
    assert stats["vertices"] < stats["welded_from"] and 2 * stats["vertices"] == stats["triangles"]
    back = bezcore.load(out).polyhedra[0]
    assert len(back.vertices) == stats["vertices"] and back.face_count == stats["triangles"]
    # the teapot at level 6: open (its rims), 24 triangles of no area beside its collapsed sides
    # dropped, its lid's sides lying along grid lines of the patches below (edges of four
    # triangles), and creases where its patches meet at an angle
    assert main(["tessellate", "example:teapot", "-o", str(tmp_path / "t.ply"), "--level", "6", "--weld",
                 "--json"]) == 0
    stats = json.loads(capsys.readouterr().out)
    assert (stats["welded_from"], stats["triangles"], stats["dropped_triangles"]) == (32 * 49, 32 * 72 - 24, 24)
    assert stats["open_edges"] > 0 and stats["edges_over_two"] == 8 and stats["creases"] > 0
    assert main(["tessellate", "example:teapot", "-o", str(tmp_path / "t.ply"), "--level", "6", "--weld"]) == 0
    text = capsys.readouterr().out
    assert "welded from 1568 vertices" in text and "24 triangles of no area dropped" in text
    assert "8 of more than two" in text and "a crease" in text
    assert main(["tessellate", "example:teapot", "-o", str(tmp_path / "t.ply"), "--level", "6", "--json"]) == 0
    assert "open_edges" not in json.loads(capsys.readouterr().out)


def test_cli_reports_parse_errors(tmp_path, capsys):
    bad = tmp_path / "bad.bv"
    bad.write_text("4 3\n1 2 x\n")
    assert main(["tessellate", str(bad), "-o", str(tmp_path / "x.ply")]) == 2
    err = capsys.readouterr().err
    assert f"{bad}:2:5: expected" in err


def test_python_dash_m():
    out = subprocess.run([sys.executable, "-m", "bezcore", "info"], capture_output=True, text=True, check=True)
    assert out.stdout.startswith("bezcore ")


def test_uniform_float64_mesh_is_the_float64_evaluation(data_dir):
    """dtype=np.float64 evaluates the file's float64 points: the float32 copy it took before
    moved the teapot's vertices by up to 6.7e-7 and refused coordinates beyond float32's range
    (docs/LIMITS.md: a uniform float64 mesh is not bound to it)."""
    for name in ("teapot", "tor"):  # polynomial; rational (its sides of one weight evaluated again)
        s = bezcore.load(data_dir / f"{name}.bv")
        (b,) = s.buckets
        m = bezcore.tessellate(s, level=7, dtype=np.float64)
        ref = bezcore.evaluate(b.control_points(np.float64), grid=8, dtype=np.float64).points.reshape(-1, 3)
        if name == "teapot":
            # but for the rows along sides collapsed to a point (the lid's pole), which are that
            # point exactly (the grid's sum of equal points can miss it by an ulp)
            pole = np.zeros(len(ref), bool)
            pts = b.control_points(np.float64)
            for p in range(b.count):
                for side, row in ((pts[p, :, 0], np.s_[:, 0]), (pts[p, :, -1], np.s_[:, -1]),
                                  (pts[p, 0, :], np.s_[0, :]), (pts[p, -1, :], np.s_[-1, :])):
                    if np.all(side == side[0]):
                        grid = np.arange(64).reshape(8, 8)[row] + 64 * p
                        pole[grid] = True
                        assert np.all(m.vertices[grid] == side[0])
            assert pole.sum() == 4 * 8 and np.array_equal(m.vertices[~pole], ref[~pole])  # (the lid's 4 patches)
            assert np.max(np.abs(m.vertices - ref)) < 1e-15 * np.max(np.abs(ref))
        else:
            assert np.max(np.abs(m.vertices - ref)) <= 1e-14 * np.max(np.abs(ref))
        coarse = bezcore.evaluate(b.control_points(np.float32), grid=8, dtype=np.float64).points.reshape(-1, 3)
        assert np.max(np.abs(coarse - ref)) > 1e-9 * np.max(np.abs(ref))  # (the float32 copy is another net)
    net = np.zeros((1, 4, 4, 3))
    for i in range(4):
        for j in range(4):
            net[0, i, j] = (i * 1e39, j * 1e39, (i * j % 3) * 1e39)
    big = bezcore.Scene.from_patches(net)
    m = bezcore.tessellate(big, level=4, dtype=np.float64)
    assert np.array_equal(m.vertices, bezcore.evaluate(net, grid=5, dtype=np.float64).points.reshape(-1, 3))
    with pytest.raises(bezcore.EvaluationError, match="float32"):
        bezcore.tessellate(big, level=4)


def test_cli_tessellate_refuses_what_it_cannot_do(tmp_path, capsys):
    """An output that cannot be written, a size that is not positive, and view settings without
    a view: a one-line error and exit code 2 (a traceback or a silently ignored flag before)."""
    assert main(["tessellate", "example:teapot", "-o", str(tmp_path / "no" / "t.obj"), "--level", "2"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bezcore: error: cannot write") and "t.obj" in err and "Traceback" not in err
    for size in ("0x0", "5x0", "-3x4"):
        with pytest.raises(SystemExit) as e:
            main(["tessellate", "example:tor", "-o", str(tmp_path / "t.obj"), "--tolerance", "1", f"--size={size}"])
        assert e.value.code == 2 and "each side from 1 to" in capsys.readouterr().err
    for flags in (["--size", "64x48"], ["--no-cull"], ["--off-view", "exact"], ["--no-tight-bounds"]):
        for mode in ([], ["--level", "3"], ["--world-tolerance", "0.1"]):
            assert main(["tessellate", "example:tor", "-o", str(tmp_path / "t.obj"), *mode, *flags]) == 2
            err = capsys.readouterr().err
            assert f"{flags[0].replace('--no-tight', '--[no-]tight')} applies to a view: give --tolerance" in err, err
    assert not (tmp_path / "t.obj").exists()
    assert main(["tessellate", "example:tor", "-o", str(tmp_path / "t.obj"), "--size", "64x48", "--no-cull",
                 "--azimuth", "30"]) == 0  # with a view they apply


def test_cli_render_numbers_frames_in_the_file_name(tmp_path, capsys):
    """A turntable's frames are numbered in the file's name, not in a directory's that has a
    dot, and without a suffix they are PNG; --camera (one fixed view) is refused with --frames."""
    (tmp_path / "out.d").mkdir()
    assert main(["render", "example:tor", "-o", str(tmp_path / "out.d" / "img"), "--frames", "2", "--size", "16x12",
                 "--no-ssao", "--no-shadows"]) == 0
    assert sorted(p.name for p in (tmp_path / "out.d").iterdir()) == ["img_0000.png", "img_0001.png"]
    assert main(["render", "example:tor", "-o", str(tmp_path / "c.png"), "--frames", "2",
                 "--camera", "5,0,2,0,0,0"]) == 2
    assert "--camera" in capsys.readouterr().err and not (tmp_path / "c_0000.png").exists()


def test_render_refuses_tessellation_settings_it_would_not_use(data_dir):
    """level= with a given mesh, tolerance_px= with level= or a mesh: refused, as split= and the
    others are (they were dropped silently)."""
    scene = bezcore.load(data_dir / "tor.bv")
    mesh = bezcore.tessellate(scene, level=4)
    for kw in (dict(mesh=mesh, level=8), dict(level=4, tolerance_px=2.0), dict(mesh=mesh, tolerance_px=0.25)):
        with pytest.raises(ValueError, match="level=|tolerance_px="):
            bezcore.render(scene, 16, 12, ssao=False, shadows=False, **kw)
    with pytest.raises(ValueError, match="tolerance_px="):
        bezcore.render(mesh, 16, 12, tolerance_px=2.0)
    bezcore.render(scene, 16, 12, ssao=False, shadows=False, level=4, tolerance_px=0.5)  # (the default: fine)


def test_camera_views_at_any_finite_scale():
    """Eye and target 1e-200 apart, or 1e200: a finite view matrix (the squared length left
    float64's range and gave NaN: a silent 16-triangle mesh); a difference beyond float64's range
    is refused."""
    for eye, target in (((1e-200, 0, 0), (0, 0, 0)), ((1e200, 3e199, -2e199), (0, 0, 0)), ((5, 1e-300, 3), (0, 0, 0))):
        v = bezcore.Camera(eye, target).view_matrix()
        assert np.all(np.isfinite(v))
        d = np.subtract(target, eye) / np.max(np.abs(np.subtract(target, eye)))
        np.testing.assert_allclose(-v[2, :3], d / np.linalg.norm(d), rtol=1e-15)
    with pytest.raises(ValueError, match="target - eye"):
        bezcore.Camera((1e308, 0, 0), (-1e308, 0, 0))


def test_an_adaptive_view_refuses_a_camera_beyond_2_500(data_dir):
    """A camera 1e300 away: the view's distances overflowed when squared (the near plane became
    infinite: 16 triangles, silently, and overflow warnings); refused. At 1e150 the torus is a
    speck: the coarsest mesh, no warning."""
    import warnings

    s = bezcore.load(data_dir / "tor.bv")
    with pytest.raises(ValueError, match="2\\^500"):
        bezcore.tessellate(s, bezcore.Camera((1e300, 0, 0), (0, 0, 0)), 64, 48)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = bezcore.tessellate(s, bezcore.Camera((1e150, 0, 0), (0, 0, 0)), 64, 48)
    assert m.stats["uniform_level"] == 1 and m.stats["max_level"] == 1


def test_weld_and_edge_uses_refuse_indices_beyond_the_vertices():
    m = bezcore.Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2], [0, 1, 3]], np.int32), np.zeros(2, np.int32))
    for f in (m.weld, m.edge_uses):
        with pytest.raises(ValueError, match=r"triangle 1 is \[0, 1, 3\]"):
            f()


def test_cli_tessellate_writes_float64_meshes(tmp_path):
    """--dtype float64: the float64 mesh, written as doubles (the PrecisionWarning's advice can
    be taken on the command line)."""
    from test_mesh_save import read_ply

    for dtype, ply in (("float64", "<f8"), ("float32", "<f4")):
        out = tmp_path / f"t{dtype}.ply"
        assert main(["tessellate", "example:teapot", "-o", str(out), "--level", "3", "--dtype", dtype]) == 0
        v = read_ply(out)["vertex"]
        ref = bezcore.tessellate(bezcore.load(bezcore.examples.path("teapot")), level=3, dtype=np.dtype(dtype))
        assert v.dtype["x"] == np.dtype(ply) and np.array_equal(np.stack([v["x"], v["y"], v["z"]], 1), ref.vertices)


def test_output_names_are_checked_before_the_work(tmp_path, monkeypatch, capsys):
    """tessellate -o x.stl failed after tessellating, render -o r.xyz after rendering (with
    Pillow's "unknown file extension" that named no file); -o r without a suffix failed for one
    frame but was PNG with --frames. The name is checked first (nothing is loaded), and a
    name without a suffix is PNG either way."""
    import bezcore.cli as cli
    loads = []
    real = cli.load
    monkeypatch.setattr(cli, "load", lambda *a, **k: loads.append(a) or real(*a, **k))
    for argv, what in ((["tessellate", "example:tor", "-o", str(tmp_path / "t.stl"), "--level", "2"], "t.stl'.*.obj or .ply"),
                       (["render", "example:tor", "-o", str(tmp_path / "r.xyz"), "--size", "16x12"], "r.xyz'.*'.xyz'")):
        assert main(argv) == 2
        assert re.search(what, capsys.readouterr().err)
    assert loads == [] and list(tmp_path.iterdir()) == []
    assert main(["render", "example:tor", "-o", str(tmp_path / "r"), "--size", "16x12", "--level", "2"]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.png"]


def test_cli_output_folders_are_checked_before_the_work(tmp_path, capsys):
    from bezcore.cli import main

    for command, name in (("tessellate", "a.obj"), ("render", "a.png")):
        assert main([command, "example:teapot", "-o", str(tmp_path / "no" / name)]) == 2
        assert "no folder" in capsys.readouterr().err


def test_cli_warnings_are_one_line_and_a_closed_pipe_is_quiet(tmp_path, capsys, monkeypatch):
    import sys
    import warnings

    from bezcore import cli

    before = warnings.formatwarning
    seen = []
    monkeypatch.setattr(cli, "cmd_info", lambda args: seen.append(warnings.formatwarning(
        "far from the origin", UserWarning, "adaptive.py", 1)) or 0)
    assert cli.main(["info"]) == 0
    assert seen == ["bezcore: warning: far from the origin\n"]  # (was Python's file, line and source)
    assert warnings.formatwarning is before  # the process's own again

    class ClosedPipe:
        def write(self, text):
            raise BrokenPipeError(32, "Broken pipe")

        def flush(self):
            pass

        def fileno(self):
            raise ValueError("no descriptor")

    monkeypatch.setattr(sys, "stdout", ClosedPipe())
    monkeypatch.setattr(cli, "cmd_info", lambda args: print("x" * 100) or 0)
    assert cli.main(["info"]) == 141  # (was "bezcore: error: [Errno 32] Broken pipe", status 2)
    assert capsys.readouterr().err == ""
