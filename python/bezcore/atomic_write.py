"""Writing a file so that it appears whole or not at all.

A save that fails midway (a full disk, an error while formatting) must not leave a truncated
file where a good one was: the new file is written beside the target under a temporary name and
moved over it in one step (os.replace, atomic on POSIX and Windows within one directory).
A device or a named pipe (/dev/null, a FIFO a viewer reads) is written into, not replaced: its
node stays (moving a file over /dev/null made it a regular file)."""
from __future__ import annotations

import contextlib
import errno
import os
import secrets
import shutil
import stat
import tempfile
import time

from .stream_write import copy_all


@contextlib.contextmanager
def replacing(path: str, suffix: str | None = None):
    """Yields a temporary path in `path`'s directory, with `path`'s suffix or `suffix` (writers
    that choose the format by suffix see the one meant). When the block returns, the file written there
    replaces `path`; when it raises, the temporary file is removed and `path` keeps what it
    held. A link is followed: the file it names is replaced, with its permissions kept. An
    OSError names `path`, not the temporary name. Where `path` is (or links to) a device, a
    FIFO or a socket, the file is written in a temporary folder, then copied into `path` once
    whole."""
    if written_in_place(path):
        yield from _into(path, suffix)
        return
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


def written_in_place(path) -> bool:
    """`path` is there (through links) and neither a regular file nor a folder."""
    try:
        mode = os.stat(path).st_mode
    except OSError:  # (not there, or a dangling link: made as a file)
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


#: How long a save waits for a named pipe's reader (load waits as long for a writer)
READER_WAIT_S = 5.0


def _into(path, suffix):
    """replacing's way for a device or a pipe: the writer writes a file of its own (in the
    temporary folder, TMPDIR), which is then copied into `path` (opened as it is: /dev/stdout is
    its process's output). An OSError names `path`, the writer's too."""
    with tempfile.TemporaryDirectory() as folder:
        tmp = os.path.join(folder, "file" + (os.path.splitext(path)[1] if suffix is None else suffix))
        try:
            yield tmp
            with open(tmp, "rb") as source, _open_for_writing(path) as sink:
                copy_all(source, sink)
        except OSError as exc:
            if exc.filename == path:
                raise
            raise type(exc)(exc.errno, exc.strerror or str(exc), path) from None


def _open_for_writing(path):
    """`path` opened to write into; a named pipe no process reads is waited on READER_WAIT_S,
    then refused (an open for writing would wait for a reader for ever)."""
    if not stat.S_ISFIFO(os.stat(path).st_mode):
        return open(path, "wb")
    deadline = time.monotonic() + READER_WAIT_S
    while True:
        try:
            fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK)  # (ENXIO while no process reads it)
            break
        except OSError as exc:
            if exc.errno != errno.ENXIO or time.monotonic() > deadline:
                if exc.errno == errno.ENXIO:
                    raise OSError(errno.ENXIO, f"a named pipe no process read within {READER_WAIT_S:g} s",
                                  path) from None
                raise
            time.sleep(0.02)
    os.set_blocking(fd, True)  # (the writes wait for the reader, however slow)
    return os.fdopen(fd, "wb")


def _remove(path):
    with contextlib.suppress(OSError):
        os.remove(path)


__all__ = ["replacing", "written_in_place"]
