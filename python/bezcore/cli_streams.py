"""The command line's `-`: a scene read from standard input, an image or a mesh written to
standard output. Both are checked before any work (a terminal takes no scene and shows no
image), and a command writing to standard output reports on standard error."""
from __future__ import annotations

import contextlib
import os
import stat
import sys

STREAM = "-"


def stdin_path() -> str:
    """The path load reads standard input by, or ValueError where it cannot: closed, a terminal,
    or a file read from past its start (the path opens the file anew, from byte 0)."""
    if sys.stdin is None or sys.stdin.isatty():
        raise ValueError("- reads the scene from standard input, which is "
                         + ("closed" if sys.stdin is None else "a terminal") + " here: pipe a scene in "
                         "(cat scene.bv | bezcore ... - --format bv)")
    if not os.path.exists("/dev/stdin"):
        raise ValueError("- reads the scene from /dev/stdin, which this system does not have")
    try:
        fd = sys.stdin.fileno()
        offset = os.lseek(fd, 0, os.SEEK_CUR) if stat.S_ISREG(os.fstat(fd).st_mode) else 0
    except (OSError, ValueError):  # (no descriptor, or one that cannot seek: a pipe is read as it comes)
        offset = 0
    if offset:
        raise ValueError(f"standard input is a file the shell has read {offset} bytes of already, and - would "
                         "read it from its start: give the file's name, or pipe the rest in")
    return "/dev/stdin"


def is_standard_output(output) -> bool:
    """`output` is `-`, or a name of the process's standard output itself (/dev/stdout,
    /dev/fd/1, /proc/self/fd/1: the same file as descriptor 1). Such a name was written as a
    file of its own (the report landed in the image; a regular-file stdout got only the report,
    the image going to /dev/stdout.png)."""
    if output == STREAM:
        return True
    try:
        return os.path.samestat(os.stat(output), os.fstat(sys.stdout.fileno()))
    except (OSError, ValueError, AttributeError):  # (no such file, or no descriptor behind stdout)
        return False


def is_terminal(path) -> bool:
    """`path` names a terminal (/dev/tty, /dev/pts/N): a device the CLI writes no image into."""
    try:
        if not stat.S_ISCHR(os.stat(path).st_mode):
            return False
        fd = os.open(path, os.O_WRONLY | os.O_NOCTTY | os.O_NONBLOCK)
    except OSError:
        return False
    try:
        return os.isatty(fd)
    finally:
        os.close(fd)


def stdout_binary(what: str, output=STREAM):
    """Standard output as a binary stream to write `what` ("the image", "the mesh") to, or
    ValueError: closed, or a terminal (its bytes would be shown as text)."""
    if sys.stdout is None:
        raise ValueError(f"-o {output} writes {what} to standard output, which is closed here")
    if sys.stdout.isatty():
        raise ValueError(f"-o {output} writes {what} to standard output, which is a terminal here: redirect it "
                         "(> out.png) or pipe it to a program")
    return _Named(sys.stdout.buffer, what)


class _Named:
    """Standard output's binary stream, its write errors naming it ("No space left on device"
    alone said nothing of where); a reader gone (BrokenPipeError) is left as it is, for main."""

    def __init__(self, stream, what):
        self._stream, self._what = stream, what

    def seekable(self):  # (written as it comes, even where a file is under it: no seek, no tell)
        return False

    def write(self, data):
        n = self._named(self._stream.write, data)
        if n is None:  # (python -u: a raw stream, non-blocking and full, took nothing)
            raise OSError(f"cannot write {self._what} to standard output: it is non-blocking, and full")
        return n

    def flush(self):
        return self._named(self._stream.flush)

    def _named(self, call, *args):
        try:
            return call(*args)
        except BrokenPipeError:
            raise
        except OSError as e:
            named = OSError(f"cannot write {self._what} to standard output: {e.strerror or e}")
            named.errno = e.errno
            raise named from None


@contextlib.contextmanager
def output_aside(args):
    """Runs a command whose `-o` (where its parser sets `stream_what`) is standard output (`-`,
    /dev/stdout): `args.stream` is that output as binary (checked first), and the command's
    prints (its report, --json) go to standard error meanwhile. Elsewhere `args.stream` is None."""
    what = getattr(args, "stream_what", None)
    if what is None or not is_standard_output(args.output):
        args.stream = None
        yield
        return
    args.stream = stdout_binary(what, args.output)
    with contextlib.redirect_stdout(sys.stderr):
        yield
