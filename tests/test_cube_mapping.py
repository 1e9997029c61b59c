import numpy as np
import pytest

from pystipple.render import cube_mapping as cm
from pystipple.texture.tone_texture import bayer_texture


def test_reference_position_is_glsl_mod():
    p = np.array([[-0.25, 1.75, 3.0]])
    assert np.allclose(cm.reference_position(p, 1.0), [[0.75, 0.75, 0.0]])
    assert np.allclose(cm.reference_position(p, 1.0, cube_offset=0.5), [[0.25, 0.25, 0.5]])


def test_axis_normal_reads_the_position_itself():
    p_c = np.array([[0.2, 0.3, 0.9]])
    uv, side = cm.side_coordinates(p_c, np.array([[0.0, 0.0, 1.0]]), 1.0)
    assert side[0] == 2 and np.allclose(uv, [[0.2, 0.3]])
    uv, side = cm.side_coordinates(p_c, np.array([[-1.0, 0.0, 0.0]]), 1.0)
    assert side[0] == 0 and np.allclose(uv, [[0.3, 0.9]])


def test_major_axis_side_even_if_another_side_is_hit_first():
    # Figure 2b: from near the +x wall, a normal mostly along +y would leave
    # through x = size first; the y side is used all the same.
    p_c = np.array([[0.95, 0.1, 0.5]])
    n = np.array([[0.6, 0.8, 0.0]])
    uv, side = cm.side_coordinates(p_c, n, 1.0, hit="clamp")
    assert side[0] == 1
    t = (1.0 - 0.1) / 0.8
    # the hit's x leaves the cube and is clamped to its wall
    assert np.allclose(uv, [[min(0.95 + t * 0.6, 1.0), 0.5]])
    assert uv[0, 0] == 1.0


def test_negative_normal_meets_the_zero_side():
    p_c = np.array([[0.5, 0.5, 0.5]])
    uv, side = cm.side_coordinates(p_c, np.array([[0.3, 0.0, -0.9]]), 1.0, hit="clamp")
    t = (0.0 - 0.5) / -0.9
    assert side[0] == 2 and np.allclose(uv, [[0.5 + t * 0.3, 0.5]])


def test_texel_index_keeps_uv_one_inside():
    assert cm.texel_index(np.array([0.0, 0.999, 1.0]), 16).tolist() == [0, 15, 15]


def test_ties_and_degenerate_normals_are_deterministic():
    n = np.array([[1, 1, 0], [0, 1, 1], [1, 0, 1], [1, 1, 1], [0, 0, 0], [np.nan, 0, 0]], float)
    assert cm.major_axis(n).tolist() == [0, 1, 0, 0, 0, 0]
    uv, _ = cm.side_coordinates(np.full((6, 3), 0.5), n, 1.0)
    assert np.all(np.isfinite(uv)) and np.all((uv >= 0) & (uv <= 1))


def test_darkness_follows_grey_reaching_intensity():
    tex = bayer_texture()
    p = np.array([[x / 16 + 1 / 32, y / 16 + 1 / 32, 0.0] for y in range(16) for x in range(16)])
    n = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    for intensity in (0.1, 0.5, 0.9, 1.0):
        dark = cm.stipple_darkness(p, n, np.full(len(p), intensity), 1.0, tex.grey)
        expected = (tex.grey.reshape(-1) / 255.0 >= intensity - cm.TONE_TOLERANCE)
        assert np.array_equal(dark.astype(bool), expected)


def test_grey_zero_stays_white_on_black_surfaces():
    tex = bayer_texture()
    p = np.random.default_rng(0).uniform(0, 1, (500, 3))
    n = np.tile([0.0, 0.0, 1.0], (500, 1))
    dark = cm.stipple_darkness(p, n, np.zeros(500), 1.0, tex.grey)
    grey = cm.texel_grey(p, n, 1.0, tex.grey)
    assert np.array_equal(dark.astype(bool), grey > 0)


def test_blend_mixes_two_levels():
    tex = bayer_texture()
    rng = np.random.default_rng(1)
    p = rng.uniform(0, 4, (1000, 3))
    n = rng.normal(size=(1000, 3))
    i = rng.uniform(0, 1, 1000)
    a = cm.stipple_darkness(p, n, i, 1.0, tex.grey)
    b = cm.stipple_darkness(p, n, i, 0.5, tex.grey)
    mixed = cm.stipple_darkness(p, n, i, 1.0, tex.grey, blend_cube_size=0.5, blend_weight=0.25)
    assert np.allclose(mixed, 0.75 * a + 0.25 * b)


def test_bisector_goes_a_fraction_of_the_normal_ray_and_wraps():
    # n = (0.6, 0, 0.8): the bisector of n and +z meets the z = 1 side at
    # lambda = 0.8 / 1.8 of the normal ray's offset; beyond the side it wraps.
    n = np.array([[0.6, 0.0, 0.8], [-0.6, 0.0, -0.8]])
    p_c = np.array([[0.9, 0.5, 0.1], [0.1, 0.5, 0.1]])
    uv, side = cm.side_coordinates(p_c, n, 1.0, hit="bisector")
    t = np.array([(1.0 - 0.1) / 0.8, (0.0 - 0.1) / -0.8])
    x = p_c[:, 0] + (0.8 / 1.8) * t * n[:, 0]
    assert side.tolist() == [2, 2]
    assert x[0] > 1.0 and np.allclose(uv[:, 0], x % 1.0) and np.allclose(uv[:, 1], 0.5)
    # The normal ray would have gone further and been clamped to the wall.
    clamped, _ = cm.side_coordinates(p_c, n, 1.0, hit="clamp")
    assert clamped[0, 0] == 1.0


@pytest.mark.parametrize("tilt", [0.0, 20.0, 44.0, 54.0])
def test_bisector_lays_a_tilted_plane_on_the_side_without_stretch(tilt):
    # Points of a plane tilted towards the cube diagonal keep their distances
    # in uv (cube size 2: uv distance = surface distance / 2); the paper's ray
    # shortens them by up to cos(tilt) along the tilt.
    th = np.radians(tilt)
    n = np.array([np.sin(th) / np.sqrt(2), np.sin(th) / np.sqrt(2), np.cos(th)])
    e1 = np.cross(n, [-1.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    rng = np.random.default_rng(3)
    ab = rng.uniform(-0.05, 0.05, (200, 2))
    p = np.array([1.0, 1.0, 1.7]) + ab[:, :1] * e1 + ab[:, 1:] * e2
    normals = np.tile(n, (len(p), 1))
    uv, side = cm.side_coordinates(p, normals, 2.0, hit="bisector")
    assert np.all(side == 2)
    surface = np.linalg.norm(p[:, None] - p[None], axis=-1)
    assert np.allclose(np.linalg.norm(uv[:, None] - uv[None], axis=-1) * 2.0, surface, atol=1e-9)
    ray, _ = cm.side_coordinates(p, normals, 2.0, hit="wrap")
    along_tilt = np.linalg.norm(ray[0] - ray[1]) * 2.0 / surface[0, 1]
    assert tilt < 30.0 or along_tilt > 1.05  # the normal ray does stretch


def test_wrap_is_the_default_and_stays_in_the_side_far_from_the_origin():
    from pystipple.render.property import Property

    assert cm.DEFAULT_HIT == "wrap" and Property().hit == "wrap"
    rng = np.random.default_rng(5)
    n = rng.normal(size=(20000, 3))
    p = rng.uniform(-1, 1, (20000, 3)) + 1e6
    grey = bayer_texture().grey
    dark = cm.stipple_darkness(p, n, np.full(20000, 0.5), 0.37, grey)
    p_c = cm.reference_position(p, 0.37)
    uv, _ = cm.side_coordinates(p_c, n, 0.37)
    assert np.all((uv >= 0) & (uv < 1))
    # Random points and normals sample the texture evenly: its coverage at this tone.
    coverage = np.mean(grey / 255.0 >= 0.5 - cm.TONE_TOLERANCE)
    assert abs(dark.mean() - coverage) < 0.02  # 6 standard errors
