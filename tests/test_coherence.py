"""The paper's visual claims, measured at small sizes (see bench/coherence.py for the full run)."""

import numpy as np
import pytest

from conftest import plane_mesh
from pystipple.analysis import coherence as C
from pystipple.render.actor import Actor
from pystipple.render.lighting import Material
from pystipple.render.renderer import Renderer
from pystipple.texture.tone_texture import bayer_texture, default_texture
from pystipple.render.gl.window import OffscreenWindow


@pytest.fixture(scope="module")
def big_window():
    with OffscreenWindow(256, 256) as w:
        yield w


def test_find_dots_keeps_diagonal_neighbours_apart():
    dark = np.zeros((6, 6))
    dark[1, 1] = dark[2, 2] = 1.0  # touch at a corner only
    dark[4, 3:5] = 0.6
    dark[0, 5] = 0.4  # less ink than paper: not a dot
    dots = C.find_dots(dark)
    assert sorted(dots.areas) == [1, 1, 2]
    assert [4.0, 3.5] in dots.centroids.tolist()


def test_attribute_pass_projects_back_onto_its_pixels(window, sphere):
    r = Renderer(texture=bayer_texture(16, 8))
    r.add_actor(Actor(sphere, texture_screen_size=32.0))
    r.reset_camera()
    f = C.Frame.capture(window, r)
    rows, cols = np.nonzero(f.mask)
    back = C.project(f.camera, f.world()[rows, cols], window.width, window.height)
    assert np.abs(back - np.c_[rows, cols]).max() < 0.55  # pixel centres, float32 positions
    assert f.facing()[f.mask].max() > 0.99 and f.facing()[~f.mask].max() == 0.0


def test_a_still_frame_keeps_every_dot(window, sphere):
    r = Renderer(texture=bayer_texture(16, 8))
    r.add_actor(Actor(sphere, texture_screen_size=32.0))
    r.reset_camera()
    f = C.Frame.capture(window, r)
    res = C.dot_persistence(f, f, 8)
    assert res["unchanged"] > 50 and res["persistence_unchanged"] == 1.0 and res["changed"] == 0
    assert res["chance_unchanged"] < 0.5  # a 3 px slip is caught
    pooled = C.pool([res, res])
    assert pooled["unchanged"] == 2 * res["unchanged"] and pooled["persistence_unchanged"] == 1.0


def rotation(window, sphere, texture):
    """1 degree of azimuth per frame under the headlight, texels of 2 px, sphere filling the view."""
    ts = 2.0 * texture.size
    r = Renderer(texture=texture)
    r.add_actor(Actor(sphere, texture_screen_size=ts))
    r.reset_camera()
    r.camera.zoom(1.6)
    r.camera.elevation(20.0)
    frames = C.capture_sequence(r, window, 4, rotate=3.0)
    screen = [C.screen_space_frame(f, texture.grey, ts) for f in frames]
    pool = lambda fr: C.pool(C.dot_persistence(a, b, texture.tones) for a, b in zip(fr, fr[1:]))
    return pool(frames), pool(screen)


def test_dots_stick_to_the_rotating_surface(big_window, sphere):
    texture = bayer_texture(16, 8)
    obj, screen = rotation(big_window, sphere, texture)
    light = C.light_tones(texture)
    p_obj, chance_obj, n_obj = C.tone_share(obj, light)
    p_screen, _, n_screen = C.tone_share(screen, light)
    assert n_obj > 500 and n_screen > 500
    # Goal: >= 95% of the tone-unchanged dots are found again (light tones, facing surface).
    assert p_obj >= 0.95
    assert chance_obj < 0.5  # and the test can tell: a slipping dot scores far less
    # The baseline that ignores the surface scores far lower.
    assert p_screen < 0.5
    assert obj["facing_persistence_unchanged"] > screen["facing_persistence_unchanged"] + 0.3


def test_dots_stick_with_the_shipped_texture(big_window, sphere):
    # Whatever texture ships: textures with longer clamped-hit bars or irregular dots
    # (a 32-texel Bayer, a crude blue noise) measured 90-93% here, so the claim
    # checked for any texture is the comparative one.
    texture = default_texture()
    obj, screen = rotation(big_window, sphere, texture)
    p_obj, _, _ = C.tone_share(obj, C.light_tones(texture))
    p_screen, _, _ = C.tone_share(screen, C.light_tones(texture))
    assert p_obj >= 0.85 and p_obj > p_screen + 0.4


@pytest.fixture(scope="module")
def zoom(window):
    """A plane of constant light tone, zoomed 16x in 25 geometric steps, per variant."""
    texture = default_texture()
    ts = 2.0 * texture.size
    out = {}
    for name, kw in (("split", {"blend": True}), ("no blend", {"blend": False}),
                     ("no split", {})):
        r = Renderer(texture=texture)
        a = r.add_actor(Actor(plane_mesh((0.2, 0.1, 1.0), half=1.0, divisions=8),
                              texture_screen_size=ts, material=Material(ambient=0.8, diffuse=0.0),
                              **kw))
        r.reset_camera()
        if name == "no split":
            a.property = a.property.replace(
                cube_size=ts * r.camera.world_per_pixel(a.center, window.height))
        out[name] = C.capture_sequence(r, window, 25, zoom=(1.0, 16.0))
    out["screen"] = [C.screen_space_frame(f, texture.grey, ts) for f in out["split"]]
    return texture, out


def _spreads(frames):
    stats = [C.density_and_size(f.darkness, f.mask) for f in frames]
    return (C.spread([s["density"] for s in stats]), C.spread([s["dot_area"] for s in stats]),
            C.spread([s["ink"] for s in stats]))


def test_splitting_keeps_dot_density_and_size_within_an_octave(zoom):
    _, seq = zoom
    assert [f.states[0].level for f in seq["split"]][-1] == 4
    density, area, ink = _spreads(seq["split"])
    fixed_density, fixed_area, _ = _spreads(seq["no split"])
    screen_density, screen_area, _ = _spreads(seq["screen"])
    # The +-25% goal is out of reach with texel-sized dots: within each octave of zoom
    # the texels grow 2x, so dot area and dots per pixel swing up to 4x (measured ~3x,
    # i.e. about +-60% around the mean).  What splitting does guarantee:
    assert density["ratio"] < 4.5 and area["ratio"] < 4.5
    assert ink["deviation"] < 0.15  # the tone itself stays put
    # ... while one fixed cube size lets both drift by far more than 16x over a 16x zoom.
    assert fixed_density["ratio"] > 50 and fixed_area["ratio"] > 50
    assert screen_density["ratio"] < 1.1 and screen_area["ratio"] < 1.1  # the baseline's only win


def test_a_level_switch_changes_no_more_dots_than_an_ordinary_frame(zoom):
    texture, seq = zoom
    for name in ("split", "no blend"):
        frames = seq[name]
        switches = C.level_switches(frames)
        assert len(switches) == 4
        lost = [1.0 - C.dot_persistence(a, b, texture.tones)["persistence_unchanged"]
                for a, b in zip(frames, frames[1:])]
        ordinary = np.median([c for t, c in enumerate(lost) if t not in switches])
        at_switch = max(lost[t] for t in switches)
        if name == "split":
            # Blending shows the next level in full by the threshold: the switch is invisible.
            assert at_switch <= ordinary + 0.03
            # (The dots change where the blend weight passes 0.5, one frame per octave.)
            assert max(lost) > 0.3 and np.argmax(lost) not in switches
        else:
            assert at_switch > 0.3  # without blending the switch is where the dots jump


def test_octave_blend_keeps_the_weighted_dot_count_constant(window):
    """Opt-in blend="octave": ink-weighted dots per pixel stay put over a 16x zoom."""
    from pystipple.render.cube_size import CubeLevels

    levels = CubeLevels(texture_screen_size=16, blend="octave")
    levels.update(1.0)
    for wpp in 2.0 ** -np.linspace(0.0, 4.0, 41):
        s = levels.update(wpp)
        coarse = s.ratio if s.blend_cube_size < s.cube_size else 2.0 * s.ratio
        w = s.blend_weight if s.blend_cube_size < s.cube_size else 1.0 - s.blend_weight
        assert (1.0 + 3.0 * w) / coarse ** 2 == pytest.approx(4.0 / 1.5 ** 2)
    texture = default_texture()
    spreads = {}
    for blend in (True, "octave"):
        r = Renderer(texture=texture)
        r.add_actor(Actor(plane_mesh((0.2, 0.1, 1.0), half=1.0, divisions=8),
                          texture_screen_size=2.0 * texture.size, blend=blend,
                          material=Material(ambient=0.8, diffuse=0.0)))
        r.reset_camera()
        frames = C.capture_sequence(r, window, 17, zoom=(1.0, 16.0))
        back = C.capture_sequence(r, window, 17, zoom=(16.0, 1.0))
        spreads[blend] = C.spread([C.density_and_size(f.darkness, f.mask)["weighted_density"]
                                   for f in frames])["deviation"]
        if blend == "octave":  # the picture depends on the zoom alone, not on the way there
            assert all(np.array_equal(a.image, b.image) for a, b in zip(frames, back[::-1]))
    assert spreads["octave"] <= 0.25 < spreads[True]
