"""Batch rendering on local worker processes: cases, summary, failures, retries, resume, Ctrl-C."""

import csv
import io
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import trimesh
from PIL import Image

from conftest import default_signals, subprocess_env
from pystipple.batch.cases import read_manifest
from pystipple.batch.local_pool import LocalPool
from pystipple.batch.run import run_batch
from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.scene.options import RenderOptions
from pystipple.files.signals import descendants

import batch_helpers


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("inputs")
    trimesh.creation.capsule(height=1.0, radius=0.5).export(folder / "capsule.stl")
    trimesh.creation.icosphere(3).export(folder / "ball.ply")
    (folder / "corrupt.stl").write_bytes(b"solid nonsense\nfacet normal 0 0\n")
    (folder / "pair.toml").write_text(
        'title = "pair"\n'
        '[[structure]]\nname = "capsule"\nmesh = "capsule.stl"\nstyle = "stipple"\n'
        '[[structure]]\nname = "ball"\nmesh = "ball.ply"\nstyle = "shade"\n'
        'color = [0.8, 0.2, 0.1]\nopacity = 0.5\n')
    return folder


def pixels(path):
    """A PNG's format and pixels (its text chunks name the command, which differs)."""
    with Image.open(path) as im:
        return im.format, im.mode, np.asarray(im).tobytes()


def render_alone(tmp_path, input_path, *options):
    out = tmp_path / f"alone_{Path(input_path).stem}.png"
    assert main(["render", str(input_path), "-o", str(out), *options]) == 0
    return pixels(out)


def no_partial_files(folder):
    return [p.name for p in Path(folder).iterdir() if p.name.endswith(".part")]


def test_manifest_rows_csv_and_toml(tmp_path, inputs):
    (tmp_path / "m.csv").write_text(
        "input,output,size,view,style\n"
        f"{inputs / 'capsule.stl'},front.png,64x48,,\n"
        f"{inputs / 'capsule.stl'},side.png,,\"90,20\",shade\n")
    defaults = RenderOptions(size=(32, 32), zoom=2.0)
    cases = read_manifest(tmp_path / "m.csv", defaults)
    assert [c.output for c in cases] == ["front.png", "side.png"]
    assert cases[0].options == defaults.replace(size=(64, 48))
    assert cases[1].options == defaults.replace(azimuth=90.0, elevation=20.0, style="shade")
    # TOML: typed values; inputs relative to the manifest's folder.
    (inputs / "study.toml").write_text(
        '[[case]]\ninput = "ball.ply"\nsize = [40, 30]\northo = true\ncolor = [1, 0, 0]\n')
    [case] = read_manifest(inputs / "study.toml", RenderOptions())
    assert case.input == str(inputs / "ball.ply") and case.output == "ball.png"
    assert case.options == RenderOptions(size=(40, 30), ortho=True, color=(1.0, 0.0, 0.0))


@pytest.mark.parametrize("text, message", [
    ("input,colour\n{capsule},1\n", "row 2: colour: unknown column"),
    ("input,size\n{capsule},0\n", "row 2: size: expected a positive integer"),
    ("input\nmissing.stl\n", "row 2: input: no such file"),
    ("input,output\n{capsule},../up.png\n", "row 2: output: must be a plain file name"),
    ("input,output\n{capsule},a.gif\n", "row 2: output: batch writes PNG"),
    ("name\nx\n", "needs a header row with an 'input' column"),
])
def test_bad_manifest_is_one_line_naming_row_and_field(tmp_path, inputs, text, message):
    path = tmp_path / "bad.csv"
    path.write_text(text.replace("{capsule}", str(inputs / "capsule.stl")))
    with pytest.raises(InputError) as caught:
        read_manifest(path, RenderOptions())
    assert str(caught.value).startswith(str(path)) and message in str(caught.value)
    assert "\n" not in str(caught.value)


def test_batch_renders_each_case_as_render_would_and_reports_the_bad_one(tmp_path, inputs, capsys,
                                                                        monkeypatch):
    from pystipple.files import progress

    monkeypatch.setattr(progress, "DELAY_S", 0.0)  # the bar of these quick cases shows
    out = tmp_path / "out"
    manifest = tmp_path / "m.csv"
    manifest.write_text(f"input,output,view,size\n{inputs / 'capsule.stl'},turned.png,\"60,-30\",48\n")
    args = ["batch", str(inputs / "capsule.stl"), str(inputs / "ball.ply"),
            str(inputs / "corrupt.stl"), str(inputs / "pair.toml"), "--manifest", str(manifest),
            "--out", str(out), "--workers", "2", "--size", "64", "40"]
    assert main(args) == 1  # one case failed
    err = capsys.readouterr().err
    assert "cases" in err and "failed=1" in err  # the bar counts failures
    assert f"failed: {inputs / 'corrupt.stl'}" in err
    summary = json.loads((out / "batch.json").read_text())["cases"]
    by_output = {Path(r["output"]).name: r for r in summary}
    assert sorted(by_output) == ["ball.png", "capsule.png", "corrupt.png", "pair.png", "turned.png"]
    bad = by_output.pop("corrupt.png")
    assert bad["status"] == "failed" and "corrupt.stl" in bad["message"]
    assert not (out / "corrupt.png").exists()
    for row in by_output.values():
        assert row["status"] == "done" and row["worker"].split(":")[-1] != str(os.getpid())
    with open(out / "batch.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["status"] for r in rows] == [r["status"] for r in summary]
    assert list(rows[0]) == ["input", "output", "status", "message", "seconds", "worker"]
    # Pixel for pixel what `pystipple render` writes for each case alone.
    for name in ("capsule", "ball", "pair"):
        source = next(inputs.glob(f"{name}.*"))
        assert pixels(out / f"{name}.png") == render_alone(tmp_path, source, "--size", "64", "40")
    assert pixels(out / "turned.png") == render_alone(
        tmp_path, inputs / "capsule.stl", "--size", "48", "--azimuth", "60", "--elevation", "-30")
    with Image.open(out / "pair.png") as im:
        assert im.size == (64, 40) and im.mode == "RGB"
    assert no_partial_files(out) == []

    # A rerun skips what is done and tries the failed case again; --force redoes all.
    stamps = {p.name: p.stat().st_mtime_ns for p in out.glob("*.png")}
    assert main(args[:-5] + ["--workers", "1", "--size", "64", "40", "--no-progress"]) == 1
    again = {Path(r["output"]).name: r["status"]
             for r in json.loads((out / "batch.json").read_text())["cases"]}
    assert again == {"capsule.png": "skipped", "ball.png": "skipped", "corrupt.png": "failed",
                     "pair.png": "skipped", "turned.png": "skipped"}
    assert {p.name: p.stat().st_mtime_ns for p in out.glob("*.png")} == stamps


def test_worker_killed_mid_case_is_retried_once(tmp_path, monkeypatch):
    with LocalPool(2) as pool:
        results = dict(pool.run(batch_helpers.die_once, [(tmp_path / "a", "a")]))
        assert results[0]["status"] == "done" and results[0]["value"] == "a"
        assert (tmp_path / "a").read_text() != results[0]["worker"]  # a new process did it
        results = dict(pool.run(batch_helpers.die_always, [()]))
        assert results[0]["status"] == "failed"
        assert "SIGKILL" in results[0]["message"] and "2 times" in results[0]["message"]
        assert dict(pool.run(batch_helpers.echo, [(1,), (2,)]))[1]["value"] == 2
        procs = [w.process for w in pool._procs]
    assert procs and not any(p.is_alive() for p in procs)


def test_killed_case_leaves_no_partial_output(tmp_path, inputs, monkeypatch):
    monkeypatch.setenv("BATCH_TEST_MARKERS", str(tmp_path))
    from pystipple.batch.cases import cases_from_inputs

    cases = cases_from_inputs([inputs / "capsule.stl", inputs / "ball.ply"],
                              RenderOptions(size=(32, 32)))
    with LocalPool(1) as pool:
        rows = run_batch(cases, tmp_path / "out", pool, progress=False,
                         task=batch_helpers.render_or_die)
    assert [r["status"] for r in rows] == ["done", "done"]
    assert (tmp_path / "capsule.stl.died").exists() and (tmp_path / "ball.ply.died").exists()
    assert pixels(tmp_path / "out" / "ball.png") == render_alone(
        tmp_path, inputs / "ball.ply", "--size", "32")
    assert no_partial_files(tmp_path / "out") == []


def test_ctrl_c_stops_workers_and_leaves_no_partial_files(tmp_path, inputs):
    many = tmp_path / "many"
    many.mkdir()
    for k in range(12):
        (many / f"case{k:02d}.stl").write_bytes((inputs / "capsule.stl").read_bytes())
    out = tmp_path / "out"
    proc = subprocess.Popen([sys.executable, "-m", "pystipple", "batch", *sorted(map(str, many.iterdir())),
                             "--out", str(out), "--workers", "2", "--size", "96", "--no-progress"],
                            env=subprocess_env(), stderr=subprocess.PIPE, text=True,
                            preexec_fn=default_signals)  # Ctrl-C reaches it even under nohup
    deadline = time.monotonic() + 60
    while not list(out.glob("*.png")) and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.05)
    workers = descendants(proc.pid)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "pystipple batch: interrupted"
    assert len(workers) >= 3  # the two workers and the resource tracker, at least
    # The workers were joined before exit; the helpers go when their pipes close.
    deadline = time.monotonic() + 10
    while [pid for pid in workers if Path(f"/proc/{pid}").exists()] and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not [pid for pid in workers if Path(f"/proc/{pid}").exists()]
    assert no_partial_files(out) == []
    statuses = [r["status"] for r in json.loads((out / "batch.json").read_text())["cases"]]
    assert "not run" in statuses and "done" in statuses
    # Resume: the rerun does only what is left.
    done = statuses.count("done")
    rerun = subprocess.run([sys.executable, "-m", "pystipple", "batch", *sorted(map(str, many.iterdir())),
                            "--out", str(out), "--workers", "1", "--size", "96", "--no-progress"],
                           env=subprocess_env(), capture_output=True, text=True, timeout=120)
    assert rerun.returncode == 0, rerun.stderr
    statuses = [r["status"] for r in json.loads((out / "batch.json").read_text())["cases"]]
    assert statuses.count("skipped") == done and statuses.count("done") == 12 - done


def test_help_and_bad_arguments(tmp_path, inputs, capsys):
    out = subprocess.run([sys.executable, "-m", "pystipple", "batch", "--help"],
                         capture_output=True, text=True, env=subprocess_env())
    assert out.returncode == 0
    for text in ("--manifest", "--workers", "--scheduler", "--force", "batch.json", "byte for byte"):
        assert text in out.stdout
    assert main(["batch", "--out", str(tmp_path / "o")]) == 2
    assert "give INPUT files or a --manifest" in capsys.readouterr().err
    assert main(["batch", str(inputs / "capsule.stl"), str(inputs / "capsule.stl"),
                 "--out", str(tmp_path / "o")]) == 2
    assert "two cases write 'capsule.png'" in capsys.readouterr().err
    assert main(["batch", str(tmp_path / "nope.stl"), "--out", str(tmp_path / "o")]) == 2
    assert "nope.stl: no such file" in capsys.readouterr().err


def test_bench_smoke_run(tmp_path):
    from bench.batch import main as bench_main

    assert bench_main(["--cases", "2", "--faces", "400", "--size", "32", "--repeats", "1",
                       "--no-dask", "--out", str(tmp_path)]) == 0
    report = json.loads((tmp_path / "batch.json").read_text())
    assert report["outputs_identical_across_modes"] is True
    assert set(report["median_seconds"]) == {"local_1", "local_2"}
    assert abs(report["faces_per_case"] - 400) <= 40 and report["machine"]["cpu_count"] >= 1
    assert len(report["runs"]["local_2"][0]["workers"]) in (1, 2)


def test_a_worker_keeps_one_context_across_cases(inputs):
    from pystipple.batch.tasks import render_case
    from pystipple.scene.options import RenderOptions

    tasks = [(str(inputs / "capsule.stl"), RenderOptions(size=size))
             for size in ((32, 32), (48, 24), (32, 32))]
    tasks.append((str(inputs / "ball.ply"), RenderOptions(size=(32, 32))))
    with LocalPool(1) as pool:
        results = [r for _, r in sorted(pool.run(render_case, tasks))]
    assert [r["status"] for r in results] == ["done"] * 4
    assert len({(r["worker"], r["context"]) for r in results}) == 1
    assert results[0]["compiles"] >= 1 and results[-1]["compiles"] == results[0]["compiles"]
    sizes = [Image.open(io.BytesIO(r["png"])).size for r in results]
    assert sizes == [(32, 32), (48, 24), (32, 32), (32, 32)]


def test_workers_share_the_cores_between_their_rasterisers(monkeypatch):
    from pystipple.batch import local_pool

    monkeypatch.delenv("LP_NUM_THREADS", raising=False)
    monkeypatch.setattr(local_pool, "usable_cores", lambda: 8)
    assert local_pool.rasteriser_threads(1) is None  # one worker keeps llvmpipe's own choice
    assert local_pool.rasteriser_threads(2) == 4
    assert local_pool.rasteriser_threads(3) == 2
    assert local_pool.rasteriser_threads(16) == 1
    monkeypatch.setenv("LP_NUM_THREADS", "3")
    assert local_pool.rasteriser_threads(2) is None  # the user's setting wins
