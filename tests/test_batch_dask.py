"""The same batch on a Dask LocalCluster (two worker processes, loopback only)."""

import argparse
import json
import os
from pathlib import Path

import numpy as np
import pytest
import trimesh

from pystipple.scene.options import RenderOptions
from pystipple.batch.dask_pool import DaskPool, local_cluster
from pystipple.batch.frames import render_animation
from pystipple.batch.local_pool import LocalPool
from pystipple.cli import main


@pytest.fixture(scope="module")
def cluster():
    with local_cluster(2) as running:
        yield running


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("dask_inputs")
    trimesh.creation.capsule(height=1.0, radius=0.5).export(folder / "capsule.stl")
    trimesh.creation.torus(1.0, 0.4).export(folder / "torus.ply")
    (folder / "broken.obj").write_text("v 0 0 0\nf 1 2 3\n")
    return folder


def test_cluster_listens_on_loopback_only(cluster):
    assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
    workers = cluster.scheduler_info["workers"]
    assert len(workers) == 2 and all(a.startswith("tcp://127.0.0.1:") for a in workers)
    assert all(w["nthreads"] == 1 for w in workers.values())


def _listening(pids):
    """Local addresses (hex, as /proc/net/tcp writes them) of sockets that ``pids`` listen on."""
    inodes = set()
    for pid in pids:
        for fd in Path(f"/proc/{pid}/fd").glob("*"):
            try:
                target = os.readlink(fd)
            except OSError:
                continue
            if target.startswith("socket:["):
                inodes.add(target[8:-1])
    found = []
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        for line in Path(table).read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:  # LISTEN
                found.append(fields[1].split(":")[0])
    return found


def test_nothing_listens_beyond_loopback(cluster):
    children = [int(p) for p in Path(f"/proc/{os.getpid()}/task/{os.getpid()}/children")
                .read_text().split()]
    addresses = _listening([os.getpid(), *children])
    assert len(addresses) >= 3  # scheduler and two workers
    assert set(addresses) == {"0100007F"}  # 127.0.0.1


def pixels(path):
    from PIL import Image

    with Image.open(path) as im:
        return im.format, im.mode, im.tobytes()


def test_batch_on_the_cluster_equals_local_renders(cluster, inputs, tmp_path, capsys):
    out = tmp_path / "out"
    code = main(["batch", *(str(p) for p in sorted(inputs.iterdir())), "--out", str(out),
                 "--scheduler", cluster.scheduler_address, "--size", "64", "--azimuth", "40",
                 "--json", "--no-progress"])
    assert code == 1
    report = json.loads(capsys.readouterr().out)
    rows = {Path(r["output"]).name: r for r in report["cases"]}
    assert rows["broken.png"]["status"] == "failed" and "broken.obj" in rows["broken.png"]["message"]
    done = [rows["capsule.png"], rows["torus.png"]]
    assert all(r["status"] == "done" for r in done)
    assert all(r["worker"].split(":")[-1] != str(os.getpid()) for r in done)  # not the client
    for name, source in (("capsule", "capsule.stl"), ("torus", "torus.ply")):
        alone = tmp_path / f"{name}_alone.png"
        assert main(["render", str(inputs / source), "-o", str(alone), "--size", "64",
                     "--azimuth", "40"]) == 0
        assert pixels(out / f"{name}.png") == pixels(alone)  # text chunks name the command


def test_animation_on_the_cluster_equals_the_local_pool(cluster, inputs):
    opts = RenderOptions(size=(48, 48), texture_screen_size=24.0, progress=False)
    path = str(inputs / "capsule.stl")
    pool = DaskPool(cluster.scheduler_address)
    try:
        on_cluster, levels = render_animation(path, opts, 6, 90.0, (1.0, 5.0), pool)
    finally:
        pool.close()
    with LocalPool(1) as local:
        on_pool, local_levels = render_animation(path, opts, 6, 90.0, (1.0, 5.0), local)
    assert levels == local_levels and levels[-1][0] >= 2
    assert all(np.array_equal(a, b) for a, b in zip(on_cluster, on_pool))


def test_unreachable_scheduler_is_one_line():
    from pystipple.errors import InputError

    with pytest.raises(InputError) as caught:
        DaskPool("tcp://127.0.0.1:9", timeout="1s")
    message = str(caught.value)
    assert message.startswith("tcp://127.0.0.1:9: --scheduler: cannot reach the Dask scheduler")
    assert "\n" not in message
