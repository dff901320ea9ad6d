"""flip_normals: orientation reversed (normals and winding); one-sided rendering shows it."""
import numpy as np

import bezcore
from bezcore import Camera, DirectionalLight, Mesh

QUIET = {"ssao": False, "shadows": False}


def plane_scene():
    ctrl = np.zeros((1, 2, 2, 3))
    ctrl[0, :, :, 0] = [[-1, -1], [1, 1]]
    ctrl[0, :, :, 1] = [[-1, 1], [-1, 1]]
    return bezcore.Scene.from_patches(ctrl)  # normal +z


def face_normals(mesh):
    v = np.asarray(mesh.vertices, np.float64)
    t = mesh.triangles
    return np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])


def test_flipped_mesh_reverses_normals_and_winding(data_dir):
    mesh = bezcore.tessellate(bezcore.load(data_dir / "tor.bv"), level=6)
    flip = mesh.flipped()
    np.testing.assert_array_equal(flip.normals, -mesh.normals)
    np.testing.assert_array_equal(flip.triangles, mesh.triangles[:, ::-1])
    np.testing.assert_array_equal(flip.vertices, mesh.vertices)
    # still consistent: the winding's face normal agrees with the vertex normals
    fn = face_normals(flip)
    big = np.linalg.norm(fn, axis=1) > 1e-8
    assert (np.einsum("ij,ij->i", fn[big], flip.normals[flip.triangles[big, 0]]) > 0).all()
    # and flipping twice gives the mesh back
    np.testing.assert_array_equal(flip.flipped().triangles, mesh.triangles)


def test_one_sided_plane_front_and_back_swap():
    # one-sided (two_sided=False): a plane shows only the side its normal points to. Lit by a
    # light behind the camera, seen from +z it is lit, from -z culled; flipped, the reverse.
    for eye, light_dir in (((0, 0, 4), (0, 0, -1)), ((0, 0, -4), (0, 0, 1))):
        cam = Camera(eye, (0, 0, 0), up=(0, 1, 0), fov=40)
        lights = [DirectionalLight(light_dir, intensity=1.0)]
        seen = {}
        for flip in (False, True):
            f = bezcore.render(plane_scene(), 64, 64, camera=cam, lights=lights, two_sided=False, flip_normals=flip,
                               ambient=0.0, specular=0.0, **QUIET)
            seen[flip] = f
        front = eye[2] > 0
        visible, hidden = (seen[False], seen[True]) if front else (seen[True], seen[False])
        assert (visible.patch_id >= 0).sum() > 1000
        assert (hidden.patch_id >= 0).sum() == 0
        # the visible side's normal faces the camera (view space +z) and is lit
        n = visible.normal[visible.patch_id >= 0]
        np.testing.assert_allclose(n, np.tile([0, 0, 1.0], (len(n), 1)), atol=1e-6)
        assert visible.rgb[visible.patch_id >= 0].min() > 100


def test_two_sided_plane_looks_the_same_flipped():
    # two-sided lighting shows a back face like a front one: flipping changes nothing
    cam = Camera((0.5, -1, 4), (0, 0, 0), up=(0, 0, 1))
    a = bezcore.render(plane_scene(), 64, 48, camera=cam, **QUIET)
    b = bezcore.render(plane_scene(), 64, 48, camera=cam, flip_normals=True, **QUIET)
    assert np.array_equal(a.rgb, b.rgb)


def test_one_sided_flipped_sphere_shows_its_inside():
    # a closed surface, flipped and one-sided: the near half is culled and the inside of the
    # far half shows; at the centre pixel the depth is dist + R instead of dist - R
    th, ph = np.meshgrid(np.linspace(0, np.pi, 49), np.linspace(0, 2 * np.pi, 97), indexing="ij")
    n = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(48), np.arange(96), indexing="ij")
    a = (i * 97 + j).ravel()
    tris = np.concatenate([np.stack([a, a + 97, a + 98], 1), np.stack([a, a + 98, a + 1], 1)]).astype(np.int32)
    sphere = Mesh(n.astype(np.float32), n.astype(np.float32), tris, np.zeros(len(tris), np.int32))
    cam = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=40)
    for flip, expect in ((False, 4.0), (True, 6.0)):
        f = bezcore.render(sphere, 65, 65, camera=cam, two_sided=False, flip_normals=flip, **QUIET)
        assert abs(f.depth[32, 32] - expect) < 0.01


def test_flipped_curvature_changes_sign_with_the_normal():
    v = np.eye(3, dtype=np.float32)
    m = Mesh(v, v.copy(), np.array([[0, 1, 2]], np.int32), np.zeros(1, np.int32))
    m.curvature = {"gaussian": np.array([2, 3, -1], np.float32), "mean": np.array([1.5, 2, 0], np.float32),
                   "k1": np.array([2, 3, 1], np.float32), "k2": np.array([1, 1, -1], np.float32),
                   "degenerate": np.array([False, True, False])}
    f = m.flipped().curvature
    np.testing.assert_array_equal(f["gaussian"], m.curvature["gaussian"])
    np.testing.assert_array_equal(f["mean"], -m.curvature["mean"])
    np.testing.assert_array_equal(f["k1"], -m.curvature["k2"])  # still k1 >= k2
    np.testing.assert_array_equal(f["k2"], -m.curvature["k1"])
    assert (f["k1"] >= f["k2"]).all()
    np.testing.assert_array_equal(f["degenerate"], m.curvature["degenerate"])
