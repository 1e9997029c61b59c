"""The shipped scenes render as planning pictures (Figure 5 c/d), and as all-dots (5 a/b)."""

import json

import numpy as np
import pytest
from PIL import Image

from conftest import SCENES, needs_cranium, needs_liver
from pystipple.cli import main


@pytest.fixture(scope="module")
def shared_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("scene-cache")


@pytest.fixture(autouse=True)
def private_cache(shared_cache, monkeypatch):
    """One cache for this module: each scene is built once, then read back."""
    monkeypatch.setenv("PYSTIPPLE_CACHE", str(shared_cache))
    return shared_cache


def render(scene, tmp_path, capsys, *extra):
    out = tmp_path / f"{scene}.png"
    code = main(["render", str(SCENES / f"{scene}.toml"), "-o", str(out), "--size", "256", "--json",
                 *extra])
    assert code == 0
    return json.loads(capsys.readouterr().out), np.asarray(Image.open(out)).astype(int)


def has_colour(image, rgb, tolerance=60):
    rgb = np.asarray(rgb) * 255
    return np.count_nonzero(np.abs(image - rgb).max(axis=-1) < tolerance)


@needs_liver
def test_liver_scene_colours_focus_and_stipples_context(tmp_path, capsys):
    report, image = render("liver", tmp_path, capsys)
    actors = {a["actor"]: a for a in report["actors"]}
    assert {"liver", "tumour", "vessels"} <= set(actors)
    assert actors["liver"]["style"] == "color-stipple" and actors["tumour"]["style"] == "shade"
    assert has_colour(image, (0.95, 0.80, 0.20), 90) > 200  # tumour (shaded yellow)
    assert np.count_nonzero(image.sum(axis=-1) < 60) > 200  # black dots
    # all dots: Figure 5a/b
    report, dots = render("liver", tmp_path, capsys, "--style", "stipple")
    assert {a["style"] for a in report["actors"]} == {"stipple"}
    grey = dots.max(axis=-1) - dots.min(axis=-1)
    assert np.count_nonzero(grey > 30) == 0  # no colour left
    assert np.count_nonzero(dots[..., 0] < 128) > 500


def test_neck_phantom_scene(tmp_path, capsys):
    report, image = render("neck", tmp_path, capsys)
    roles = {a["actor"] for a in report["actors"]}
    assert {"tumour", "lymph nodes", "vessels", "glands", "sternocleidomastoid"} <= roles
    assert np.count_nonzero(image[..., 0] < 128) > 300


@needs_cranium
def test_head_scene(tmp_path, capsys):
    report, image = render("head", tmp_path, capsys)
    assert report["faces"] > 10000
    assert np.count_nonzero(image.sum(axis=-1) < 200) > 500
