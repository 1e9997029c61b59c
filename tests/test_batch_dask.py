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
from pystipple.batch.animate import render_animation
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


@pytest.mark.parametrize("address,says", [
    ("http://127.0.0.1:8786", "unknown protocol 'http://': give tcp://HOST:PORT or tls://HOST:PORT"),
    ("foo://127.0.0.1:8786", "unknown protocol 'foo://'"),
    ("tcp://127.0.0.1", "no port: give tcp://HOST:PORT"),
    ("tls://127.0.0.1:8786", "tls:// needs Dask's TLS settings distributed.comm.tls.ca-file"),
])
def test_an_unusable_scheduler_address_is_one_line_naming_what_to_set(address, says, inputs,
                                                                      tmp_path, capsys):
    import dask

    with dask.config.set({"distributed.comm.tls.ca-file": None,
                          "distributed.comm.tls.client.cert": None}):
        code = main(["batch", str(inputs / "capsule.stl"), "--out", str(tmp_path / "out"),
                     "--scheduler", address, "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(f"pystipple batch: error: {address}: --scheduler: {says}")
    if address.startswith("tls"):  # names the settings and their environment variables
        for name in ("distributed.comm.tls.client.cert", "distributed.comm.tls.client.key",
                     "DASK_DISTRIBUTED__COMM__TLS__CA_FILE"):
            assert name in err


def _self_signed(folder):
    """A certificate for 127.0.0.1 that is its own CA, and its key (openssl, a second)."""
    import shutil
    import subprocess

    if shutil.which("openssl") is None:
        pytest.skip("needs the openssl command (Debian package openssl) to make certificates")
    cert, key = folder / "cert.pem", folder / "key.pem"
    subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                    "-subj", "/CN=localhost", "-addext", "subjectAltName=IP:127.0.0.1",
                    "-keyout", str(key), "-out", str(cert)], check=True, capture_output=True)
    return cert, key


def test_batch_over_tls_with_dask_settings_equals_local_renders(inputs, tmp_path, capsys):
    import dask
    import distributed

    cert, key = (str(p) for p in _self_signed(tmp_path))
    security = distributed.Security(
        tls_ca_file=cert, tls_scheduler_cert=cert, tls_scheduler_key=key, tls_worker_cert=cert,
        tls_worker_key=key, tls_client_cert=cert, tls_client_key=key, require_encryption=True)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  protocol="tls", host="127.0.0.1", dashboard_address=None,
                                  security=security) as tls_cluster:
        address = tls_cluster.scheduler_address
        assert address.startswith("tls://127.0.0.1:")
        with dask.config.set({"distributed.comm.tls.ca-file": cert,
                              "distributed.comm.tls.client.cert": cert,
                              "distributed.comm.tls.client.key": key}):
            code = main(["batch", str(inputs / "capsule.stl"), "--out", str(tmp_path / "out"),
                         "--scheduler", address, "--size", "48", "--no-progress"])
    assert code == 0, capsys.readouterr().err
    assert main(["render", str(inputs / "capsule.stl"), "-o", str(tmp_path / "alone.png"),
                 "--size", "48"]) == 0
    assert pixels(tmp_path / "out" / "capsule.png") == pixels(tmp_path / "alone.png")
