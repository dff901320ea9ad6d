"""Points evaluated side by side. Tensor patches at scattered (u, v): the CPU kernels make the
Bernstein values of 512 points at a time, contract 32 points per SIMD chunk and, on fewer patches
than threads, share the blocks out between the threads (tensor grids on fewer patches than
threads: their chunks of 32 columns). Triangular patches (grids and
barycentric points): eight points at a time through the shared math instantiated on lanes. None
of that may change a bit: each point must come out as it does alone (one point, one chunk),
whatever the thread count, and as the OpenCL kernels (one point per work-item through the same
shared functions) compute it."""
import numpy as np
import pytest

import bezcore
from bezcore.backends import opencl as ocl

# 1,300 points: two whole blocks and a partial one whose last chunk is partial too (276 = 8*32 + 20)
K = 1300

# (m, n, rational): the bicubic has its own kernel with both degrees fixed; up to degree 5 each
# stage has its degree fixed (equal degrees join the rows into one SIMD loop); past 5 a stage
# loops over its degree at run time, in one direction (6, 2), (2, 7) or both (7, 6)
CASES = [(3, 3, False), (2, 5, False), (3, 3, True), (1, 4, True), (5, 5, False), (6, 2, False), (2, 7, True),
         (7, 6, False)]


def patches(rng, P, m, n, rational):
    pts = rng.uniform(-2.0, 2.0, size=(P, m + 1, n + 1, 3))
    pts[0, 0, :, :] = pts[0, 0, :1, :]  # patch 0 has a collapsed edge (u = 0): degenerate normals there
    if not rational:
        return pts
    w = rng.uniform(0.5, 2.0, size=(P, m + 1, n + 1, 1))
    return np.concatenate([pts * w, w], axis=-1)


def points(rng):
    uv = rng.uniform(0.0, 1.0, size=(K, 2))
    uv[:40, 0] = 0.0  # on the collapsed edge
    uv[40:44] = [[0, 0], [1, 1], [0, 1], [1, 0]]
    return uv


def assert_same(a, b):
    arrays = a.arrays()
    assert arrays.keys() == b.arrays().keys()
    for name, x in arrays.items():
        np.testing.assert_array_equal(x, b.arrays()[name], err_msg=name)


@pytest.mark.parametrize("m,n,rational", CASES, ids=lambda c: str(c))
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_blocks_give_each_point_its_own_bits(rng, m, n, rational, dtype):
    ctrl = patches(rng, 3, m, n, rational)
    uv = points(rng)
    kw = dict(derivatives=2, normals=True, dtype=dtype)
    whole = bezcore.evaluate(ctrl, uv=uv, threads=1, **kw)
    assert np.all(np.isfinite(whole.normals))
    # the collapsed edge really is degenerate, so the limit-normal rule ran there
    assert np.abs(whole.dv[0, :40]).max() < 1e-12 * np.abs(whole.dv).max()
    sample = np.r_[0:50, 500:530, 1020:1040, K - 30:K]  # block and chunk boundaries, the corners, the edge
    for k in sample:
        alone = bezcore.evaluate(ctrl, uv=uv[k:k + 1], **kw)
        for name, x in whole.arrays().items():
            np.testing.assert_array_equal(x[:, k:k + 1], alone.arrays()[name], err_msg=f"{name} at point {k}")


@pytest.mark.parametrize("P", [1, 2, 3])
def test_threads_sharing_the_blocks_of_few_patches_change_nothing(rng, P):
    ctrl = patches(rng, P, 3, 3, False)
    uv = points(rng)
    kw = dict(derivatives=1, normals=True)
    one = bezcore.evaluate(ctrl, uv=uv, threads=1, **kw)
    for threads in (2, 3, 8):
        assert_same(one, bezcore.evaluate(ctrl, uv=uv, threads=threads, **kw))


@pytest.mark.parametrize("P", [1, 2, 3])
@pytest.mark.parametrize("m,n,rational", [(3, 3, False), (2, 5, False), (3, 3, True)], ids=lambda c: str(c))
def test_threads_sharing_the_grid_columns_of_few_patches_change_nothing(rng, P, m, n, rational):
    """Fewer patches than threads: the threads share out each grid's chunks of 32 columns."""
    ctrl = patches(rng, P, m, n, rational)
    for grid in (33, 70, 100):  # 2, 3 and 4 column chunks, the last one partial
        kw = dict(grid=grid, derivatives=2, normals=True)
        one = bezcore.evaluate(ctrl, threads=1, **kw)
        assert np.all(np.isfinite(one.normals))
        for threads in (2, 3, 8):
            assert_same(one, bezcore.evaluate(ctrl, threads=threads, **kw))
        # and each patch as it comes alone, its own job on one thread
        for p in range(P):
            alone = bezcore.evaluate(ctrl[p:p + 1], threads=1, **kw)
            for name, x in one.arrays().items():
                np.testing.assert_array_equal(x[p:p + 1], alone.arrays()[name], err_msg=f"{name} of patch {p}")


def test_pn_normal_patches_in_blocks(rng):
    ctrl = patches(rng, 2, 3, 3, False)
    normals = rng.standard_normal((2, 3, 3, 3))
    normals[1, 1, 1] = 0.0
    uv = points(rng)
    whole = bezcore.evaluate(ctrl, uv=uv, normals=True, normal_patches=normals, threads=2)
    for k in (0, 511, 512, K - 1):
        alone = bezcore.evaluate(ctrl, uv=uv[k:k + 1], normals=True, normal_patches=normals)
        np.testing.assert_array_equal(whole.normals[:, k:k + 1], alone.normals)


@pytest.mark.skipif(not ocl.opencl_devices(), reason=f"no OpenCL device ({ocl.INSTALL_HINT})")
@pytest.mark.parametrize("m,n,rational", CASES, ids=lambda c: str(c))
def test_blocks_match_opencl_bit_for_bit(rng, m, n, rational):
    device = ocl.OpenCL()
    if not device.fp64:
        pytest.skip("the device computes in float32")
    ctrl = patches(rng, 2, m, n, rational)
    uv = points(rng)
    kw = dict(derivatives=2, normals=True, dtype=np.float64)
    assert_same(bezcore.evaluate(ctrl, uv=uv, **kw), bezcore.evaluate(ctrl, uv=uv, backend=device, **kw))


# ---------------------------------------------------------------------------------------------
# Triangular patches, eight points side by side

def triangles(rng, P, d, rational):
    n = (d + 1) * (d + 2) // 2
    pts = rng.uniform(-2.0, 2.0, size=(P, n, 3))
    pts[0, 1] = pts[0, 0]  # patch 0: corner u = 1 collapsed onto its two neighbours
    pts[0, d + 1] = pts[0, 0]
    if not rational:
        return pts
    w = rng.uniform(0.5, 2.0, size=(P, n, 1))
    return np.concatenate([pts * w, w], axis=-1)


def barycentric(rng, count):
    b = rng.uniform(0.0, 1.0, size=(count, 3))
    b /= b.sum(axis=1, keepdims=True)
    b[:3] = np.eye(3)  # the corners, the collapsed one first
    return b


@pytest.mark.parametrize("d,rational", [(3, False), (2, True), (5, False)], ids=lambda c: str(c))
@pytest.mark.parametrize("dtype", [np.float32, np.float64], ids=["f32", "f64"])
def test_triangle_lanes_give_each_point_its_own_bits(rng, d, rational, dtype):
    ctrl = triangles(rng, 2, d, rational)
    bary = barycentric(rng, 45)  # five chunks of eight and a partial one
    kw = dict(derivatives=2, normals=True, dtype=dtype)
    whole = bezcore.evaluate_triangles(ctrl, bary=bary, **kw)
    assert np.all(np.isfinite(whole.normals))
    # the collapsed corner is degenerate, so the limit-normal rule ran there
    assert np.abs(whole.du[0, 0]).max() < 1e-12 * np.abs(whole.du).max()
    for k in range(len(bary)):
        alone = bezcore.evaluate_triangles(ctrl, bary=bary[k:k + 1], **kw)
        for name, x in whole.arrays().items():
            np.testing.assert_array_equal(x[:, k:k + 1], alone.arrays()[name], err_msg=f"{name} at point {k}")


@pytest.mark.parametrize("grid", [2, 5, 13])
def test_triangle_grid_lanes_match_the_same_points_given(rng, grid):
    """A grid's points in lanes, its boundary points from the side's own curve (what keeps shared
    edges bit-identical), against the same parameters given as points one at a time: the
    interior must agree bit for bit, the boundary within rounding (a different sum)."""
    ctrl = triangles(rng, 2, 3, False)
    ev = bezcore.evaluate_triangles(ctrl, grid=grid, derivatives=1, normals=True)
    k = 0
    for a in range(grid):
        for b in range(grid - a):
            u, v, w = (grid - 1 - a - b) / (grid - 1), b / (grid - 1), a / (grid - 1)  # as the kernel makes them
            alone = bezcore.evaluate_triangles(ctrl, bary=np.array([[u, v, w]]), derivatives=1, normals=True)
            boundary = a == 0 or b == 0 or a + b == grid - 1
            if boundary:
                np.testing.assert_allclose(ev.points[:, k], alone.points[:, 0], atol=1e-6)
            else:
                np.testing.assert_array_equal(ev.points[:, k], alone.points[:, 0])
                np.testing.assert_array_equal(ev.normals[:, k], alone.normals[:, 0])
            k += 1


@pytest.mark.skipif(not ocl.opencl_devices(), reason=f"no OpenCL device ({ocl.INSTALL_HINT})")
# degrees 1 to 5 have their sums unrolled at compile time, 7 loops over the degree; polynomial
# chunks whose lanes are all inside with regular normals are stored straight from the lanes
@pytest.mark.parametrize("d,rational", [(3, False), (2, True), (1, False), (4, False), (7, False)], ids=lambda c: str(c))
def test_triangle_lanes_match_opencl_bit_for_bit(rng, d, rational):
    device = ocl.OpenCL()
    if not device.fp64:
        pytest.skip("the device computes in float32")
    ctrl = triangles(rng, 3, d, rational)
    for kw in (dict(derivatives=2, normals=True), dict(derivatives=0, normals=False), dict(derivatives=1)):
        for sampling in (dict(bary=barycentric(rng, 45)), dict(grid=11)):
            assert_same(bezcore.evaluate_triangles(ctrl, dtype=np.float64, **kw, **sampling),
                        bezcore.evaluate_triangles(ctrl, backend=device, dtype=np.float64, **kw, **sampling))


@pytest.mark.parametrize("P", [1, 2])
@pytest.mark.parametrize("d", [3, 24])  # blocks of 512 points, and of 128 at degree 24
def test_triangle_threads_sharing_the_blocks_of_few_patches_change_nothing(rng, P, d):
    """Fewer triangles than threads: the threads share out the blocks of points, a grid's too
    (each range of blocks starts at its own grid row and column)."""
    ctrl = triangles(rng, P, d, False)
    for sampling in (dict(grid=50), dict(bary=barycentric(rng, 1300))):
        kw = dict(derivatives=2, normals=True, **sampling)
        one = bezcore.evaluate_triangles(ctrl, threads=1, **kw)
        assert np.all(np.isfinite(one.normals))
        for threads in (2, 3, 8):
            assert_same(one, bezcore.evaluate_triangles(ctrl, threads=threads, **kw))


def test_triangle_blocks_at_a_high_degree(rng):
    """At degree 24 a block holds 128 points (its bases kept near 1 MiB): 300 points and a grid of
    325 span three blocks, carried across from one block to the next; each point as alone."""
    ctrl = triangles(rng, 2, 24, False)
    bary = barycentric(rng, 300)
    whole = bezcore.evaluate_triangles(ctrl, bary=bary, derivatives=2, normals=True)
    for k in (0, 1, 2, 127, 128, 129, 255, 256, 299):
        alone = bezcore.evaluate_triangles(ctrl, bary=bary[k:k + 1], derivatives=2, normals=True)
        for name, x in whole.arrays().items():
            np.testing.assert_array_equal(x[:, k:k + 1], alone.arrays()[name], err_msg=f"{name} at point {k}")
    grid = bezcore.evaluate_triangles(ctrl, grid=25, normals=True)
    assert_same(grid, bezcore.evaluate_triangles(ctrl, grid=25, normals=True, threads=1))
    k, checked = 0, 0
    for a in range(25):
        for b in range(25 - a):
            if a and b and a + b < 24 and k in (26, 140, 200, 300):  # interior points of blocks 1 to 3
                checked += 1
                u, v, w = (24 - a - b) / 24, b / 24, a / 24
                alone = bezcore.evaluate_triangles(ctrl, bary=np.array([[u, v, w]]), normals=True)
                np.testing.assert_array_equal(grid.points[:, k], alone.points[:, 0])
                np.testing.assert_array_equal(grid.normals[:, k], alone.normals[:, 0])
            k += 1
    assert checked == 4


def test_a_vanishing_weight_names_the_lowest_patch_for_any_thread_count():
    """Points outside the domain can meet a zero of the weight: w(u) = 1 - u/2 vanishes at u = 2
    (patch 0, at a point of the second block), w(u) = 1 - u/3 at u = 3 (patch 1, in the first).
    Blocks run through every patch in turn, so the first zero found was patch 1's; the error
    names the lowest patch with one, whatever the thread count."""
    def net(w1):
        return np.array([[[i * w, j * w, 0.3 * w, w] for j in range(2)] for i, w in ((0, 1.0), (1, w1))])

    ctrl = np.stack([net(0.5), net(2.0 / 3.0)])
    uv = np.random.default_rng(0).uniform(0.0, 1.0, size=(K, 2))
    uv[600], uv[5] = [2.0, 0.5], [3.0, 0.5]
    for threads in (1, 2, 3):
        with pytest.raises(bezcore.EvaluationError, match="^patch 0: the rational weight vanishes"):
            bezcore.evaluate(ctrl, uv=uv, derivatives=1, threads=threads)
