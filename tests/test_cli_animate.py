import json
import subprocess
import sys

import pytest
import trimesh
from PIL import Image

from conftest import subprocess_env
from pystipple.analysis import animation
from pystipple.cli import main


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "capsule.stl"
    trimesh.creation.capsule(height=1.0, radius=0.5).export(path)
    return path


def animate(args, capsys):
    code = main(["animate", *map(str, args)])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_help_lists_the_options():
    out = subprocess.run([sys.executable, "-m", "pystipple", "animate", "--help"],
                         capture_output=True, text=True, env=subprocess_env())
    assert out.returncode == 0
    for option in ("--rotate", "--zoom", "--frames", "--fps", "--size", "--texture-screen-size",
                   "--no-progress", "--json", ".mp4", "folder"):
        assert option in out.stdout
    top = subprocess.run([sys.executable, "-m", "pystipple", "--help"], capture_output=True,
                         text=True, env=subprocess_env())
    assert "animate" in top.stdout


def test_zoom_gif_splits_cubes(tmp_path, mesh_file, capsys, monkeypatch):
    from pystipple.files import progress

    monkeypatch.setattr(progress, "DELAY_S", 0.0)  # the bar of these few frames shows
    out = tmp_path / "zoom.gif"
    code, stdout, err = animate([mesh_file, "-o", out, "--zoom", "1", "8", "--frames", "7",
                                 "--size", "64", "48", "--texture-screen-size", "32", "--json"],
                                capsys)
    assert code == 0
    report = json.loads(stdout)
    assert report["frames"] == 7 and report["output"] == str(out)
    levels = [lv[0] for lv in report["levels"]]
    assert levels[0] == 0 and levels[-1] == 3 and levels == sorted(levels)
    assert "frames" in err  # the progress bar
    with Image.open(out) as im:
        assert im.n_frames == 7 and im.size == (64, 48)


def test_rotation_to_frames_folder(tmp_path, mesh_file, capsys):
    out = tmp_path / "frames"
    code, _, err = animate([mesh_file, "-o", out, "--frames", "3", "--size", "40",
                            "--no-progress"], capsys)
    assert code == 0 and "wrote" in err and "frame/s" not in err
    pngs = sorted(out.iterdir())
    assert len(pngs) == 3
    a, b = (Image.open(p).tobytes() for p in pngs[:2])
    assert a != b  # the default is a turn: frames differ


def test_errors_are_one_line_and_leave_no_file(tmp_path, mesh_file, capsys, monkeypatch):
    code, _, err = animate([tmp_path / "none.stl", "-o", tmp_path / "a.gif"], capsys)
    assert code == 2 and err.count("\n") == 1 and "no such file" in err
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    code, _, err = animate([mesh_file, "-o", tmp_path / "a.mp4", "--frames", "2"], capsys)
    assert code == 2 and err.count("\n") == 1 and "ffmpeg" in err
    code, _, err = animate([mesh_file, "-o", tmp_path / "a.webm"], capsys)
    assert code == 2 and "unsupported" in err
    assert list(tmp_path.iterdir()) == []


def test_default_texel_size_is_two_pixels_and_kept_when_given(tmp_path, mesh_file, capsys):
    def frames(*extra):
        out = tmp_path / f"f{len(list(tmp_path.iterdir()))}"
        code, _, _ = animate([mesh_file, "-o", out, "--frames", "2", "--rotate", "1",
                              "--size", "64", "--no-progress", *extra], capsys)
        assert code == 0
        return [Image.open(p).tobytes() for p in sorted(out.iterdir())]

    default = frames()
    assert default == frames("--texture-screen-size", str(2 * 16))  # shipped texture: 16 texels
    assert default != frames("--texture-screen-size", "16")
