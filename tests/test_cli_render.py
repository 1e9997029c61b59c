import json
import time
import os
import subprocess
import sys

import numpy as np
import pytest
import trimesh
from PIL import Image

from pystipple.geometry.mesh_files import read_mesh

from conftest import subprocess_env
from pystipple.cli import main


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "capsule.stl"
    trimesh.creation.capsule(height=1.0, radius=0.5).export(path)
    return path


def render(args, capsys):
    code = main(["render", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_help_explains_every_option():
    out = subprocess.run([sys.executable, "-m", "pystipple", "render", "--help"],
                         capture_output=True, text=True, env=subprocess_env())
    assert out.returncode == 0
    for option in ("--size", "--style", "--color", "--opacity", "--texture", "--texture-screen-size",
                   "--cube-size", "--azimuth", "--elevation", "--zoom", "--ortho", "--json"):
        assert option in out.stdout
    top = subprocess.run([sys.executable, "-m", "pystipple", "--help"], capture_output=True,
                         text=True, env=subprocess_env())
    assert top.returncode == 0 and "render" in top.stdout


def test_json_report_and_png(tmp_path, mesh_file, capsys):
    out = tmp_path / "a.png"
    start = time.perf_counter()
    code, stdout, _ = render([mesh_file, "-o", out, "--size", "120", "90", "--json"], capsys)
    elapsed_ms = 1000.0 * (time.perf_counter() - start)
    assert code == 0
    report = json.loads(stdout)
    assert report["output"] == str(out) and report["level"] == 0
    assert report["faces"] == read_mesh(mesh_file).face_count
    assert 0.0 < report["render_ms"] < elapsed_ms
    image = np.asarray(Image.open(out))
    assert image.shape == (90, 120, 3) and len(np.unique(image)) > 1


def test_fixed_cube_size_and_zoom(tmp_path, mesh_file, capsys):
    _, a, _ = render([mesh_file, "-o", tmp_path / "a.png", "--size", "64", "--cube-size", "0.25",
                      "--json"], capsys)
    assert json.loads(a)["cube_size"] == 0.25
    _, b, _ = render([mesh_file, "-o", tmp_path / "b.png", "--size", "64", "--zoom", "3", "--json"],
                     capsys)
    _, c, _ = render([mesh_file, "-o", tmp_path / "c.png", "--size", "64", "--json"], capsys)
    # the first frame of a render sizes cubes afresh: a zoomed view gets smaller cubes
    assert json.loads(b)["cube_size"] == pytest.approx(json.loads(c)["cube_size"] / 3, rel=0.02)


def test_styles_and_colour(tmp_path, mesh_file, capsys):
    out = tmp_path / "c.png"
    code, _, _ = render([mesh_file, "-o", out, "--size", "64", "--style", "color-stipple",
                         "--color", "1,0,0", "--opacity", "1"], capsys)
    assert code == 0
    image = np.asarray(Image.open(out)).reshape(-1, 3).astype(int)
    assert np.any((image[:, 0] > 200) & (image[:, 1] < 60))


@pytest.mark.parametrize("args, message", [
    (["missing.stl"], "missing.stl: no such file"),
    (["{mesh}", "--zoom", "0"], "--zoom"),
    (["{mesh}", "--color", "2,0,0"], "--color"),
    (["{mesh}", "--opacity", "1.5"], "--opacity"),
    (["{mesh}", "--size", "0"], "--size"),
    (["{mesh}", "--style", "hatch"], "--style"),
    (["{mesh}", "--texture", "{bad_texture}"], "square"),
    (["{empty}"], "empty"),
])
def test_bad_input_exits_non_zero_and_writes_nothing(tmp_path, mesh_file, args, message):
    empty = tmp_path / "empty.obj"
    empty.write_text("")
    bad_texture = tmp_path / "bad.png"
    Image.fromarray(np.zeros((16, 32), np.uint8)).save(bad_texture)
    out = tmp_path / "never.png"
    args = [a.format(mesh=mesh_file, empty=empty, bad_texture=bad_texture) for a in args]
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", *args, "-o", str(out)],
                         capture_output=True, text=True, cwd=tmp_path, env=subprocess_env())
    assert run.returncode != 0
    assert message in run.stderr
    assert "Traceback" not in run.stderr
    assert len(run.stderr.strip().splitlines()[-1]) < 300
    assert not out.exists()
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".part")]


def test_unwritable_output_folder(tmp_path, mesh_file, capsys):
    code, _, err = render([mesh_file, "-o", tmp_path / "nowhere" / "x.png"], capsys)
    assert code == 2 and "does not exist" in err


def test_output_whose_folder_is_a_file(tmp_path, mesh_file, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, _, err = render([mesh_file, "-o", blocker / "x.png"], capsys)
    assert code == 2 and "is not a folder" in err


def test_output_gets_the_usual_file_mode(tmp_path, mesh_file, capsys):
    out = tmp_path / "mode.png"
    render([mesh_file, "-o", out, "--size", "16"], capsys)
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask


def test_hit_rule_option(tmp_path, mesh_file, capsys):
    images = {}
    for hit in ("clamp", "wrap"):
        out = tmp_path / f"{hit}.png"
        code, _, _ = render([mesh_file, "-o", out, "--size", "96", "--hit", hit], capsys)
        assert code == 0
        images[hit] = np.asarray(Image.open(out))
    assert not np.array_equal(images["clamp"], images["wrap"])
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(mesh_file), "-o",
                          str(tmp_path / "x.png"), "--hit", "mirror"], capture_output=True,
                         text=True, env=subprocess_env())
    assert run.returncode == 2 and "--hit" in run.stderr


def test_unwritable_folder_is_reported(tmp_path, mesh_file, capsys, monkeypatch):
    locked = tmp_path / "locked"
    locked.mkdir()
    real_access = os.access
    monkeypatch.setattr(os, "access", lambda p, mode: False if str(p) == str(locked) else
                        real_access(p, mode))  # root writes anywhere: pretend we may not
    code, _, err = render([mesh_file, "-o", locked / "x.png"], capsys)
    assert code == 2 and "is not writable" in err and not list(locked.iterdir())


@pytest.mark.parametrize("quiet", [False, True])
def test_no_progress_silences_the_surface_bar_of_a_scene(tmp_path, capsys, quiet, monkeypatch):
    from pystipple.files import progress

    monkeypatch.setattr(progress, "DELAY_S", 0.0)  # a bar even for this short build
    trimesh.creation.box().export(tmp_path / "a.stl")
    trimesh.creation.icosphere(2).export(tmp_path / "b.stl")
    scene = tmp_path / "s.toml"
    scene.write_text('[[structure]]\nname = "a"\nmesh = "a.stl"\n\n'
                     '[[structure]]\nname = "b"\nmesh = "b.stl"\n')
    argv = ["render", str(scene), "-o", str(tmp_path / "s.png"), "--size", "64"]
    assert main(argv + (["--no-progress"] if quiet else [])) == 0
    err = capsys.readouterr().err
    assert ("building surfaces" in err) is not quiet
    assert "wrote" in err


def test_json_into_a_closed_pipe_ends_without_a_traceback(tmp_path, mesh_file):
    import subprocess
    import sys

    from conftest import subprocess_env

    out = tmp_path / "p.png"
    child = subprocess.Popen([sys.executable, "-m", "pystipple", "render", str(mesh_file), "-o",
                              str(out), "--size", "32", "--json", "--no-progress"],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=subprocess_env())
    child.stdout.close()  # as `| head -c 0` does: the JSON has nowhere to go
    err = child.stderr.read().decode()
    assert child.wait() == 141
    assert "Traceback" not in err and err == ""
    assert out.stat().st_size > 100  # the picture was written before the report
