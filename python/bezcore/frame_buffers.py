"""Frame buffers kept for the next frame: when the pool of freed buffers (``_core``'s) may hold
more than its default 512 MiB.

A frame the same as the last one its thread rendered (a turntable, a benchmark, a notebook cell
run again) raises the pool's limit to its buffers, so that the next reuses their pages instead of
faulting in fresh ones (a 1024x768 frame at supersample=4 spent about a fifth of its time there).
A single large frame, one of another size, or an OpenCL frame (whose buffers are NumPy's) brings
it back, freeing the rest; with several threads rendering, the limit is the largest any asks for.
"""
from __future__ import annotations

import threading

from . import _core

#: the pool's limit when no frame asks for more (pixel_buffer.hpp, kPixelPoolBytes)
DEFAULT_BYTES = 512 << 20

_lock = threading.Lock()
_last = threading.local()  # .frame: (generation, key) of this thread's last frame
_wanted = {}  # thread ident -> bytes its last frame keeps (0: none)
_generation = 0  # release() forgets every thread's last frame


def _same_as_last(key) -> bool:
    return key is not None and getattr(_last, "frame", None) == (_generation, key)


def reusable_bytes(key) -> int:
    """Bytes of the pool a frame of `key` may count as free memory: all of it where the frame
    is its thread's last again (it reuses them), else what bringing the limit back frees."""
    held = _core.render_pool_bytes()
    return held if _same_as_last(key) else max(0, held - DEFAULT_BYTES)


def keep_for(key, need: int) -> None:
    """As a frame's passes start: `key` identifies its buffers (None: none from the pool), `need`
    their bytes, kept after it where the frame is the same as its thread's last."""
    with _lock:
        _wanted[threading.get_ident()] = int(need) if _same_as_last(key) else 0
        alive = {t.ident for t in threading.enumerate()}
        for ident in [i for i in _wanted if i not in alive]:  # (threads gone keep nothing)
            del _wanted[ident]
        _core.render_pool_set_limit(max(_wanted.values(), default=0))
        _last.frame = (_generation, key)


def free_frame_buffers() -> None:
    """Hands the frame buffers kept for the next frame back to the system now (the pool's limit
    back to its default; the next frame keeps nothing until one is rendered again)."""
    global _generation
    with _lock:
        _generation += 1
        _wanted.clear()
        _core.render_pool_set_limit(0)
        _core.render_pool_trim()


__all__ = ["DEFAULT_BYTES", "free_frame_buffers", "keep_for", "reusable_bytes"]
