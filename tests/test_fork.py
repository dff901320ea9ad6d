"""A process forked after bezcore has run threads (multiprocessing's default on Linux) can still
call it: GNU OpenMP's threads do not survive fork(), so there it runs on one thread, and gives
the same results (each is the same for any thread count)."""
import multiprocessing
import sys

import numpy as np
import pytest

import bezcore

pytestmark = pytest.mark.skipif(sys.platform == "win32" or "fork" not in multiprocessing.get_all_start_methods(),
                                reason="needs fork()")


def _work(path):
    scene = bezcore.load(path)
    cam = bezcore.Camera.frame(scene, aspect=4 / 3)
    grid = bezcore.evaluate(scene.buckets[0].points, grid=9, threads=2).points
    mesh = bezcore.tessellate(scene, cam, 320, 240, threads=2)
    image = bezcore.render(scene, 96, 72, camera=cam, threads=2).rgb
    return bezcore.info()["threads"], grid.tobytes(), mesh.triangles.tobytes(), image.tobytes()


def test_a_forked_child_runs_on_one_thread_with_the_same_results(data_dir):
    path = str(data_dir / "teapot.bv")
    _, *parent = _work(path)  # the parent's threads (two asked for) have run before the fork
    with multiprocessing.get_context("fork").Pool(1) as pool:
        # a timeout, so that a hang fails the test instead of stopping the suite
        child_threads, *child = pool.apply_async(_work, (path,)).get(timeout=60)
    assert child_threads == 1
    assert child == parent
