"""Frame buffers kept for the next frame: a frame the same size as the last raises the buffer
pool's limit to its buffers (past the default 512 MiB, whose frames faulted every page in fresh
each time), a single frame or one of another size brings it back. Reused pages give the same
image bits."""
import gc

import numpy as np
import pytest

import bezcore
from bezcore import _core, rendering

MiB = 1 << 20
SIDE = 2896  # its frames free about 640 MiB of buffers: past the default limit


@pytest.fixture(scope="module")
def teapot():
    return bezcore.load(bezcore.examples.path("teapot"))


def _render(scene, side):
    return bezcore.render(scene, side, side, level=3)


def test_the_same_size_twice_keeps_its_buffers(teapot):
    need = rendering._check_size(SIDE, SIDE, rendering.QUALITY["shadow_size"], 1)  # (one shadowed light)
    assert need > _core.render_pool_limit() == 512 * MiB
    _render(teapot, 40)  # (another size last)
    first = _render(teapot, SIDE)
    assert _core.render_pool_limit() == 512 * MiB  # one large frame holds nothing back
    second = _render(teapot, SIDE)
    assert _core.render_pool_limit() == need
    rgb = first.rgb.copy()
    del first
    gc.collect()
    kept = _core.render_pool_bytes()
    assert kept > 512 * MiB  # the first frame's buffers, and the second's passes' ones
    third = _render(teapot, SIDE)  # from the kept pages
    assert np.array_equal(third.rgb, rgb) and np.array_equal(second.rgb, rgb)
    assert np.array_equal(third.depth, second.depth)
    del second, third
    gc.collect()
    _render(teapot, 40)
    assert _core.render_pool_limit() == 512 * MiB and _core.render_pool_bytes() <= 512 * MiB
