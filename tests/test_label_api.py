"""The library API: label_layout and label_data for a user's own renderer and camera."""

import copy
import doctest
import itertools
import json

import numpy as np
import trimesh

import pystipple
from pystipple.geometry.mesh import Mesh
from pystipple.render.labels.placement import boxes_overlap, crossings


def three_balls(offset=(0.0, 0.0, 0.0)):
    renderer = pystipple.Renderer()
    for k, (x, r) in enumerate([(0.0, 1.0), (1.6, 0.5), (-1.5, 0.4)]):
        ball = trimesh.creation.icosphere(2, r)
        ball.apply_translation(np.add((x, 0.3 * k, 0.0), offset))
        renderer.add_actor(Mesh(ball.vertices, ball.faces, name=f"ball {k}"))
    renderer.reset_camera()
    return renderer


def test_label_layout_places_typed_labels_on_their_own_pixels_far_from_the_origin():
    from pystipple.output.labels import draw_id_pass

    renderer = three_balls(offset=(1e5, -1e5, 2e5))  # far from the origin
    camera = copy.deepcopy(renderer.camera).azimuth(30)
    before = camera.view_matrix().copy()
    labels = pystipple.label_layout(renderer, camera, (160, 120), font_px=10)
    assert np.array_equal(camera.view_matrix(), before)  # the camera is not changed
    assert all(isinstance(a, pystipple.Label) for a in labels)
    assert sorted(a.text for a in labels) == ["ball 0", "ball 1", "ball 2"]
    ids = draw_id_pass(renderer, (160, 120), camera)
    for a in labels:
        start, end = a.leader
        assert end == a.anchor_px
        # the leader starts at the box's inner edge
        assert min(abs(start[0] - a.box_px[0]), abs(start[0] - a.box_px[2])) < 4
    for a, b in itertools.combinations(labels, 2):
        assert not boxes_overlap(a.box_px, b.box_px)
    assert crossings([a.leader for a in labels]) == []
    # the anchors, less the canvas's widening, lie on their own structure's pixels
    data = pystipple.label_data(renderer, camera, (160, 120), font_px=10)
    shift = data["widened_left"]
    for a in labels:
        assert ids.shows(a.actor, (a.anchor_px[0] - shift, a.anchor_px[1]))


def test_label_data_is_json_and_the_same_placement():
    renderer = three_balls()
    renderer.actors[2].caption = None  # left out on purpose
    renderer.actors[1].caption = "Small ball"
    data = json.loads(json.dumps(pystipple.label_data(renderer, size=(200, 150))))
    labels = pystipple.label_layout(renderer, size=(200, 150))
    assert [p["text"] for p in data["placed"]] == [a.text for a in labels]
    assert sorted(p["text"] for p in data["placed"]) == ["Small ball", "ball 0"]
    for p, a in zip(data["placed"], labels):
        assert np.allclose(p["box"], a.box_px, atol=0.01)
    assert data["font"] == "Aileron" and data["canvas"][1] == 150
    numbers = pystipple.label_data(renderer, size=(200, 150), style="numbers")
    assert [p["text"] for p in numbers["placed"]] != [] and numbers["key"] == [
        "1  ball 0", "2  Small ball"]


def test_the_examples_run():
    import pystipple.output.labels as module

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 2 and result.failed == 0


def test_label_data_positions_project_back_onto_the_anchors():
    from pystipple.render.projection import to_pixels

    renderer = three_balls(offset=(300.0, -200.0, 50.0))
    data = pystipple.label_data(renderer, size=(200, 150), widen=False)
    cam = renderer.camera
    clip = cam.projection_matrix(200 / 150) @ cam.view_matrix()
    for p in data["placed"]:
        xy = to_pixels(clip, np.array([p["position"]]), 200, 150)[0, :2]
        assert np.allclose(xy, p["anchor"], atol=1.0)


def test_the_one_call_draws_labels_into_the_picture_it_returns(tmp_path):
    import trimesh as tm

    ball = tm.creation.icosphere(2, 1.0)
    plain = pystipple.render(ball, size=(64, 48))
    labelled = pystipple.render(ball, size=(64, 48), labels=True)
    assert plain.shape == (48, 64, 3) and labelled.shape[0] == 48 and labelled.shape[1] > 64
    written = pystipple.render(ball, size=(64, 48), labels=True, output=tmp_path / "b.png")
    assert np.array_equal(written, labelled)
