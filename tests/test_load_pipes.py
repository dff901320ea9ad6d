"""Scenes read from pipes: a shell's <(...) and a piped standard input (/dev/fd/N, /dev/stdin),
named FIFOs, and files whose size says nothing (/proc's say 0). A FIFO no process writes to
was refused (fopen would have waited for ever); now it is read when a writer is there and
refused at once, saying so, when none is."""
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import bezcore

TEAPOT = bezcore.examples.path("teapot")
pytestmark = pytest.mark.skipif(not os.path.exists("/dev/fd"), reason="pipes by name need /dev/fd")


def _same_scene(a, b):
    assert len(a) == len(b) and [x.kind for x in a.buckets] == [x.kind for x in b.buckets]
    for x, y in zip(a.buckets, b.buckets):
        assert np.array_equal(x.control_points(), y.control_points())


def _pipe_holding(data: bytes):
    """The read end of a pipe that holds `data`, its writer closed (data under the pipe's 64 KiB)."""
    r, w = os.pipe()
    os.write(w, data)
    os.close(w)
    return r


def test_an_anonymous_pipe_is_read_to_its_end():
    data = open(TEAPOT, "rb").read()
    assert len(data) < 60_000
    r = _pipe_holding(data)
    try:
        scene = bezcore.load(f"/dev/fd/{r}", format="bv")
    finally:
        os.close(r)
    _same_scene(scene, bezcore.load(TEAPOT))
    assert scene.source == f"/dev/fd/{r}"


def test_a_pipe_larger_than_the_limit_is_refused():
    r = _pipe_holding(b"4 1\n" + b"0 0 0\n" * 2000)
    try:
        with pytest.raises(bezcore.ParseError, match="expected a file of at most 1000 bytes, found more than 1000"):
            bezcore.load(f"/dev/fd/{r}", format="bv", max_file_bytes=1000)
    finally:
        os.close(r)


def _opened(path):
    """How many of this process's file descriptors are open on `path`."""
    fds = os.listdir("/proc/self/fd")
    return sum(os.path.realpath(f"/proc/self/fd/{fd}") == str(path) for fd in fds if os.path.exists(f"/proc/self/fd/{fd}"))


@pytest.mark.skipif(not os.path.isdir("/proc/self/fd"), reason="needs /proc/self/fd (Linux)")
def test_a_named_fifo_with_a_writer_is_read(tmp_path):
    """The writer is there first, as a `cat scene.bv > fifo &` waiting for its reader is. The
    test holds the FIFO open read-write (a writer that does not wait, on Linux), writes the
    scene, lets load open it in a thread, then closes its end: load reads to that end."""
    fifo = tmp_path / "scene.bv"
    os.mkfifo(fifo)
    keep = os.open(fifo, os.O_RDWR)
    os.write(keep, open(TEAPOT, "rb").read())
    result = {}

    def read():
        try:
            result["scene"] = bezcore.load(fifo)  # (by its extension)
        except Exception as exc:  # (reported below, not lost in the thread)
            result["error"] = exc

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    deadline = time.monotonic() + 60
    while _opened(fifo) < 2 and reader.is_alive() and time.monotonic() < deadline:
        time.sleep(0.005)
    os.close(keep)
    reader.join(60)
    assert not reader.is_alive() and "error" not in result, result
    _same_scene(result["scene"], bezcore.load(TEAPOT))


def test_a_fifo_writer_that_opens_late_is_waited_for(tmp_path):
    """A writer started just before load, but at its open only after load opened the FIFO (a
    shell's `cat scene.bv > fifo &`): it was refused ('no data') and the writer hung."""
    fifo = tmp_path / "scene.bv"
    os.mkfifo(fifo)
    writer = subprocess.Popen(["sh", "-c", 'sleep 0.5; exec cat "$0" > "$1"', TEAPOT, str(fifo)])
    try:
        scene = bezcore.load(fifo)
    finally:
        assert writer.wait(timeout=60) == 0
    _same_scene(scene, bezcore.load(TEAPOT))


def test_a_slow_writer_is_waited_for_past_the_writer_wait():
    """A writer that has the pipe open but writes after longer than the 5 s a FIFO is waited on
    for a writer (a slow <(gunzip -c ...)): it was refused as 'no writer'."""
    writer = subprocess.Popen(["sh", "-c", 'sleep 5.5; exec cat "$0"', TEAPOT], stdout=subprocess.PIPE)
    try:
        scene = bezcore.load(f"/dev/fd/{writer.stdout.fileno()}", format="bv")
    finally:
        writer.stdout.close()
        assert writer.wait(timeout=60) == 0
    _same_scene(scene, bezcore.load(TEAPOT))


def test_a_pipe_whose_writer_wrote_nothing_is_refused_at_once():
    writer = subprocess.Popen(["true"], stdout=subprocess.PIPE)
    writer.wait(timeout=60)
    t = time.monotonic()
    with pytest.raises(bezcore.ParseError, match="found no data \\(its writer wrote nothing\\)"):
        bezcore.load(f"/dev/fd/{writer.stdout.fileno()}", format="bv")
    assert time.monotonic() - t < 4
    writer.stdout.close()


def test_a_fifo_no_process_writes_to_is_refused_in_seconds(tmp_path):
    """In a child, with a timeout: before pipes were read, fopen blocked for ever here."""
    fifo = tmp_path / "scene.bv"
    os.mkfifo(fifo)
    code = ("import sys, time, bezcore\nt = time.monotonic()\n"
            "try:\n    bezcore.load(sys.argv[1])\nexcept bezcore.ParseError as e:\n"
            "    print(e)\nprint(time.monotonic() - t)\n")
    out = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    message, waited = out.stdout.splitlines()
    assert "expected a scene written to the pipe, found no writer within 5 s" in message
    assert 4.5 < float(waited) < 60


SIGNAL_CHILD = """
import signal, subprocess, sys, bezcore
teapot = bezcore.examples.path("teapot")
# 100 bytes, then a pause: the alarm lands in the read (or in the wait for the first bytes)
writer = subprocess.Popen(["sh", "-c", f"head -c 100 {teapot}; sleep 1; tail -c +101 {teapot}"],
                          stdout=subprocess.PIPE)
def stop(*_):
    raise TimeoutError("the handler's own exception")
signal.signal(signal.SIGALRM, stop if sys.argv[1] == "raise" else (lambda *_: None))
signal.setitimer(signal.ITIMER_REAL, float(sys.argv[2]))
try:
    print(len(bezcore.load(f"/dev/fd/{writer.stdout.fileno()}", format="bv")))
except TimeoutError as e:
    print("TimeoutError:", e)
writer.kill()
"""


@pytest.mark.parametrize("when", [0.05, 0.4])  # in the wait for data, in the read after 100 bytes
def test_a_signal_during_the_read_runs_its_handler(when):
    """Python installs its handlers without SA_RESTART, so a signal ended the read as an error
    ("Interrupted system call"). Now the handler runs and the read goes on, or, where the
    handler raises, the load ends with its exception (Ctrl-C: KeyboardInterrupt)."""
    quiet = subprocess.run([sys.executable, "-c", SIGNAL_CHILD, "quiet", str(when)], capture_output=True, text=True,
                           timeout=120)
    assert quiet.returncode == 0 and quiet.stdout.strip() == "32", quiet.stdout + quiet.stderr
    raised = subprocess.run([sys.executable, "-c", SIGNAL_CHILD, "raise", str(when)], capture_output=True,
                            text=True, timeout=120)
    assert raised.returncode == 0 and raised.stdout.strip() == "TimeoutError: the handler's own exception", \
        raised.stdout + raised.stderr


def test_a_signal_while_waiting_for_a_writer_runs_its_handler(tmp_path):
    """The wait for a FIFO's writer (poll) ends with a raising handler's exception, its file
    descriptor closed; a quiet handler's signal leaves the wait going."""
    fifo = tmp_path / "scene.bv"
    os.mkfifo(fifo)
    code = """
import os, signal, sys, time, bezcore
def stop(*_):
    raise TimeoutError("stop")
fds = len(os.listdir("/proc/self/fd"))
for raising in (True, False):
    signal.signal(signal.SIGALRM, stop if raising else (lambda *_: None))
    signal.setitimer(signal.ITIMER_REAL, 0.3)
    t = time.monotonic()
    try:
        bezcore.load(sys.argv[1])
    except TimeoutError:
        print("raised", round(time.monotonic() - t, 1) < 3)
    except bezcore.ParseError as e:
        print("waited", round(time.monotonic() - t, 1) >= 4.5, "no writer within 5 s" in str(e))
print("fds", len(os.listdir("/proc/self/fd")) == fds)
"""
    out = subprocess.run([sys.executable, "-c", code, str(fifo)], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["raised", "True", "waited", "True", "True", "fds", "True"], out.stdout


@pytest.mark.parametrize("through_a_pipe", [False, True])
def test_the_byte_limit_is_exact(tmp_path, through_a_pipe):
    """A file of exactly max_file_bytes loads, whether its size is known or not; one byte over
    is refused (at 65,537: just past the reader's 64 KiB chunk)."""
    data = open(TEAPOT, "rb").read()
    pad = b" " * (65_536 - len(data)) + b"\n"  # (blanks at the end: the same scene)
    data = data + pad
    assert len(data) == 65_537
    f = tmp_path / "padded.bv"
    f.write_bytes(data)
    for limit, ok in ((len(data), True), (len(data) - 1, False)):
        if through_a_pipe:  # (a writer process: the pipe holds 64 KiB)
            writer = subprocess.Popen(["cat", str(f)], stdout=subprocess.PIPE)
            path = f"/dev/fd/{writer.stdout.fileno()}"
        try:
            if ok:
                _same_scene(bezcore.load(path if through_a_pipe else f, format="bv", max_file_bytes=limit),
                            bezcore.load(TEAPOT))
            else:
                with pytest.raises(bezcore.ParseError, match=f"expected a file of at most {limit} bytes"):
                    bezcore.load(path if through_a_pipe else f, format="bv", max_file_bytes=limit)
        finally:
            if through_a_pipe:
                writer.stdout.close()
                writer.wait(timeout=60)


def test_threads_with_small_stacks_can_load():
    """The reader's 64 KiB chunk was on the stack: a thread of 64 KiB ended the process (SIGSEGV)."""
    code = ("import threading, bezcore\nthreading.stack_size(65536)\nout = []\n"
            "t = threading.Thread(target=lambda: out.append(len(bezcore.load(bezcore.examples.path('teapot')))))\n"
            "t.start(); t.join(); print(out)\n")
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0 and run.stdout.strip() == "[32]", (run.returncode, run.stdout, run.stderr)


def test_a_file_whose_size_says_zero_is_read():
    """/proc's files have size 0: they were read as empty ("found end of file" at 1:1)."""
    assert os.stat("/proc/self/status").st_size == 0
    with pytest.raises(bezcore.ParseError) as e:
        bezcore.load("/proc/self/status", format="obj")
    assert e.value.line == 1 and e.value.found.startswith("'Name:")


def _cli(args, stdin):
    return subprocess.run([sys.executable, "-m", "bezcore", *args], input=stdin, capture_output=True, timeout=300)


def test_cli_reads_standard_input_as_dash(tmp_path):
    data = open(TEAPOT, "rb").read()
    out = _cli(["inspect", "-", "--format", "bv", "--json"], data)
    assert out.returncode == 0, out.stderr
    assert b'"patches": 32' in out.stdout
    png = tmp_path / "t.png"
    out = _cli(["render", "-", "--format", "bv", "-o", str(png), "--size", "32x24", "--level", "2"], data)
    assert out.returncode == 0, out.stderr
    ref = bezcore.render(bezcore.load(TEAPOT), 32, 24, level=2)
    from PIL import Image
    assert np.array_equal(np.asarray(Image.open(png).convert("RGB")), ref.rgb)


def test_cli_standard_input_needs_a_format():
    out = _cli(["inspect", "-"], b"")
    assert out.returncode == 2
    assert b"standard input, which has no file name to tell its format: give --format bv, obj or off" in out.stderr


def test_cli_names_its_flag_where_load_names_its_keyword(tmp_path, capsys):
    from bezcore.cli import main

    (tmp_path / "scene.txt").write_text("4 1\n")
    assert main(["inspect", str(tmp_path / "scene.txt")]) == 2
    err = capsys.readouterr().err
    assert "expected a .bv, .obj or .off file (or --format bv, obj or off), found 'txt'" in err
    assert "format=" not in err
