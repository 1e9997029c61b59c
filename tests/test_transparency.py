import numpy as np
import trimesh

from pystipple.render.actor import Actor, Property
from pystipple.render.lighting import Material
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.render.renderer import Renderer

FLAT = Material(ambient=1.0, diffuse=0.0)  # constant intensity 1: no dots, exact colours


def sphere(radius, center=(0, 0, 0)):
    tm = trimesh.creation.icosphere(3, radius=radius)
    tm.apply_translation(center)
    return from_trimesh(tm)


def centre_pixel(window, renderer):
    image = window.render(renderer).astype(float) / 255.0
    return image[window.height // 2, window.width // 2, :3]


def test_nested_translucent_over_opaque(window):
    r = Renderer(background=(0, 0, 0))
    inner = Actor(sphere(0.5), Property(style="shade", color=(1, 0, 0), material=FLAT), name="tumour")
    outer = Actor(sphere(1.0), Property(style="color-stipple", color=(0, 0, 1), opacity=0.4,
                                        material=FLAT), name="liver")
    for order in ([outer, inner], [inner, outer]):  # insertion order must not matter
        r.actors = list(order)
        r.reset_camera()
        got = centre_pixel(window, r)
        # outer front face over the opaque inner sphere; outer back face hidden
        assert np.allclose(got, [0.6, 0.0, 0.4], atol=2 / 255)


def test_two_nested_translucent_shells_blend_in_depth_order(window):
    r = Renderer(background=(0, 0, 0))
    big = Actor(sphere(1.0), Property(style="shade", color=(0, 0, 1), opacity=0.5, material=FLAT))
    small = Actor(sphere(0.5), Property(style="shade", color=(1, 0, 0), opacity=0.5, material=FLAT))
    r.actors = [small, big]
    r.reset_camera()
    got = centre_pixel(window, r)
    # back to front: big back, small back, small front, big front (each alpha 0.5)
    c = np.zeros(3)
    for colour in ([0, 0, 1], [1, 0, 0], [1, 0, 0], [0, 0, 1]):
        c = 0.5 * np.array(colour) + 0.5 * c
    assert np.allclose(got, c, atol=3 / 255)


def test_dots_only_stippling_lets_inner_structures_show(window):
    r = Renderer(background=(1, 1, 1))
    r.add_actor(Actor(sphere(0.5), Property(style="shade", color=(1, 0, 0), material=FLAT)))
    r.add_actor(Actor(sphere(1.0), Property(style="stipple", opacity=0.0,
                                            material=Material(diffuse=0.5))))
    r.reset_camera()
    image = window.render(r)
    h, w = image.shape[:2]
    centre = image[h // 2 - 10:h // 2 + 10, w // 2 - 10:w // 2 + 10, :3].reshape(-1, 3).astype(int)
    red = (centre[:, 0] > 200) & (centre[:, 1] < 50)
    black = centre.sum(axis=1) < 30
    assert red.mean() > 0.3 and black.mean() > 0.05 and (red | black).all()
