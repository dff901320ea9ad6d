"""Curvature (bezcore/curvature.py, bezcore/curvature_view.py) against analytic surfaces: a sphere
of rational patches (poles included), the torus, plane, cylinder, a cone's apex (undefined),
triangular patches (a stereographic sphere piece, a paraboloid), the teapot's collapsed edges;
the per-vertex values, the curvature views, the CLI."""
from fractions import Fraction

import numpy as np
import pytest

import bezcore
import exact
from bezcore import curvature_view
from bezcore.cli import main
from test_eval_geometry import exact_torus_patches

S2 = np.sqrt(0.5)
QUIET = {"ssao": False, "shadows": False}


# --- analytic surfaces as Bezier patches ------------------------------------------------------

def sphere_patches(R=1.0, center=(0.0, 0.0, 0.0)):
    """Eight rational biquadratic patches, exactly the sphere of radius R: quarter circles
    (weights 1, sqrt(2)/2, 1) swept by quarter circles. u runs around the axis, v from a pole
    (a collapsed edge, v = 0) to the equator; the lower half sweeps backwards so that every
    S_u x S_v points inwards."""
    profile = [(0.0, 1.0, 1.0), (1.0, 1.0, S2), (1.0, 0.0, 1.0)]  # (rho, z, w): pole to equator
    patches = []
    for half in (1.0, -1.0):
        for q in range(4):
            a0, a1 = (q * np.pi / 2, (q + 1) * np.pi / 2) if half > 0 else ((q + 1) * np.pi / 2, q * np.pi / 2)
            mid = 0.5 * (a0 + a1)
            dirs = [((np.cos(a0), np.sin(a0)), 1.0), ((np.cos(mid) / S2, np.sin(mid) / S2), S2),
                    ((np.cos(a1), np.sin(a1)), 1.0)]
            P = np.zeros((3, 3, 4))
            for a, ((dx, dy), wa) in enumerate(dirs):
                for k, (rho, z, wk) in enumerate(profile):
                    w = wa * wk
                    p = np.array([R * rho * dx, R * rho * dy, half * R * z]) + center
                    P[a, k] = [*(p * w), w]
            patches.append(P)
    return np.array(patches)


def cylinder_patch(r=1.5, height=2.0):
    """A quarter cylinder: a rational quadratic quarter circle (u) times a line (v)."""
    circle = [((r, 0.0), 1.0), ((r, r), S2), ((0.0, r), 1.0)]
    P = np.zeros((3, 2, 4))
    for a, ((x, y), w) in enumerate(circle):
        for k, z in enumerate((0.0, height)):
            P[a, k] = [x * w, y * w, z * w, w]
    return P


def cone_patch(height=1.0, r=1.0):
    """A quarter cone: its apex is the collapsed edge u = 0 (curvature undefined there)."""
    circle = [((r, 0.0), 1.0), ((r, r), S2), ((0.0, r), 1.0)]
    P = np.zeros((2, 3, 4))
    for k, ((x, y), w) in enumerate(circle):
        P[0, k] = [0.0, 0.0, height * w, w]
        P[1, k] = [x * w, y * w, 0.0, w]
    return P


def triangle_from_polynomials(blossom, corners, d=2):
    """Control points (BezierView order, tests/exact.py's tri_index) of the degree-2 triangular
    patch whose value at the domain point of barycentric coordinates (u, v, w) is the quadratic
    map with symmetric polar form ``blossom(p, q)`` evaluated at p = q = uA + vB + wC."""
    A, B, C = (np.asarray(c, float) for c in corners)
    pts = []
    for k in range(d + 1):          # power of w (t)
        for j in range(d + 1 - k):  # power of v (s)
            i = d - j - k
            args = [A] * i + [B] * j + [C] * k
            pts.append(blossom(*args))
    return np.array(pts)


def stereographic_triangle(R, corners):
    """A rational quadratic triangle exactly on the sphere of radius R: the inverse stereographic
    projection (x, y) -> R (2x, 2y, x^2 + y^2 - 1) / (x^2 + y^2 + 1), in homogeneous form, of the
    plane triangle ``corners``."""
    def polar(p, q):
        dot = p[0] * q[0] + p[1] * q[1]
        return np.array([R * (p[0] + q[0]), R * (p[1] + q[1]), R * (dot - 1), dot + 1])
    return triangle_from_polynomials(polar, corners)


# z = a x^2 + b x y + c y^2 + e x + f y over a plane triangle
PARABOLOID = (0.7, -0.4, 0.3, 0.2, -0.1)


def paraboloid_triangle(corners):
    a, b, c, e, f = PARABOLOID

    def polar(p, q):
        z = a * p[0] * q[0] + b * (p[0] * q[1] + p[1] * q[0]) / 2 + c * p[1] * q[1] + e * (p[0] + q[0]) / 2 \
            + f * (p[1] + q[1]) / 2
        return np.array([(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, z])
    return triangle_from_polynomials(polar, corners)


def paraboloid_curvature(x, y):
    """K and H of the graph z = f(x, y) with respect to the upward normal (-f_x, -f_y, 1)."""
    a, b, c, e, f = PARABOLOID
    fx, fy = 2 * a * x + b * y + e, b * x + 2 * c * y + f
    fxx, fxy, fyy = 2 * a, b, 2 * c
    g = 1 + fx ** 2 + fy ** 2
    K = (fxx * fyy - fxy ** 2) / g ** 2
    H = ((1 + fy ** 2) * fxx - 2 * fx * fy * fxy + (1 + fx ** 2) * fyy) / (2 * g ** 1.5)
    return K, H


def torus_reference(points, normals, R=2.0, r=1.0):
    """Analytic K, H (H for the outward normal) at torus points, and the sign of each normal
    against the outward one: K = cos t / (r (R + r cos t)), H = -(R + 2 r cos t) / (2 r (R + r cos t))."""
    p = np.asarray(points, np.float64)
    rho = np.hypot(p[..., 0], p[..., 1])
    cos_t = (rho - R) / r
    core = np.stack([R * p[..., 0] / rho, R * p[..., 1] / rho, np.zeros_like(rho)], -1)
    outward = p - core
    side = np.sign(np.sum(outward * normals, -1))
    return cos_t / (r * (R + r * cos_t)), -(R + 2 * r * cos_t) / (2 * r * (R + r * cos_t)), side


def rel(a, b):
    return float(np.max(np.abs(np.asarray(a, np.float64) - b) / np.abs(b)))


# --- values -----------------------------------------------------------------------------------

@pytest.mark.parametrize("R", [1.0, 2.5, 100.0])
def test_sphere_everywhere_including_the_poles(R, rng):
    ctrl = sphere_patches(R)
    ev = bezcore.evaluate(ctrl, grid=33, curvature=True, dtype=np.float32)
    assert ev.gaussian.shape == ev.points.shape[:-1] and ev.gaussian.dtype == np.float32
    assert ev.degenerate.dtype == bool and not ev.degenerate.any()
    # the grid holds the poles (v = 0): the limit rule there, the direct formula elsewhere
    assert rel(ev.gaussian, 1 / R ** 2) < 1e-4
    # S_u x S_v points inwards: the sphere bends towards the normal, H = k1 = k2 = +1/R
    for name in ("mean", "k1", "k2"):
        assert rel(getattr(ev, name), 1 / R) < 1e-4, name
    # at and near the poles: v = 0 exactly, and offsets from 1e-12 up (the direct formula alone
    # would lose everything below about 1e-6)
    v = np.concatenate([[0.0], 10.0 ** -np.arange(12, 1, -1.0)])
    uv = np.column_stack([rng.random(len(v)), v])
    ev = bezcore.evaluate(ctrl, uv=uv, curvature=True, normals=True, dtype=np.float32)
    assert not ev.degenerate.any()
    assert rel(ev.gaussian, 1 / R ** 2) < 1e-4
    assert rel(ev.mean, 1 / R) < 1e-4
    assert rel(ev.k2, 1 / R) < 1e-4
    assert np.all(ev.k1 >= ev.k2)


def test_sphere_sign_follows_the_normals():
    ctrl = sphere_patches(2.0)
    ev = bezcore.evaluate(ctrl, grid=9, curvature=True, normals=True, dtype=np.float64)
    inward = np.sum(ev.normals * ev.points, -1) < 0
    assert inward.all()
    assert np.allclose(ev.mean, 0.5, rtol=1e-12)
    flipped = ctrl[:, ::-1]  # reversing u turns S_u x S_v outwards
    ev = bezcore.evaluate(flipped, grid=9, curvature=True, normals=True, dtype=np.float64)
    assert np.all(np.sum(ev.normals * ev.points, -1) > 0)
    assert np.allclose(ev.mean, -0.5, rtol=1e-12) and np.allclose(ev.k1, -0.5, rtol=1e-12)
    assert np.allclose(ev.gaussian, 0.25, rtol=1e-12)


def test_scene_evaluate_curvature():
    R = 3.0
    scene = bezcore.Scene.from_patches(sphere_patches(R))
    (ev,) = scene.evaluate(grid=17, curvature=True, dtype=np.float32)
    assert ev.gaussian.dtype == np.float32 and ev.degenerate.shape == (8, 17, 17)
    assert rel(ev.gaussian, 1 / R ** 2) < 1e-4 and rel(ev.mean, 1 / R) < 1e-4
    (plain,) = scene.evaluate(grid=17, dtype=np.float32)
    assert plain.gaussian is None and plain.degenerate is None


@pytest.mark.parametrize("dtype, tol", [(np.float64, 1e-12), (np.float32, 1e-6)])
def test_exact_torus(dtype, tol):
    ctrl = exact_torus_patches()
    ev = bezcore.evaluate(ctrl, grid=33, curvature=True, dtype=dtype)
    ref = bezcore.evaluate(ctrl, grid=33, normals=True, dtype=np.float64)
    K, H, side = torus_reference(ref.points, ref.normals)
    assert np.abs(ev.gaussian - K).max() < tol
    assert np.abs(ev.mean * side - H).max() < tol
    # the grid holds the outer (t = 0) and inner (t = pi) equators: the range is [-1, 1/3]
    assert abs(ev.gaussian.min() + 1) < tol and abs(ev.gaussian.max() - 1 / 3) < tol
    k1, k2 = ev.k1 * side, ev.k2 * side  # outward: the principal curvatures -1/r and -cos t/(R + r cos t)
    lo, hi = np.minimum(k1, k2), np.maximum(k1, k2)
    ct = (np.hypot(ref.points[..., 0], ref.points[..., 1]) - 2.0)
    assert np.abs(lo - np.minimum(-1.0, -ct / (2 + ct))).max() < 10 * tol
    assert np.abs(hi - np.maximum(-1.0, -ct / (2 + ct))).max() < 10 * tol
    assert np.all(ev.k1 >= ev.k2) and not ev.degenerate.any()


def test_torus_file(data_dir):
    # tor.bv stores 5 significant digits (.66667, .70711): the surface is a torus only within ~3e-5,
    # and its curvature within ~2e-5 (measured 1.9e-5 in K, 1.2e-5 in H)
    scene = bezcore.load(data_dir / "tor.bv")
    (ev,) = scene.evaluate(grid=25, curvature=True, normals=True, dtype=np.float32)
    K, H, side = torus_reference(ev.points, ev.normals)
    assert np.abs(ev.gaussian - K).max() < 1e-4
    assert np.abs(ev.mean * side - H).max() < 1e-4
    assert abs(ev.gaussian.min() + 1) < 1e-4 and abs(ev.gaussian.max() - 1 / 3) < 1e-4


def test_plane(rng):
    # a bicubic patch inside a tilted plane, its control points jittered in the plane
    e1, e2 = np.array([1.0, 0.3, -0.2]), np.array([-0.1, 0.8, 0.5])
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    a = i / 3 + 0.05 * rng.standard_normal((4, 4))
    b = j / 3 + 0.05 * rng.standard_normal((4, 4))
    ctrl = 5.0 * (a[..., None] * e1 + b[..., None] * e2) + np.array([1.0, 2.0, 3.0])
    ev = bezcore.evaluate(ctrl, grid=17, curvature=True, dtype=np.float64)
    for name in ("gaussian", "mean", "k1", "k2"):
        assert np.abs(getattr(ev, name)).max() < 1e-12, name
    assert not ev.degenerate.any()


def test_cylinder():
    r = 1.5
    ev = bezcore.evaluate(cylinder_patch(r), grid=17, curvature=True, normals=True, dtype=np.float32)
    assert np.abs(ev.gaussian).max() < 1e-6
    assert rel(np.abs(ev.mean), 1 / (2 * r)) < 1e-5
    # one principal curvature is 0 (along the rulings), the other +-1/r
    big = np.where(np.abs(ev.k1) > np.abs(ev.k2), ev.k1, ev.k2)
    small = np.where(np.abs(ev.k1) > np.abs(ev.k2), ev.k2, ev.k1)
    assert rel(np.abs(big), 1 / r) < 1e-5 and np.abs(small).max() < 1e-6


def test_cone_apex_is_undefined():
    ctrl = cone_patch()
    uv = np.array([[0.0, 0.0], [0.0, 0.5], [0.0, 1.0], [0.5, 0.3], [1.0, 0.7]])
    ev = bezcore.evaluate(ctrl, uv=uv, curvature=True, dtype=np.float32)
    # at the apex H diverges like 1/distance: the limit estimates disagree
    assert ev.degenerate[:3].all() and not ev.degenerate[3:].any()
    for name in ("gaussian", "mean", "k1", "k2"):
        a = getattr(ev, name)
        assert np.isfinite(a).all() and np.all(a[:3] == 0), name
    assert np.abs(ev.gaussian[3:]).max() < 1e-6 and np.abs(ev.mean[3:]).min() > 0.1


def test_pole_with_direction_dependent_limits_is_undefined(rng):
    # a collapsed edge whose next control row lies in one plane through the point: the surface
    # has a tangent plane there, but its curvature's limit depends on the meridian of approach
    uv_edge = np.column_stack([np.zeros(5), np.linspace(0, 1, 5)])
    for _ in range(4):
        P = rng.standard_normal((4, 4, 3))
        P[0] = P[0, 0]
        P[1, :, 2] = P[0, 0, 2]
        ev = bezcore.evaluate(P, uv=np.concatenate([uv_edge, uv_edge + [1e-7, 0], [[0.4, 0.6]]]), curvature=True)
        assert ev.degenerate[:10].all() and not ev.degenerate[10]
        assert np.all(ev.gaussian[:10] == 0) and np.all(ev.mean[:10] == 0)
    # while the sphere's poles (one limit along every meridian) are not
    ev = bezcore.evaluate(sphere_patches(1.0), uv=uv_edge, curvature=True)
    assert not ev.degenerate.any()


def test_stereographic_sphere_triangle(rng):
    R = 2.0
    tri = stereographic_triangle(R, [(-0.3, -0.2), (0.9, 0.1), (0.2, 1.1)])
    bary = rng.dirichlet([1, 1, 1], 200)
    bary[:3] = np.eye(3)  # the corners too
    ev = bezcore.evaluate_triangles(tri, bary=bary, curvature=True, normals=True, dtype=np.float32)
    assert np.allclose(np.linalg.norm(ev.points, axis=-1), R, rtol=1e-6)
    assert rel(ev.gaussian, 1 / R ** 2) < 1e-4 and rel(np.abs(ev.mean), 1 / R) < 1e-4
    side = np.sign(np.sum(ev.normals * ev.points, -1))
    assert np.all(side == side[0])
    assert rel(ev.mean * side, -1 / R) < 1e-4  # outward normals: H = -1/R
    (grid,) = [bezcore.evaluate_triangles(tri, grid=9, curvature=True, dtype=np.float32)]
    assert grid.gaussian.shape == (45,) and rel(grid.gaussian, 1 / R ** 2) < 1e-4


def test_paraboloid_triangle(rng):
    corners = [(-1.0, -0.5), (1.2, -0.3), (0.1, 1.4)]  # counter-clockwise: S_s x S_t points up
    tri = paraboloid_triangle(corners)
    bary = rng.dirichlet([1, 1, 1], 300)
    ev = bezcore.evaluate_triangles(tri, bary=bary, curvature=True, normals=True, dtype=np.float64)
    xy = bary @ np.asarray(corners)
    assert np.allclose(ev.points[:, :2], xy, atol=1e-14)
    K, H = paraboloid_curvature(xy[:, 0], xy[:, 1])
    assert np.all(ev.normals[:, 2] > 0)
    assert np.abs(ev.gaussian - K).max() < 1e-12 and np.abs(ev.mean - H).max() < 1e-12
    disc = np.sqrt(np.maximum(H ** 2 - K, 0))
    assert np.abs(ev.k1 - (H + disc)).max() < 1e-9 and np.abs(ev.k2 - (H - disc)).max() < 1e-9
    # barycentric (K, 3) and (s, t) (K, 2) name the same points
    ev2 = bezcore.evaluate_triangles(tri, bary=bary[:, 1:], curvature=True, dtype=np.float64)
    assert np.allclose(ev.gaussian, ev2.gaussian, rtol=1e-12, atol=0)


def collapsed_edges(points):
    """(patch, 'u0'|'u1'|'v0'|'v1') of every collapsed boundary of tensor patches."""
    out = []
    for p, P in enumerate(points):
        for name, row in (("u0", P[0]), ("u1", P[-1]), ("v0", P[:, 0]), ("v1", P[:, -1])):
            if np.ptp(row, axis=0).max() == 0:
                out.append((p, name))
    return out


def test_teapot_collapsed_edges_have_limit_values(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    for dtype in (np.float32, np.float64):
        (ev,) = scene.evaluate(grid=17, curvature=True, dtype=dtype)
        for name in ("gaussian", "mean", "k1", "k2"):
            assert np.isfinite(getattr(ev, name)).all(), name
        assert not ev.degenerate.any()
    b = scene.buckets[0]
    edges = collapsed_edges(b.points)
    assert len(edges) >= 4
    # the value on a collapsed edge is the limit of the direct formula's values from inside:
    # quadratic extrapolation from offsets 2.5e-4, 5e-4, 1e-3 (where |S_u x S_v| is large enough
    # for the direct formula; error O(1e-9) of the variation), other offsets than the limit rule's
    s = np.linspace(0, 1, 9)
    worst = 0.0
    for p, name in edges:
        fixed, axis = {"u0": (0.0, 0), "u1": (1.0, 0), "v0": (0.0, 1), "v1": (1.0, 1)}[name]
        inward = -1.0 if fixed == 1.0 else 1.0

        def at(offset):
            uv = np.empty((len(s), 2))
            uv[:, axis], uv[:, 1 - axis] = fixed + inward * offset, s
            return bezcore.evaluate(b.points[p], uv=uv, curvature=True, dtype=np.float64)

        edge, f1, f2, f4 = at(0.0), at(2.5e-4), at(5e-4), at(1e-3)
        for q in ("gaussian", "mean", "k1", "k2"):
            v1, v2, v4 = (getattr(e, q) for e in (f1, f2, f4))
            lim = 8 / 3 * v1 - 2 * v2 + 1 / 3 * v4
            scale = np.abs(v1).max() + np.abs(v4 - v1).max()
            err = np.abs(getattr(edge, q) - lim).max() / scale
            worst = max(worst, err)
            assert err < 1e-5, (p, name, q, err)
    assert worst > 0  # the check compared something


def exact_curvature(P, u, v):
    """K and H (float64, rounded once) of a tensor patch P (polynomial xyz, or homogeneous xyzw)
    at (u, v) from exact Fraction derivatives (tests/exact.py) and the quotient rule done
    exactly: K = (L'N' - M'^2) / |c|^4 and H^2 = (E N' - 2F M' + G L')^2 / (4 |c|^6), with
    c = S_u x S_v and L' = S_uu . c (all rational); H's sign from its numerator."""
    u, v = Fraction(u), Fraction(v)
    d = {(a, b): exact.tensor_point(P, u, v, a, b) for a, b in ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))}
    if len(P[0][0]) == 4:
        w = {k: x[3] for k, x in d.items()}
        S = [c / w[0, 0] for c in d[0, 0][:3]]
        Su = [(d[1, 0][i] - S[i] * w[1, 0]) / w[0, 0] for i in range(3)]
        Sv = [(d[0, 1][i] - S[i] * w[0, 1]) / w[0, 0] for i in range(3)]
        Suu = [(d[2, 0][i] - 2 * Su[i] * w[1, 0] - S[i] * w[2, 0]) / w[0, 0] for i in range(3)]
        Svv = [(d[0, 2][i] - 2 * Sv[i] * w[0, 1] - S[i] * w[0, 2]) / w[0, 0] for i in range(3)]
        Suv = [(d[1, 1][i] - Su[i] * w[0, 1] - Sv[i] * w[1, 0] - S[i] * w[1, 1]) / w[0, 0] for i in range(3)]
    else:
        Su, Sv, Suu, Suv, Svv = d[1, 0], d[0, 1], d[2, 0], d[1, 1], d[0, 2]

    def dot(a, b):
        return sum(x * y for x, y in zip(a, b))
    c = [Su[1] * Sv[2] - Su[2] * Sv[1], Su[2] * Sv[0] - Su[0] * Sv[2], Su[0] * Sv[1] - Su[1] * Sv[0]]
    c2 = dot(c, c)
    L, M, N = dot(Suu, c), dot(Suv, c), dot(Svv, c)
    E, F, G = dot(Su, Su), dot(Su, Sv), dot(Sv, Sv)
    K = (L * N - M * M) / (c2 * c2)
    num = E * N - 2 * F * M + G * L
    H2 = num * num / (4 * c2 ** 3)
    return float(K), float(np.sign(float(num))) * np.sqrt(float(H2))


@pytest.mark.parametrize("rational", [False, True])
def test_random_patches_against_exact_arithmetic(rational, rng):
    for _ in range(3):
        if rational:
            P = rng.standard_normal((3, 4, 4))
            P[..., 3] = rng.uniform(0.5, 2.0, (3, 4))
            P[..., :3] *= P[..., 3:]
        else:
            P = rng.standard_normal((4, 4, 3))
        uv = rng.random((6, 2))
        ev = bezcore.evaluate(P, uv=uv, curvature=True, dtype=np.float64)
        ref = np.array([exact_curvature(P.tolist(), *p) for p in uv])
        # measured: within 1e-13 relative
        assert np.allclose(ev.gaussian, ref[:, 0], rtol=1e-11, atol=1e-12 * np.abs(ref[:, 0]).max())
        assert np.allclose(ev.mean, ref[:, 1], rtol=1e-11, atol=1e-12 * np.abs(ref[:, 1]).max())


def test_curvature_with_other_methods_and_out():
    ctrl = exact_torus_patches()
    ref = bezcore.evaluate(ctrl, grid=9, curvature=True, dtype=np.float32)
    ev = bezcore.evaluate(ctrl.astype(np.float32), grid=9, curvature=True, method="decasteljau", precision="float32")
    # curvature always comes from float64 Bernstein (of the float32-rounded control points here)
    assert np.abs(ev.gaussian - ref.gaussian).max() < 1e-5
    again = bezcore.evaluate(ctrl, grid=9, curvature=True, dtype=np.float32, out=ref)
    assert np.array_equal(again.gaussian, ref.gaussian)
    single = bezcore.evaluate(ctrl[3], grid=9, curvature=True)
    assert single.gaussian.shape == (9, 9) and np.array_equal(single.degenerate, ref.degenerate[3])


def test_opencl_matches_cpu():
    if not bezcore.opencl_devices():
        pytest.skip("no OpenCL device")
    ctrl = sphere_patches(2.0)
    cpu = bezcore.evaluate(ctrl, grid=17, curvature=True, dtype=np.float64)
    ocl = bezcore.evaluate(ctrl, grid=17, curvature=True, dtype=np.float64, backend="opencl")
    for name in ("gaussian", "mean", "k1", "k2"):
        assert np.allclose(getattr(ocl, name), getattr(cpu, name), rtol=1e-12, atol=0), name
    assert np.array_equal(ocl.degenerate, cpu.degenerate)


# --- per vertex -------------------------------------------------------------------------------

def test_mesh_curvature_matches_evaluate(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    level = 8
    mesh = bezcore.tessellate(scene, level=level)
    mc = bezcore.mesh_curvature(scene, mesh)
    assert set(mc) == {"gaussian", "mean", "k1", "k2", "degenerate"}
    assert mc["gaussian"].dtype == np.float32 and mc["gaussian"].shape == (len(mesh.vertices),)
    (ev,) = scene.evaluate(grid=level + 1, curvature=True, dtype=np.float64)
    for name in ("gaussian", "mean", "k1", "k2"):
        ref = getattr(ev, name).reshape(-1)
        # mesh.uv is float32 (i/8 exactly): the same parameters, float32 values
        assert np.allclose(mc[name], ref, rtol=1e-5, atol=1e-7 * np.abs(ref).max()), name
    mesh.curvature = mc  # the Mesh attribute that carries them (contract with Mesh.save)
    # welded: each vertex keeps the first patch's uv, and the values of that patch (the values the
    # unwelded mesh has at the first vertex of each position)
    welded = mesh.weld()
    mw = bezcore.mesh_curvature(scene, welded)
    key = np.ascontiguousarray(mesh.vertices).view(np.dtype((np.void, 12))).ravel()
    _, first = np.unique(key, return_index=True)
    assert len(first) == len(welded.vertices) < len(mesh.vertices)
    for name in ("gaussian", "mean", "k1", "k2", "degenerate"):
        assert np.array_equal(mw[name], mc[name][first]), name


def test_mesh_curvature_triangles_and_polyhedra(data_dir):
    tri = paraboloid_triangle([(-1.0, -0.5), (1.2, -0.3), (0.1, 1.4)])
    scene = bezcore.Scene.from_patches(tri[None])
    mesh = bezcore.tessellate(scene, level=6)
    mc = bezcore.mesh_curvature(scene, mesh)
    K, H = paraboloid_curvature(mesh.vertices[:, 0].astype(np.float64), mesh.vertices[:, 1].astype(np.float64))
    assert np.abs(mc["gaussian"] - K).max() < 1e-5 and np.abs(mc["mean"] - H).max() < 1e-5
    poly = bezcore.load(data_dir / "cube.bv")
    if poly.polyhedra:
        m = bezcore.tessellate(poly)
        pc = bezcore.mesh_curvature(poly, m)
        for name in ("gaussian", "mean", "k1", "k2"):
            assert not pc[name].any()
        assert not pc["degenerate"].any()
    with pytest.raises(ValueError, match="uv"):
        bezcore.mesh_curvature(scene, bezcore.Mesh(mesh.vertices, mesh.normals, mesh.triangles, mesh.patch_ids))


# --- views ------------------------------------------------------------------------------------

def surface_pixels(frame):
    """Pixels of the scene's patches, the legend's box (with its labels to the left) left out."""
    m = frame.patch_id >= 0
    box = frame.stats["curvature"]["legend_box"]
    if box is not None:
        m[:, box[0] - 60:] = False
    return m


@pytest.mark.parametrize("view", ["gaussian", "mean", "max", "min"])
def test_sphere_view_is_one_colour(view):
    scene = bezcore.Scene.from_patches(sphere_patches(2.0))
    f = bezcore.render(scene, 160, 120, view=view, **QUIET)
    m = surface_pixels(f)
    assert m.sum() > 2000
    colours = np.unique(f.rgb[m], axis=0)
    # a sphere has one curvature: one colour, the middle of the map (the range is widened)
    assert len(colours) == 1 and tuple(colours[0]) == (0, 255, 0)
    expected = {"gaussian": 0.25, "mean": 0.5, "max": 0.5, "min": 0.5}[view]
    assert np.allclose(f.curvature[f.patch_id >= 0], expected, rtol=1e-6)
    assert np.isnan(f.curvature[f.patch_id == -1]).all()
    assert f.stats["curvature"]["degenerate_pixels"] == 0 and not f.curvature_degenerate.any()


def test_curvature_range_is_respected():
    scene = bezcore.Scene.from_patches(sphere_patches(1.0))  # K = 1
    for rng, rgb in (((0.0, 2.0), (0, 255, 0)), ((-1.0, 1.0), (255, 0, 0)), ((1.0, 5.0), (0, 0, 255)),
                     ((0.0, 4.0 / 3.0), (255, 255, 0))):
        f = bezcore.render(scene, 96, 72, view="gaussian", curvature_range=rng, legend=False, **QUIET)
        assert f.stats["curvature"]["range"] == rng and f.stats["curvature"]["range_rule"] == "explicit"
        cols = np.unique(f.rgb[f.patch_id >= 0], axis=0)
        assert len(cols) == 1 and tuple(cols[0]) == rgb, rng
    f = bezcore.render(scene, 96, 72, view="gaussian", curvature_range=(0.0, 4.0), curvature_style="gray",
                       legend=False, **QUIET)
    assert tuple(np.unique(f.rgb[f.patch_id >= 0], axis=0)[0]) == (64, 64, 64)


def torus_scene():
    return bezcore.Scene.from_patches(exact_torus_patches())


def test_torus_view_values_and_colours():
    scene = torus_scene()
    cam = bezcore.Camera.frame(scene, azimuth=0, elevation=50, aspect=4 / 3)
    f = bezcore.render(scene, 200, 150, camera=cam, view="gaussian", **QUIET)
    m = f.patch_id >= 0
    # each pixel's value is the exact curvature at the surface point it shows
    pid, uv = f.patch_id[m], f.uv[m].astype(np.float64)
    pts = np.empty((len(pid), 3))
    for p in np.unique(pid):
        sel = pid == p
        pts[sel] = bezcore.evaluate(scene.buckets[0].points[p], uv=uv[sel], dtype=np.float64).points
    K, _, _ = torus_reference(pts, np.ones_like(pts))
    assert np.abs(f.curvature[m] - K).max() < 1e-6
    lo, hi = f.stats["curvature"]["range"]
    assert -1.0 <= lo < -0.5 and 0.3 < hi <= 1 / 3 + 1e-9
    # outer equator (K near 1/3): the red end; inner equator (K near -1): the blue end
    box = f.stats["curvature"]["legend_box"]
    m[:, box[0] - 60:] = False
    outer, inner = m & (f.curvature >= hi), m & (f.curvature <= lo)
    assert outer.sum() > 20 and inner.sum() > 20
    assert np.all(f.rgb[outer] == (255, 0, 0)) and np.all(f.rgb[inner] == (0, 0, 255))
    # and K = 0 (the top and bottom circles, t = +-pi/2) sits between: green-cyan, not an end
    mid = m & (np.abs(f.curvature - 0.5 * (lo + hi)) < 0.01)
    assert mid.any() and np.all(f.rgb[mid][:, 1] > 200) and np.all(f.rgb[mid][:, 0] < 60)


def test_legend():
    scene = bezcore.Scene.from_patches(sphere_patches(1.0))
    f = bezcore.render(scene, 160, 120, view="mean", curvature_range=(-2.0, 3.0), **QUIET)
    x0, y0, x1, y1 = f.stats["curvature"]["legend_box"]
    bar = f.rgb[y0:y1, x0:x1]
    # top: hi, red; bottom: lo, blue
    assert bar[0, 0, 0] == 255 and bar[0, 0, 2] == 0 and bar[-1, 0, 2] == 255 and bar[-1, 0, 0] == 0
    assert np.all(bar == bar[:, :1])  # one colour per row
    # the labels: dark text pixels left of the bar, at its top and bottom
    left = f.rgb[y0:y1, max(0, x0 - 50):x0 - 3]
    assert (left.max(-1) < 100).sum() > 10
    plain = bezcore.render(scene, 160, 120, view="mean", curvature_range=(-2.0, 3.0), legend=False, **QUIET)
    assert plain.stats["curvature"]["legend_box"] is None
    assert not np.array_equal(plain.rgb[y0:y1, x0:x1], bar)
    bands = bezcore.render(scene, 160, 120, view="mean", curvature_range=(-2.0, 3.0), curvature_style="bands",
                           curvature_bands=5, **QUIET)
    x0, y0, x1, y1 = bands.stats["curvature"]["legend_box"]
    assert len(np.unique(bands.rgb[y0:y1, x0], axis=0)) == 5


def test_teapot_views_have_no_nan(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    for view in ("gaussian", "mean", "max", "min"):
        for style in curvature_view.STYLES:
            f = bezcore.render(scene, 128, 96, view=view, curvature_style=style, ground=True, legend=False, **QUIET)
            visible = f.patch_id != -1
            assert np.isfinite(f.curvature[visible]).all(), (view, style)
            assert np.isnan(f.curvature[~visible]).all()
            assert np.isfinite(f.stats["curvature"]["range"]).all()
            assert np.all(f.rgb[f.patch_id == -2] == curvature_view.GROUND_RGB)
    # an anaglyph takes one range for both eyes
    f = bezcore.render(scene, 96, 72, view="mean", anaglyph=True, **QUIET)
    assert np.isfinite(f.curvature[f.patch_id >= 0]).all()


def test_degenerate_pixels_get_their_colour():
    # a G-buffer whose pixels sit on a cone, three of them on its apex (u = 0)
    scene = bezcore.Scene.from_patches(cone_patch()[None])
    pid = np.array([[0, 0, 0, 0, -1]], np.int32)
    uv = np.array([[[0.0, 0.2], [0.0, 0.9], [0.0, 0.5], [0.5, 0.5], [np.nan, np.nan]]], np.float32)
    q = {**bezcore.rendering.QUALITY, "legend": False}
    images, buffers, stats = curvature_view.shade(scene, "mean", [{"patch_id": pid, "uv": uv}], np.ones(3), q,
                                                 radius=1.0)
    img = images[0]
    assert stats["degenerate_pixels"] == 3
    assert np.all(img[0, :3] == curvature_view.DEGENERATE_RGB) and tuple(img[0, 3]) != curvature_view.DEGENERATE_RGB
    assert np.all(img[0, 4] == 255)
    assert buffers["curvature_degenerate"][0].tolist() == [True, True, True, False, False]
    assert np.all(buffers["curvature"][0, :3] == 0) and np.isnan(buffers["curvature"][0, 4])


def test_flipped_normals_flip_the_signs():
    # shade() with flip_normals (render's keyword on the views branch): -H, and k1, k2 -> -k2, -k1
    scene = torus_scene()
    bucket = scene.buckets[0]
    uv = np.array([[[0.2, 0.1], [0.3, 0.5], [0.7, 0.9]]], np.float32)
    r = {"patch_id": np.array([[0, 3, 5]], np.int32), "uv": uv}
    ref = [bezcore.evaluate(bucket.points[p], uv=uv[0, [k]].astype(np.float64), curvature=True)
           for k, p in enumerate((0, 3, 5))]
    for view, name, sign in (("gaussian", "gaussian", 1), ("mean", "mean", -1), ("max", "k2", -1), ("min", "k1", -1)):
        q = {**bezcore.rendering.QUALITY, "flip_normals": True}
        _, buffers, _ = curvature_view.shade(scene, view, [r], np.ones(3), q, radius=1.0)
        expected = np.array([sign * getattr(e, name)[0] for e in ref])
        assert np.allclose(buffers["curvature"][0], expected, rtol=1e-6), view


def test_curvature_view_errors(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    mesh = bezcore.tessellate(scene, level=4)
    with pytest.raises(ValueError, match="needs a Scene"):
        bezcore.render(mesh, 32, 24, view="gaussian", **QUIET)
    for bad in ({"curvature_range": (1.0, 1.0)}, {"curvature_range": (2.0, 1.0)}, {"curvature_range": (0, np.inf)},
                {"curvature_range": "wide"}, {"curvature_style": "rainbow"}, {"curvature_bands": 1}):
        with pytest.raises(ValueError):
            bezcore.render(scene, 32, 24, view="mean", level=2, **QUIET, **bad)


def test_curvature_deterministic(data_dir):
    scene = bezcore.load(data_dir / "teapot.bv")
    a = bezcore.render(scene, 96, 72, view="gaussian", **QUIET)
    b = bezcore.render(scene, 96, 72, view="gaussian", **QUIET)
    assert np.array_equal(a.rgb, b.rgb) and np.array_equal(a.curvature, b.curvature, equal_nan=True)


def test_cli_curvature(tmp_path):
    out = tmp_path / "k.png"
    assert main(["render", "example:teapot", "-o", str(out), "--size", "64x48", "--view", "gaussian", "--level", "4",
                 "--curvature-range=-0.01,0.01", "--curvature-style", "bands", "--no-legend", "--no-ssao"]) == 0
    assert out.stat().st_size > 0
    assert main(["render", "example:teapot", "-o", str(out), "--size", "64x48", "--view", "max", "--level", "4",
                 "--curvature-range", "1,0"]) == 2


def test_every_shared_file(data_dir):
    # every kind the loader makes (tensor, general degrees, rational, triangles, polyhedra):
    # finite values everywhere, in evaluate, per vertex and per pixel
    for path in sorted(data_dir.glob("*.bv")):
        scene = bezcore.load(path)
        for ev in scene.evaluate(grid=9, curvature=True):
            for name in ("gaussian", "mean", "k1", "k2"):
                assert np.isfinite(getattr(ev, name)).all(), (path.name, name)
            assert np.all(ev.k1 >= ev.k2)
        mc = bezcore.mesh_curvature(scene, bezcore.tessellate(scene, level=4))
        assert all(np.isfinite(mc[n]).all() for n in ("gaussian", "mean", "k1", "k2")), path.name
        f = bezcore.render(scene, 64, 48, view="min", **QUIET)
        assert np.isfinite(f.curvature[f.patch_id != -1]).all(), path.name


def test_mesh_curvature_names_what_the_mesh_lacks():
    """A mesh without patch ids, with too few, or with a triangle past its vertices: named (they
    failed inside int(), or with an IndexError)."""
    scene = bezcore.load(bezcore.examples.path("teapot"))
    cases = ((lambda m: setattr(m, "patch_ids", None), "needs a mesh with patch_ids"),
             (lambda m: setattr(m, "patch_ids", m.patch_ids[:5]), r"patch_ids must be \(T,\) = \(256,\)"),
             (lambda m: setattr(m, "triangles", m.triangles + 1000), r"triangle 0 is \[1000, 1003, 1004\]"),
             (lambda m: setattr(m, "patch_ids", m.patch_ids + 100), "patch ordinal 100 is not a patch"))
    for spoil, message in cases:
        mesh = bezcore.tessellate(scene, level=2)
        spoil(mesh)
        with pytest.raises(ValueError, match=message):
            bezcore.mesh_curvature(scene, mesh)


def test_weld_names_rows_that_are_not_one_per_vertex():
    scene = bezcore.load(bezcore.examples.path("teapot"))
    mesh = bezcore.tessellate(scene, level=2)
    mesh.curvature = bezcore.mesh_curvature(scene, mesh)
    assert len(mesh.weld().vertices) == 144
    short = bezcore.tessellate(scene, level=2)
    short.normals = short.normals[:-1]  # (was a broadcast error of shapes (511,3) (512,3))
    with pytest.raises(ValueError, match=r"normals must be \(288, 3\), one row per vertex, got shape \(287, 3\)"):
        short.weld()
    mesh.curvature["mean"] = mesh.curvature["mean"][:3]
    with pytest.raises(ValueError, match=r"curvature\['mean'\] must be \(288,\)"):
        mesh.weld()
