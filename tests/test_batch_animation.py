"""Animations split over workers equal the serial render pixel for pixel."""

import json

import numpy as np
import pytest
import trimesh

from pystipple.analysis.animation import render_sequence
from pystipple.batch.animate import render_animation
from pystipple.batch.frames import chunks, level_schedule, sequence_cameras
from pystipple.batch.local_pool import LocalPool
from pystipple.cli import main
from pystipple.scene.options import RenderOptions
from pystipple.scene.pipeline import build_renderer
from pystipple.render.gl.window import OffscreenWindow


@pytest.fixture(scope="module")
def capsule(tmp_path_factory):
    path = tmp_path_factory.mktemp("anim") / "capsule.stl"
    trimesh.creation.capsule(height=1.0, radius=0.5).export(path)
    return path


def options(**changes):
    return RenderOptions(**{"size": (64, 48), "texture_screen_size": 32.0, "progress": False,
                            **changes})


def serial(path, opts, count, rotate, zoom):
    renderer, _ = build_renderer(path, opts)
    with OffscreenWindow(64, 48) as window:
        return [(image, [s.level for s in record["states"]])
                for image, record in render_sequence(renderer, window, count, rotate, zoom)]


def test_chunks_cover_every_frame_once():
    assert [len(c) for c in chunks(9, 4)] in ([2, 2, 3, 2], [2, 3, 2, 2])
    assert chunks(2, 8) == [[0], [1]]
    assert sum(chunks(37, 5), []) == list(range(37))


def test_parallel_zoom_equals_serial_and_a_naive_split_would_not(capsule):
    opts, count, zoom = options(), 8, (1.0, 6.0)
    reference = serial(capsule, opts, count, 30.0, zoom)
    levels = [lv for _, lv in reference]
    assert levels[0] == [0] and levels[-1][0] >= 2  # the zoom splits cubes
    with LocalPool(2) as pool:
        images, parallel_levels = render_animation(str(capsule), opts, count, 30.0, zoom, pool)
    assert parallel_levels == levels
    for (expected, _), got in zip(reference, images):
        assert np.array_equal(expected, got)
    # Without the replay, a worker starting at frame 5 would size cubes afresh there.
    renderer, _ = build_renderer(capsule, opts)
    assert level_schedule(renderer, 48, count, 30.0, zoom)[5] != [(None, 0)]
    renderer.camera = sequence_cameras(renderer, count, 30.0, zoom)[5]
    with OffscreenWindow(64, 48) as window:
        fresh = window.render(renderer)
    assert renderer.actors[0].last_state.level == 0 != levels[5][0]
    assert not np.array_equal(fresh, reference[5][0])

def test_cli_zoom_out_with_workers_equals_one_worker(tmp_path, capsule, capsys):
    # Zooming out merges at a different ratio than zooming in splits (hysteresis).
    reports = {}
    for workers in (1, 2):
        out = tmp_path / f"w{workers}"
        assert main(["animate", str(capsule), "-o", str(out), "--zoom", "6", "1", "--frames", "7",
                     "--size", "64", "48", "--texture-screen-size", "32", "--json",
                     "--no-progress", "--workers", str(workers)]) == 0
        reports[workers] = json.loads(capsys.readouterr().out)
    assert reports[1]["levels"] == reports[2]["levels"]
    assert reports[1]["levels"][0] == [0] and reports[1]["levels"][-1][0] < 0
    for frame in sorted((tmp_path / "w1").iterdir()):
        assert frame.read_bytes() == (tmp_path / "w2" / frame.name).read_bytes()
