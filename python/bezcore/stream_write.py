"""Writing bytes to a file object whole: a write may take fewer than it is given."""
import errno
import io


def write_all(stream, data) -> None:
    """Writes all of `data` to `stream`. A buffered stream on a pipe whose reader has gone
    returns the bytes it took, not an error (CPython raises on the next write), and a raw stream
    may take part of them. A write that returns None is taken as whole where `stream` is a
    file-like object of one's own; from a raw stream it means a non-blocking one took nothing, a
    BlockingIOError, as is a write that takes nothing (it would be asked again forever)."""
    view = memoryview(data).cast("B")
    total = len(view)
    while view:
        n = stream.write(view)
        if n is None and not isinstance(stream, io.RawIOBase):
            return
        if not n:
            raise BlockingIOError(errno.EAGAIN, "the file object took none of the bytes written to it",
                                  total - len(view))
        view = view[n:]


def copy_all(source, stream, chunk=1 << 20) -> None:
    """Copies the binary file `source` to `stream`, each chunk whole (see write_all)."""
    while True:
        block = source.read(chunk)
        if not block:
            return
        write_all(stream, block)


__all__ = ["write_all", "copy_all"]
