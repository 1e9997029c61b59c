"""The surface cache shared by processes: one build per key, no corrupt entry after a crash."""

import fcntl
import multiprocessing
import os
import signal
import time

import numpy as np
import trimesh

from pystipple.geometry.mesh_files import from_trimesh
from pystipple.surfaces.cache import SurfaceCache

import batch_helpers


def test_two_processes_build_one_surface_once(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    log = tmp_path / "builds.log"
    with ctx.Pool(2) as pool:
        results = pool.starmap(batch_helpers.build_slowly, [(tmp_path / "c", "k1", log)] * 2)
    assert len(log.read_text().split()) == 1  # the second waited for the first, then read it
    assert sorted(hit for _, hit in results) == [False, True]
    assert {faces for faces, _ in results} == {len(trimesh.creation.icosphere(2).faces)}


def test_worker_killed_mid_write_leaves_no_entry_and_no_lock(tmp_path):
    ctx = multiprocessing.get_context("spawn")
    folder, ready = tmp_path / "c", tmp_path / "ready"
    proc = ctx.Process(target=batch_helpers.hang_mid_write, args=(folder, "k2", ready))
    proc.start()
    deadline = time.monotonic() + 60
    while not ready.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert ready.exists()
    os.kill(proc.pid, signal.SIGKILL)
    proc.join()
    assert proc.exitcode == -signal.SIGKILL
    assert not (folder / "k2.arrays").exists()
    assert [p.name.endswith(".part") for p in folder.iterdir() if p.name.startswith(".k2")] == [True]
    with open(folder / "k2.lock", "a+b") as fh:  # the dead holder's lock went with it
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
        fcntl.flock(fh, fcntl.LOCK_UN)
    cache = SurfaceCache(folder)
    assert cache.load("k2") is None
    ball = from_trimesh(trimesh.creation.icosphere(1), name="ball")
    mesh, hit = cache.get_or_build("k2", lambda: ball)
    assert not hit and np.array_equal(SurfaceCache(folder).load("k2").faces, ball.faces)


def test_truncated_entry_is_rebuilt(tmp_path):
    cache = SurfaceCache(tmp_path)
    cache.path("k3").parent.mkdir(parents=True, exist_ok=True)
    cache.path("k3").write_bytes(b"PK\x03\x04 not a whole archive")
    ball = from_trimesh(trimesh.creation.icosphere(1), name="ball")
    mesh, hit = cache.get_or_build("k3", lambda: ball)
    assert not hit and cache.misses == 1 and cache.hits == 0
    again, hit = cache.get_or_build("k3", lambda: 1 / 0)
    assert hit and np.array_equal(again.vertices, ball.vertices)
