"""Round dots: at 2 px per texel and more a dark texel prints as a disc of its own area."""

import numpy as np
import pytest

from conftest import plane_mesh
from pystipple.errors import InputError
from pystipple.render import cube_mapping as cm
from pystipple.render.cube_size import CubeState
from pystipple.render.renderer import Renderer
from pystipple.render.cube_mapping import cube_offset
from pystipple.output.vector import render_stipples
from pystipple.render.lighting import Light, Material
from pystipple.render.property import Property
from pystipple.render.styles import shader_defines
from pystipple.texture.tone_texture import ToneTexture, default_texture

UP = np.array([0.0, 0.0, 1.0])


def axis_plane_points(texels, per_texel):
    """Sample centres on the z = 0 plane, cube edge 1, ``per_texel`` per texel side."""
    s = (np.arange(texels * per_texel) + 0.5) / (texels * per_texel)
    x, y = np.meshgrid(s, s)
    return np.stack([x.ravel(), y.ravel(), np.full(x.size, 0.5)], axis=-1)


def one_dark_texel(size=16, at=(5, 7)):
    grey = np.zeros((size, size), np.uint8)
    grey[at[1], at[0]] = 255
    return grey


def test_a_lone_dot_is_a_disc_of_one_texel_area():
    grey = one_dark_texel()
    per = 256  # samples per texel side, over the 3 x 3 texels about the dark one
    s = (np.arange(3 * per) + 0.5) / per
    x, y = np.meshgrid(4.0 + s, 6.0 + s)
    p = np.stack([x.ravel() / 16, y.ravel() / 16, np.full(x.size, 0.5)], axis=-1)
    n = np.tile(UP, (len(p), 1))
    dark = cm.stipple_darkness(p, n, np.full(len(p), 0.5), 1.0, grey, round_dots=True)
    area = dark.sum() / per ** 2
    assert area == pytest.approx(np.pi * cm.DOT_RADIUS_SQUARED, abs=1e-3)
    assert area == pytest.approx(1.0, abs=3e-3)  # the ink of the square dot
    centre = p[dark > 0, :2].mean(axis=0) * 16
    assert np.allclose(centre, [5.5, 7.5], atol=1e-9)
    # it reaches the neighbours across each edge, never a diagonal one
    texels = np.unique(np.floor(p[dark > 0, :2] * 16).astype(int), axis=0).tolist()
    assert sorted(texels) == [[4, 7], [5, 6], [5, 7], [5, 8], [6, 7]]


def test_disc_edge_ties_are_dark_and_a_hair_beyond_is_paper():
    grey = one_dark_texel()
    # (35, 9) / 64 texel from the centre: 35**2 + 9**2 = 1306, exactly on the edge
    centre = np.array([5.5, 7.5])
    offsets = np.array([[35, 9], [-35, -9], [9, -35], [35 + 1 / 256, 9], [0, 36.2]]) / 64
    uv = (centre + offsets) / 16
    p = np.column_stack([uv, np.full(len(uv), 0.5)])
    n = np.tile(UP, (len(p), 1))
    dark = cm.stipple_darkness(p, n, np.full(len(p), 0.5), 1.0, grey, round_dots=True)
    assert dark.tolist() == [1.0, 1.0, 1.0, 0.0, 0.0]
    distance = cm.boundary_distance(p, n, np.full(len(p), 0.5), 1.0, grey, round_dots=True)
    assert np.all(distance[:3] < 1e-12)


def test_neighbours_wrap_across_the_texture_edge():
    # A dark texel in the last column lends its disc to column 0 of the next tile.
    grey = one_dark_texel(at=(15, 3))
    p = np.array([[1.0 + 0.05 / 16, 3.5 / 16, 0.5], [1.0 + 0.05 / 16, 5.5 / 16, 0.5]])
    n = np.tile(UP, (2, 1))
    dark = cm.stipple_darkness(p, n, np.full(2, 0.5), 1.0, grey, round_dots=True)
    assert dark.tolist() == [1.0, 0.0]


def test_round_dots_keep_the_ink_of_square_dots_at_every_tone():
    texture = default_texture()
    p = axis_plane_points(16, 24)
    n = np.tile(UP, (len(p), 1))
    for tone in range(1, texture.tones):
        intensity = np.full(len(p), (texture.tones - tone) / texture.tones)
        square = cm.stipple_darkness(p, n, intensity, 1.0, texture.grey).mean()
        round_ = cm.stipple_darkness(p, n, intensity, 1.0, texture.grey, round_dots=True).mean()
        assert square == pytest.approx(texture.coverage()[tone], abs=1e-9)
        # discs of neighbouring dots overlap a little: at most 2 % of the ink is lost
        assert 0.98 * square <= round_ <= 1.003 * square


def test_dot_shape_is_validated_and_decided_by_pixels_per_texel():
    with pytest.raises(InputError, match="dot_shape: unknown dot shape 'oval'"):
        Property(dot_shape="oval")
    state = CubeState(1.0, 0, 1.0, 1.0, 0.0)
    assert Property().dot_shape == "round"
    assert not Property().round_dots(16, state)  # default: one texel per pixel
    assert not Property(texture_screen_size=31.9).round_dots(16, state)
    assert Property(texture_screen_size=32.0).round_dots(16, state)
    assert not Property(texture_screen_size=32.0, dot_shape="square").round_dots(16, state)
    assert not Property(style="shade", texture_screen_size=64.0).round_dots(16, state)
    # a fixed cube edge: what this frame shows (ratio = screen edge / T_s, T_s = 16 px)
    fixed = Property(cube_size=1.0)
    assert fixed.round_dots(16, CubeState(1.0, 0, 2.0, 1.0, 0.0))
    assert not fixed.round_dots(16, CubeState(1.0, 0, 1.5, 1.0, 0.0))
    # with T_s given, T_s decides, so a zooming sequence keeps its shape
    assert fixed.replace(texture_screen_size=32.0).round_dots(16, CubeState(1.0, 0, 0.3, 1.0, 0.0))
    assert "ROUND_DOTS" in shader_defines("stipple", round_dots=True)
    assert "ROUND_DOTS" not in shader_defines("shade", round_dots=True)
    assert "ROUND_DOTS" not in shader_defines("attributes", round_dots=True)


def compare_with_twin(window, renderer, actor, round_dots=True):
    image = window.render(renderer)
    att = window.render_attributes(renderer)
    s, m = actor.last_state, att["mask"]
    p, n, i = att["position"][m], att["normal"][m], att["intensity"][m]
    grey = renderer.texture.grey
    hit = actor.property.hit
    offset = cube_offset(actor.grid_shift, s.cube_size)
    twin = cm.stipple_darkness(p, n, i, s.cube_size, grey, offset,
                               blend_cube_size=s.blend_cube_size,
                               blend_offset=cube_offset(actor.grid_shift, s.blend_cube_size),
                               blend_weight=s.blend_weight, hit=hit, round_dots=round_dots)
    square = cm.stipple_darkness(p, n, i, s.cube_size, grey, offset, hit=hit)
    differ = np.abs(1.0 - image[..., 0][m] / 255.0 - twin) > 0.02
    distance = cm.boundary_distance(p, n, i, s.cube_size, grey, offset, hit=hit,
                                    round_dots=round_dots)
    if s.blend_weight > 0.0:
        distance = np.minimum(distance, cm.boundary_distance(
            p, n, i, s.blend_cube_size, grey, cube_offset(actor.grid_shift, s.blend_cube_size),
            hit=hit, round_dots=round_dots))
    return m, differ, distance, twin, square


@pytest.mark.parametrize("normal, center, hit", [
    ((0.3, 0.2, 1.0), (0.0, 0.0, 0.0), "wrap"),
    ((0.9, -0.2, 0.4), (0.0, 0.0, 0.0), "bisector"),
    ((1.0, 1.0, 1.0), (0.0, 0.0, 0.0), "clamp"),
    ((0.3, 0.2, 1.0), (3.0e5, -1.0e5, 2.0e5), "wrap"),  # far from the origin
])
def test_round_dots_on_tilted_planes_agree_with_twin(window, normal, center, hit):
    r = Renderer()
    a = r.add_actor(plane_mesh(normal, half=2.0, center=center), style="stipple", hit=hit,
                    texture_screen_size=64.0, material=Material(diffuse=0.8, ambient=0.05))
    r.camera.position = np.asarray(center) + [0.4, 0.5, 6.0] + 3 * np.asarray(normal)
    r.camera.focal_point = np.asarray(center, float)
    m, differ, distance, twin, square = compare_with_twin(window, r, a)
    assert r.last_frame[0]["dots"] == "round"
    assert m.sum() > 2000
    assert differ.mean() <= 0.01
    assert np.all(distance[differ] < 0.05)  # only at a texel, side, disc or tone boundary
    assert np.mean(twin != square) > 0.01  # and the discs are not the squares


def test_blended_round_dots_agree_with_twin(window, sphere):
    r = Renderer()
    a = r.add_actor(sphere, style="stipple", texture_screen_size=48.0)
    r.reset_camera()
    window.render(r)
    r.camera.zoom(1.35)  # inside the blend band: both levels draw discs
    m, differ, distance, twin, _ = compare_with_twin(window, r, a)
    assert 0.0 < a.last_state.blend_weight < 1.0
    assert differ.mean() <= 0.01
    assert np.all(distance[differ] < 0.05)


def ortho_axis_plane(window, px_per_texel, diffuse, **prop):
    """The z = 0 plane seen straight on, cube edge 1 (16 texels), texel corners on pixel edges."""
    r = Renderer()
    a = r.add_actor(plane_mesh((0, 0, 1), half=20.0), style="stipple", cube_size=1.0,
                    material=Material(diffuse=diffuse), **prop)
    r.light = Light((0.0, 0.0, 1.0))
    cam = r.camera
    cam.orthographic = True
    cam.position, cam.focal_point = np.array([0.0, 0.0, 5.0]), np.zeros(3)
    cam.parallel_scale = window.height / 2 / (16.0 * px_per_texel)
    return r, a


def test_large_round_dots_are_the_exact_discs_ties_included(window):
    # 32 px per texel: pixel centres sit (odd / 64) texel from texel centres, so some
    # fall exactly on a disc's edge ((35, 9) / 64); only those may go either way.
    px = 32
    r, a = ortho_axis_plane(window, px, 0.2)
    image = window.render(r)
    assert r.last_frame[0]["dots"] == "round"
    h, w = window.height, window.width
    cols, rows = np.meshgrid(np.arange(w), np.arange(h))
    p = np.stack([(cols + 0.5 - w / 2) / (16 * px), (h / 2 - rows - 0.5) / (16 * px),
                  np.full(cols.shape, 0.5)], axis=-1).reshape(-1, 3)  # z: same uv, off the cube wall
    n = np.tile(UP, (len(p), 1))
    i = np.full(len(p), 0.2)
    expected = cm.stipple_darkness(p, n, i, 1.0, r.texture.grey, round_dots=True) > 0
    distance = cm.boundary_distance(p, n, i, 1.0, r.texture.grey, round_dots=True)
    dark = (image[..., 0] < 128).reshape(-1)
    ties = distance < 1e-9  # on the edge of some disc, dark or not
    assert expected[ties].sum() >= 4  # the twin counts a dark disc's edge as ink
    assert np.array_equal(dark[~ties], expected[~ties])
    assert 0.2 < dark.mean() < 0.6


def test_below_two_px_per_texel_the_picture_is_unchanged(window, torus):
    images = {}
    for shape in ("round", "square"):
        for ts in (24.0, 40.0):
            r = Renderer()
            r.add_actor(torus, style="stipple", texture_screen_size=ts, dot_shape=shape)
            r.reset_camera()
            r.camera.elevation(35).zoom(1.4)
            images[shape, ts] = window.render(r)
    assert np.array_equal(images["round", 24.0], images["square", 24.0])
    assert np.mean(images["round", 40.0] != images["square", 40.0]) > 0.01


def disc_image(dots, width, height):
    """Pixels whose centre lies inside any of the dots' circles."""
    cols, rows = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    inside = np.zeros((height, width), bool)
    for x, y, radius in zip(dots.x, dots.y, dots.radius):
        inside |= (cols - x) ** 2 + (rows - y) ** 2 <= radius ** 2
    return inside


def test_vector_circles_are_the_round_raster_dots(window):
    # 8 px per texel: a round dot is a disc of 64 px^2, a square dot an 8 x 8 block.
    overlap = {}
    for shape in ("round", "square"):
        r, a = ortho_axis_plane(window, 8, 0.5, dot_shape=shape, name="plane")
        raster = window.render(r)[..., 0] < 128
        stipples = render_stipples(window, r, window.width, window.height)
        dots = stipples.structures[0]
        assert len(dots) > 40
        assert np.allclose(dots.area, 64.0)  # one texel's pixels per dot: the disc's area
        vector = disc_image(dots, window.width, window.height)
        overlap[shape] = (raster & vector).sum() / (raster | vector).sum()
    assert overlap["round"] > 0.98
    assert overlap["square"] < overlap["round"] - 0.03


def test_command_line_and_scene_choose_the_dot_shape(tmp_path, capsys):
    import json
    import textwrap

    import trimesh
    from PIL import Image

    from pystipple.cli import main
    from pystipple.scene import load_scene

    mesh = tmp_path / "capsule.stl"
    trimesh.creation.capsule(height=1.0, radius=0.5).export(mesh)
    images = {}
    for shape in ("round", "square"):
        out = tmp_path / f"{shape}.png"
        assert main(["render", str(mesh), "-o", str(out), "--size", "96", "--json",
                     "--texture-screen-size", "96", "--dots", shape]) == 0
        assert json.loads(capsys.readouterr().out)["actors"][0]["dots"] == shape
        images[shape] = np.asarray(Image.open(out))
    assert np.mean(images["round"] != images["square"]) > 0.003
    with pytest.raises(SystemExit) as exit_:
        main(["render", str(mesh), "-o", str(tmp_path / "x.png"), "--dots", "oval"])
    assert exit_.value.code == 2 and "--dots" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()

    scene = tmp_path / "s.toml"
    body = f'[[structure]]\nname = "capsule"\nmesh = "{mesh.name}"\n'
    scene.write_text(body + 'dots = "square"\n')
    assert load_scene(scene).structures[0].property.dot_shape == "square"
    scene.write_text(body + 'dots = "oval"\n')
    with pytest.raises(InputError) as err:
        load_scene(scene)
    text = str(err.value)
    assert text.startswith(f"{scene}: structure 'capsule': dots: expected one of round, square")
    assert "\n" not in text


def test_batch_manifest_column_dots(tmp_path):
    from pystipple.batch.cases import read_manifest
    from pystipple.scene.options import RenderOptions

    mesh = tmp_path / "m.stl"
    mesh.write_bytes(b"")  # read_manifest checks that the input exists, not what it holds
    manifest = tmp_path / "m.csv"
    manifest.write_text(f"input,output,dots\n{mesh},a.png,square\n{mesh},b.png,\n")
    cases = read_manifest(manifest, RenderOptions())
    assert cases[0].options.dots == "square"
    assert cases[1].options.dots is None  # None: the Property default, round
    manifest.write_text(f"input,output,dots\n{mesh},a.png,oval\n")
    with pytest.raises(InputError) as err:
        read_manifest(manifest, RenderOptions())
    assert str(err.value).startswith(f"{manifest}: row 2: dots: expected one of round, square")
