"""The rendered image against the float64 NumPy twin of the fragment mapping."""

import numpy as np
import pytest

from conftest import plane_mesh
from pystipple.render import cube_mapping as cm
from pystipple.render.actor import Actor, Property
from pystipple.render.lighting import Light, Material
from pystipple.render.renderer import Renderer
from pystipple.render.cube_mapping import cube_offset


def compare_with_twin(window, renderer, actor):
    image = window.render(renderer)
    attributes = window.render_attributes(renderer)
    state = actor.last_state
    mask = attributes["mask"]
    p, n, i = attributes["position"][mask], attributes["normal"][mask], attributes["intensity"][mask]
    grey = renderer.texture.grey
    offset = cube_offset(actor.grid_shift, state.cube_size)
    twin = cm.stipple_darkness(p, n, i, state.cube_size, grey, offset,
                               blend_cube_size=state.blend_cube_size,
                               blend_offset=cube_offset(actor.grid_shift, state.blend_cube_size),
                               blend_weight=state.blend_weight, hit=actor.property.hit)
    gpu = 1.0 - image[..., 0][mask] / 255.0
    differ = np.abs(gpu - twin) > 0.02
    distance = cm.boundary_distance(p, n, i, state.cube_size, grey, offset, hit=actor.property.hit)
    return mask, differ, distance, image


@pytest.mark.parametrize("normal", [(0, 0, 1), (0.3, 0.2, 1.0), (1, 1, 1), (0.9, -0.2, 0.4), (0.05, 1, 0.1)])
def test_planes_agree_with_twin(window, normal):
    r = Renderer()
    a = r.add_actor(plane_mesh(normal, half=2.0), style="stipple",
                    material=Material(diffuse=0.8, ambient=0.05))
    r.camera.position = np.array([0.4, 0.5, 6.0]) + 3 * np.asarray(normal)
    r.camera.focal_point = np.zeros(3)
    mask, differ, distance, _ = compare_with_twin(window, r, a)
    assert mask.sum() > 2000
    assert differ.mean() <= 0.01
    # whatever disagrees sits on a texel, side or tone boundary
    assert np.all(distance[differ] < 0.05)


@pytest.mark.parametrize("mesh_name, azimuth, hit", [("sphere", 0, "wrap"),
                                                     ("sphere", 37, "bisector"),
                                                     ("torus", 15, "wrap"),
                                                     ("torus", 15, "bisector"),
                                                     ("torus", 15, "clamp")])
def test_curved_surfaces_agree_with_twin(window, request, mesh_name, azimuth, hit):
    mesh = request.getfixturevalue(mesh_name)
    r = Renderer()
    a = r.add_actor(Actor(mesh, Property(style="stipple", hit=hit,
                                         material=Material(specular=0.4, shininess=10))))
    assert Property().hit == "wrap"  # the default the other twin tests exercise
    r.reset_camera()
    r.camera.elevation(35).azimuth(azimuth).zoom(1.4)
    mask, differ, distance, image = compare_with_twin(window, r, a)
    assert mask.sum() > 3000
    assert differ.mean() <= 0.01
    assert np.all(distance[differ] < 0.05)
    if hit != "clamp":  # the twin itself tells the rules apart on this view
        att = window.render_attributes(r)
        m = att["mask"]
        size = a.last_state.cube_size
        offset = cube_offset(a.grid_shift, size)
        rules = [cm.stipple_darkness(att["position"][m], att["normal"][m], att["intensity"][m],
                                     size, r.texture.grey, offset, hit=h) for h in (hit, "clamp")]
        assert np.mean(rules[0] != rules[1]) > 0.02


def test_blended_frame_agrees_with_twin(window, sphere):
    r = Renderer()
    a = r.add_actor(sphere, style="stipple")
    r.reset_camera()
    window.render(r)
    r.camera.zoom(1.35)  # inside the blend band below the split
    mask, differ, distance, image = compare_with_twin(window, r, a)
    assert 0.0 < a.last_state.blend_weight < 1.0
    assert differ.mean() <= 0.01
    grey_levels = np.unique(image[..., 0][mask])
    assert len(grey_levels) > 2  # mixed levels show as grey dots


def test_axis_plane_with_fixed_cube_size_is_the_tiled_texture(window):
    # Orthographic, one texel per pixel: pixel (row, col) sits at a texel centre.
    texel = 1.0 / 16.0
    r = Renderer()
    a = r.add_actor(plane_mesh((0, 0, 1), half=20.0), style="stipple", cube_size=1.0,
                    material=Material(diffuse=1.0))
    r.light = Light((0.0, 0.0, 1.0))
    cam = r.camera
    cam.orthographic = True
    cam.position, cam.focal_point = np.array([0.0, 0.0, 5.0]), np.zeros(3)
    cam.parallel_scale = window.height / 2 * texel
    grey = r.texture.grey
    for diffuse in (0.2, 0.5, 0.8):
        a.property = a.property.replace(material=Material(diffuse=diffuse))
        image = window.render(r)
        dark = image[..., 0] < 128
        rows = (window.height // 2 - 1 - np.arange(window.height)) % 16
        cols = (np.arange(window.width) - window.width // 2) % 16
        expected = grey[np.ix_(rows, cols)] / 255.0 >= diffuse - cm.TONE_TOLERANCE
        assert np.array_equal(dark, expected)


def test_reasonable_image(window, sphere):
    r = Renderer()
    r.add_actor(sphere, style="stipple", material=Material(diffuse=1.0))
    r.light = Light((0.0, 0.0, 1.0))
    r.reset_camera()
    image = window.render(r)[..., 0]
    assert 0 < np.count_nonzero(image < 128) < image.size
    h, w = image.shape
    centre = image[h // 2 - 4:h // 2 + 4, w // 2 - 4:w // 2 + 4]
    assert np.all(centre == 255)  # fully lit: no dots
    attributes = window.render_attributes(r)
    rim = attributes["mask"] & (attributes["intensity"] < 0.2)
    assert np.count_nonzero(image[rim] < 128) / rim.sum() > 0.2  # dark: dots


def test_shade_style_is_lit_colour(window, sphere):
    r = Renderer(background=(0, 0, 0))
    r.add_actor(sphere, style="shade", color=(1.0, 0.5, 0.0))
    r.light = Light((0.0, 0.0, 1.0))
    r.reset_camera()
    image = window.render(r).astype(int)
    h, w = image.shape[:2]
    assert image[h // 2, w // 2, 0] > 250 and abs(image[h // 2, w // 2, 1] - 128) < 4
    assert image[h // 2, w // 2, 2] == 0


@pytest.mark.parametrize("mesh_name", ["sphere", "torus"])
def test_wrapped_hits_agree_with_twin_and_change_only_clamped_pixels(window, request, mesh_name):
    mesh = request.getfixturevalue(mesh_name)
    results = {}
    for hit in ("clamp", "wrap"):
        r = Renderer()
        a = r.add_actor(Actor(mesh, Property(style="stipple", hit=hit)))
        r.reset_camera()
        r.camera.elevation(35).azimuth(20).zoom(1.4)
        mask, differ, distance, image = compare_with_twin(window, r, a)
        assert differ.mean() <= 0.01 and np.all(distance[differ] < 0.05)
        results[hit] = (image[..., 0] < 128, window.render_attributes(r), a.last_state.cube_size)
    (dark_c, att, size), (dark_w, _, _) = results["clamp"], results["wrap"]
    m = att["mask"]
    p_c = cm.reference_position(att["position"][m], size)
    raw, _ = cm.side_coordinates(p_c, att["normal"][m], size, hit="wrap")
    clamped, _ = cm.side_coordinates(p_c, att["normal"][m], size, hit="clamp")
    engaged = np.any(np.abs(raw - clamped) > 1e-6, axis=-1)
    changed = dark_c[m] != dark_w[m]
    assert engaged.mean() > 0.05  # curved surfaces do leave the side
    assert changed.any() and (changed & ~engaged).mean() < 0.005


@pytest.mark.parametrize("ortho", [False, True])
def test_vertex_intensity_twin_matches_the_vertex_shader(window, ortho):
    from pystipple.render.lighting import vertex_intensity

    from pystipple.geometry.mesh import Mesh

    flat = plane_mesh((0.2, 0.3, 1.0), half=1.5, divisions=1)  # two triangles
    bent = flat.normals + np.array([[0.3, 0, 0], [0, 0.4, 0], [-0.2, -0.3, 0], [0.1, 0.2, 0.3]])
    mesh = Mesh(flat.vertices, flat.faces, bent)  # normals vary: so does the intensity
    material = Material(ambient=0.05, diffuse=0.7, specular=0.6, shininess=8.0, two_sided=False)
    r = Renderer()
    a = r.add_actor(mesh, style="stipple", material=material)
    r.light = Light((0.4, 0.2, 1.0))
    cam = r.camera
    cam.orthographic = ortho
    cam.position, cam.focal_point = np.array([0.5, 0.4, 3.0]), np.zeros(3)
    cam.parallel_scale = 1.5
    window.render(r)
    att = window.render_attributes(r)
    m = att["mask"]
    mv = cam.view_matrix() @ a.model_matrix()
    local = a.mesh.vertices - a.mapper.anchor
    per_vertex = vertex_intensity(local, a.mesh.normals, mv, r.light, material, orthographic=ortho)
    # Varyings interpolate linearly on the surface: barycentric weights in object space.
    p = att["position"][m].astype(np.float64)
    expected = np.full(len(p), np.nan)
    for face in a.mesh.faces:
        tri = local[face]
        basis = np.stack([tri[1] - tri[0], tri[2] - tri[0]], axis=1)
        uv, *_ = np.linalg.lstsq(basis, (p - tri[0]).T, rcond=None)
        w = np.vstack([1 - uv.sum(axis=0), uv]).T
        inside = np.all(w >= -1e-4, axis=1)
        expected[inside] = w[inside] @ per_vertex[face]
    assert np.isfinite(expected).all() and len(p) > 1000
    assert np.ptp(per_vertex) > 0.05  # specular varies across the plane
    assert np.abs(expected - att["intensity"][m]).max() < 2e-3
