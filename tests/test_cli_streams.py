"""Where the command line writes: `-o -`, an image or a mesh on standard output (a real pipe
here), the same bytes as the file, the report on standard error; what cannot be written there,
or a folder given for a file, refused before any work. And `-` for a scene on a standard input
that is a file read part-way."""
import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest

import bezcore
from bezcore.cli import main

TEAPOT = bezcore.examples.path("teapot")
RENDER = ["render", "example:teapot", "--size", "48x36", "--level", "3"]


#: the environment of a shell's command: standard output buffered (a test runner may set
#: PYTHONUNBUFFERED, under which a full stdout failed differently)
ENV = {k: v for k, v in os.environ.items() if k != "PYTHONUNBUFFERED"}


def _cli(args, **kw):
    streams = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE, "env": ENV, **kw}
    return subprocess.run([sys.executable, "-m", "bezcore", *args], timeout=300, **streams)


def test_render_to_standard_output_writes_the_files_bytes(tmp_path):
    out = _cli([*RENDER, "-o", "-"])
    assert out.returncode == 0, out.stderr
    assert _cli([*RENDER, "-o", str(tmp_path / "t.png")]).returncode == 0
    assert out.stdout == (tmp_path / "t.png").read_bytes()
    assert out.stderr.startswith(b"wrote standard output: 48x36, ")  # (the report, off the image's stream)


def test_render_json_goes_to_standard_error_with_the_image_on_standard_output():
    out = _cli([*RENDER, "-o", "-", "--json"])
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(b"\x89PNG\r\n\x1a\n")
    stats = json.loads(out.stderr)
    assert stats["frames"][0]["output"] == "-" and stats["frames"][0]["width"] == 48


@pytest.mark.parametrize("fmt, pil", [("tiff", "TIFF"), ("tif", "TIFF"), ("jpeg", "JPEG"), ("png", "PNG")])
def test_render_output_format_on_a_pipe(fmt, pil):
    """TIFF seeks back to write its directory: through a pipe it is made in memory first."""
    from PIL import Image

    out = _cli([*RENDER, "-o", "-", "--output-format", fmt])
    assert out.returncode == 0, out.stderr
    back = Image.open(io.BytesIO(out.stdout))
    assert back.format == pil and back.size == (48, 36)
    if pil != "JPEG":
        ref = bezcore.render(bezcore.load(TEAPOT), 48, 36, level=3)
        assert np.array_equal(np.asarray(back.convert("RGB")), ref.rgb)


@pytest.mark.parametrize("fmt", ["obj", "ply"])
def test_tessellate_to_standard_output_writes_the_files_bytes(tmp_path, fmt):
    args = ["tessellate", "example:teapot", "--level", "3"]
    out = _cli([*args, "-o", "-"] + (["--output-format", fmt] if fmt != "obj" else []))  # (obj: the default)
    assert out.returncode == 0, out.stderr
    assert _cli([*args, "-o", str(tmp_path / f"t.{fmt}")]).returncode == 0
    assert out.stdout == (tmp_path / f"t.{fmt}").read_bytes()
    assert out.stderr.startswith(b"wrote standard output: ")


def test_stdin_to_stdout():
    data = open(TEAPOT, "rb").read()
    a = _cli(["render", "-", "--format", "bv", "-o", "-", "--size", "48x36", "--level", "3"], input=data)
    b = _cli([*RENDER, "-o", "-"])
    assert a.returncode == 0 and a.stdout == b.stdout


@pytest.mark.parametrize("args, message", [
    ([*RENDER, "-o", "-", "--frames", "2"], "-o - writes one image to standard output: --frames needs a file name"),
    ([*RENDER, "-o", "-", "--output-format", "jpeg", "--transparent"],
     "cannot save a transparent image as standard output: JPEG files do not keep its alpha"),
    ([*RENDER, "-o", "-", "--output-format", "nope"], "as standard output: no image format is called 'nope'"),
    ([*RENDER, "-o", "x.png", "--output-format", "png"], "--output-format applies to -o -"),
    (["tessellate", "example:teapot", "-o", "x.obj", "--output-format", "ply"], "--output-format applies to -o -"),
    (["tessellate", "example:teapot", "-o", "x.stl"], "expected a .obj or .ply file name (or - for standard output)"),
    # a folder for a file name: render wrote FOLDER.png beside it, or said FOLDER/.png had no suffix
    ([*RENDER, "-o", "."], "cannot write '.': it is a folder; give a file name, such as './image.png'"),
    ([*RENDER, "-o", "sub/"], "cannot write 'sub/': it is a folder; give a file name, such as 'sub/image.png'"),
    (["tessellate", "example:teapot", "-o", "."], "it is a folder; give a file name, such as './mesh.obj'"),
    (["tessellate", "example:teapot", "-o", "sub/.obj"], "cannot save 'sub/.obj': expected a .obj or .ply file"),
])
def test_what_cannot_be_written_is_refused_first(tmp_path, monkeypatch, capsys, args, message):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and "format=" not in err
    assert [p.name for p in tmp_path.rglob("*")] == ["sub"]


class _Terminal(io.TextIOWrapper):
    def isatty(self):
        return True


def test_a_terminal_is_not_written_to(monkeypatch, capsys):
    """Its bytes would show as text: refused, before the scene is read."""
    for command, what in ((["render", "no-such-scene.bv"], "the image"),
                          (["tessellate", "no-such-scene.bv"], "the mesh")):
        terminal = _Terminal(io.BytesIO())
        monkeypatch.setattr(sys, "stdout", terminal)
        assert main([*command, "-o", "-"]) == 2
        monkeypatch.undo()
        err = capsys.readouterr().err
        assert f"-o - writes {what} to standard output, which is a terminal here" in err
        assert "no-such-scene" not in err and terminal.buffer.getvalue() == b""


def test_a_reader_that_stops_early_ends_the_command_quietly():
    """(bezcore render ... -o - | head -c 100): as a process ended by SIGPIPE, no traceback."""
    big = ["render", "example:teapot", "--size", "512x512", "--level", "2", "--output-format", "tiff", "-o", "-"]
    proc = subprocess.Popen([sys.executable, "-m", "bezcore", *big], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    head = proc.stdout.read(100)  # (a 768 KiB image: more than a pipe holds)
    proc.stdout.close()
    err = proc.stderr.read()
    assert proc.wait(timeout=300) == 141 and len(head) == 100
    assert b"Traceback" not in err and b"Error" not in err


def test_a_standard_input_file_read_part_way_is_refused(tmp_path):
    """- opens standard input anew (/dev/stdin), from the file's start: where the shell read part
    of it first, that is not what it meant, so it is refused; from its start it is read."""
    with open(TEAPOT, "rb") as f:
        whole = _cli(["inspect", "-", "--format", "bv", "--json"], stdin=f)
        f.seek(10)
        part = _cli(["inspect", "-", "--format", "bv", "--json"], stdin=f)
    assert whole.returncode == 0 and json.loads(whole.stdout)["patches"] == 32
    assert part.returncode == 2
    assert b"standard input is a file the shell has read 10 bytes of already" in part.stderr


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="no /dev/full")
@pytest.mark.parametrize("unbuffered", [False, True], ids=["buffered", "unbuffered"])
def test_a_full_standard_output_is_named(unbuffered):
    """Once: the bytes a buffered stdout still held failed again at exit ("Exception ignored",
    status 120)."""
    with open("/dev/full", "wb") as full:
        out = _cli([*RENDER, "-o", "-"], stdout=full, env={**ENV, **({"PYTHONUNBUFFERED": "1"} if unbuffered else {})})
    assert out.returncode == 2
    assert out.stderr.decode().strip() == "bezcore: error: cannot write the image to standard output: No space " \
                                          "left on device"


@pytest.mark.parametrize("unbuffered", [False, True], ids=["buffered", "unbuffered"])
def test_a_non_blocking_standard_output_that_fills_is_an_error(unbuffered):
    """A raw (python -u) non-blocking stdout's write returns None when full: it was taken as
    written whole, and 64 KiB of a 768 KiB image arrived with status 0."""
    read_end, write_end = os.pipe()
    os.set_blocking(write_end, False)
    big = ["render", "example:teapot", "--size", "512x512", "--level", "2", "--output-format", "tiff", "-o", "-"]
    try:
        out = _cli(big, stdout=write_end, env={**ENV, **({"PYTHONUNBUFFERED": "1"} if unbuffered else {})})
    finally:
        os.close(write_end)
        os.close(read_end)
    assert out.returncode == 2
    assert b"cannot write the image to standard output" in out.stderr and b"Traceback" not in out.stderr


def test_dev_stdout_is_standard_output(tmp_path):
    """-o /dev/stdout is -o -: the report went into the image through a pipe, and over a file
    the image went to a new file /dev/stdout.png."""
    if not os.path.exists("/dev/stdout"):
        pytest.skip("no /dev/stdout")
    ref = _cli([*RENDER, "-o", "-"]).stdout
    piped = _cli([*RENDER, "-o", "/dev/stdout", "--json"])
    assert piped.returncode == 0 and piped.stdout == ref and json.loads(piped.stderr)["frames"][0]["width"] == 48
    with open(tmp_path / "t.png", "wb") as f:
        assert _cli([*RENDER, "-o", "/dev/stdout"], stdout=f).returncode == 0
    assert (tmp_path / "t.png").read_bytes() == ref


def test_tiff_to_standard_output_redirected_to_a_file(tmp_path):
    """A file under standard output can seek, but the image is written as it comes there too."""
    from PIL import Image

    with open(tmp_path / "t.tif", "wb") as f:
        assert _cli([*RENDER, "-o", "-", "--output-format", "tiff"], stdout=f).returncode == 0
    assert _cli([*RENDER, "-o", str(tmp_path / "ref.tif")]).returncode == 0
    assert (tmp_path / "t.tif").read_bytes() == (tmp_path / "ref.tif").read_bytes()
    assert Image.open(tmp_path / "t.tif").size == (48, 36)


def test_a_named_pipe_for_a_file_name_gets_the_output(tmp_path):
    """-o FIFO (a viewer reading it) or /dev/null: written into as it is, in --output-format's
    format (PNG, obj by default); render named FIFO.png before, and tessellate refused it."""
    import threading

    for command, fmt, ref_name in ((RENDER, [], "ref.png"), (RENDER, ["--output-format", "tiff"], "ref.tif"),
                                   (["tessellate", "example:teapot", "--level", "3"], [], "ref.obj"),
                                   (["tessellate", "example:teapot", "--level", "3"], ["--output-format", "ply"],
                                    "ref.ply")):
        fifo = tmp_path / "fifo"
        os.mkfifo(fifo)
        got = []
        reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
        reader.start()
        out = _cli([*command, "-o", str(fifo), *fmt])
        reader.join(60)
        assert out.returncode == 0, out.stderr
        assert _cli([*command, "-o", str(tmp_path / ref_name)]).returncode == 0
        assert got == [(tmp_path / ref_name).read_bytes()], command
        fifo.unlink()
    # a FIFO's suffix names the format where --output-format does not (it wrote PNG to view.jpg)
    from PIL import Image

    for name, fmt, pil in (("view.jpg", [], "JPEG"), ("view.jpg", ["--output-format", "png"], "PNG")):
        fifo = tmp_path / name
        os.mkfifo(fifo)
        got = []
        reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
        reader.start()
        assert _cli([*RENDER, "-o", str(fifo), *fmt]).returncode == 0
        reader.join(60)
        assert Image.open(io.BytesIO(got[0])).format == pil
        fifo.unlink()
    assert main([*RENDER, "-o", "/dev/null"]) == 0
    assert main([*RENDER, "-o", "/dev/null", "--frames", "2"]) == 2
    assert sorted(p.name for p in tmp_path.iterdir()) == ["ref.obj", "ref.ply", "ref.png", "ref.tif"]


def test_a_named_pipe_whose_reader_closes_early_is_said(tmp_path):
    """Standard output's reader closing early ends the command quietly (status 141); a named
    pipe given to -o is an output asked for by name: its early close is an error, named."""
    fifo = tmp_path / "fifo.tif"
    os.mkfifo(fifo)
    big = ["render", "example:teapot", "--size", "512x512", "--level", "2", "-o", str(fifo)]
    proc = subprocess.Popen([sys.executable, "-m", "bezcore", *big], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            env=ENV)
    with open(fifo, "rb") as f:
        f.read(100)
    out, err = proc.communicate(timeout=300)
    assert proc.returncode == 2 and b"Broken pipe" in err and str(fifo).encode() in err


def test_a_terminal_named_for_the_output_is_refused(capsys):
    """-o /dev/pts/N (or /dev/tty) is a device like /dev/null, but the image's bytes would show
    as text there, as on a terminal standard output: refused, before the scene is read."""
    leader, follower = os.openpty()
    try:
        name = os.ttyname(follower)
        for command in (["render", "no-such-scene.bv"], ["tessellate", "no-such-scene.bv"]):
            assert main([*command, "-o", name]) == 2
            err = capsys.readouterr().err
            assert f"-o {name} is a terminal" in err and "no-such-scene" not in err
    finally:
        os.close(leader)
        os.close(follower)
