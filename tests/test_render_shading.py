"""Shading against analytic answers: Lambert, ambient occlusion, shadows."""
import numpy as np
import pytest

import bezcore
from bezcore import Camera, DirectionalLight, Mesh, PointLight


def srgb(c):
    c = np.clip(c, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def quad_mesh(corners, n=8, patch=0):
    """A flat quad (4 corners, counter-clockwise about its normal) as an n x n grid mesh."""
    c = np.asarray(corners, np.float64)
    s, t = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1), indexing="ij")
    s, t = s[..., None], t[..., None]
    p = (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3]
    normal = np.cross(c[1] - c[0], c[3] - c[0])
    normal /= np.linalg.norm(normal)
    tris = bezcore.mesh.grid_triangles(n + 1)
    v = p.reshape(-1, 3).astype(np.float32)
    return Mesh(v, np.tile(normal.astype(np.float32), (len(v), 1)), tris, np.full(len(tris), patch, np.int32))


def join(*meshes):
    off = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    return Mesh(np.concatenate([m.vertices for m in meshes]), np.concatenate([m.normals for m in meshes]),
                np.concatenate([m.triangles + o for m, o in zip(meshes, off)]).astype(np.int32),
                np.concatenate([m.patch_ids for m in meshes]))


def uv_sphere(center, radius, nu=96, nv=192, patch=0):
    th, ph = np.meshgrid(np.linspace(0, np.pi, nu + 1), np.linspace(0, 2 * np.pi, nv + 1), indexing="ij")
    n = np.stack([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)], -1).reshape(-1, 3)
    tris = bezcore.mesh.grid_triangles(nv + 1)  # rows along phi
    # grid_triangles wants an N x N grid: build our own for (nu+1) x (nv+1)
    i, j = np.meshgrid(np.arange(nu), np.arange(nv), indexing="ij")
    a = (i * (nv + 1) + j).ravel()
    b, c, d = a + (nv + 1), a + 1, a + nv + 2
    tris = np.concatenate([np.stack([a, b, d], 1), np.stack([a, d, c], 1)]).astype(np.int32)
    v = (np.asarray(center) + radius * n).astype(np.float32)
    return Mesh(v, n.astype(np.float32), tris, np.full(len(tris), patch, np.int32))


def test_lambert_flat_patch_head_on():
    # a bilinear (flat) Bezier patch in z = 0, seen and lit straight on
    ctrl = np.zeros((1, 2, 2, 3))
    ctrl[0, :, :, 0] = [[-1, -1], [1, 1]]
    ctrl[0, :, :, 1] = [[-1, 1], [-1, 1]]
    scene = bezcore.Scene.from_patches(ctrl)
    albedo = np.array([0.5, 0.6, 0.7])
    cam = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=30)
    for shadows in (False, True):
        f = bezcore.render(scene, 64, 64, camera=cam, lights=[DirectionalLight((0, 0, -1), intensity=0.8)],
                           ssao=False, shadows=shadows, ambient=0.0, specular=0.0, albedo=albedo, shadow_size=256)
        expected = np.round(255 * srgb(albedo * 0.8))
        covered = f.patch_id >= 0
        assert covered.sum() > 500
        assert np.abs(f.rgb[covered].astype(int) - expected).max() <= 1
        assert np.all(f.shadow[covered] == 1.0)


def test_lambert_cosine_law():
    # tilted 60 degrees to the light: cos = 1/2
    mesh = quad_mesh([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)])
    cam = Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=30)
    light = DirectionalLight((0, np.sin(np.radians(60)), -np.cos(np.radians(60))), intensity=1.0)
    f = bezcore.render(mesh, 48, 48, camera=cam, lights=[light], ssao=False, shadows=False, ambient=0.0,
                       specular=0.0, albedo=(0.8, 0.8, 0.8))
    covered = f.patch_id >= 0
    assert np.abs(f.rgb[covered].astype(int) - np.round(255 * srgb(0.4))).max() <= 1


def test_unoccluded_plane_has_no_ao():
    mesh = quad_mesh([(-10, -10, 0), (10, -10, 0), (10, 10, 0), (-10, 10, 0)], n=4)
    for elev in (90, 60, 35):
        cam = Camera.frame(((-2, -2, 0), (2, 2, 0)), azimuth=30, elevation=elev, aspect=1.0)
        f = bezcore.render(mesh, 96, 96, camera=cam, shadows=False, ssao_radius=0.5)
        covered = f.patch_id >= 0
        assert covered.mean() > 0.5
        assert np.abs(f.ao[covered] - 1).max() <= 0.02, elev


def test_crease_ao_is_one_half():
    # floor z = 0 (x >= 0) and wall x = 0 (z >= 0): on the crease line the wall hides half of
    # the hemisphere above the floor. Tolerance 0.1 on the mean along the line: 32 stratified
    # samples per pixel (1/32 steps) under 16 rotations, and the selected pixels lie up to 1.5%
    # of the radius off the line, where slightly less than half is hidden (measured: mean 0.53,
    # range 0.50-0.56). Full-resolution sampling and no blur: this checks the estimator; the
    # default half-resolution fill-in and the blur widen the crease (mean ~0.59 here).
    L = 4.0
    floor = quad_mesh([(0, -L, 0), (L, -L, 0), (L, L, 0), (0, L, 0)], n=8)
    wall = quad_mesh([(0, -L, 0), (0, -L, L), (0, L, L), (0, L, 0)], n=8, patch=1)
    mesh = join(floor, wall)
    cam = Camera((6, -1.5, 6), (0, 0, 0), fov=30)
    R = 0.5
    f = bezcore.render(mesh, 128, 128, camera=cam, shadows=False, ssao_radius=R, blur_radius=0, ssao_samples=32,
                       ssao_half=False)
    inv = np.linalg.inv(cam.view_matrix())
    p = f.position.reshape(-1, 3).astype(np.float64) @ inv[:3, :3].T + inv[:3, 3]
    on_line = (np.abs(p[:, 0]) < 0.015 * R) & (np.abs(p[:, 2]) < 0.015 * R) & (np.abs(p[:, 1]) < 1.0)
    on_line &= f.patch_id.ravel() >= 0
    assert on_line.sum() >= 10
    ao = f.ao.ravel()[on_line]
    assert abs(ao.mean() - 0.5) <= 0.1 and ao.min() >= 0.4, (ao.mean(), ao.min())
    # far from the crease the floor is unoccluded
    far = (p[:, 0] > 2 * R) & (p[:, 2] < 1e-3) & (f.patch_id.ravel() == 0)
    assert far.sum() > 100 and np.abs(f.ao.ravel()[far] - 1).max() <= 0.02


def ground_footprints(cam, w, h):
    """World area of each pixel's footprint on the plane z = 0 (rays through its corners)."""
    view = cam.view_matrix()
    rot = view[:3, :3].T
    t = np.tan(np.radians(cam.fov) / 2)
    xs, ys = np.meshgrid(np.arange(w + 1), np.arange(h + 1))
    d = np.stack([(2 * xs / w - 1) * t * (w / h), (1 - 2 * ys / h) * t, -np.ones(xs.shape)], -1) @ rot.T
    hit = cam.eye + (-cam.eye[2] / d[..., 2])[..., None] * d
    x, y = hit[..., 0], hit[..., 1]
    # shoelace over the corners (0,0) (1,0) (1,1) (0,1) of every pixel
    c = [(x[:-1, :-1], y[:-1, :-1]), (x[:-1, 1:], y[:-1, 1:]), (x[1:, 1:], y[1:, 1:]), (x[1:, :-1], y[1:, :-1])]
    area = sum(c[k][0] * c[(k + 1) % 4][1] - c[(k + 1) % 4][0] * c[k][1] for k in range(4))
    return np.abs(area) / 2, np.hypot(x[1:, :-1] - x[:-1, :-1], y[1:, :-1] - y[:-1, :-1])


@pytest.mark.parametrize("pcf", [1, 3, 5])
def test_sphere_casts_a_disk(pcf):
    # sphere of radius R at height 2 over a plane, light straight down: the shadow is the disk
    # of radius R under it. The camera looks from 30 degrees elevation, so the sphere does not
    # hide its own shadow; each shadowed pixel counts its exact footprint on the plane.
    R, S, w = 1.0, 1024, 200
    ground = quad_mesh([(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], n=2, patch=1)
    mesh = join(uv_sphere((0, 0, 2.0), R), ground)
    el = np.radians(30)
    cam = Camera(12 * np.array([0, -np.cos(el), np.sin(el)]), (0, 0, 0), fov=20)
    f = bezcore.render(mesh, w, w, camera=cam, lights=[DirectionalLight((0, 0, -1))], ssao=False, pcf=pcf,
                       shadow_size=S)
    foot, step = ground_footprints(cam, w, w)
    shadowed = (f.patch_id == 1) & (f.shadow < 0.5)
    area = foot[shadowed].sum()
    # the shadow map spans the bounding sphere of the whole scene (ground included)
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    texel = 2 * (np.linalg.norm(hi - lo) / 2) / S
    tol = 2 * np.pi * R * ((pcf // 2 + 1) * texel + 0.5 * step[shadowed].max())
    assert abs(area - np.pi * R * R) <= tol, (area, np.pi, tol)
    # the disk is centred under the sphere
    inv = np.linalg.inv(cam.view_matrix())
    p = f.position[shadowed].astype(np.float64) @ inv[:3, :3].T + inv[:3, 3]
    wts = foot[shadowed][:, None]
    assert np.abs((p[:, :2] * wts).sum(0) / wts.sum()).max() < 0.02
    assert np.hypot(p[:, 0], p[:, 1]).max() < R + tol


@pytest.mark.parametrize("tilt", [0, 15, 30, 45, 60, 75, 85])
def test_tilted_plane_has_no_acne(tilt):
    t = np.radians(tilt)
    # rotated about x by `tilt`: normal (0, -sin t, cos t), lit straight down
    u, v = np.array([1.0, 0, 0]), np.array([0, np.cos(t), np.sin(t)])
    corners = [-2 * u - 2 * v, 2 * u - 2 * v, 2 * u + 2 * v, -2 * u + 2 * v]
    mesh = quad_mesh(corners, n=4)
    n = np.cross(u, v)
    cam = Camera(6 * n + 0.01 * u, (0, 0, 0), up=v, fov=40)
    for pcf in (3, 7):
        f = bezcore.render(mesh, 64, 64, camera=cam, lights=[DirectionalLight((0, 0, -1))], ssao=False, pcf=pcf,
                           shadow_size=512)
        covered = f.patch_id >= 0
        assert covered.sum() > 1000
        assert np.all(f.shadow[covered] == 1.0), (tilt, pcf, (f.shadow[covered] < 1).sum())


def test_composite_codes_are_exact_srgb():
    # a row of flat patches lit head-on with albedos stepping through [0, 1]: each pixel's code
    # is round(255 * srgb(albedo * intensity)) computed here in float64
    n = 64
    albedos = np.linspace(0, 1, n)
    ok = 0
    for a in albedos[::7]:
        mesh = quad_mesh([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], n=1)
        f = bezcore.render(mesh, 8, 8, camera=Camera((0, 0, 5), (0, 0, 0), up=(0, 1, 0), fov=10),
                           lights=[DirectionalLight((0, 0, -1), intensity=0.9)], ssao=False, shadows=False,
                           ambient=0.0, specular=0.0, albedo=(a, a * 0.5, a * 0.25))
        # as the lighting pass: float32 albedo times the light in float64, stored as float32
        lit = (np.array([a, a * 0.5, a * 0.25], np.float32).astype(np.float64) * 0.9).astype(np.float32)
        expected = np.round(255 * srgb(lit.astype(np.float64)))
        assert (f.rgb.reshape(-1, 3) == expected).all(), (a, f.rgb[0, 0], expected)
        ok += 1
    assert ok == len(albedos[::7])


@pytest.mark.parametrize("pcf", [1, 3])
def test_point_light_sphere_shadow(pcf):
    # a point light at height H straight above a sphere (radius R, centre at height h): the
    # shadow is the disk of radius H tan(a), sin(a) = R / (H - h), on the plane z = 0
    R, h, H, S, w = 1.0, 2.0, 10.0, 1024, 200
    ground = quad_mesh([(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], n=2, patch=1)
    mesh = join(uv_sphere((0, 0, h), R), ground)
    el = np.radians(30)
    cam = Camera(14 * np.array([0, -np.cos(el), np.sin(el)]), (0, 0, 0), fov=24)
    f = bezcore.render(mesh, w, w, camera=cam, lights=[PointLight((0, 0, H))], ssao=False, pcf=pcf, shadow_size=S)
    assert f.shadow_map is not None
    foot, step = ground_footprints(cam, w, w)
    shadowed = (f.patch_id == 1) & (f.shadow < 0.5)
    a = np.arcsin(R / (H - h))
    rho = H * np.tan(a)
    # texel width at the plane: the frustum spans the scene's bounding sphere as seen from the light
    lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
    c, r = (lo + hi) / 2, np.linalg.norm(hi - lo) / 2
    tan_half = np.tan(np.arcsin(r / np.linalg.norm(c - (0, 0, H))))
    texel = 2 * tan_half * H / S
    tol = 2 * np.pi * rho * ((pcf // 2 + 1) * texel + 0.5 * step[shadowed].max())
    area = foot[shadowed].sum()
    assert abs(area - np.pi * rho ** 2) <= tol, (area, np.pi * rho ** 2, tol)


def test_a_point_light_shadows_the_ground_plane():
    """ground=True with a point light above the scene: the ground plane (1.6 bounding radii
    wide) widened the sphere the light's frustum was fitted to until the light was inside it, and
    no shadow was cast at all. The frustum is fitted to the casters now: on the ground at z = 0
    the sphere's shadow is the disk of radius H tan(a), sin(a) = R / (H - h)."""
    R, h, H, S, w = 1.0, 1.0, 4.0, 1024, 200
    sphere = uv_sphere((0, 0, h), R)
    el = np.radians(35)
    cam = Camera(14 * np.array([0, -np.cos(el), np.sin(el)]), (0, 0, 0), fov=30)
    light = PointLight((0, 0, H))
    f = bezcore.render(sphere, w, w, camera=cam, lights=[light], ssao=False, shadow_size=S, ground=True)
    assert f.shadow_map is not None and f.stats["shadow_maps"] == 1 and f.stats["shadow_size"] == S
    foot, step = ground_footprints(cam, w, w)
    ground = f.patch_id == -2
    rho = H * np.tan(np.arcsin(R / (H - h)))
    # (the sphere, standing on the ground, hides part of its shadow: the disk's pixels the camera sees)
    world = f.position.astype(np.float64) @ np.linalg.inv(cam.view_matrix())[:3, :3].T + \
        np.linalg.inv(cam.view_matrix())[:3, 3]  # (Frame.position is in view space)
    in_disk = ground & (np.hypot(world[..., 0], world[..., 1]) < rho)
    shadowed = ground & (f.shadow < 0.5)
    texel = 2 * np.tan(np.arcsin(np.sqrt(3) * R / (H - h))) * H / S  # (the casters' box sphere, radius R sqrt 3)
    tol = 2 * np.pi * rho * (2 * texel + 0.5 * step[ground].max())
    assert shadowed.sum() > 500 and abs(foot[shadowed].sum() - foot[in_disk].sum()) <= tol
    # a light inside the casters' own sphere still casts none, and says so in the stats
    inside = bezcore.render(sphere, 32, 32, camera=cam, lights=[PointLight((0, 0, h + 1.2))], ssao=False, ground=True)
    assert inside.shadow_map is None and inside.stats["shadow_maps"] == 0 and inside.stats["shadow_size"] == 0


def test_point_light_plane_has_no_acne():
    mesh = quad_mesh([(-3, -3, 0), (3, -3, 0), (3, 3, 0), (-3, 3, 0)], n=4)
    cam = Camera((0, -6, 6), (0, 0, 0), fov=50)
    for pos in ((0, 0, 4), (5, 0, 2), (0, 8, 0.7)):
        f = bezcore.render(mesh, 64, 64, camera=cam, lights=[PointLight(pos)], ssao=False, shadow_size=512)
        covered = f.patch_id >= 0
        assert covered.sum() > 1000
        assert np.all(f.shadow[covered] == 1.0), (pos, (f.shadow[covered] < 1).sum())


def test_lit_two_sided_the_normals_not_the_winding_say_which_side_is_the_front():
    """A sphere as given, with every triangle wound the other way, and with its normals turned
    inward: lit two-sided the three are one image, each pixel lit by Lambert's law with the
    sphere's outward normal at the point seen (before, the two rewound ones were lit from
    behind: black). One-sided, the winding decides what is culled: the rewound sphere shows its
    inside (the far half, lit through its inward-facing triangles)."""
    sphere = uv_sphere((0, 0, 0), 1.0, nu=48, nv=96)
    v, n, t = sphere.vertices.astype(np.float64), sphere.normals, sphere.triangles
    face = np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]])
    wound = np.einsum("ij,ij->i", face, n[t].sum(1))
    assert np.all(wound[np.linalg.norm(face, axis=1) > 0] > 0)  # counter-clockwise about its normals
    rewound = Mesh(sphere.vertices, n, np.ascontiguousarray(t[:, ::-1]), sphere.patch_ids)
    inward = Mesh(sphere.vertices, -n, t, sphere.patch_ids)
    cam = Camera((0, 0, 6), (0, 0, 0), up=(0, 1, 0), fov=25)
    light = DirectionalLight((0, 0, -1), intensity=1.0)
    kw = dict(camera=cam, lights=[light], ssao=False, shadows=False, ambient=0.0, specular=0.0,
              albedo=(0.8, 0.8, 0.8))
    frames = [bezcore.render(m, 64, 64, **kw) for m in (sphere, rewound, inward)]
    covered = frames[0].patch_id >= 0
    assert covered.sum() > 1000
    for f in frames[1:]:
        np.testing.assert_array_equal(f.rgb, frames[0].rgb)
        # (the rewound corners interpolate in another order: the last bit can differ)
        np.testing.assert_allclose(f.normal, frames[0].normal, rtol=0, atol=1e-6)
    # the view-space normal faces the camera (z > 0) and Lambert's law holds on it, away from
    # the silhouette (interpolated normals there lean off the sphere's)
    inner = covered & (frames[0].normal[..., 2] > 0.3)
    assert inner.sum() > 0.8 * covered.sum()
    expected = np.round(255 * srgb(0.8 * frames[0].normal[..., 2].astype(np.float64)))
    assert np.abs(frames[0].rgb[inner][:, 0].astype(int) - expected[inner]).max() <= 1
    one_sided = bezcore.render(rewound, 64, 64, two_sided=False, **kw)
    assert (one_sided.patch_id >= 0).sum() == covered.sum()  # the far half: the same disc
    assert np.all(one_sided.depth[covered] > frames[0].depth[covered])
