"""Sizes and estimates: each format's limit (as its own writer has it), a refusal that names
format, limit and way out, and renders of minutes or of more bytes than are free refused
unless --yes."""

import io
import shutil
import signal
import subprocess
import sys
import time
from collections import namedtuple
from pathlib import Path

import pytest
import trimesh
from PIL import Image

from conftest import default_signals, subprocess_env
from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.output import budget


@pytest.fixture(scope="module")
def ball(tmp_path_factory):
    path = tmp_path_factory.mktemp("mesh") / "ball.ply"
    trimesh.creation.icosphere(3).export(path)
    return path


def run(argv, capsys):
    code = main([*map(str, argv)])
    return code, capsys.readouterr().err


def saves(fmt, width, height=1, **options):
    try:
        Image.new("RGB", (width, height), "white").save(io.BytesIO(), format=fmt, **options)
        return True
    except (OSError, ValueError, OverflowError):
        return False


def test_format_limits_are_the_writers_own():
    """The numbers the refusals quote, checked against Pillow's encoders."""
    assert saves("WEBP", 16383, lossless=True) and not saves("WEBP", 16384, lossless=True)
    assert saves("JPEG", 65500, 8) and not saves("JPEG", 65501, 8)
    assert saves("GIF", 65535) and not saves("GIF", 65536)
    # No side limit of their own: one image in memory is what stops them at 16384.
    assert saves("TIFF", 70000, compression="tiff_deflate") and saves("BMP", 70000)
    assert budget.size_limit("a.webp").side == 16383
    assert budget.size_limit("a.webp", ("animation",)).side == 16383
    assert "the format's own limit" in budget.size_limit("a.webp").why
    for name in ("a.jpg", "a.tif", "a.bmp"):  # below their own limits: one image in memory
        assert budget.size_limit(name).side == 16384
        assert "one image in memory" in budget.size_limit(name).why


def test_one_image_limit_is_the_window_limit():
    from pystipple.render.gl.window import MAX_SIZE

    assert budget.ONE_IMAGE_MAX == MAX_SIZE


@pytest.mark.parametrize("suffix,side", [(".tif", 16384), (".tiff", 16384), (".jpg", 16384),
                                         (".jpeg", 16384), (".bmp", 16384), (".webp", 16383)])
def test_a_raster_over_its_limit_names_format_limit_and_way_out(suffix, side):
    budget.check_size(f"out{suffix}", side, side)  # at the limit: fine
    budget.check_size(f"out{suffix}", 10, side)
    with pytest.raises(InputError) as caught:
        budget.check_size(f"out{suffix}", side + 1, 7)
    text = str(caught.value)
    name = budget.size_limit(f"out{suffix}").format
    assert text.startswith(f"out{suffix}: {name} ")
    assert f"at most {side} x {side} pixels" in text and f"not {side + 1} x 7" in text
    assert text.endswith("; use .png (drawn in tiles, any size)")


def test_the_tiff_refusal_reads_as_the_issue_asks():
    with pytest.raises(InputError) as caught:
        budget.check_size("out.tif", 20000, 20000)
    assert str(caught.value) == ("out.tif: TIFF is written from one image in memory, at most "
                                 "16384 x 16384 pixels, not 20000 x 20000; use .png (drawn in "
                                 "tiles, any size)")


def test_png_and_svg_take_any_size():
    budget.check_size("out.png", 10 ** 6, 10 ** 6)
    budget.check_size("out.svg", 10 ** 6, 3)


def test_a_pdf_page_is_at_most_14400_points():
    budget.check_size("out.pdf", 14400, 100)  # 72 pixels per inch: one point per pixel
    with pytest.raises(InputError, match="at most 14400 x 14400 points.*give --dpi or "
                                         "--print-size.*or use .svg"):
        budget.check_size("out.pdf", 14401, 100)
    budget.check_size("out.pdf", 60000, 60000, page_mm=(5080.0, 5080.0))  # 200 inches
    with pytest.raises(InputError, match="this one would be 14457 x 14457"):
        budget.check_size("out.pdf", 100, 100, page_mm=(5100.0, 5100.0))


def test_animation_and_batch_limits():
    animation = ("animation",)
    budget.check_size("a.gif", 16384, 16384, animation)
    with pytest.raises(InputError, match="a.gif: GIF frames are drawn in one window of at most "
                                         "16384 x 16384 pixels, not 16385 x 10; give a smaller"):
        budget.check_size("a.gif", 16385, 10, animation)
    with pytest.raises(InputError, match="frames: Animation frames are drawn in one window"):
        budget.check_size("frames", 20000, 10, animation)
    with pytest.raises(InputError, match="WebP images are at most 16383"):
        budget.check_size("a.webp", 16384, 10, animation)
    budget.check_case_size("c.png", 16384, 16384)
    with pytest.raises(InputError, match=r"^c.png: size: a batch case is drawn in one window .* "
                                         r"render it alone with pystipple render"):
        budget.check_case_size("c.png", 16385, 16)


@pytest.mark.parametrize("width,height", [(1, 1), (33, 7), (64, 3), (1001, 2)])
def test_bmp_bytes_are_exact(width, height):
    """Rows padded to four bytes, a 54-byte header: as Pillow writes it."""
    buffer = io.BytesIO()
    Image.new("RGB", (width, height)).save(buffer, format="BMP")
    assert budget.estimate(width, height, ".bmp").bytes == len(buffer.getvalue())


def test_estimates_grow_with_pixels_faces_and_frames():
    small, big = budget.estimate(1024, 1024, ".png"), budget.estimate(2048, 2048, ".png")
    assert big.seconds == pytest.approx(4 * small.seconds)  # no faces: pixels alone
    assert big.bytes == pytest.approx(4 * small.bytes, abs=4)  # bytes are whole
    faces = budget.estimate(4096, 4096, ".png", faces=10 ** 6)
    # Four tiles of 2048: each face is drawn four times.
    assert faces.seconds - budget.estimate(4096, 4096, ".png").seconds == pytest.approx(
        4 * 10 ** 6 * budget.S_PER_FACE_DRAW)
    one = budget.estimate_animation(256, 256, 1, ".gif")
    assert budget.estimate_animation(256, 256, 36, ".gif").seconds == pytest.approx(
        36 * one.seconds)
    coarse = budget.estimate(4096, 4096, ".svg", texel_px=2.0)  # 2 ** -0.75 of the dots
    fine = budget.estimate(4096, 4096, ".svg")
    assert coarse.bytes == pytest.approx(fine.bytes * 2 ** -0.75, rel=1e-3)


def test_the_issues_two_long_renders_are_over_a_minute():
    for est in (budget.estimate(100000, 100000, ".png"),
                budget.estimate(236220, 236220, ".png")):  # 5000 mm at 1200 dpi
        assert est.seconds > budget.LIMIT_S
    assert budget.estimate(4096, 4096, ".png", faces=327680).seconds < budget.LIMIT_S


def test_describe_names_pixels_bytes_and_seconds():
    est = budget.Estimate(100000, 100000, bytes=6 * 10 ** 8, seconds=450.0)
    assert est.describe() == ("100000 x 100000 pixels (10 billion pixels), about 600 MB and "
                              "7.5 minutes")
    frames = budget.Estimate(512, 512, bytes=2500, seconds=2.0, frames=36)
    assert frames.describe() == ("36 frames of 512 x 512 pixels (9.44 million pixels), about "
                                 "2.5 kB and 2 s")


def test_a_render_of_minutes_is_refused_before_reading_its_input(tmp_path, capsys):
    code, err = run(["render", tmp_path / "missing.stl", "-o", tmp_path / "out.png",
                     "--size", "100000"], capsys)
    assert code == 2
    est = budget.estimate(100000, 100000, ".png")  # faces unknown yet: pixels alone
    assert err == (f"pystipple render: error: {tmp_path / 'out.png'}: {est.describe()} "
                   f"(estimated): over a minute; give --yes to start it anyway\n")
    assert err.count("100000 x 100000 pixels (10 billion pixels), about 600 MB and ") == 1
    code, err = run(["render", tmp_path / "missing.stl", "-o", tmp_path / "out.png",
                     "--print-size", "5000x5000mm", "--dpi", "1200"], capsys)
    assert code == 2 and "236220 x 236220 pixels" in err and "--yes" in err
    assert list(tmp_path.iterdir()) == []


def test_animate_and_batch_refuse_too_and_name_the_case(ball, tmp_path, capsys):
    code, err = run(["animate", ball, "-o", tmp_path / "a.gif", "--size", "4096",
                     "--frames", "100"], capsys)
    assert code == 2 and "100 frames of 4096 x 4096 pixels" in err and "--yes" in err
    code, err = run(["batch", ball, "--out", tmp_path / "out", "--size", "20000"], capsys)
    assert code == 2
    assert err.startswith("pystipple batch: error: ball.png: size: a batch case is drawn in one "
                          "window of at most 16384 x 16384 pixels, not 20000 x 20000")
    assert not (tmp_path / "out").exists() and not (tmp_path / "a.gif").exists()


Usage = namedtuple("Usage", "total used free")


def test_more_bytes_than_free_is_refused_unless_yes(ball, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(budget.shutil, "disk_usage", lambda folder: Usage(10 ** 6, 10 ** 6, 100))
    out = tmp_path / "out.png"
    code, err = run(["render", ball, "-o", out, "--size", "256"], capsys)
    assert code == 2
    assert "more than the 100 bytes free in" in err and "give --yes to start it anyway" in err
    assert not out.exists()
    code, err = run(["render", ball, "-o", out, "--size", "256", "--yes"], capsys)
    assert code == 0 and out.is_file()
    assert "more than the 100 bytes free" in err and "starting it (--yes)" in err
    code, err = run(["batch", ball, "--out", tmp_path / "b", "--size", "64", "--workers", "1",
                     "--no-progress"], capsys)
    assert code == 2 and "its 1 images, about" in err and "--yes" in err


def test_a_render_within_budget_says_nothing_of_it(ball, tmp_path, capsys):
    code, err = run(["render", ball, "-o", tmp_path / "out.jpg", "--size", "128"], capsys)
    assert code == 0 and "estimated" not in err and "--yes" not in err


def test_yes_starts_it_and_sigterm_stops_it_cleanly(ball, tmp_path):
    """--size 100000 --yes prints the estimate and starts; a SIGTERM then leaves nothing."""
    proc = subprocess.Popen([sys.executable, "-m", "pystipple", "render", str(ball), "-o",
                             str(tmp_path / "huge.png"), "--size", "100000", "--tile", "256",
                             "--yes", "--no-progress"], env=subprocess_env(),
                            stderr=subprocess.PIPE, text=True, preexec_fn=default_signals)
    deadline = time.monotonic() + 120
    while not list(tmp_path.glob(".*.part")) and time.monotonic() < deadline:
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.02)
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 143, err
    lines = err.strip().splitlines()
    assert "100000 x 100000 pixels" in lines[0] and lines[0].endswith("starting it (--yes)")
    assert lines[-1] == "pystipple render: stopped by SIGTERM"
    # the mesh's terms may be cached (the test's private cache folder); no output is left
    assert [p for p in tmp_path.iterdir() if p.name != "cache"] == []
