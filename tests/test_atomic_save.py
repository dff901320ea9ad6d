"""A save that fails midway keeps the file that was there: Scene.save and Mesh.save write
beside the target and move the file over it. The failure is a real one, a write past the
process's file-size limit (EFBIG, as a full disk fails a write), in a child process."""
import subprocess
import sys
import textwrap

CHILD = textwrap.dedent('''
    import os, resource, signal, sys
    import numpy as np
    import bezcore
    d = sys.argv[1]
    rng = np.random.default_rng(0)
    small = bezcore.Scene.from_patches(rng.standard_normal((1, 4, 4, 3)))
    big = bezcore.Scene.from_patches(rng.standard_normal((400, 4, 4, 3)))
    small.save(os.path.join(d, "scene.bv"))
    bezcore.tessellate(small, level=1).save(os.path.join(d, "mesh.obj"))
    bezcore.tessellate(small, level=1).save(os.path.join(d, "mesh.ply"))
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write fails with EFBIG instead of killing us
    resource.setrlimit(resource.RLIMIT_FSIZE, (8192, 8192))
    failures = []
    for name, thing in (("scene.bv", big), ("mesh.obj", bezcore.tessellate(big, level=8)),
                        ("mesh.ply", bezcore.tessellate(big, level=8))):
        try:
            thing.save(os.path.join(d, name))
        except OSError as e:
            failures.append((name, e.errno, e.filename))
    # a device is written from a temporary file, which the limit fails too: named as the device
    frame = bezcore.render(small, 256, 256, level=2)
    for save in (lambda: big.save("/dev/null"), lambda: bezcore.tessellate(big, level=8).save("/dev/null", format="obj"),
                 lambda: frame.save("/dev/null", format="tiff")):
        try:
            save()
        except OSError as e:
            failures.append(("/dev/null", e.errno, e.filename))
    print(failures)
''')


def test_a_failed_save_keeps_the_file_there_before(tmp_path):
    out = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    failures = eval(out.stdout.strip().splitlines()[-1])
    assert [(n, e) for n, e, _ in failures] == [("scene.bv", 27), ("mesh.obj", 27), ("mesh.ply", 27)] + \
        [("/dev/null", 27)] * 3  # EFBIG
    assert all(f == (n if n.startswith("/") else str(tmp_path / n)) for n, _, f in failures)  # as the caller named it
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mesh.obj", "mesh.ply", "scene.bv"]  # no temporary left
    import bezcore
    import numpy as np
    rng = np.random.default_rng(0)
    small = rng.standard_normal((1, 4, 4, 3))
    assert np.array_equal(bezcore.load(tmp_path / "scene.bv").buckets[0].points, small)  # the first, whole
    assert len(bezcore.load(tmp_path / "mesh.obj").polyhedra[0].vertices) == 4  # level 1: the 4 corners
    assert (tmp_path / "mesh.ply").read_bytes().startswith(b"ply") and (tmp_path / "mesh.ply").stat().st_size < 8192


def test_a_save_through_a_link_replaces_the_file_it_names_and_keeps_its_mode(tmp_path):
    import os
    import numpy as np
    import bezcore
    scene = bezcore.Scene.from_patches(np.zeros((1, 2, 2, 3)))
    real = tmp_path / "real.bv"
    scene.save(real)
    os.chmod(real, 0o640)
    (tmp_path / "link.bv").symlink_to(real)
    bezcore.Scene.from_patches(np.ones((1, 2, 2, 3))).save(tmp_path / "link.bv")
    assert (tmp_path / "link.bv").is_symlink() and bezcore.load(real).buckets[0].points.min() == 1
    assert (real.stat().st_mode & 0o777) == 0o640
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.bv", "real.bv"]


def _saves(scene):
    """Each save a name without a suffix takes, with the bytes it writes to a regular file."""
    import bezcore

    mesh = bezcore.tessellate(scene, level=2)
    frame = bezcore.render(scene, 16, 12, level=2)
    return [("scene", scene.save), ("mesh", lambda p: mesh.save(p, format="ply")),
            ("image", lambda p: frame.save(p, format="png"))]


def test_a_named_pipe_is_written_into_not_replaced(tmp_path):
    """Moving a file over a FIFO (a viewer reading it) left the FIFO gone and the reader waiting:
    a pipe gets the bytes the file would hold, and stays a pipe."""
    import os
    import stat
    import threading

    import bezcore

    scene = bezcore.load(bezcore.examples.path("teapot"))
    for name, save in _saves(scene):
        save(tmp_path / f"{name}.ref")
        fifo = tmp_path / f"{name}.fifo"
        os.mkfifo(fifo)
        got = []
        reader = threading.Thread(target=lambda: got.append(open(fifo, "rb").read()), daemon=True)
        reader.start()
        save(fifo)
        reader.join(60)
        assert got == [(tmp_path / f"{name}.ref").read_bytes()], name
        assert stat.S_ISFIFO(os.stat(fifo).st_mode)
    assert not [p for p in tmp_path.iterdir() if ".tmp" in p.name]


def test_a_device_is_written_into_not_replaced(tmp_path):
    """A save to a device (/dev/null) replaced its node with a regular file. A null device made
    here (root may make one; others use /dev/null itself, which they cannot replace anyway)."""
    import os
    import stat

    import bezcore

    device = tmp_path / "null"
    try:
        os.mknod(device, 0o666 | stat.S_IFCHR, os.stat("/dev/null").st_rdev)
    except (PermissionError, AttributeError):
        device = "/dev/null"
    scene = bezcore.load(bezcore.examples.path("teapot"))
    for name, save in _saves(scene):
        save(device)
        assert stat.S_ISCHR(os.stat(device).st_mode), name
    assert sorted(p.name for p in tmp_path.iterdir()) == (["null"] if device != "/dev/null" else [])


def test_a_named_pipe_no_process_reads_is_refused(tmp_path, monkeypatch):
    """Opening a FIFO to write waits for a reader for ever: a save waits READER_WAIT_S (5 s;
    here shortened), then says so, as load does of a FIFO with no writer."""
    import os
    import time

    import pytest

    import bezcore
    from bezcore import atomic_write

    monkeypatch.setattr(atomic_write, "READER_WAIT_S", 0.3)
    fifo = tmp_path / "nobody.png"
    os.mkfifo(fifo)
    frame = bezcore.render(bezcore.load(bezcore.examples.path("teapot")), 16, 12, level=2)
    t0 = time.monotonic()
    with pytest.raises(OSError, match=r"a named pipe no process read within 0.3 s: '.*nobody.png'"):
        frame.save(fifo)
    assert time.monotonic() - t0 < 30
