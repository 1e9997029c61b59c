"""bench/labels.py runs, and its measures can fail: a tiny turn of three balls."""

import sys

import numpy as np
import trimesh

import pystipple
from pystipple.geometry.mesh import Mesh

from conftest import REPO

sys.path.insert(0, str(REPO))
from bench import labels as bench  # noqa: E402


def balls():
    renderer = pystipple.Renderer()
    for k, (x, r) in enumerate([(0.0, 1.0), (1.7, 0.5), (-1.6, 0.4), (0.2, 0.05)]):
        ball = trimesh.creation.icosphere(2, r)
        ball.apply_translation((x, 0.2 * k, 1.05 if k == 3 else 0.0))
        renderer.add_actor(Mesh(ball.vertices, ball.faces, name=f"ball {k}"))
    renderer.reset_camera()
    renderer.labels = True
    return renderer


def test_the_turn_is_measured_and_the_texts_found(tmp_path):
    from pystipple.analysis.animation import camera_path

    renderer = balls()
    cameras = list(camera_path(renderer.camera, 6, 300.0))
    kept = bench.keep_largest(renderer, cameras, (96, 96), top=3)
    assert kept == ["ball 0", "ball 1", "ball 2"]  # the tiny one is not among the 3 largest
    result = bench.measure_turn(renderer, 96, 6)
    assert result["overlaps"] == 0 and result["crossings"] == 0
    assert result["anchors"] > 0 and result["anchors_on_own_share"] == 1.0
    assert result["max_side_changes"] <= 1
    motion = result["motion"]
    assert motion["pairs"] == len(motion["steps_px"]) > 0
    assert np.isfinite(motion["median_step_ratio"])
    text = bench.text_found(renderer, 96, tmp_path, "balls")
    assert text["svg"]["found_by_xml"] == text["svg"]["labels"] == 3
    if text["pdf"] is not None:
        assert text["pdf"]["found_by_pdftotext"] == 3
