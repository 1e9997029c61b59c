"""The texture metrics on inputs whose answers are known."""

import math

import numpy as np
import pytest

from pystipple.texture import metrics as tm
from pystipple.errors import InputError
from pystipple.texture.tone_texture import (NEVER, ToneTexture, bayer_texture,
                                    levels_from_ranks, linear_ramp)


def two_tone(mask):
    """Texture with one dark tone: black where ``mask``."""
    levels = np.where(mask, 1, NEVER).astype(np.int32)
    return ToneTexture.from_levels(levels, 2)


def test_successors_and_predecessors_are_inverse():
    succ, pred = tm.successors(16), tm.predecessors(16)
    for p in range(256):
        for q in succ[p]:
            assert p in pred[q]
    # Every fine texel lies in exactly four coarse footprints.
    assert np.array_equal(np.bincount(succ.ravel(), minlength=256), np.full(256, 4))


def test_hand_made_broken_successor():
    mask = np.zeros((4, 4), dtype=bool)
    mask[1, 1] = True  # footprint (2..3, 2..3) is empty: broken
    m = tm.measure(two_tone(mask), ramp=[0, 1 / 16])
    assert m["persistence"] == 0.0 and m["broken_dots"] == 1
    mask[2, 3] = True  # (1, 1) now persists; (2, 3) -> footprint rows 0..1, cols 2..3: empty
    m = tm.measure(two_tone(mask), ramp=[0, 2 / 16])
    assert m["persistence"] == 0.5 and m["per_tone"][0]["broken"] == 1
    assert tm.persisting(two_tone(mask).levels).reshape(4, 4)[1, 1]
    mask[0, 2] = True  # footprint rows 0..1, cols 0..1 holds (1, 1): all persist
    m = tm.measure(two_tone(mask), ramp=[0, 3 / 16])
    assert m["persistence"] == 1.0 and m["broken_dots"] == 0


def test_persistence_is_per_tone():
    # Level 2 dot whose only successor turns black at tone 2, not tone 1.
    levels = np.full((4, 4), NEVER, dtype=np.int32)
    levels[0, 0] = 1  # its own successor
    levels[1, 1] = 1  # successor (2, 2) is level 2: broken at tone 1 only
    levels[2, 2] = 2  # successor (0, 0)
    m = tm.measure(ToneTexture.from_levels(levels, 3), ramp=[0, 2 / 16, 3 / 16])
    # At tone 2 both successors are black: every dot persists.
    assert [t["persistence"] for t in m["per_tone"]] == [0.5, 1.0]


def test_bayer_persists_and_is_a_lattice():
    m = tm.measure(bayer_texture())
    assert m["persistence"] == 1.0
    for t in m["per_tone"]:
        assert t["persistence"] == 1.0
        # A lattice: some frequency adds every dot in phase.
        assert t["peak"] == pytest.approx(t["dots"])
    peak_goals = [g for g in tm.goals(m) if g["goal"] == "peak"]
    assert all(not g["met"] and g["shortfall"] == pytest.approx(g["value"] - 8) for g in peak_goals)


def test_square_lattice_rho_and_peak():
    mask = np.zeros((16, 16), dtype=bool)
    mask[::4, ::4] = True
    pts = tm.dot_points(mask)
    stats = tm.radius_stats(pts)
    d_hex = math.sqrt(2 / (math.sqrt(3) * 16))
    assert stats["d_min"] == pytest.approx(0.25)
    assert stats["rho"] == pytest.approx(0.25 / d_hex)
    assert stats["mean_nn"] == pytest.approx(0.25)
    assert tm.periodogram_peak(pts, 16) == pytest.approx(16)


def test_hexagonal_packing_has_rho_one():
    # 4 rows of 2 on a torus 1 x sqrt(3)/2 are not square; instead check the
    # formula: N dots at the hex distance fill exactly the unit area.
    n = 50
    d = tm.hex_distance(n)
    assert n * (math.sqrt(3) / 2) * d * d == pytest.approx(1.0)


def test_single_dot_periodogram_is_flat():
    p = tm.periodogram(np.array([[0.3, 0.7]]), 8)
    assert np.allclose(p, 1.0)


def test_white_noise_metrics():
    rng = np.random.default_rng(7)
    rhos, persist, peaks = [], [], []
    for _ in range(8):
        ranks = rng.permutation(256).reshape(16, 16)
        tex = ToneTexture.from_levels(levels_from_ranks(ranks, linear_ramp(8)), 8)
        m = tm.measure(tex)
        rhos.append(m["per_tone"][0]["rho"])
        persist.append(m["per_tone"][0]["persistence"])
        peaks += [t["peak"] for t in m["per_tone"]]
    # White noise: rho near 0.23, persistence of the sparse tone near its
    # chance (1 - (1 - 18/256)^4 ~ 0.25), peaks around 4 to 6.
    assert 0.1 < np.mean(rhos) < 0.4
    assert np.mean(persist) < 0.5
    assert 3.0 < np.median(peaks) < 7.0


def test_coverage_against_ramp():
    tex = bayer_texture()
    m = tm.measure(tex)
    for t in m["per_tone"]:
        assert t["coverage"] == pytest.approx(t["dots"] / 256)
        assert abs(t["coverage_error_texels"]) <= 0.5
    # A ramp far from the texture's is a miss, with its size.
    m = tm.measure(tex, ramp=linear_ramp(8, 0.25))
    cov = [g for g in tm.goals(m) if g["goal"] == "coverage"]
    assert not cov[-1]["met"] and cov[-1]["shortfall"] == pytest.approx(128 - 64 - 1)


def test_split_points():
    mask = np.zeros((4, 4), dtype=bool)
    mask[0, 0] = True  # its footprint (fine texels 0..1) holds the fine copy of itself
    raw = tm.split_points(mask)
    merged = tm.split_points(mask, merge=True)
    assert len(raw) == 1 + 4
    assert len(merged) == 1 + 3
    # The persisting pair: coarse centre and fine centre half a fine texel apart per axis.
    d = tm.nearest_distances(raw)
    assert d.min() == pytest.approx(math.sqrt(2) * 0.5 / 8)


def test_measure_any_png(tmp_path):
    from PIL import Image

    grey = bayer_texture().grey
    path = tmp_path / "other.png"
    Image.fromarray(grey, mode="L").save(path)  # no pystipple text chunk
    tex = ToneTexture.load(path)
    assert tex.tones == 8
    assert tm.measure(tex)["persistence"] == 1.0
    bad = tmp_path / "wide.png"
    Image.fromarray(np.zeros((8, 16), dtype=np.uint8), mode="L").save(bad)
    with pytest.raises(InputError, match="square"):
        ToneTexture.load(bad)


def test_format_goals_names_misses():
    text = tm.format_goals(tm.measure(bayer_texture()))
    assert "peak: MISSED" in text and "by 120" in text
    assert "persistence: met" in text
