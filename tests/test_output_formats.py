"""Every output is written in the format its name says, or refused before any work."""

import subprocess
import sys

import numpy as np
import pytest
import trimesh
from PIL import Image

from conftest import subprocess_env
from pystipple.cli import main


@pytest.fixture(scope="module")
def mesh_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("meshes") / "capsule.stl"
    trimesh.creation.capsule(height=1.0, radius=0.5).export(path)
    return path


@pytest.fixture(scope="module")
def reference(mesh_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("reference") / "reference.png"
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64"]) == 0
    return np.asarray(Image.open(out).convert("RGB")).astype(int)


@pytest.mark.parametrize("name, pillow_format, lossless", [
    ("a.png", "PNG", True), ("a.jpg", "JPEG", False), ("a.JPEG", "JPEG", False),
    ("a.tif", "TIFF", True), ("a.tiff", "TIFF", True), ("a.webp", "WEBP", True),
    ("a.bmp", "BMP", True), ("a.PNG", "PNG", True),
])
def test_render_writes_the_format_its_name_says(tmp_path, mesh_file, reference, name,
                                                pillow_format, lossless):
    out = tmp_path / name
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64"]) == 0
    with Image.open(out) as image:
        assert image.format == pillow_format
        pixels = np.asarray(image.convert("RGB")).astype(int)
    assert len(np.unique(reference)) > 1
    if lossless:
        assert np.array_equal(pixels, reference)
    else:
        assert np.abs(pixels - reference).mean() < 10


def test_tiff_output_reads_back_in_another_reader(tmp_path, mesh_file, reference):
    import tifffile

    out = tmp_path / "a.tif"
    assert main(["render", str(mesh_file), "-o", str(out), "--size", "64"]) == 0
    assert np.array_equal(tifffile.imread(out).astype(int), reference)


@pytest.mark.parametrize("name, message", [
    ("out.xyz", "unsupported image format '.xyz'; use one of .png, .jpg"),
    ("out.xyz", ".bmp, .svg, .pdf"),  # every format render writes is offered
    ("out.gif", "unsupported image format '.gif'"),
    ("out", "no file extension to tell the image format"),
])
def test_render_refuses_other_names_before_reading_the_input(tmp_path, name, message):
    out = tmp_path / name
    # The input does not exist: the output's name is checked first, before any work.
    run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(tmp_path / "no.stl"),
                          "-o", str(out)], capture_output=True, text=True, env=subprocess_env())
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1 and message in run.stderr, run.stderr
    assert str(out) in run.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name, pillow_format", [("a.gif", "GIF"), ("a.webp", "WEBP"),
                                                 ("a.png", "PNG")])
def test_animate_writes_the_format_its_name_says(tmp_path, mesh_file, name, pillow_format):
    out = tmp_path / name
    assert main(["animate", str(mesh_file), "-o", str(out), "--size", "48", "--frames", "3",
                 "--rotate", "40", "--no-progress"]) == 0
    with Image.open(out) as image:
        assert image.format == pillow_format
        assert image.n_frames == 3
        frames = []
        for k in range(3):
            image.seek(k)
            frames.append(np.asarray(image.convert("RGB")).astype(int))
    assert not np.array_equal(frames[0], frames[2])  # it turns
    assert np.count_nonzero(frames[0][..., 0] < 128) > 20  # dots


def test_animate_refuses_a_still_format(tmp_path, mesh_file):
    out = tmp_path / "a.jpg"
    run = subprocess.run([sys.executable, "-m", "pystipple", "animate", str(mesh_file), "-o",
                          str(out)], capture_output=True, text=True, env=subprocess_env())
    assert run.returncode == 2
    assert run.stderr.count("\n") == 1
    assert "unsupported animation format '.jpg'; use .gif, .webp, .png, .mp4" in run.stderr
    assert not out.exists()


def test_write_image_writes_the_format_its_name_says(tmp_path):
    from pystipple import write_image

    image = np.zeros((4, 4, 4), np.uint8)
    write_image(tmp_path / "a.jpg", image)
    assert Image.open(tmp_path / "a.jpg").format == "JPEG"
    assert [p.name for p in tmp_path.iterdir()] == ["a.jpg"]
