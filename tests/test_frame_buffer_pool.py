"""Frame buffers kept for the next frame (bezcore/frame_buffers.py): a frame the same as the
last one its thread rendered raises the buffer pool's limit to its buffers (past the default
512 MiB, whose frames faulted every page in fresh each time); a single frame, one of another
size or an OpenCL frame brings it back; free_frame_buffers hands everything back. Reused pages
give the same image bits."""
import gc
import threading

import numpy as np
import pytest

import bezcore
from bezcore import _core, frame_buffers, rendering

MiB = 1 << 20
SIDE = 2896  # its frames free about 640 MiB of buffers: past the default limit


@pytest.fixture(scope="module")
def teapot():
    return bezcore.load(bezcore.examples.path("teapot"))


@pytest.fixture(autouse=True)
def fresh():
    bezcore.free_frame_buffers()
    yield
    bezcore.free_frame_buffers()


def _render(scene, side, **kw):
    return bezcore.render(scene, side, side, level=3, **kw)


def test_the_same_frame_twice_keeps_its_buffers(teapot):
    need = rendering._check_size(SIDE, SIDE, rendering.QUALITY["shadow_size"], 1)  # (one shadowed light)
    assert need > _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES
    first = _render(teapot, SIDE)
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES  # one large frame holds nothing back
    second = _render(teapot, SIDE)
    assert _core.render_pool_limit() == need
    rgb = first.rgb.copy()
    del first
    gc.collect()
    assert _core.render_pool_bytes() > frame_buffers.DEFAULT_BYTES  # the first frame's, the second's passes'
    third = _render(teapot, SIDE)  # from the kept pages
    assert np.array_equal(third.rgb, rgb) and np.array_equal(second.rgb, rgb)
    assert np.array_equal(third.depth, second.depth)
    del second, third
    gc.collect()
    _render(teapot, SIDE, shadows=False)  # other buffers (no shadow map): the limit comes back
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES
    assert _core.render_pool_bytes() <= frame_buffers.DEFAULT_BYTES


def test_free_frame_buffers_hands_them_back(teapot):
    for _ in range(2):
        _render(teapot, SIDE)
    gc.collect()
    assert _core.render_pool_limit() > frame_buffers.DEFAULT_BYTES
    bezcore.free_frame_buffers()
    assert _core.render_pool_bytes() == 0 and _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES
    _render(teapot, SIDE)  # the last frame is forgotten: this one is a first again
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES


def test_failed_calls_and_opencl_frames_keep_nothing(teapot):
    with pytest.raises(TypeError):
        bezcore.render("not a scene", SIDE, SIDE, level=3)  # (refused before any pass)
    _render(teapot, SIDE)  # after a failed call of its size, still a first
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES
    frame_buffers.keep_for(None, 1 << 40)  # (an OpenCL frame: its buffers are NumPy's)
    frame_buffers.keep_for(None, 1 << 40)
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES
    assert frame_buffers.reusable_bytes(None) == max(0, _core.render_pool_bytes() - frame_buffers.DEFAULT_BYTES)


def test_threads_each_keep_their_own_frames():
    """The last frame is each thread's: a thread rendering small frames beside one rendering
    large ones switched the large ones' buffers off."""
    big, small = 900 * MiB, 600 * MiB
    frame_buffers.keep_for(("big",), big)
    frame_buffers.keep_for(("big",), big)
    assert _core.render_pool_limit() == big
    done = threading.Event()
    stop = threading.Event()

    def other():
        frame_buffers.keep_for(("small",), small)
        frame_buffers.keep_for(("small",), small)
        done.set()
        stop.wait(60)

    t = threading.Thread(target=other)
    t.start()
    assert done.wait(60)
    assert _core.render_pool_limit() == big  # the largest any thread asks for
    frame_buffers.keep_for(("other",), 0)  # this thread moves on: the other's frames stay kept
    assert _core.render_pool_limit() == small
    stop.set()
    t.join(60)
    frame_buffers.keep_for(("other",), 0)  # (a thread gone keeps nothing)
    assert _core.render_pool_limit() == frame_buffers.DEFAULT_BYTES


def test_the_memory_check_counts_what_the_frame_reuses(monkeypatch):
    need = rendering._check_size(2000, 2000, 2048, 1)
    monkeypatch.setattr(rendering, "available_memory", lambda: int(need / 0.8) - MiB)
    with pytest.raises(rendering.RenderError, match="needs about"):
        rendering._check_size(2000, 2000, 2048, 1)
    assert rendering._check_size(2000, 2000, 2048, 1, reusable=2 * MiB) == need


def test_an_anaglyph_needs_both_eyes_buffers(teapot, monkeypatch):
    """Its two eyes' passes are held at once: the memory check counted one, so an anaglyph
    passed where only one eye fitted."""
    one = rendering._check_size(400, 300, 2048, 1)
    monkeypatch.setattr(rendering, "available_memory", lambda: int(one / 0.8) + MiB)  # one eye fits
    assert bezcore.render(teapot, 400, 300, level=2).rgb.shape == (300, 400, 3)
    with pytest.raises(rendering.RenderError, match="needs about"):
        bezcore.render(teapot, 400, 300, level=2, anaglyph=True)
