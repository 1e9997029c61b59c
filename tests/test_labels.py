"""Label placement (GL-free): anchors on visible pixels of their own structure, labels in
the margins without overlaps or crossing leaders, widening, stacking, hysteresis."""

import itertools

import numpy as np
import pytest

from pystipple.render.labels.font import LabelFont, font_pixels, parse_font_size
from pystipple.render.labels.placement import (LabelRequest, boxes_overlap, choose_anchors,
                                        crossings, inner_depth, place_labels, segments_cross,
                                        stack)


def discs(size, centres, radius):
    """An id image of overlapping discs, later ones in front."""
    h, w = size
    yy, xx = np.mgrid[:h, :w]
    ids = np.full(size, -1)
    for k, (cx, cy) in enumerate(centres):
        ids[(xx - cx) ** 2 + (yy - cy) ** 2 <= radius ** 2] = k
    return ids


def requests(n, width=40.0, height=12.0):
    return [LabelRequest(k, f"s{k}", (width, height)) for k in range(n)]


def check(layout, ids):
    labels = layout.labels
    h, w = ids.shape
    for label in labels:  # anchor on a visible pixel of its own structure
        x, y = (int(np.floor(v)) for v in label.anchor_px)
        x -= layout.offset
        assert ids[y, x] == label.actor
        left, top, right, bottom = label.box_px
        assert 0 <= left and right <= layout.canvas[0] and 0 <= top and bottom <= h
    for a, b in itertools.combinations(labels, 2):
        assert not boxes_overlap(a.box_px, b.box_px), (a, b)
    assert crossings([label.leader for label in labels]) == []
    drawn = np.flatnonzero(np.any(ids >= 0, axis=0))
    for label in labels:  # outside the silhouette's box
        left, _, right, _ = label.box_px
        assert right <= drawn[0] + layout.offset or left >= drawn[-1] + 1 + layout.offset


def test_run_depth_is_deepest_in_the_middle():
    ids = np.full((9, 15), -1)
    ids[2:7, 3:12] = 4
    depth = inner_depth(ids)
    assert depth[4, 7] == 3 and depth[2, 3] == 1
    assert depth[ids == 4].max() == depth[4, 7]


def test_anchors_are_on_their_own_visible_pixels_and_the_hidden_left_out():
    ids = discs((120, 160), [(60, 60), (90, 60), (200, 200)], 25)
    layout = place_labels(ids, requests(3))
    assert {label.actor for label in layout.labels} == {0, 1}
    assert layout.left_out == {"s2": "not visible"}
    check(layout, ids)


def test_a_partly_hidden_structure_anchors_on_its_visible_part():
    ids = discs((100, 100), [(50, 50), (56, 50)], 30)  # 1 hides all of 0 but a crescent
    anchors = choose_anchors(ids, [0, 1])
    x, y = anchors[0]
    assert ids[int(y), int(x)] == 0 and x < 40


@pytest.mark.parametrize("seed", range(6))
def test_random_scenes_have_no_overlaps_or_crossings(seed):
    rng = np.random.default_rng(seed)
    centres = rng.uniform([70, 20], [190, 180], size=(14, 2))
    ids = discs((200, 260), centres, 14)
    layout = place_labels(ids, requests(14, width=rng.uniform(20, 60)))
    check(layout, ids)
    assert len(layout.labels) + len(layout.left_out) == 14


def test_a_full_picture_widens_the_canvas_on_both_sides():
    ids = np.zeros((80, 100), dtype=int)
    ids[:, 50:] = 1
    layout = place_labels(ids, requests(2, width=30))
    assert layout.widened and layout.canvas[0] == 100 + layout.offset + layout.right
    check(layout, ids)
    narrow = place_labels(ids, requests(2, width=30), widen=False)
    assert narrow.canvas == (100, 80) and set(narrow.left_out.values()) == {"no room"}


def test_too_many_labels_for_the_height_go_over_then_are_left_out():
    ids = discs((60, 200), [(100, 30)], 20)
    many = [LabelRequest(0, f"t{k}", (20, 12)) for k in range(1)] + \
        [LabelRequest(k, f"t{k}", (20, 12)) for k in range(1, 12)]
    ids2 = ids.copy()
    for k in range(1, 12):  # small structures in a row across the disc
        ids2[28:32, 80 + 3 * k:82 + 3 * k] = k
    layout = place_labels(ids2, many)
    check(layout, ids2)
    assert "no room" in layout.left_out.values()


def test_a_kept_side_survives_small_moves_and_changes_past_the_band():
    ids = discs((100, 200), [(90, 50), (140, 50)], 12)
    first = place_labels(ids, requests(2))
    assert {a.actor: a.side for a in first.labels} == {0: "left", 1: "right"}
    # structure 0's anchor just right of the middle: it stays left
    moved = discs((100, 200), [(118, 50), (150, 30)], 12)
    again = place_labels(moved, requests(2), sides={0: "left", 1: "right"})
    assert {a.actor: a.side for a in again.labels}[0] == "left"
    far = discs((100, 200), [(175, 50), (60, 50)], 12)
    flipped = place_labels(far, requests(2), sides={0: "left", 1: "right"})
    assert {a.actor: a.side for a in flipped.labels} == {0: "right", 1: "left"}


def test_hints_are_kept_while_valid_and_replaced_when_hidden():
    ids = discs((100, 100), [(50, 50)], 30)
    assert choose_anchors(ids, [0], {0: (45.2, 52.7)})[0] == (45.2, 52.7)
    assert choose_anchors(ids, [0], {0: (95.0, 5.0)})[0] != (95.0, 5.0)  # not its pixel
    assert choose_anchors(ids, [0], {0: (21.5, 50.5)})[0] != (21.5, 50.5)  # at the rim


def test_stacking_keeps_order_bounds_and_spacing():
    tops = stack([10, 11, 12, 90], 10, 0, 100)
    assert np.all(np.diff(tops) >= 10 - 1e-9) and tops[0] >= 0 and tops[-1] <= 90
    assert tops[-1] == 90
    assert np.allclose(stack([-20, -15], 10, 0, 100), [0, 10])  # clamped at the top


def test_segments_cross_counts_proper_crossings_only():
    assert segments_cross((0, 0), (10, 10), (0, 10), (10, 0))
    assert not segments_cross((0, 0), (10, 0), (10, 0), (20, 5))  # a shared end
    assert not segments_cross((0, 0), (1, 1), (2, 2), (3, 3))


def test_single_pixel_structures_and_far_coordinates():
    ids = np.full((50, 50), -1)
    ids[20:30, 20:30] = 0
    ids[25, 25] = 1  # one pixel
    layout = place_labels(ids, requests(2))
    check(layout, ids)
    assert {a.actor for a in layout.labels} == {0, 1}


def test_numbers_key_sits_right_of_the_right_column():
    ids = discs((100, 200), [(90, 50), (140, 50)], 12)
    layout = place_labels(ids, requests(2, width=8), key=[("1  first", (40, 12)),
                                                         ("2  second", (50, 12))])
    right = max(a.box_px[2] for a in layout.labels)
    assert all(k.box_px[0] >= right for k in layout.key)
    assert max(k.box_px[2] for k in layout.key) <= layout.canvas[0]


def test_font_is_the_bundled_one_at_the_size_asked():
    font = LabelFont(font_pixels(*parse_font_size("9pt"), dpi=300))
    assert font.pixels == round(9 * 300 / 72) and font.family == "Aileron"
    w, h = font.size("Liver")
    assert w > 0 and h >= font.pixels
    assert font.font_bytes()[:4] == b"\x00\x01\x00\x00"
    with pytest.raises(ValueError):
        parse_font_size("huge")


def test_without_widening_a_label_goes_over_to_the_side_with_room():
    ids = np.full((80, 200), -1)
    ids[20:60, 100:190] = 0  # the right margin: 10 px
    ids[30:40, 170:185] = 1  # a structure at the right
    layout = place_labels(ids, requests(2, width=30), widen=False)
    assert layout.canvas == (200, 80) and not layout.left_out
    assert {a.side for a in layout.labels} == {"left"}
    check(layout, ids)


def test_a_big_picture_is_searched_in_blocks_and_anchors_stay_on_own_pixels():
    rng = np.random.default_rng(7)
    centres = rng.uniform([250, 80], [450, 440], size=(12, 2))
    ids = discs((520, 700), centres, 30)
    ids[300, 200:500] = 12  # a one-pixel line: on no block centre's row, or on one
    layout = place_labels(ids, [LabelRequest(k, f"s{k}", (40, 12)) for k in range(13)])
    check(layout, ids)
    def anchors(lay):
        return {a.actor: (a.anchor_px[0] - lay.offset, a.anchor_px[1]) for a in lay.labels
                if a.actor < 12}

    hinted = place_labels(ids, requests(12), hints=anchors(layout))
    assert anchors(hinted) == anchors(layout)  # valid hints are kept


def test_steady_sides_change_at_most_once_and_only_where_it_pays():
    from pystipple.render.labels.placement import steady_sides

    # actor 0 orbits: left, right, left again; actor 1 stays right; actor 2 wobbles
    # about the middle
    xs = np.r_[np.linspace(20, 180, 12), np.linspace(180, 20, 12)]
    frames = [{0: (x, 50.0), 1: (170.0, 40.0), 2: (100 + 3 * (-1) ** k, 60.0)}
              for k, x in enumerate(xs)]
    frames[5].pop(0)  # hidden for a frame
    sides = steady_sides(frames, (0.0, 200.0))
    for actor in (0, 1, 2):
        seq = [f[actor] for f in sides if actor in f]
        assert sum(a != b for a, b in zip(seq, seq[1:])) <= 1
    assert {f[1] for f in sides} == {"right"}
    assert len({f[2] for f in sides}) == 1  # a wobble does not pay for a change
    assert 0 not in sides[5] and all(0 in f for k, f in enumerate(sides) if k != 5)


def test_steady_sides_keep_a_forced_side_with_as_few_changes_as_it_allows():
    from pystipple.render.labels.placement import steady_sides

    frames = [{1: (170.0, 40.0)} for _ in range(24)]
    forced = [{} for _ in frames]
    forced[10] = {1: "left"}
    sides = [f[1] for f in steady_sides(frames, (0.0, 200.0), forced=forced)]
    assert sides[10] == "left" and sum(a != b for a, b in zip(sides, sides[1:])) == 1
    forced[2], forced[20] = {1: "right"}, {1: "right"}  # right, left, right: two changes
    sides = [f[1] for f in steady_sides(frames, (0.0, 200.0), forced=forced)]
    assert (sides[2], sides[10], sides[20]) == ("right", "left", "right")
    assert sum(a != b for a, b in zip(sides, sides[1:])) == 2


def test_without_widening_the_key_moves_to_the_left_margin_or_is_left_out():
    ids = np.full((100, 300), -1)
    ids[20:80, 150:290] = 0  # room on the left only
    key = [("1  first structure", (80, 12))]
    layout = place_labels(ids, requests(1, width=8), widen=False, key=key)
    assert layout.key and layout.key[0].box_px[2] <= 150 and layout.canvas == (300, 100)
    ids[20:80, 40:290] = 0  # no room anywhere
    layout = place_labels(ids, requests(1, width=8), widen=False, key=key)
    assert not layout.key and layout.left_out["(key)"] == "no room"


def test_nothing_drawn_leaves_every_label_out_and_the_canvas_as_it_is():
    layout = place_labels(np.full((40, 60), -1), requests(3))
    assert layout.labels == () and layout.canvas == (60, 40) and layout.offset == 0
    assert layout.left_out == {f"s{k}": "not visible" for k in range(3)}


def test_identical_anchors_and_ties_still_stack_without_crossings():
    ids = np.full((120, 200), -1)
    ids[40:80, 80:120] = 0
    ids[58:62, 98:102] = 1  # the same centre as 0's deepest pixel, nearly
    ids[59:61, 99:101] = 2
    layout = place_labels(ids, requests(3, width=20))
    check(layout, ids)
    assert len(layout.labels) == 3
