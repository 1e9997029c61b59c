"""Tone from shape: occlusion against a ray count, curvature's sign, the GL pixels against the
float64 twin, the cache, what is built only when asked for, and the interfaces."""

import json

import numpy as np
import pytest
import trimesh

from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.geometry.mesh import Mesh
from pystipple.geometry.occlusion import grid_occlusion, ray_occlusion
from pystipple.render.actor import Actor
from pystipple.render.renderer import Renderer
from pystipple.render.lighting import Light, Material, vertex_intensity
from pystipple.render.mapper import StippleMapper
from pystipple.render.property import Property
from pystipple.render.styles import shader_defines
from pystipple.render.tone import (Tone, depth_fraction, depth_range, shape_factor,
                                   toned_intensity)
from pystipple.scene import load_scene

from bench.shapes import height_field
from conftest import SCENES, caller_view


def dish_and_dome(k=49, center=(0.0, 0.0, 0.0)):
    return height_field(k, half=(3.0, 1.5), bumps=((-1.5, 0.0, -0.8), (1.5, 0.0, 0.8)),
                        center=center)


def nearest(mesh, point):
    return int(np.argmin(np.linalg.norm(mesh.vertices - np.asarray(point), axis=1)))


# -- ambient occlusion ----------------------------------------------------------------
def test_bowl_is_darker_inside_than_on_its_rim_and_the_grid_matches_a_ray_count():
    bowl = height_field(k=25)
    radius = 1.5
    fast = grid_occlusion(bowl.vertices, bowl.faces, bowl.normals, radius=radius)
    r = np.linalg.norm(bowl.vertices[:, :2], axis=1)
    which = np.flatnonzero(np.arange(len(r)) % 5 == 0)
    slow = ray_occlusion(bowl.vertices, bowl.faces, bowl.normals, radius=radius,
                         directions=160, which=which)
    inside, rim = r[which] < 0.5, (r[which] > 1.2) & (r[which] < 1.6)
    # The bottom sees the walls over a quarter of its (cosine-weighted) sky, the flat rim none.
    assert slow[inside].mean() > 0.3 and np.all(slow[rim] == 0.0)
    assert fast[which][inside].mean() > 0.3 and fast[which][rim].max() < 0.02
    assert np.abs(fast[which] - slow).mean() < 0.04
    assert np.corrcoef(fast[which], slow)[0, 1] > 0.95


def test_a_convex_solid_is_unoccluded_and_a_closed_box_inside_a_box_is_shaded():
    sphere = trimesh.creation.icosphere(3)
    o = grid_occlusion(sphere.vertices, sphere.faces, sphere.vertex_normals, closed=True)
    # grazing rays rounded to the grid graze the sphere itself now and then
    assert o.mean() < 0.01 and o.max() < 0.12
    # a small cube resting on a large slab: the slab's top next to the cube is occluded
    slab = trimesh.creation.box((4.0, 4.0, 0.2))
    cube = trimesh.creation.box((1.0, 1.0, 1.0))
    cube.apply_translation((0.0, 0.0, 0.6))
    both = trimesh.util.concatenate([slab.subdivide().subdivide().subdivide(), cube])
    o = grid_occlusion(both.vertices, both.faces, both.vertex_normals, radius=1.0, closed=True)
    top = both.vertices[:, 2] > 0.09
    near = top & (np.abs(both.vertices[:, 2] - 0.1) < 1e-6) & (
        np.max(np.abs(both.vertices[:, :2]), axis=1) < 0.9)
    far = top & (np.abs(both.vertices[:, 2] - 0.1) < 1e-6) & (
        np.max(np.abs(both.vertices[:, :2]), axis=1) > 1.8)
    assert near.any() and far.any()
    assert o[near].mean() > 0.15 and o[far].mean() < 0.05


def test_numpy_fill_matches_scipy_on_a_torus_and_a_hollow_ball():
    from scipy import ndimage

    from pystipple.geometry.occlusion import filled_numpy, occupancy

    torus = trimesh.creation.torus(1.0, 0.4, 48, 24)
    grid = occupancy(torus.vertices, torus.faces, np.full(3, -1.6), 0.05, (66, 66, 20))
    assert np.array_equal(filled_numpy(grid), ndimage.binary_fill_holes(grid))
    # two nested spheres: both insides fill, and the fill reaches the inner cavity too
    shells = trimesh.util.concatenate([trimesh.creation.icosphere(3, radius=1.0),
                                       trimesh.creation.icosphere(3, radius=0.5)])
    grid = occupancy(shells.vertices, shells.faces, np.full(3, -1.2), 0.05, (49, 49, 49))
    filled = filled_numpy(grid)
    assert np.array_equal(filled, ndimage.binary_fill_holes(grid)) and filled[24, 24, 24]
    assert not filled[0, 0, 0]


def test_occlusion_is_the_same_far_from_the_origin_and_at_any_scale():
    bowl = height_field(k=21)
    base = grid_occlusion(bowl.vertices, bowl.faces, bowl.normals, radius=1.5)
    for offset, scale in ((np.array([3e6, -2e6, 1e6]), 1.0), (np.zeros(3), 1e-6),
                          (np.zeros(3), 1e5)):
        moved = grid_occlusion(bowl.vertices * scale + offset, bowl.faces, bowl.normals,
                               radius=1.5 * scale)
        # grid-aligned vertices sit on voxel faces, where rounding may pick either side
        assert np.abs(moved - base).mean() < 0.01 and np.abs(moved - base).max() < 0.15
    # the mapper works anchor-relative, so a mesh far away gets the same attribute
    far = Mesh(bowl.vertices + [3e6, -2e6, 1e6], bowl.faces, bowl.normals)
    tone = Tone(ao=1.0, curvature=1.0)
    near_values = StippleMapper(bowl).tone_shape(tone)
    far_values = StippleMapper(far).tone_shape(tone)
    assert np.abs(far_values - near_values).mean() < 0.01


def test_degenerate_and_tiny_triangles_give_finite_occlusion():
    bowl = height_field(k=15)
    v = np.vstack([bowl.vertices, bowl.vertices[:3], bowl.vertices[:1]])
    n = np.vstack([bowl.normals, bowl.normals[:3], [[0.0, 0.0, 0.0]]])  # a zero normal too
    m = len(bowl.vertices)
    faces = np.vstack([bowl.faces, [[m, m, m + 1], [m, m + 1, m + 2], [0, 0, 0],
                                    [m + 3, m + 3, m + 3]]])
    v[m + 2] = v[m] + 1e-12  # a sliver
    o = grid_occlusion(v, faces, n, radius=1.5)
    assert np.all(np.isfinite(o)) and o.min() >= 0.0 and o.max() <= 1.0
    assert o[m + 3] == 0.0  # no normal: no hemisphere, no occlusion
    base = grid_occlusion(bowl.vertices, bowl.faces, bowl.normals, radius=1.5)
    assert np.abs(o[:m] - base).max() < 0.05
    assert np.all(grid_occlusion(v[:3], np.array([[0, 0, 0]]), n[:3]) == 0.0)  # a point


# -- curvature and the combined intensity ---------------------------------------------
def test_concavities_are_darker_than_convex_caps_under_the_same_light():
    field = dish_and_dome()
    mapper = StippleMapper(field)
    terms = mapper.shape_terms()
    dish, dome, flat = (nearest(field, p) for p in ((-1.5, 0, -0.8), (1.5, 0, 0.8), (0, 1.3, 0)))
    c = terms.curvature
    assert c[dish] < -0.1 and c[dome] > 0.1 and abs(c[flat]) < 0.05
    # The same normal (up) at all three, so the same reflected intensity without tone.
    tone = Tone(ao=0.6, curvature=0.4)
    s = shape_factor(terms.occlusion, c, tone)
    assert s[dish] < s[flat] - 0.1 and s[dome] > s[flat] + 0.03
    assert s[flat] == pytest.approx(1.0, abs=0.02)


def test_curvature_of_a_sphere_and_of_split_corners():
    sphere = trimesh.creation.icosphere(4, radius=2.0)
    mesh = Mesh(sphere.vertices, sphere.faces, sphere.vertex_normals)
    c = StippleMapper(mesh).shape_terms().curvature
    # H = 1/R = 0.5, L = a tenth of the diagonal 4 * sqrt(3): c = tanh(0.5 * 0.693)
    assert np.allclose(c, np.tanh(0.5 * 0.4 * np.sqrt(3.0)), atol=0.01)
    corners = sphere.vertices[sphere.faces].reshape(-1, 3)  # as STL stores them
    split = Mesh(corners, np.arange(len(corners)).reshape(-1, 3),
                 sphere.vertex_normals[sphere.faces].reshape(-1, 3))
    c_split = StippleMapper(split).shape_terms().curvature
    assert len(c_split) == len(corners) and np.allclose(c_split, c[sphere.faces].reshape(-1))


def _scene(mesh, tone, style="shade"):
    r = Renderer()
    a = r.add_actor(Actor(mesh, Property(style=style, tone=tone,
                                         material=Material(ambient=0.1, diffuse=0.8))))
    r.light = Light((0.2, 0.3, 1.0))
    r.camera.orthographic = True
    r.reset_camera()
    r.camera.elevation(-25)
    r.camera.zoom(1.15)
    return r, a


def twin_vertex_intensity(renderer, actor, tone):
    """Per mesh vertex: the float64 twin of surface.vert with tone, clamped like shade.frag."""
    mapper = actor.mapper
    mv = renderer.camera.view_matrix() @ actor.model_matrix()
    local = mapper.mesh.vertices - mapper.anchor
    intensity = vertex_intensity(local, mapper.mesh.normals, mv, renderer.light,
                                 actor.property.material, orthographic=True)
    terms = mapper.shape_terms()
    shape = shape_factor(terms.occlusion if tone.ao else 0.0,
                         terms.curvature if tone.curvature else 0.0, tone)
    depth = depth_fraction(local, mv, depth_range(renderer.bounds(), renderer.camera.view_matrix()))
    return toned_intensity(intensity, tone, shape, depth)


def interpolate_on_field(values, positions, k, half):
    """Values at ``positions`` (x, y) linearly inside the triangles of ``height_field``."""
    gx = (positions[:, 0] + half[0]) / (2 * half[0]) * (k - 1)
    gy = (positions[:, 1] + half[1]) / (2 * half[1]) * (k - 1)
    i = np.clip(np.floor(gx).astype(int), 0, k - 2)
    j = np.clip(np.floor(gy).astype(int), 0, k - 2)
    fx, fy = gx - i, gy - j
    a = j * k + i
    v0, v1, v2, v3 = values[a], values[a + 1], values[a + k + 1], values[a + k]
    lower = v0 + fx * (v1 - v0) + fy * (v2 - v1)       # triangle a, a+1, a+k+1 (fx >= fy)
    upper = v0 + fy * (v3 - v0) + fx * (v2 - v3)       # triangle a, a+k+1, a+k
    return np.where(fx >= fy, lower, upper)


def test_rendered_pixels_agree_with_the_twin(window):
    field = dish_and_dome()
    tone = Tone(ao=0.7, curvature=0.5, depth=0.6)
    renderer, actor = _scene(field, tone)
    image = window.render(renderer)
    attributes = window.render_attributes(renderer)
    mask = attributes["mask"]
    assert mask.sum() > 5000
    twin = twin_vertex_intensity(renderer, actor, tone)
    position = attributes["position"][mask].astype(np.float64) + actor.mapper.anchor
    expected = interpolate_on_field(twin, position, 49, (3.0, 1.5))
    # the measurement pass carries the same toned intensity the stipple stage reads
    assert np.abs(attributes["intensity"][mask] - expected).max() < 2e-3
    gpu = image[..., 0][mask] / 255.0
    difference = np.abs(gpu - np.clip(expected, 0.0, 1.0))
    assert np.quantile(difference, 0.99) < 1.5 / 255 and difference.max() < 4 / 255
    # and tone made a difference that size
    mv = renderer.camera.view_matrix() @ actor.model_matrix()
    plain = vertex_intensity(field.vertices - actor.mapper.anchor, field.normals, mv,
                             renderer.light, actor.property.material, orthographic=True)
    assert np.abs(np.clip(plain, 0, 1) - np.clip(twin, 0, 1)).max() > 0.2


def test_depth_cue_lightens_the_far_side(window):
    field = height_field(k=9, half=(2.0, 2.0), bumps=())
    renderer, actor = _scene(field, Tone(depth=1.0))
    renderer.camera.elevation(-40)
    image = window.render(renderer)[..., 0].astype(float)
    plain, _ = _scene(field, None)
    plain.camera.elevation(-40)
    base = window.render(plain)[..., 0].astype(float)
    rows = np.flatnonzero((base < 250).any(axis=1))
    top, bottom = rows[:3], rows[-3:]  # the far edge is at the top of the picture
    lighter = image - base
    assert lighter[top][base[top] < 250].mean() > lighter[bottom][base[bottom] < 250].mean() + 40
    assert actor.mapper._shape_terms is None  # depth alone needs no per-vertex terms


def test_stippled_tone_is_darker_in_the_dish(window):
    field = dish_and_dome()
    counts = []
    for tone in (None, Tone(ao=0.8, curvature=0.5)):
        renderer, actor = _scene(field, tone, style="stipple")
        renderer.camera.elevation(25)  # straight down
        image = window.render(renderer)
        attributes = window.render_attributes(renderer)
        pos = attributes["position"] + actor.mapper.anchor
        dish = attributes["mask"] & (np.hypot(pos[..., 0] + 1.5, pos[..., 1]) < 0.4)
        counts.append((image[..., 0][dish] < 128).mean())
    assert counts[1] > 1.3 * counts[0]


# -- only what is used is built; the cache ----------------------------------------------
def test_nothing_is_computed_or_compiled_without_tone(window, monkeypatch):
    from pystipple.geometry import occlusion, shape_tone

    calls = []
    monkeypatch.setattr(occlusion, "grid_occlusion", lambda *a, **k: calls.append(1) or 0 / 0)
    renderer, actor = _scene(dish_and_dome(k=9), None, style="stipple")
    window.render(renderer)
    assert not calls and actor.mapper._shape_terms is None
    assert shader_defines("stipple", tone=None) == shader_defines("stipple")
    assert not {"TONE_SHAPE", "DEPTH_CUE"} & set(shader_defines("stipple", tone=None))
    assert Tone.of(Tone(ao=0.0)) is None and Property(tone={"ao": 0}).tone is None
    # curvature alone computes no occlusion
    renderer, actor = _scene(dish_and_dome(k=9), Tone(curvature=0.5), style="stipple")
    window.render(renderer)
    assert not calls and actor.mapper.shape_terms().computed == ["curvature"]
    assert shape_tone.ShapeTerms  # the module the terms come from


def test_precompute_makes_only_the_terms_asked_for():
    from pystipple.render.tone import precompute

    actors = [Actor(dish_and_dome(k=9), Property(tone=tone), name=name) for name, tone in
              (("ao", Tone(ao=0.5)), ("depth", Tone(depth=0.5)), ("none", None))]
    assert precompute(actors, progress=False) == ["ao"]
    assert actors[0].mapper.shape_terms().computed == ["occlusion"]
    assert actors[1].mapper._shape_terms is None and actors[2].mapper._shape_terms is None


def test_terms_are_cached_on_disk_per_mesh():
    field = dish_and_dome(k=17)
    first = StippleMapper(field)
    values = first.tone_shape(Tone(ao=0.5, curvature=0.3))
    assert first.shape_terms().computed == ["occlusion", "curvature"]
    again = StippleMapper(dish_and_dome(k=17))
    assert np.array_equal(again.tone_shape(Tone(ao=0.5, curvature=0.3)), values)
    assert again.shape_terms().computed == []  # both read back
    changed = StippleMapper(height_field(k=17))
    changed.tone_shape(Tone(ao=0.5))
    assert changed.shape_terms().computed == ["occlusion"]
    assert values.dtype == np.float32 and not values.flags.writeable


def test_own_program_reads_the_tone_attribute(window):
    from OpenGL import GL

    from pystipple.render.gl.stipple_program import StippleProgram

    window.context.make_current()
    plain = StippleProgram("shade", resources=window.resources)
    assert plain.tone_location() == -1
    program = StippleProgram("shade", tone=Tone(ao=1.0), resources=window.resources)
    assert "TONE_SHAPE" in program.defines and program.tone_location() >= 0
    with pytest.raises(InputError):
        StippleProgram("shade", tone=Tone(depth=0.5), resources=window.resources
                       ).bind().set_object_uniforms()
    program.unbind()
    GL.glUseProgram(0)


def test_a_callers_immediate_mode_quad_feeds_tone_shape():
    from pystipple.render.gl.context import create_context
    from pystipple.render.gl.stipple_program import StippleProgram
    from pystipple.render.tone import ATTRIBUTE

    size = 64
    with create_context():
        from OpenGL import GL

        caller_view(GL, size, (0, 0, 0, 1), 2, 1)
        program = StippleProgram("shade", tone=Tone(ao=1.0))
        assert ATTRIBUTE == "tone_shape"
        with program:
            location = program.tone_location()
            program.set_object_uniforms(light=Light((0, 0, 1)), material=Material(diffuse=0.8))
            GL.glBegin(GL.GL_QUADS)  # left half: the attribute runs 0.25 -> 0.75 across
            GL.glNormal3f(0, 0, 1)
            for x, y, s in ((0, 0, 0.25), (1, 0, 0.75), (1, 1, 0.75), (0, 1, 0.25)):
                GL.glVertexAttrib1f(location, s)
                GL.glVertex3f(x, y, 0)
            GL.glEnd()
            program.bind()  # right half: unfed, the attribute reads 1
            GL.glBegin(GL.GL_QUADS)
            GL.glNormal3f(0, 0, 1)
            for x, y in ((1, 0), (2, 0), (2, 1), (1, 1)):
                GL.glVertex3f(x, y, 0)
            GL.glEnd()
        pixels = GL.glReadPixels(0, 0, size, size, GL.GL_RGBA, GL.GL_UNSIGNED_BYTE)
        image = np.frombuffer(pixels, np.uint8).reshape(size, size, 4)[..., 0] / 255.0
        program.release()
    x = (np.arange(32) + 0.5) / 32  # pixel centres across the left quad
    assert np.abs(image[32, :32] - 0.8 * (0.25 + 0.5 * x)).max() < 1.5 / 255
    assert np.abs(image[32, 32:] - 0.8).max() < 1.5 / 255


# -- interfaces -------------------------------------------------------------------------
@pytest.mark.parametrize("text, expected", [
    ("ao", Tone(ao=0.6)), ("ao,curvature,depth", Tone(0.6, 0.4, 0.5)),
    ("ao=0.5,curvature=0.3", Tone(ao=0.5, curvature=0.3)), (" depth = 1 ", Tone(depth=1.0)),
    ("none", None), ("ao=0", None)])
def test_tone_parse(text, expected):
    assert Tone.parse(text) == expected


@pytest.mark.parametrize("text, words", [("occlusion", "unknown tone term"),
                                         ("ao=1.5", "[0, 1]"), ("ao=x", "a number"),
                                         ("ao,ao", "twice"), ("ao=nan", "[0, 1]")])
def test_tone_parse_errors(text, words):
    with pytest.raises(InputError) as err:
        Tone.parse(text)
    assert words in str(err.value) and "\n" not in str(err.value)


@pytest.mark.parametrize("fields, field", [({"ao": 2.0}, "ao"), ({"depth": -0.1}, "depth"),
                                           ({"curvature": True}, "curvature"),
                                           ({"ao": float("inf")}, "ao")])
def test_bad_tone_values_name_the_field(fields, field):
    with pytest.raises(InputError) as err:
        Tone(**fields)
    assert err.value.field == field
    with pytest.raises(InputError):
        Property(tone=fields)
    with pytest.raises(InputError, match="unknown key"):
        Property(tone={"occlusion": 0.5})


def test_scene_tone_table(cube_scene):
    spec = load_scene(cube_scene("tone = { ao = 0.5, depth = 0.2 }")).structures[0]
    assert spec.property.tone == Tone(ao=0.5, depth=0.2)
    assert load_scene(cube_scene("tone = true")).structures[0].property.tone == Tone(0.6, 0.4, 0.5)
    assert load_scene(cube_scene("")).structures[0].property.tone is None
    assert load_scene(cube_scene("tone = false")).structures[0].property.tone is None


@pytest.mark.parametrize("extra, field, words", [
    ("tone = { ao = 1.5 }", "tone.ao", "must lie in"),
    ("tone = { occlusion = 0.5 }", "tone.occlusion", "unknown key"),
    ("tone = { depth = \"far\" }", "tone.depth", "expected a finite number"),
    ("tone = 3", "tone", "expected a table"),
])
def test_scene_tone_errors_name_the_field(cube_scene, extra, field, words):
    with pytest.raises(InputError) as err:
        load_scene(cube_scene(extra))
    assert err.value.field == field and words in str(err.value)
    assert "structure 'cube'" in str(err.value) and "\n" not in str(err.value)


def test_cli_tone_and_json(tmp_path, capsys):
    mesh = tmp_path / "cube.stl"
    trimesh.creation.box().export(mesh)
    out = tmp_path / "cube.png"
    code = main(["render", str(mesh), "-o", str(out), "--size", "64", "--tone",
                 "ao=0.5,curvature=0.3", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and out.is_file()
    assert report["tone_settings"]["cube"] == {"terms": ["ao", "curvature"], "ao": 0.5,
                                               "curvature": 0.3, "depth": 0.0}
    code = main(["render", str(mesh), "-o", str(out), "--size", "64", "--json", "--tone", "none"])
    assert json.loads(capsys.readouterr().out)["tone_settings"]["cube"] is None
    with pytest.raises(SystemExit):
        main(["render", str(mesh), "-o", str(tmp_path / "x.png"), "--tone", "shadow"])
    assert "unknown tone term 'shadow'" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_cli_tone_overrides_a_scene_and_animate_reports_it(cube_scene, tmp_path, capsys):
    scene = cube_scene("tone = { ao = 0.5 }")
    out = tmp_path / "a.gif"
    code = main(["animate", str(scene), "-o", str(out), "--size", "48", "--frames", "2",
                 "--tone", "depth", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 0 and report["tone_settings"]["cube"]["terms"] == ["depth"]
    code = main(["render", str(scene), "-o", str(tmp_path / "s.png"), "--size", "48", "--json"])
    assert json.loads(capsys.readouterr().out)["tone_settings"]["cube"]["ao"] == 0.5
    for command in ("render", "animate"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        assert "--tone" in capsys.readouterr().out


def test_shipped_scenes_shade_by_shape_where_it_helps():
    neck = {s.name: s.property.tone for s in load_scene(SCENES / "neck.toml").structures}
    assert neck["vertebrae"].uses_shape and neck["trachea"] == Tone(depth=0.5)
    assert neck["tumour"] is None  # focus structures keep their plain colour
    liver = {s.name: s.property.tone for s in load_scene(SCENES / "liver.toml").structures}
    assert liver["tumour"].ao > 0 and liver["tumour"].curvature > 0
    assert liver["bone"].depth > 0


def test_occlusion_reads_the_same_bits_from_look_up_cells_as_from_whole_shifted_grids():
    from scipy import ndimage

    from pystipple.geometry import occlusion as ao

    rng = np.random.default_rng(3)
    grid = rng.random((23, 17, 30)) < 0.08
    grid[0, :, :] = grid[:, -1, :] = True  # occupied borders: shifts off the grid read free
    cells = np.unique(rng.integers(0, grid.size, 400))
    dirs = ao.sphere_directions(48)
    for distances in ([1, 2, 3], [2, 3], [2.0, 3.0, 4.0, 5.0, 29.5]):  # 29.5: beyond an axis
        assert np.array_equal(ao._seen_from(grid, cells, dirs, distances),
                              ao._seen_whole(grid, cells, dirs, distances))
    # the labelling fill is binary_fill_holes' (a hollow ball with a cavity, a torus)
    torus = trimesh.creation.torus(1.0, 0.4, 48, 24)
    grid = ao.occupancy(torus.vertices, torus.faces, np.full(3, -1.6), 0.05, (66, 66, 20))
    assert np.array_equal(ao._filled(grid), ndimage.binary_fill_holes(grid))
    shells = trimesh.util.concatenate([trimesh.creation.icosphere(3, radius=1.0),
                                       trimesh.creation.icosphere(3, radius=0.5)])
    grid = ao.occupancy(shells.vertices, shells.faces, np.full(3, -1.2), 0.05, (49, 49, 49))
    assert np.array_equal(ao._filled(grid), ndimage.binary_fill_holes(grid))
    assert not ao._filled(np.zeros((4, 4, 4), bool)).any()


def test_distinct_cells_is_unique_with_inverse():
    from pystipple.geometry.occlusion import _distinct_cells

    flat = np.random.default_rng(5).integers(0, 5000, size=20000) ** 2 // 5000
    cells, which = _distinct_cells(flat, 5000)
    want, inverse = np.unique(flat, return_inverse=True)
    assert np.array_equal(cells, want) and np.array_equal(which, inverse)
