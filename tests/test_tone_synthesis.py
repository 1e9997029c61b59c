"""The generators: determinism, exact ramps, and the goals at the default 16x16 / 8 tones."""

import numpy as np
import pytest

from pystipple.texture import metrics as tm
from pystipple.texture import synthesis as ts
from pystipple.errors import InputError
from pystipple.texture.tone_texture import ToneTexture, default_texture, linear_ramp


@pytest.fixture(scope="module")
def default_run():
    return ts.self_similar(16, 8, seed=0, progress=False)


def test_void_and_cluster_ranks_are_a_seeded_permutation():
    a = ts.void_and_cluster_ranks(16, seed=3)
    assert sorted(a.ravel().tolist()) == list(range(256))
    assert np.array_equal(a, ts.void_and_cluster_ranks(16, seed=3))
    assert not np.array_equal(a, ts.void_and_cluster_ranks(16, seed=4))


def test_void_and_cluster_is_blue_but_does_not_persist():
    m = tm.measure(ts.void_and_cluster(16, 8, seed=0))
    first = m["per_tone"][0]
    assert first["rho"] > 0.6 and first["peak"] < 8
    assert first["persistence"] < 0.8


def test_self_similar_small_is_deterministic_and_persistent():
    a = ts.self_similar(8, 8, seed=5, progress=False)
    b = ts.self_similar(8, 8, seed=5, progress=False)
    c = ts.self_similar(8, 8, seed=6, progress=False)
    assert np.array_equal(a.grey, b.grey)
    assert not np.array_equal(a.grey, c.grey)
    m = tm.measure(a)
    assert m["persistence"] == 1.0


def test_default_run_meets_every_goal(default_run):
    m = tm.measure(default_run)
    missed = [g for g in tm.goals(m) if not g["met"]]
    assert missed == []
    counts = np.round(linear_ramp(8) * 256).astype(int)
    assert [t["dots"] for t in m["per_tone"]] == counts[1:].tolist()


def test_shipped_default_is_this_code_at_seed_0(default_run):
    shipped = default_texture()
    assert shipped.tones == 8
    assert np.array_equal(shipped.grey, default_run.grey)


def test_greys_follow_the_paper_encoding(default_run):
    lv, grey = default_run.levels, default_run.grey
    assert np.all(grey[lv > 7] == 0)
    # Brighter dark tones have the higher grey: g >= I keeps them black longest.
    greys = [int(grey[lv == t][0]) for t in range(1, 8)]
    assert greys == sorted(greys, reverse=True) and min(greys) > 0


def test_stage_order_builds_the_densest_of_each_spacing_class_first():
    counts = np.round(linear_ramp(8) * 256).astype(int)
    order = ts.stage_order(counts, 16, 0.6)
    assert sorted(order) == list(range(1, 8))
    assert order.index(5) < order.index(3) < order.index(4)


def test_registry_and_bad_input():
    assert ts.DEFAULT_METHOD == "self-similar"
    assert set(ts.METHODS) == {"self-similar", "bayer", "void-and-cluster"}
    bayer = ts.generate("bayer", size=16, tones=8)
    assert tm.measure(bayer)["persistence"] == 1.0
    with pytest.raises(InputError, match="unknown method"):
        ts.generate("magic")
    with pytest.raises(InputError, match="size"):
        ts.generate("self-similar", size=12)
    with pytest.raises(InputError, match="ramp"):
        ts.self_similar(8, 4, ramp=[0, 0.3, 0.2, 0.4], progress=False)


def test_round_trip_through_png(tmp_path, default_run):
    path = default_run.save(tmp_path / "t.png")
    back = ToneTexture.load(path)
    assert np.array_equal(back.levels, default_run.levels)


def test_texture_by_name():
    assert np.array_equal(ts.texture_by_name("default").grey, default_texture().grey)
    assert ts.texture_by_name("bayer").name.startswith("bayer")
    vac = ts.texture_by_name("void-and-cluster")
    assert tm.measure(vac)["persistence"] < 1.0
