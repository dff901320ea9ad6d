"""evaluate / evaluate_triangles at any float64 scale (bezcore/coordinate_scale.py): a patch
scaled by 2^k gives the points and derivatives times 2^k, the same normals and degenerate flags,
and curvature times 2^-k (Gaussian 2^-2k), bit for bit, far past where the products overflowed
(normals were zero beyond about 1e77 and wrong below 1e-100). Patches near 1 are not touched."""
import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl
from bezcore.coordinate_scale import RANGE, scale_into_range

KS = [-500, -200, -70, 70, 200, 500]


def nets(data_dir):
    """(name, control points, evaluate function, parameters keyword) for tensor, rational
    tensor and triangular patches of the shared files."""
    teapot = bezcore.load(data_dir / "teapot.bv").buckets[0].control_points(np.float64)[:3]
    torus = bezcore.load(data_dir / "tor.bv").buckets[0].control_points(np.float64)[:2]
    tri = bezcore.load(data_dir / "tri1.bv").buckets[0].control_points(np.float64)[:2]
    uv = np.array([[0.0, 0.0], [0.3, 0.7], [0.5, 0.5], [1.0, 0.25]])
    bary = np.array([[1.0, 0.0, 0.0], [0.2, 0.3, 0.5], [1 / 3, 1 / 3, 1 / 3], [0.0, 0.5, 0.5]])
    return [("teapot", teapot, bezcore.evaluate, {"uv": uv}), ("torus", torus, bezcore.evaluate, {"uv": uv}),
            ("tri1", tri, bezcore.evaluate_triangles, {"bary": bary})]


def scaled(ctrl, k):
    out = ctrl.copy()
    out[..., :3] = np.ldexp(out[..., :3], k)
    return out


@pytest.mark.parametrize("k", KS)
def test_power_of_two_scale_commutes_with_evaluation(data_dir, k):
    for name, ctrl, fn, params in nets(data_dir):
        ref = fn(ctrl, derivatives=2, normals=True, curvature=True, dtype=np.float64, **params)
        ev = fn(scaled(ctrl, k), derivatives=2, normals=True, curvature=True, dtype=np.float64, **params)
        for field, power in (("points", 1), ("du", 1), ("dv", 1), ("duu", 1), ("duv", 1), ("dvv", 1),
                             ("normals", 0), ("mean", -1), ("k1", -1), ("k2", -1), ("gaussian", -2)):
            np.testing.assert_array_equal(getattr(ev, field), np.ldexp(getattr(ref, field), power * k),
                                          err_msg=f"{name} {field} at 2^{k}")
        np.testing.assert_array_equal(ev.degenerate, ref.degenerate)
        assert np.all(np.abs(np.linalg.norm(ev.normals, axis=-1) - 1) < 1e-14)


def test_decimal_scales_give_the_same_normals(data_dir):
    """Where the old code failed: 1e77 (zero normals), 1e150, 1e-100 (the fallback normal)."""
    for name, ctrl, fn, params in nets(data_dir):
        ref = fn(ctrl, normals=True, dtype=np.float64, **params).normals
        for s in (1e77, 1e150, 1e300 / 1e3, 1e-100, 1e-250):
            n = fn(ctrl * np.array([s, s, s, 1.0])[: ctrl.shape[-1]], normals=True, dtype=np.float64, **params).normals
            assert np.abs(n - ref).max() < 1e-12, (name, s)


@pytest.mark.parametrize("method", ["bernstein", "decasteljau", "compensated"])
@pytest.mark.parametrize("k", [-60, -40, 20, 40, 60])
def test_float32_working_precision_scales_too(data_dir, method, k):
    """In float32, |S_u x S_v|^2 overflowed from about 1e10 (normals zero) and underflowed
    below about 1e-12 (the control net's fallback normal): patches past 2^+-16 are scaled in
    that precision (coordinate_scale.RANGE32), so 2^k gives the same normals bit for bit."""
    for name, ctrl, fn, params in nets(data_dir):
        kw = dict(derivatives=1, normals=True, dtype=np.float64, method=method, precision="float32", **params)
        ref = fn(ctrl, **kw)
        ev = fn(scaled(ctrl, k), **kw)
        np.testing.assert_array_equal(ev.normals, ref.normals, err_msg=f"{name} at 2^{k}")
        np.testing.assert_array_equal(ev.points, np.ldexp(ref.points, k), err_msg=f"{name} at 2^{k}")
        assert np.all(np.abs(np.linalg.norm(ev.normals, axis=-1) - 1) < 1e-6)


def test_mixed_scales_in_one_call(data_dir):
    _, ctrl, fn, params = nets(data_dir)[0]
    ref = fn(ctrl, normals=True, dtype=np.float64, **params)
    mixed = np.stack([scaled(ctrl[0], 300), ctrl[1], scaled(ctrl[2], -300)])
    ev = fn(mixed, normals=True, dtype=np.float64, **params)
    np.testing.assert_array_equal(ev.normals, ref.normals)
    np.testing.assert_array_equal(ev.points[0], np.ldexp(ref.points[0], 300))
    np.testing.assert_array_equal(ev.points[1], ref.points[1])
    np.testing.assert_array_equal(ev.points[2], np.ldexp(ref.points[2], -300))


def test_ordinary_scales_and_weights_are_evaluated_as_given(data_dir):
    """No copy, no change: the shared files, and coordinates up to 2^RANGE."""
    for _, ctrl, _, _ in nets(data_dir):
        for k in (0, -RANGE + 8, RANGE - 8):
            c = scaled(ctrl, k)
            same, exponent = scale_into_range(c)
            assert same is c and exponent is None
        big, exponent = scale_into_range(scaled(ctrl, RANGE + 8))
        assert exponent is not None and np.abs(big[..., :3]).max() < 1


def test_rational_weights_far_from_one_are_brought_in_first(data_dir):
    _, torus, fn, params = nets(data_dir)[1]
    ref = fn(torus, normals=True, derivatives=1, dtype=np.float64, **params)
    for k in (-700, 700):
        heavy = np.ldexp(torus, k)  # every homogeneous coordinate: the same surface
        ev = fn(heavy, normals=True, derivatives=1, dtype=np.float64, **params)
        for field in ("points", "normals", "du", "dv"):
            np.testing.assert_array_equal(getattr(ev, field), getattr(ref, field))


@pytest.mark.skipif(not ocl.opencl_devices(), reason=f"no OpenCL device ({ocl.INSTALL_HINT})")
def test_opencl_takes_the_same_scaling(data_dir):
    for name, ctrl, fn, params in nets(data_dir):
        cpu = fn(scaled(ctrl, 400), normals=True, dtype=np.float64, **params)
        gpu = fn(scaled(ctrl, 400), normals=True, dtype=np.float64, backend="opencl", **params)
        assert np.abs(gpu.normals - cpu.normals).max() < 1e-12, name
        np.testing.assert_allclose(gpu.points, cpu.points, rtol=1e-13, atol=0)


def test_no_patches_and_float32_outputs(data_dir):
    """Zero patches still evaluate (the range check once reshaped an empty array), and float32
    outputs of a scaled patch are the float64 ones rounded (within float32's normal range)."""
    assert bezcore.evaluate(np.zeros((0, 4, 4, 3)), grid=4).points.shape == (0, 4, 4, 3)
    assert bezcore.evaluate_triangles(np.zeros((0, 10, 3)), grid=3).points.shape == (0, 6, 3)
    assert bezcore.evaluate(np.zeros((0, 4, 4, 4)), grid=2, normals=True).normals.shape == (0, 2, 2, 3)
    _, ctrl, fn, params = nets(data_dir)[0]
    big = scaled(ctrl, 90)
    f64 = fn(big, normals=True, dtype=np.float64, **params)
    f32 = fn(big.astype(np.float32), normals=True, dtype=np.float32, precision="float64", **params)
    np.testing.assert_array_equal(f32.points, f64.points.astype(np.float32))


def test_mesh_curvature_of_a_tiny_scene_is_infinite_without_a_warning(data_dir):
    """mesh_curvature returns float32: a Gaussian curvature past its range (the teapot scaled by
    2^-120: about 1e68) is an infinity of the right sign, with no overflow warning; the mean
    curvature (about 1e34) still fits and is the scaled one, to float32 rounding."""
    import warnings

    s = bezcore.load(data_dir / "teapot.bv")
    m = bezcore.tessellate(s, level=4)
    ref = bezcore.mesh_curvature(s, m)
    tiny = bezcore.Scene.from_patches(scaled(s.buckets[0].control_points(np.float64), -120))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        c = bezcore.mesh_curvature(tiny, bezcore.tessellate(tiny, level=4))
    big = np.abs(ref["gaussian"].astype(np.float64)) * 2.0**240 > np.finfo(np.float32).max
    assert big.any() and np.all(np.isinf(c["gaussian"][big]))
    assert np.all(np.sign(c["gaussian"][big]) == np.sign(ref["gaussian"][big]))
    ok = ~ref["degenerate"]
    np.testing.assert_allclose(c["mean"][ok], ref["mean"][ok].astype(np.float64) * 2.0**120, rtol=1e-5)
