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
    print(failures)
''')


def test_a_failed_save_keeps_the_file_there_before(tmp_path):
    out = subprocess.run([sys.executable, "-c", CHILD, str(tmp_path)], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    failures = eval(out.stdout.strip().splitlines()[-1])
    assert [(n, e) for n, e, _ in failures] == [("scene.bv", 27), ("mesh.obj", 27), ("mesh.ply", 27)]  # EFBIG
    assert all(f == str(tmp_path / n) for n, _, f in failures)  # named as the caller named it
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
