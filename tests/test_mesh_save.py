"""Mesh.save with curvature: PLY vertex properties read back by an independent reader."""
import numpy as np
import pytest

import bezcore
from bezcore import Mesh

PLY_TYPES = {"float": "<f4", "uchar": "u1", "int": "<i4", "uint": "<u4", "char": "i1", "short": "<i2",
             "ushort": "<u2", "double": "<f8"}


def read_ply(path):
    """A small binary little-endian PLY reader: {element: structured array}; face lists must
    be 'uchar int' triangles."""
    data = open(path, "rb").read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert header[0] == "ply" and header[1] == "format binary_little_endian 1.0"
    elements = []
    for line in header:
        words = line.split()
        if words[0] == "element":
            elements.append([words[1], int(words[2]), []])
        elif words[0] == "property":
            if words[1] == "list":
                assert words[2:4] == ["uchar", "int"]
                elements[-1][2] += [(words[4] + "_count", "u1"), (words[4], "<i4", (3,))]
            else:
                elements[-1][2].append((words[2], PLY_TYPES[words[1]]))
    out, pos = {}, end
    for name, count, fields in elements:
        dt = np.dtype(fields)
        out[name] = np.frombuffer(data, dt, count, pos)
        pos += dt.itemsize * count
    assert pos == len(data)
    return out


def curved_mesh(rng, n=40):
    v = rng.standard_normal((n, 3)).astype(np.float32)
    nn = rng.standard_normal((n, 3))
    nn = (nn / np.linalg.norm(nn, axis=1, keepdims=True)).astype(np.float32)
    t = rng.integers(0, n, (60, 3)).astype(np.int32)
    m = Mesh(v, nn, t, rng.integers(0, 5, 60).astype(np.int32), uv=rng.random((n, 2)).astype(np.float32))
    k1 = rng.standard_normal(n).astype(np.float32)
    k2 = k1 - np.abs(rng.standard_normal(n)).astype(np.float32)
    m.curvature = {"gaussian": k1 * k2, "mean": (k1 + k2) / 2, "k1": k1, "k2": k2,
                   "degenerate": rng.random(n) < 0.2}
    return m


def test_ply_carries_curvature_per_vertex(tmp_path, rng):
    m = curved_mesh(rng)
    path = tmp_path / "c.ply"
    m.save(path, curvature=True)
    ply = read_ply(path)
    v = ply["vertex"]
    assert v.dtype.names == ("x", "y", "z", "nx", "ny", "nz", "u", "v", "gaussian", "mean", "k1", "k2", "degenerate")
    assert v.dtype["degenerate"] == np.uint8
    np.testing.assert_array_equal(np.stack([v["x"], v["y"], v["z"]], 1), m.vertices)
    np.testing.assert_array_equal(np.stack([v["nx"], v["ny"], v["nz"]], 1), m.normals)
    for k in ("gaussian", "mean", "k1", "k2"):
        np.testing.assert_array_equal(v[k], m.curvature[k])
    np.testing.assert_array_equal(v["degenerate"].astype(bool), m.curvature["degenerate"])
    np.testing.assert_array_equal(ply["face"]["vertex_indices"], m.triangles)
    np.testing.assert_array_equal(ply["face"]["patch_id"], m.patch_ids)


def test_ply_without_curvature_is_unchanged(tmp_path, rng):
    m = curved_mesh(rng)
    m.save(tmp_path / "p.ply")
    assert read_ply(tmp_path / "p.ply")["vertex"].dtype.names == ("x", "y", "z", "nx", "ny", "nz", "u", "v")


def test_curvature_errors(tmp_path, rng):
    m = curved_mesh(rng)
    with pytest.raises(ValueError, match="ply"):
        m.save(tmp_path / "c.obj", curvature=True)
    m.save(tmp_path / "c.obj")  # without curvature, OBJ is fine
    bare = Mesh(m.vertices, m.normals, m.triangles, m.patch_ids)
    assert bare.curvature is None
    with pytest.raises(ValueError, match="bezcore.mesh_curvature"):
        bare.save(tmp_path / "b.ply", curvature=True)
    short = curved_mesh(rng)
    short.curvature["k1"] = short.curvature["k1"][:-1]
    with pytest.raises(ValueError, match="k1"):
        short.save(tmp_path / "s.ply", curvature=True)
    del short.curvature["mean"]
    with pytest.raises(ValueError, match="mean"):
        short.save(tmp_path / "s.ply", curvature=True)


@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_values_a_file_cannot_hold_are_refused_and_nothing_is_written(tmp_path, rng, suffix):
    """NaN, infinities (float64 normals beyond float32's range become one) and wrong shapes name
    the array and the row; a degenerate flag other than 0/1 is not wrapped into a byte."""
    m = curved_mesh(rng)
    path = tmp_path / f"m{suffix}"
    cases = []
    v = m.vertices.copy()
    v[7, 1] = np.nan
    cases.append((Mesh(v, m.normals, m.triangles, m.patch_ids, uv=m.uv), "vertices row 7"))
    big = m.vertices.astype(np.float64)
    big[3] = np.inf
    cases.append((Mesh(big, m.normals, m.triangles, m.patch_ids, uv=m.uv), "vertices row 3 .* float64"))
    big = m.normals.astype(np.float64)
    big[5] = 1e300  # (normals are written as float32)
    cases.append((Mesh(m.vertices, big, m.triangles, m.patch_ids, uv=m.uv), "normals row 5 .* float32"))
    n = m.normals.copy()
    n[11] = np.inf
    cases.append((Mesh(m.vertices, n, m.triangles, m.patch_ids, uv=m.uv), "normals row 11"))
    cases.append((Mesh(m.vertices, m.normals[:-1], m.triangles, m.patch_ids, uv=m.uv), "normals has 39 rows"))
    cases.append((Mesh(m.vertices, m.normals, m.triangles, m.patch_ids, uv=m.uv[:, :1]), r"uv must be \(V, 2\)"))
    cases.append((Mesh(m.vertices[:, :2], m.normals, m.triangles, m.patch_ids, uv=m.uv), r"vertices must be \(V, 3\)"))
    for mesh, message in cases:
        with pytest.raises(ValueError, match=message):
            mesh.save(path)
        assert not path.exists()
    if suffix == ".ply":
        for key, value, message in (("degenerate", 256, "only True/False"), ("k1", np.nan, r"k1'\] row 0")):
            c = curved_mesh(rng)
            c.curvature[key] = np.full(len(c.vertices), value)
            with pytest.raises(ValueError, match=message):
                c.save(path, curvature=True)
            assert not path.exists()


@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_an_empty_mesh_is_saved(tmp_path, suffix):
    m = Mesh(np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros((0, 3), np.int32),
             np.zeros(0, np.int32), uv=np.zeros((0, 2), np.float32))
    m.save(tmp_path / f"e{suffix}")
    if suffix == ".ply":
        ply = read_ply(tmp_path / "e.ply")
        assert len(ply["vertex"]) == 0 and len(ply["face"]) == 0


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_weld_takes_minus_and_plus_zero_as_one_point(dtype):
    # two triangles on the edge (0, 0, 0)-(1, 0, 0), one with -0 where the other has +0 (a
    # homogeneous net and its negation evaluate so): one edge after welding, the bits kept
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [-0.0, -0.0, 0], [1, -0.0, 0], [0, -1, 0]], dtype)
    m = Mesh(v, None, np.array([[0, 1, 2], [4, 3, 5]], np.int32), np.zeros(2, np.int32)).weld()
    a, b = m.triangles
    assert len(m.vertices) == 4 and len(set(a) & set(b)) == 2
    shared = m.vertices[sorted(set(a) & set(b))]
    assert sorted(shared.tolist()) == [[0, 0, 0], [1, 0, 0]] and not np.signbit(shared).any()  # the first's bits


def test_weld_drops_the_triangles_that_repeat_a_vertex(data_dir):
    # the teapot's lid and bottom are patch sides collapsed to a point: their grid triangles there
    # have two equal corners, which welding makes one index (no area, and edges used by more than
    # two triangles where they stayed)
    m = bezcore.tessellate(bezcore.load(data_dir / "teapot.bv"), level=5)
    c = m.vertices[m.triangles]
    repeats = np.all(c[:, 0] == c[:, 1], 1) | np.all(c[:, 1] == c[:, 2], 1) | np.all(c[:, 0] == c[:, 2], 1)
    assert repeats.sum() > 0
    w = m.weld()
    t = w.triangles
    assert len(t) == np.sum(~repeats) and np.all((t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2]))
    assert np.array_equal(w.vertices[t], c[~repeats]) and np.array_equal(w.patch_ids, m.patch_ids[~repeats])
    _, uses = w.edge_uses()
    assert uses.max() == 2 and np.sum(uses == 1) > 0  # open (rim, lid); at level 5 no other surfaces touch
    weld = w.stats["weld"]
    assert (w.stats["vertices"], w.stats["triangles"]) == (len(w.vertices), len(t))
    assert (weld["from_vertices"], weld["from_triangles"]) == (len(m.vertices), len(m.triangles))
    assert weld["dropped_triangles"] == repeats.sum() and np.array_equal(weld["kept_triangles"], np.nonzero(~repeats)[0])
    kept = m.weld(keep_degenerate=True)
    assert kept.stats["weld"]["dropped_triangles"] == 0 and kept.stats["weld"]["kept_triangles"] is None
    assert len(kept.triangles) == len(m.triangles) and np.array_equal(kept.vertices, w.vertices)
    _, uses = kept.edge_uses()
    assert uses.max() > 2
    for t in (m.triangles, m.triangles[~repeats]):  # (with and without a triangle to drop)
        with pytest.raises(ValueError, match="patch_ids"):
            Mesh(m.vertices, None, t, np.zeros(len(t) + 1, np.int32)).weld()
    with pytest.raises(ValueError, match="triangles"):
        Mesh(m.vertices, None, m.triangles.reshape(-1), m.patch_ids).weld()


def test_weld_counts_the_creases(data_dir):
    # the cube's faces meet at right angles: its 8 corners each join three normals; the torus
    # is smooth
    cube = bezcore.tessellate(bezcore.loads("OFF\n8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                            "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n",
                                            format="off")).weld()
    assert len(cube.vertices) == 8 and cube.stats["weld"]["creases"] == 8
    assert bezcore.tessellate(bezcore.load(data_dir / "tor.bv"), level=6).weld().stats["weld"]["creases"] == 0


def test_edge_uses():
    # two triangles on the edge (1, 2), and one on its own: every other edge used once
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [5, 5, 5], [6, 5, 5], [5, 6, 5]], np.float32)
    m = Mesh(v, None, np.array([[0, 1, 2], [2, 1, 3], [4, 5, 6]], np.int32), np.zeros(3, np.int32))
    edges, uses = m.edge_uses()
    got = {tuple(e): int(u) for e, u in zip(edges.tolist(), uses)}
    assert got == {(0, 1): 1, (0, 2): 1, (1, 2): 2, (1, 3): 1, (2, 3): 1, (4, 5): 1, (4, 6): 1, (5, 6): 1}
    empty = Mesh(v, None, np.zeros((0, 3), np.int32), np.zeros(0, np.int32)).edge_uses()
    assert empty[0].shape == (0, 2) and empty[1].shape == (0,)


def test_weld_carries_curvature_from_the_first_vertex():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]], np.float32)
    n = np.tile(np.array([0, 0, 1], np.float32), (6, 1))
    m = Mesh(v, n, np.array([[0, 1, 2], [3, 5, 4]], np.int32), np.array([0, 1], np.int32))
    m.curvature = {"gaussian": np.arange(6, dtype=np.float32), "mean": -np.arange(6, dtype=np.float32),
                   "k1": np.zeros(6, np.float32), "k2": np.zeros(6, np.float32),
                   "degenerate": np.array([0, 1, 0, 0, 0, 1], bool)}
    w = m.weld()
    assert len(w.vertices) == 4
    for k in Mesh.CURVATURE_KEYS:
        assert len(w.curvature[k]) == 4
    # (1, 0, 0) is vertices 1 and 3: the first one's values
    at = int(np.nonzero(np.all(w.vertices == [1, 0, 0], axis=1))[0][0])
    assert w.curvature["gaussian"][at] == 1.0 and w.curvature["degenerate"][at]


def test_tessellated_mesh_round_trip_with_curvature(tmp_path, data_dir):
    # a real mesh with made-up (analytic in the vertex index) curvature values: bit-exact in the file
    mesh = bezcore.tessellate(bezcore.load(data_dir / "tor.bv"), level=4)
    i = np.arange(len(mesh.vertices), dtype=np.float32)
    mesh.curvature = {"gaussian": i / 7, "mean": -i / 3, "k1": i, "k2": -i, "degenerate": i % 5 == 0}
    mesh.save(tmp_path / "t.ply", curvature=True)
    v = read_ply(tmp_path / "t.ply")["vertex"]
    np.testing.assert_array_equal(v["gaussian"], i / 7)
    np.testing.assert_array_equal(v["degenerate"] == 1, i % 5 == 0)


@pytest.mark.parametrize("suffix", [".obj", ".ply"])
def test_vertices_are_written_in_their_precision(tmp_path, data_dir, suffix):
    """A float64 mesh's vertices and normals are written as doubles (17 digits, PLY double) and
    a float32 mesh's as floats (9 digits, PLY float): read back bit for bit. The teapot moved
    to x = 1e5 (a review's case) lost up to 0.0044 scene units when its float64 vertices were
    written as float32; its float64 normals lost their last 29 bits."""
    scene = bezcore.load(data_dir / "teapot.bv")
    far = bezcore.Scene.from_patches(scene.buckets[0].points + [1e5, 0, 0])
    for dtype, ply_type in ((np.float64, "<f8"), (np.float32, "<f4")):
        m = bezcore.tessellate(far, level=6, dtype=dtype)
        assert m.vertices.dtype == dtype
        path = tmp_path / f"far{suffix}"
        m.save(path)
        assert m.normals.dtype == dtype
        if dtype == np.float64:  # (normals that float32 could hold would not show a loss)
            assert not np.array_equal(m.normals.astype(np.float32).astype(np.float64), m.normals)
        if suffix == ".obj":
            back = bezcore.load(path).polyhedra[0].vertices  # (float64, as parsed)
            assert np.array_equal(back.astype(dtype), m.vertices)
            vn = [line.split()[1:] for line in path.read_text().splitlines() if line.startswith("vn ")]
            assert np.array_equal(np.array(vn, np.float64).astype(dtype), m.normals)
        else:
            v = read_ply(path)["vertex"]
            assert v.dtype["x"] == np.dtype(ply_type) and v.dtype["nx"] == np.dtype(ply_type)
            assert np.array_equal(np.stack([v["x"], v["y"], v["z"]], 1), m.vertices)
            assert np.array_equal(np.stack([v["nx"], v["ny"], v["nz"]], 1), m.normals)
    huge = Mesh(np.array([[1e300, 0, 0], [0, 1e-300, 0], [0, 0, -1e300]]), None,
                np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32))
    huge.save(tmp_path / f"h{suffix}")  # finite doubles beyond float32's range: written as they are
    if suffix == ".ply":
        v = read_ply(tmp_path / "h.ply")["vertex"]
        assert v["x"][0] == 1e300 and v["y"][1] == 1e-300


def test_a_file_that_cannot_be_written_raises_oserror(tmp_path):
    """OSError with errno and the file name (FileNotFoundError, IsADirectoryError), not a bare
    RuntimeError, and nothing left behind; a file name that is not UTF-8 (bytes) is written as
    the file system has it."""
    m = Mesh(np.eye(3, dtype=np.float32), None, np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32))
    with pytest.raises(FileNotFoundError) as e:
        m.save(tmp_path / "missing" / "m.obj")
    assert e.value.filename == str(tmp_path / "missing" / "m.obj") and e.value.errno
    (tmp_path / "d.ply").mkdir()
    with pytest.raises(IsADirectoryError):
        m.save(tmp_path / "d.ply")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.ply"]
    odd = bytes(tmp_path) + b"/\xff.obj"
    m.save(odd)
    assert open(odd, "rb").read().startswith(b"# written by bezcore")


def test_rows_of_the_wrong_shape_are_refused_not_read_as_triples(tmp_path):
    """(T, 4) quads were written as the flat list read three at a time: [[0,1,2,3],[0,2,3,1]]
    became f 1 2 3 and f 4 1 3, with no error. An index out of range names its row; a PLY
    of a mesh without patch ids writes -1 (no patch) for each face."""
    v = np.eye(4, 3, dtype=np.float32)
    for tris, what in ((np.array([[0, 1, 2, 3], [0, 2, 3, 1]], np.int32), r"\(T, 3\), got shape \(2, 4\)"),
                       (np.array([[0, 1, 2], [0, 3, 4]], np.int32), r"triangle 1 is \[0, 3, 4\]")):
        for suffix in (".obj", ".ply"):
            with pytest.raises(ValueError, match=what):
                Mesh(v, None, tris, np.zeros(len(tris), np.int32)).save(tmp_path / f"m{suffix}")
    with pytest.raises(ValueError, match="one per triangle"):
        Mesh(v, None, np.array([[0, 1, 2]], np.int32), np.zeros(2, np.int32)).save(tmp_path / "m.ply")
    assert list(tmp_path.iterdir()) == []
    Mesh(v, None, np.array([[0, 1, 2], [0, 2, 3]], np.int32), None).save(tmp_path / "m.ply")
    assert read_ply(tmp_path / "m.ply")["face"]["patch_id"].tolist() == [-1, -1]


def test_save_takes_a_format_and_a_file_object(tmp_path, rng):
    """As Frame.save: format= for a name without its suffix, and binary file objects (which
    need it); the bytes are the file's."""
    import io

    mesh = curved_mesh(rng)
    mesh.curvature = None
    for fmt in ("obj", "ply"):
        mesh.save(tmp_path / f"ref.{fmt}")
        ref = (tmp_path / f"ref.{fmt}").read_bytes()
        buf = io.BytesIO()
        mesh.save(buf, format=fmt)
        assert buf.getvalue() == ref
        mesh.save(tmp_path / f"plain_{fmt}", format=fmt)
        assert (tmp_path / f"plain_{fmt}").read_bytes() == ref
    mesh.save(tmp_path / "named.obj", format="ply")  # (format= overrides the suffix)
    assert (tmp_path / "named.obj").read_bytes() == (tmp_path / "ref.ply").read_bytes()
    with pytest.raises(ValueError, match="give format='obj' or 'ply'"):
        mesh.save(io.BytesIO())
    with pytest.raises(ValueError, match="format must be 'obj' or 'ply', got 'stl'"):
        mesh.save(tmp_path / "x.obj", format="stl")
    with pytest.raises(ValueError, match=r"expected a .obj or .ply file name \(or format="):
        mesh.save(tmp_path / "x")
    with open(tmp_path / "text.obj", "w") as text:
        with pytest.raises(TypeError, match="binary mode"):
            mesh.save(text, format="obj")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["named.obj", "plain_obj", "plain_ply", "ref.obj",
                                                          "ref.ply", "text.obj"]


def test_save_to_a_stream_that_takes_part_of_each_write(tmp_path, rng):
    """A raw stream (a pipe) may take fewer bytes than a write gives it: the rest are written
    after them (shutil.copyfileobj dropped them); a stream that takes none is an error, not a
    loop; a file-like object whose write returns None is taken as having taken them all."""
    from trickle import Trickle

    class Quiet:  # (a write without a return value)
        def __init__(self):
            self.data = bytearray()

        def write(self, b):
            self.data += bytes(b)

    mesh = curved_mesh(rng)
    mesh.curvature = None
    mesh.save(tmp_path / "ref.ply")
    ref = (tmp_path / "ref.ply").read_bytes()
    for stream in (Trickle(997), Quiet()):
        mesh.save(stream, format="ply")
        assert bytes(stream.data) == ref
    with pytest.raises(BlockingIOError, match="took none of the bytes"):
        mesh.save(Trickle(0), format="ply")
