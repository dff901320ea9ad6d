"""Writing a file so that it appears whole or not at all.

A save that fails midway (a full disk, an error while formatting) must not leave a truncated
file where a good one was: the new file is written beside the target under a temporary name and
moved over it in one step (os.replace, atomic on POSIX and Windows within one directory)."""
from __future__ import annotations

import contextlib
import errno
import os
import secrets
import shutil


@contextlib.contextmanager
def replacing(path: str, suffix: str | None = None):
    """Yields a temporary path in `path`'s directory, with `path`'s suffix or `suffix` (writers
    that choose the format by suffix see the one meant). When the block returns, the file written there
    replaces `path`; when it raises, the temporary file is removed and `path` keeps what it
    held. A link is followed: the file it names is replaced, with its permissions kept. An
    OSError names `path`, not the temporary name."""
    # through a link to the file it names (replacing the link would leave that file as it was)
    target = os.path.realpath(path) if os.path.islink(path) else path
    head, tail = os.path.split(target)
    suffix = os.path.splitext(tail)[1] if suffix is None else suffix
    tmp = os.path.join(head, f".{tail}.{secrets.token_hex(6)}.tmp{suffix}")
    try:
        if os.path.isdir(target):
            raise IsADirectoryError(errno.EISDIR, os.strerror(errno.EISDIR), path)
        yield tmp
        if os.path.exists(target):
            shutil.copymode(target, tmp)  # the file keeps its permissions
        os.replace(tmp, target)
    except OSError as exc:
        _remove(tmp)
        if exc.filename == path:
            raise
        raise type(exc)(exc.errno, exc.strerror or str(exc), path) from None
    except BaseException:
        _remove(tmp)
        raise


def _remove(path):
    with contextlib.suppress(OSError):
        os.remove(path)


__all__ = ["replacing"]
