import numpy as np
import pytest

from bezcore.point_bounds import point_bounds


def test_point_bounds_match_concatenate_then_reduce(rng):
    parts = [rng.normal(size=(1000, 3)).astype(np.float32), np.zeros((0, 3)), rng.normal(size=(7, 5, 3)) * 1e3,
             rng.normal(size=(3,))]
    lo, hi = point_bounds(parts)
    allp = np.concatenate([np.reshape(p, (-1, 3)) for p in parts])
    assert lo.dtype == allp.dtype == np.float64
    assert lo.tobytes() == allp.min(axis=0).tobytes() and hi.tobytes() == allp.max(axis=0).tobytes()
    lo32, _ = point_bounds([parts[0]])
    assert lo32.dtype == np.float32 and lo32.tobytes() == parts[0].min(axis=0).tobytes()


def test_point_bounds_dtype_follows_concatenate_and_shapes_are_checked():
    lo, hi = point_bounds([np.zeros((0, 3)), np.ones((2, 3), np.float32)])
    assert lo.dtype == np.concatenate([np.zeros((0, 3)), np.ones((2, 3), np.float32)]).dtype == np.float64
    assert point_bounds([np.arange(6).reshape(2, 3)])[1].tolist() == [3, 4, 5]
    with pytest.raises(ValueError, match="3-vectors"):
        point_bounds([np.zeros((3, 4))])


def test_point_bounds_nan_and_empty():
    lo, hi = point_bounds([np.array([[0.0, np.nan, 1.0], [2.0, 3.0, -1.0]])])
    assert lo[0] == 0 and np.isnan(lo[1]) and np.isnan(hi[1]) and hi[2] == 1
    with pytest.raises(ValueError, match="no points"):
        point_bounds([np.zeros((0, 3))])
