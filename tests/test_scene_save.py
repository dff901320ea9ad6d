"""Scene.save writes .bv that loads back to the same scene, on every shared data file."""
import numpy as np
import pytest

import bezcore
from bezcore.scene import Group

DATA_FILES = sorted((__import__("conftest").DATA).glob("*.bv"))


def assert_same_scene(a, b):
    assert len(a) == len(b)
    assert len(a.buckets) == len(b.buckets)
    for x, y in zip(a.buckets, b.buckets):
        assert (x.kind, x.degree, x.normal_degree, x.count) == (y.kind, y.degree, y.normal_degree, y.count)
        assert x.points.shape == y.points.shape
        # bit-exact: the same float64 bits, not merely close
        assert np.array_equal(x.points.view(np.uint64), y.points.view(np.uint64))
        assert (x.normals is None) == (y.normals is None)
        if x.normals is not None:
            assert np.array_equal(x.normals.view(np.uint64), y.normals.view(np.uint64))
        assert np.array_equal(x.patch_index, y.patch_index)
        assert np.array_equal(x.group, y.group)
    assert len(a.polyhedra) == len(b.polyhedra)
    for p, q in zip(a.polyhedra, b.polyhedra):
        assert np.array_equal(p.vertices.view(np.uint64), q.vertices.view(np.uint64))
        assert np.array_equal(p.face_offsets, q.face_offsets)
        assert np.array_equal(p.face_indices, q.face_indices)
        assert (p.patch_index, p.group) == (q.patch_index, q.group)
    assert [(g.name, g.color, g.subdivision) for g in a.groups] == [(g.name, g.color, g.subdivision) for g in b.groups]


@pytest.mark.parametrize("path", DATA_FILES, ids=lambda p: p.name)
def test_round_trip_every_shared_file(path, tmp_path):
    scene = bezcore.load(path)
    out = scene.save(tmp_path / "copy.bv")
    again = bezcore.load(out)
    assert_same_scene(scene, again)
    # and writing the copy gives the same text (a fixed point)
    assert open(again.save(tmp_path / "copy2.bv")).read() == open(out).read()


def test_shared_data_present(data_dir):
    assert len(DATA_FILES) >= 8


def test_awkward_numbers_round_trip_bit_exact(tmp_path, rng):
    # random doubles, tiny and huge magnitudes, negative zero, 0.1 (not a binary fraction)
    pts = rng.standard_normal((3, 4, 3, 4)) * 10.0 ** rng.integers(-300, 300, (3, 4, 3, 4))
    pts[..., 3] = np.abs(pts[..., 3]) + 0.5  # weights away from zero
    pts[0, 0, 0, :3] = [-0.0, 0.1, 1 / 3]
    tri = rng.standard_normal((2, 10, 3))
    scene = bezcore.Scene.from_patches(pts, tri, groups=[Group("first", 3, 2), Group("second", 7)])
    again = bezcore.load(scene.save(tmp_path / "x.bv"))
    assert_same_scene(scene, again)
    assert np.signbit(again.buckets[0].points[0, 0, 0, 0])


def test_pn_patches_round_trip(tmp_path):
    text = ("9 2 1\n" + "\n".join(f"{i} {i * i} 0.5" for i in range(6)) + "\n0 0 1\n0 1 1\n1 0 1\n"
            "10 1 2 1 1\n" + "\n".join(f"{i} 0.25 {-i}" for i in range(6)) + "\n0 0 1\n0 1 0\n1 0 0\n0.6 0 0.8\n")
    scene = bezcore.loads(text)
    assert {b.kind for b in scene.buckets} == {bezcore.PatchKind.PN_TRIANGLE, bezcore.PatchKind.PN_QUAD}
    assert_same_scene(scene, bezcore.load(scene.save(tmp_path / "pn.bv")))


def test_groups_interleaved_and_trailing(tmp_path):
    text = ("group 2 lid #3\n4 1\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
            "group 0 empty\ngroup 5 body\n3 1\n0 0 0\n1 0 0\n0 1 0\n4 1\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n"
            "group 1 last #0\n")
    scene = bezcore.loads(text)
    assert_same_scene(scene, bezcore.load(scene.save(tmp_path / "g.bv")))


def test_obj_scene_saves_to_bv(tmp_path):
    obj = tmp_path / "m.obj"
    obj.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng my part\nf 1 2 3 4\ng other\nf 1 3 4\n")
    scene = bezcore.load(obj)
    with pytest.warns(UserWarning, match="'my part' written to .bv as 'my_part'"):  # (it was logged, unseen)
        again = bezcore.load(scene.save(tmp_path / "m.bv"))
    assert len(again.polyhedra) == 2
    for p, q in zip(scene.polyhedra, again.polyhedra):
        assert np.array_equal(p.vertices, q.vertices) and np.array_equal(p.face_indices, q.face_indices)
    # .bv names are one token: white space becomes '_', and only what the parser splits on (a
    # no-break space was replaced too); a colour must be an integer (2.9 was written as 2)
    assert [g.name for g in again.groups] == ["my_part", "other"]
    nbsp = bezcore.Scene(polyhedra=scene.polyhedra[:1], groups=[Group("a\u00a0b")])
    assert bezcore.load(nbsp.save(tmp_path / "n.bv")).groups[0].name == "a\u00a0b"
    with pytest.raises(TypeError, match="the colour index of group 'a' must be an integer, got 2.9"):
        Group("a", 2.9)


def test_unwritable_path_is_a_clear_error(tmp_path):
    scene = bezcore.Scene.from_patches(np.zeros((1, 2, 2, 3)))
    with pytest.raises(OSError, match="cannot write"):
        scene.save(tmp_path / "no" / "such" / "dir" / "x.bv")


def test_patches_out_of_group_order(tmp_path):
    # groups [a, b] assigned a, b, a: the second run of a is declared again; every patch keeps
    # its group's name and colour
    pts = np.zeros((3, 2, 2, 3))
    pts[:, 1, :, 0] = 1
    pts[:, :, 1, 1] = 1
    pts[:, :, :, 2] = np.arange(3)[:, None, None]
    b = bezcore.PatchBucket(bezcore.PatchKind.TENSOR, (1, 1), pts, group=np.array([0, 1, 0], np.int32))
    scene = bezcore.Scene([b], groups=[Group("a", 1), Group("b", 2)])
    with pytest.warns(UserWarning, match="'a' written twice"):
        again = bezcore.load(scene.save(tmp_path / "o.bv"))
    names = [again.groups[g].name for g in again.buckets[0].group]
    assert names == ["a", "b", "a"]
    assert np.array_equal(again.buckets[0].points, pts)
    # an ungrouped patch after grouped ones cannot be said in .bv
    b.group = np.array([0, -1, 0], np.int32)
    with pytest.raises(ValueError, match="without a group"):
        scene.save(tmp_path / "u.bv")


def test_what_bv_cannot_hold_is_refused_and_no_file_written(tmp_path):
    """No .bv kind holds a rational triangle: a weight written as a fourth number loaded as the
    next point's x, or failed to parse, though save returned as if it had written the scene.
    A kind's points with the wrong count of numbers, degrees over the parser's 64 and
    polyhedron faces it refuses (under 3 vertices, an index out of range) are refused the same
    way, before any file is written."""
    from bezcore.scene import PatchBucket, PatchKind
    tri = np.ones((1, 6, 4))
    tensor4 = np.ones((1, 2, 2, 4))
    from bezcore.scene import Polyhedron
    for scene, what in ((PatchBucket(PatchKind.TRIANGLE, 2, tri, patch_index=np.array([3], np.int32)),
                         "patch 3: .*rational triangular patches .*no .bv kind"),
                        (PatchBucket(PatchKind.TENSOR, (1, 1), tensor4), "kind 4 takes 3 numbers per point"),
                        (PatchBucket(PatchKind.RATIONAL, (1, 1), np.ones((1, 2, 2, 3))), "kind 8 takes 4"),
                        (PatchBucket(PatchKind.TENSOR, (70, 70), np.zeros((1, 71, 71, 3))), "degrees 1 to 64"),
                        (Polyhedron(np.eye(3), np.array([0, 2]), np.array([0, 1])), r"face 0 is \[0, 1\]"),
                        (Polyhedron(np.eye(3), np.array([0, 3]), np.array([0, 1, 7])), "from 0 to 2")):
        scene = (bezcore.Scene(polyhedra=[scene]) if isinstance(scene, Polyhedron) else bezcore.Scene([scene]))
        with pytest.raises(ValueError, match=what):
            scene.save(tmp_path / "x.bv")
        assert not (tmp_path / "x.bv").exists()
    polynomial = bezcore.Scene.from_patches(tri[..., :3])  # the same triangle, weights dropped, writes
    assert_same_scene(polynomial, bezcore.load(polynomial.save(tmp_path / "x.bv")))


def test_a_group_is_checked_when_made():
    """A group takes what a .bv group line holds, as the parser does: a hint of -1 made its
    patches vanish from tessellate's mesh, 2.5 was read as 2, and "3" and a colour "red" were
    taken until a save failed on them."""
    for args, err, message in ((("g", 0, -1), ValueError, "the subdivision hint of group 'g' must be between 0 and 9999999"),
                               (("g", 0, 10 ** 7), ValueError, "between 0 and 9999999, got 10000000"),
                               (("g", 0, 2.5), TypeError, "the subdivision hint of group 'g' must be an integer"),
                               (("g", 0, "3"), TypeError, "must be an integer, got '3'"),
                               (("g", "red"), TypeError, "the colour index of group 'g' must be an integer"),
                               (("g", -1), ValueError, "the colour index of group 'g' must be between 0 and 1073741824"),
                               (("g", True), TypeError, "the colour index of group 'g' must be an integer"),
                               ((3,), TypeError, "a group's name must be a str, got 3")):
        with pytest.raises(err, match=message):
            Group(*args)
    g = Group("g", np.int64(2), np.int32(4))
    assert (g.color, g.subdivision) == (2, 4) and type(g.color) is int and type(g.subdivision) is int
    net = np.random.default_rng(0).uniform(-1, 1, (1, 4, 4, 3))
    assert len(bezcore.tessellate(bezcore.Scene.from_patches(net, groups=[Group("g", 0, 0)])).triangles) == 2


def test_from_patches_takes_none_for_no_group():
    net = np.random.default_rng(0).uniform(-1, 1, (1, 4, 4, 3))
    scene = bezcore.Scene.from_patches(net, net, groups=[None, "a"])
    assert scene.groups == [Group("a")] and [b.group.tolist() for b in scene.buckets] == [[-1], [0]]
    with pytest.raises(TypeError, match=r"groups\[0\] must be a name, a Group or None, got 3"):
        bezcore.Scene.from_patches(net, groups=[3])
