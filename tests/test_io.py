"""Loading every shipped .bv file with the counts the files really hold; OBJ/OFF; arrays API."""
import os

import numpy as np
import pytest

import bezcore
from bezcore import PatchKind


def kinds(scene):
    return {(b.kind, b.degree): b.count for b in scene.buckets}


def test_teapot(data_dir):
    s = bezcore.load(data_dir / "teapot.bv")
    assert len(s) == 32
    assert kinds(s) == {(PatchKind.TENSOR, (3, 3)): 32}
    pts = s.buckets[0].points
    assert pts.shape == (32, 4, 4, 3) and pts.dtype == np.float64
    # patches 29-32 (1-based) have one boundary row collapsed to a single point
    for p in range(28, 32):
        rows = [np.ptp(pts[p, a], axis=0).max() for a in (0, 3)]
        cols = [np.ptp(pts[p, :, b], axis=0).max() for b in (0, 3)]
        assert min(rows + cols) == 0.0
    for p in range(28):
        rows = [np.ptp(pts[p, a], axis=0).max() for a in (0, 3)]
        cols = [np.ptp(pts[p, :, b], axis=0).max() for b in (0, 3)]
        assert min(rows + cols) > 0.0


def test_torus(data_dir):
    s = bezcore.load(data_dir / "tor.bv")
    assert len(s) == 8
    assert kinds(s) == {(PatchKind.RATIONAL, (2, 3)): 8}
    assert s.buckets[0].points.shape == (8, 3, 4, 4)
    assert s.buckets[0].rational


def test_small_files(data_dir):
    tri = bezcore.load(data_dir / "tri1.bv")
    assert len(tri) == 3 and kinds(tri) == {(PatchKind.TRIANGLE, 3): 3}
    assert tri.buckets[0].points.shape == (3, 10, 3)
    cube = bezcore.load(data_dir / "cube.bv")
    assert len(cube) == 1 and not cube.buckets
    (poly,) = cube.polyhedra
    assert poly.vertices.shape == (8, 3) and poly.face_count == 6
    assert all(len(f) == 4 for f in poly.faces)
    hexs = bezcore.load(data_dir / "hex.bv")
    assert len(hexs) == 6 and kinds(hexs) == {(PatchKind.TENSOR_GENERAL, (2, 2)): 6}
    tp = bezcore.load(data_dir / "tp2x1.bv")
    assert len(tp) == 1 and kinds(tp) == {(PatchKind.TENSOR_GENERAL, (1, 2)): 1}
    assert tp.buckets[0].points.shape == (1, 2, 3, 3)
    # row-major, rows with u: the second row starts at (2, -2, 0)
    assert tp.buckets[0].points[0, 1, 0].tolist() == [2, -2, 0]


def test_groups(data_dir):
    s = bezcore.load(data_dir / "tp_poly.bv")
    assert len(s) == 3
    assert [(g.name, g.color, g.subdivision) for g in s.groups] == [("surface", 5, None), ("cube", 0, None)]
    (b,) = s.buckets
    assert b.degree == (2, 2) and b.group.tolist() == [0]
    assert [p.group for p in s.polyhedra] == [1, 1]
    assert [p.face_count for p in s.polyhedra] == [3, 3]
    assert [p.patch_index for p in s.polyhedra] == [1, 2]


def test_cubeg2(data_dir):
    s = bezcore.load(data_dir / "cubeg2.bv")
    assert len(s) == 96
    assert kinds(s) == {(PatchKind.TENSOR, (3, 3)): 24, (PatchKind.TENSOR_GENERAL, (5, 4)): 48,
                        (PatchKind.TENSOR, (4, 4)): 24}
    order = np.concatenate([b.patch_index for b in s.buckets])
    assert sorted(order.tolist()) == list(range(96))


def test_group_hint_and_pn_kinds():
    text = """group 3 body #4
9 1 1
0 0 0  1 0 0  0 1 0
0 0 1  0 0 1  0 0 1
Group 7 lid
10 1 1 1 1
0 0 0  0 1 0  1 0 0  1 1 0
0 0 1  0 0 1  0 0 1  0 0 1
"""
    s = bezcore.loads(text)
    assert [(g.name, g.color, g.subdivision) for g in s.groups] == [("body", 3, 4), ("lid", 7, None)]
    tri, quad = s.buckets
    assert tri.kind == PatchKind.PN_TRIANGLE and tri.degree == 1 and tri.normal_degree == 1
    assert tri.normals.shape == (1, 3, 3)
    assert quad.kind == PatchKind.PN_QUAD and quad.degree == (1, 1) and quad.normal_degree == (1, 1)
    assert quad.normals.shape == (1, 2, 2, 3)
    assert tri.group.tolist() == [0] and quad.group.tolist() == [1]


def test_arrays_are_views_not_copies(data_dir):
    s = bezcore.load(data_dir / "teapot.bv")
    p = s.buckets[0].points
    assert not p.flags.owndata and p.flags.c_contiguous
    assert s.buckets[0].control_points(np.float64) is p
    assert s.buckets[0].control_points(np.float32) is s.buckets[0].control_points(np.float32)


def test_bounds(data_dir):
    lo, hi = bezcore.load(data_dir / "cube.bv").bounds()
    assert lo.tolist() == [-1, -1, -1] and hi.tolist() == [1, 1, 1]
    lo, hi = bezcore.load(data_dir / "tor.bv").bounds()
    assert np.allclose(lo, [-3, -3, -2], atol=1e-4) and np.allclose(hi, [3, 3, 2], atol=1e-4)


def test_bounds_hold_rational_patches_with_weights_not_all_positive(rng):
    # The evaluator takes inner weights <= 0 while the weight function stays positive; the
    # surface can then leave the box of the Euclidean control points (16 of 200 random bicubics
    # with one inner weight in -2.5 to -0.1 did before), so bounds() takes the
    # control points of positive-weight pieces. Checked against dense float64 samples.
    from bezcore.evaluation import evaluate

    def bicubic(inner_weight, inner_point):
        net = np.concatenate([rng.normal(0, 1, (4, 4, 3)), np.ones((4, 4, 1))], -1)
        w = rng.uniform(0.5, 2, (4, 4))
        w[1, 2] = inner_weight
        net[..., :3] *= w[..., None]
        net[..., 3] = w
        if inner_point is not None:
            net[1, 2, :3] = inner_point  # with weight 0: a direction, a point at infinity
        return net

    left_before = 0
    for k in range(80):
        net = bicubic(-rng.uniform(0.1, 2.5), None) if k % 2 else bicubic(0.0, rng.normal(0, 3, 3))
        try:
            p = evaluate(net, grid=65, dtype=np.float64).points.reshape(-1, 3)
        except bezcore.EvaluationError:
            continue  # a weight function that vanishes: nothing to bound
        lo, hi = bezcore.Scene.from_patches(net[None]).bounds()
        assert np.all(p >= lo - 1e-12 * np.abs(lo)) and np.all(p <= hi + 1e-12 * np.abs(hi)), k
        euclid = net[..., :3].reshape(-1, 3) / np.where(net[..., 3:] == 0, 1, net[..., 3:]).reshape(-1, 1)
        left_before += bool(np.any(p < euclid.min(0)) or np.any(p > euclid.max(0)))
    assert left_before > 0  # the case the pieces are for does occur among these nets
    # a weight function that changes sign is refused, as by the evaluator
    sign_change = bicubic(1.0, None)
    sign_change[..., 3] = np.linspace(-1, 1, 4)[:, None]
    with pytest.raises(bezcore.EvaluationError, match="changes sign"):
        bezcore.Scene.from_patches(sign_change[None]).bounds()
    # a weight function negative on the domain is the same surface as its negative, also with
    # a zero or positive inner weight (its pieces have negative weights: not a sign change)
    for inner in (0.0, -0.2):
        net = bicubic(inner, rng.normal(0, 1, 3) if inner == 0 else None)
        p = evaluate(net, grid=65, dtype=np.float64).points.reshape(-1, 3)
        lo, hi = bezcore.Scene.from_patches(net[None]).bounds()
        nlo, nhi = bezcore.Scene.from_patches(-net[None]).bounds()
        assert np.array_equal(lo, nlo) and np.array_equal(hi, nhi)
        assert np.all(p >= lo - 1e-12 * np.abs(lo)) and np.all(p <= hi + 1e-12 * np.abs(hi))


def test_from_patches(rng):
    a = rng.standard_normal((2, 3, 4, 3))
    t = rng.standard_normal((1, 10, 3))
    s = bezcore.Scene.from_patches(a, t, groups=["quads", "tris"])
    assert len(s) == 3
    assert [(b.kind, b.degree) for b in s.buckets] == [(PatchKind.TENSOR_GENERAL, (2, 3)), (PatchKind.TRIANGLE, 3)]
    assert [g.name for g in s.groups] == ["quads", "tris"]
    assert np.array_equal(s.buckets[0].points, a)
    with pytest.raises(ValueError):
        bezcore.Scene.from_patches(rng.standard_normal((1, 7, 3)))
    with pytest.raises(ValueError):
        bezcore.Scene.from_patches(np.full((1, 2, 2, 3), np.nan))


def test_obj_and_off(tmp_path):
    obj = tmp_path / "quad.obj"
    obj.write_text("# a quad and a triangle\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng first\nf 1 2 3 4\ng second\nf -4 -2 -1\n")
    s = bezcore.load(obj)
    assert [g.name for g in s.groups] == ["first", "second"]
    assert [p.face_count for p in s.polyhedra] == [1, 1]
    # each group holds the vertices its faces use, in file order (not a copy of all of them)
    assert s.polyhedra[1].faces[0].tolist() == [0, 1, 2]
    assert s.polyhedra[1].vertices.tolist() == [[0, 0, 0], [1, 1, 0], [0, 1, 0]]
    assert len(s.polyhedra[0].vertices) == 4
    off = tmp_path / "tri.off"
    off.write_text("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    s = bezcore.load(off)
    assert s.polyhedra[0].faces[0].tolist() == [0, 1, 2]
    # format= overrides the extension
    other = tmp_path / "tri.txt"
    other.write_text(off.read_text())
    assert bezcore.load(other, format="off").polyhedra[0].face_count == 1


def test_byte_order_mark_and_off_comments(tmp_path):
    """A UTF-8 byte order mark (Windows editors write one) is skipped by every reader: before, it
    glued itself to the first token, so a .bv or OFF file failed at 1:1 and an OBJ file silently
    lost its first vertex (an unknown keyword), every face index then pointing one vertex on.
    OFF's '#' comments (Geomview's format has them) are read as space."""
    bom = b"\xef\xbb\xbf"
    obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
    plain, marked = tmp_path / "plain.obj", tmp_path / "marked.obj"
    plain.write_bytes(obj)
    marked.write_bytes(bom + obj)
    a, b = bezcore.load(plain), bezcore.load(marked)
    np.testing.assert_array_equal(b.polyhedra[0].vertices, a.polyhedra[0].vertices)
    assert b.polyhedra[0].faces[1].tolist() == [1, 3, 2]
    bv = tmp_path / "marked.bv"
    bv.write_bytes(bom + b"4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 1\n")
    assert len(bezcore.load(bv)) == 1
    off = tmp_path / "commented.off"
    off.write_bytes(bom + b"# made by hand\nOFF # header\n# counts next\n3 1 0\n0 0 0 # the origin\n1 0 0\n0 1 0\n"
                    b"3 0 1 2 # a face\n")
    s = bezcore.load(off)
    np.testing.assert_array_equal(s.polyhedra[0].vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert s.polyhedra[0].faces[0].tolist() == [0, 1, 2]
    bad = tmp_path / "bad.off"
    bad.write_bytes(b"OFF\n# c\n3 1 0\n0 0 x\n")
    with pytest.raises(bezcore.ParseError) as info:
        bezcore.load(bad)
    assert (info.value.line, info.value.column) == (4, 5)
    coff = tmp_path / "c.off"
    coff.write_bytes(b"COFF\n3 1 0\n")
    with pytest.raises(bezcore.ParseError, match="COFF, NOFF and the other variants are not read"):
        bezcore.load(coff)


TRIANGLE_OBJ = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


@pytest.mark.parametrize("text, line, column, expected", [
    # a mistyped keyword was read past, so its vertex vanished and every later index shifted
    (TRIANGLE_OBJ + "vv 1 1 0\nf 1 2 3\n", 4, 1, "an OBJ statement: v, f, g, o"),
    (TRIANGLE_OBJ + "F 1 2 3\n", 4, 1, "an OBJ statement"),
    # free-form geometry is OBJ's own Bezier surfaces: refused by name, not dropped
    (TRIANGLE_OBJ + "f 1 2 3\ncstype bezier\ndeg 3 3\n", 5, 1, "free-form curves and surfaces are not read"),
    (TRIANGLE_OBJ + "call other.obj\n", 4, 1, "not followed"),
    (TRIANGLE_OBJ + "f 1/x 2 3\n", 4, 3, "a face corner i, i/t, i//n or i/t/n"),
    (TRIANGLE_OBJ + "f 1/1/ 2 3\n", 4, 3, "a face corner"),
    (TRIANGLE_OBJ + "f 1/0 2 3\n", 4, 3, "a face corner"),
    (TRIANGLE_OBJ + "f 1 2\n", 4, 6, "at least 3 vertices"),
    ("v 0 0 0 x\n", 1, 9, "a vertex's w or colour"),
    ("v 0 0 0 1 2 3 4 5\n", 1, 17, "at most 4 numbers"),
])
def test_obj_statements_refused(text, line, column, expected):
    with pytest.raises(bezcore.ParseError) as info:
        bezcore.loads(text, format="obj", path="m.obj")
    assert (info.value.line, info.value.column) == (line, column), str(info.value)
    assert expected in info.value.expected


def test_obj_statements_read_past_and_corner_forms():
    """What a polygon mesh from Blender, MeshLab or 3ds Max holds besides v and f (texture
    coordinates, normals, smoothing groups, materials, lines, trailing comments, vertex colours)
    is read past; the four corner forms give the same face."""
    text = ("mtllib m.mtl\no thing\nv 0 0 0 0.5 0.5 0.5\nv 1 0 0 1\nv 0 1 0 # apex\nvt 0 0\nvt 1 0\nvn 0 0 1\n"
            "usemtl red\ns 1\nf 1/1 2//1 3/2/1 # corners\nl 1 2\np 3\nf -3 -2 -1\n")
    s = bezcore.loads(text, format="obj", path="m.obj")
    np.testing.assert_array_equal(s.polyhedra[0].vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0]])
    assert [f.tolist() for f in s.polyhedra[0].faces] == [[0, 1, 2], [0, 1, 2]]


def test_off_counts_first_colours_and_extra_faces():
    """Geomview's OFF: the keyword is optional and a face may end in a colour of up to four
    numbers. A face past the header's count was dropped without a word; it is an error now."""
    s = bezcore.loads("3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 0.5 0.5 0.5 1\n", format="off", path="m.off")
    assert s.polyhedra[0].faces[0].tolist() == [0, 1, 2]
    body = "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2"
    for tail, (line, column), expected in (
            ("\n3 2 1 0\n", (7, 1), "the end of the file after the 1 faces the header counts"),
            (" red\n", (6, 9), "a face's colour"),
            (" 1 2 3 4 5\n", (6, 17), "at most 4 numbers")):
        with pytest.raises(bezcore.ParseError) as info:
            bezcore.loads(body + tail, format="off", path="m.off")
        assert (info.value.line, info.value.column) == (line, column) and expected in info.value.expected


def test_names_and_paths_that_are_not_utf8(tmp_path):
    """A Latin-1 group name (older CAD exports) raised UnicodeDecodeError with no path or line,
    and so did a file name that is not UTF-8 (bytes, or the str os.fsdecode makes of it). Names
    are UTF-8 where they are, else Latin-1, byte for character; paths as the file system has them."""
    (tmp_path / "latin1.bv").write_bytes(b"group 1 caf\xe9\n4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n")
    (tmp_path / "latin1.obj").write_bytes(b"v 0 0 0\nv 1 0 0\nv 0 1 0\ng Fl\xe4che\nf 1 2 3\n")
    (tmp_path / "utf8.bv").write_bytes("group 1 café\n4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n".encode())
    assert bezcore.load(tmp_path / "latin1.bv").groups[0].name == "café"
    assert bezcore.load(tmp_path / "utf8.bv").groups[0].name == "café"
    assert bezcore.load(tmp_path / "latin1.obj").groups[0].name == "Fläche"
    odd = bytes(tmp_path) + b"/bad\xffname.bv"
    open(odd, "wb").write(b"4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n")
    for p in (odd, os.fsdecode(odd)):
        scene = bezcore.load(p)
        assert len(scene) == 1 and scene.source == os.fsdecode(odd)
    with pytest.raises(bezcore.ParseError) as e:
        bezcore.load(bytes(tmp_path) + b"/missing\xff.bv")
    assert e.value.path == os.fsdecode(bytes(tmp_path) + b"/missing\xff.bv")
    assert "No such file or directory" in str(e.value)


def test_what_cannot_be_read_is_named(tmp_path):
    """A directory read as a file of 2^63 - 1 bytes; devices would be read without end
    (/dev/zero). Both are refused before opening, saying what they are (pipes are read:
    tests/test_load_pipes.py)."""
    (tmp_path / "d.bv").mkdir()
    for path, what in ((tmp_path / "d.bv", "found a directory"), ("/dev/zero", "found a character device")):
        with pytest.raises(bezcore.ParseError, match=what):
            bezcore.load(path, format="bv")


def test_obj_groups_hold_the_vertices_they_use():
    """Every group's polyhedron held a copy of all vertices read so far: 499 groups of a
    250,000-vertex file took 2 GB and were refused over the value budget. Now each holds what
    its faces use (a vertex two groups share, in both), the same surface."""
    n = 60
    lines = [f"v {i} {j} {i * j}" for i in range(n) for j in range(n)]
    for i in range(n - 1):
        lines += [f"g strip{i}"] + [f"f {i*n+j+1} {i*n+j+2} {i*n+j+n+2} {i*n+j+n+1}" for j in range(n - 1)]
    # (within a budget of 100,000 numbers: the copies took 59 x 10,800)
    s = bezcore.loads("\n".join(lines) + "\n", "obj", max_values=100_000)
    assert len(s.polyhedra) == n - 1 and all(len(p.vertices) == 2 * n for p in s.polyhedra)
    for i, p in enumerate(s.polyhedra):  # the faces name the same positions as the file's indices
        for j, f in enumerate(p.faces):
            k = [i * n + j, i * n + j + 1, i * n + j + n + 1, i * n + j + n]
            assert p.vertices[f].tolist() == [[q // n, q % n, (q // n) * (q % n)] for q in k]


@pytest.mark.parametrize("text, fmt, line, column", [
    ("4 1\n+-1 0 0\n1 0 0\n0 1 0\n1 1 0\n", "bv", 2, 1),      # strtod refuses "+-1"; it was read as -1
    ("4 1\n++1 0 0\n1 0 0\n0 1 0\n1 1 0\n", "bv", 2, 1),
    ("v +-1 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj", 1, 3),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 +-0 1 2\n", "off", 6, 3),  # an index too
    ("v 1 2\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "obj", 1, 6),        # was found on line 2
    ("4 1\r0 0 0\r1 0 0\r0 1 x\r", "bv", 4, 5),                  # lines ended by CR alone
    ("OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n", "off", 2, 3),          # no face: an empty scene, which .bv and OBJ refuse
])
def test_signs_and_line_ends_where_they_are(text, fmt, line, column):
    with pytest.raises(bezcore.ParseError) as e:
        bezcore.loads(text, fmt)
    assert (e.value.line, e.value.column) == (line, column), str(e.value)


def test_lines_ended_by_cr_alone():
    """Old Mac text: a group line swallowed the rest of the file, every error said line 1."""
    s = bezcore.loads("group 1 a\r4 1\r+0 0 0\r1 0 0\r0 1 0\r1 1 0\rgroup 2 b\r")
    assert [g.name for g in s.groups] == ["a", "b"] and len(s) == 1
    assert s.buckets[0].points[0, 0, 0].tolist() == [0, 0, 0]
    assert len(bezcore.loads("v 0 0 0\rv 1 0 0\rv 0 1 0\rf 1 2 3\r", "obj").polyhedra[0].vertices) == 3


@pytest.mark.parametrize("shape", [(0, 3, 3, 4), (0, 4, 4, 3), (0, 10, 3), (0, 10, 4)],
                         ids=["rational", "tensor", "triangle", "rational-triangle"])
def test_an_empty_bucket_changes_nothing(shape):
    """A scene with an empty bucket beside others: the bounds, the framed camera, the mesh and
    the image are the other buckets' (Scene.bounds failed on an empty rational bucket)."""
    nets = np.random.default_rng(0).uniform(-1, 1, (2, 4, 4, 3))
    with_empty, alone = bezcore.Scene.from_patches(np.zeros(shape), nets), bezcore.Scene.from_patches(nets)
    assert all(np.array_equal(a, b) for a, b in zip(with_empty.bounds(), alone.bounds()))
    cam = bezcore.Camera.frame(with_empty)
    assert np.array_equal(cam.eye, bezcore.Camera.frame(alone).eye)
    a, b = bezcore.tessellate(with_empty, cam, 64, 48), bezcore.tessellate(alone, cam, 64, 48)
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.triangles, b.triangles)
    assert np.array_equal(bezcore.render(with_empty, 32, 24).rgb, bezcore.render(alone, 32, 24).rgb)


def test_an_obj_group_line_without_names_is_the_default_group():
    """OBJ's `g` alone puts what follows in the group "default" (it was a group named "", saved
    to .bv as "unnamed")."""
    s = bezcore.loads("v 0 0 0\nv 1 0 0\nv 0 1 0\ng\nf 1 2 3\ng part # c\nf 1 2 3\no\nf 1 2 3\ng # note\n"
                      "f 1 2 3\n", format="obj")
    assert [g.name for g in s.groups] == ["default", "part", "default", "default"]  # (a comment is no name)
    assert [p.group for p in s.polyhedra] == [0, 1, 2, 3]
