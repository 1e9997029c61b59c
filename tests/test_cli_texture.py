"""The ``pystipple texture`` sub-command, driven through its own parser."""

import argparse
import json

import numpy as np
import pytest
from PIL import Image

from pystipple.cli import main
from pystipple.cli import texture as cli
from pystipple.errors import InputError
from pystipple.texture.tone_texture import ToneTexture


def run(argv):
    parser = argparse.ArgumentParser(prog="pystipple")
    cli.register(parser.add_subparsers(dest="command"))
    args = parser.parse_args(["texture", *argv])
    return args.run(args)


def test_generate_bayer_json(tmp_path, capsys):
    out = tmp_path / "b.png"
    assert run(["-o", str(out), "--method", "bayer", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert out.is_file() and ToneTexture.load(out).tones == 8
    assert report["metrics"]["persistence"] == 1.0
    assert report["goals_met"] is False
    peak = [g for g in report["goals"] if g["goal"] == "peak"]
    assert all(g["shortfall"] > 0 for g in peak)
    assert "--method bayer" in report["command"]
    # The tone ramp, darkest tone included, is stated.
    assert report["metrics"]["ramp"][-1] == 0.5


def test_generate_self_similar_with_progress(tmp_path, capsys, monkeypatch):
    from pystipple.files import progress

    monkeypatch.setattr(progress, "DELAY_S", 0.0)  # the run is shorter than the usual delay
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.0)
    out = tmp_path / "s.png"
    assert run(["-o", str(out), "--size", "8", "--seed", "2"]) == 0
    captured = capsys.readouterr()
    bars = [line for line in captured.err.splitlines() if "self-similar 8x8" in line]
    assert bars and "\r" not in captured.err  # lines, stderr being no terminal
    assert all("/7" not in line and "move" not in line for line in bars)  # no step count
    assert "persistence: met" in captured.out


def test_measure_shipped_texture(capsys):
    from importlib import resources

    ref = resources.files("pystipple.data").joinpath("tone_16x16.png")
    with resources.as_file(ref) as path:
        assert run(["--measure", str(path), "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["goals_met"] is True
    assert len(report["metrics"]["per_tone"]) == 7
    assert {"rho", "peak", "split", "split_merged"} <= set(report["metrics"]["per_tone"][0])


def test_shipped_json_records_the_command_and_seed():
    from importlib import resources

    record = json.loads(resources.files("pystipple.data").joinpath("tone_16x16.json").read_text())
    assert record["seed"] == 0 and record["command"].startswith("pystipple texture")
    assert record["goals_met"] is True


def test_bad_inputs(tmp_path):
    bad = tmp_path / "wide.png"
    Image.fromarray(np.zeros((4, 8), dtype=np.uint8), mode="L").save(bad)
    with pytest.raises(InputError, match="square"):
        run(["--measure", str(bad)])
    with pytest.raises(InputError, match="--size"):
        run(["-o", str(tmp_path / "x.png"), "--size", "12"])
    with pytest.raises(InputError, match="does not exist"):
        run(["-o", str(tmp_path / "nope" / "x.png"), "--method", "bayer"])


def test_main_reports_errors_in_one_line(tmp_path, capsys):
    code = main(["texture", "--measure", str(tmp_path / "missing.png")])
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such file" in err[0]
