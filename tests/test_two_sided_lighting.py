"""Two-sided lighting is OpenGL's: the side seen from behind is lit with its normal flipped."""

import numpy as np
import pytest

from conftest import plane_mesh
from test_render_twin import compare_with_twin
from pystipple.render import cube_mapping as cm
from pystipple.render.actor import Actor, Property
from pystipple.render.renderer import Renderer
from pystipple.render.lighting import Light, Material, vertex_intensity


def eye_normals(renderer, actor, normals):
    n = np.asarray(normals, dtype=np.float64) @ renderer.camera.view_matrix()[:3, :3].T
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def side_lit_sphere(sphere, style):
    r = Renderer(background=(1.0, 1.0, 1.0))
    material = Material(ambient=0.0, diffuse=1.0)
    a = r.add_actor(Actor(sphere, Property(style=style, material=material)))
    r.light = Light((1.0, 0.0, 0.0))  # from the image's right
    r.reset_camera()
    r.camera.zoom(1.4)
    return r, a


def test_sphere_lit_from_the_side_has_a_dark_shadow_half(window, sphere):
    r, a = side_lit_sphere(sphere, "stipple")
    mask, differ, distance, image = compare_with_twin(window, r, a)
    assert differ.mean() <= 0.01 and np.all(distance[differ] < 0.05)
    att = window.render_attributes(r)
    m = att["mask"]
    ndl = eye_normals(r, a, att["normal"][m]) @ r.light.unit_direction()
    intensity = att["intensity"][m]
    shadow, lit = ndl < -0.1, ndl > 0.1
    assert shadow.sum() > 2000 and lit.sum() > 2000
    # The shadow half: nothing reflected (abs(n.l) lit it like a mirror of the lit half).
    assert np.all(intensity[shadow] == 0.0)
    assert np.abs(intensity[lit] - ndl[lit]).max() < 0.02  # Gouraud of n.l
    # ... and drawn at the darkest tone: the texture's share of texels dark at MIN_INTENSITY.
    darkest = np.mean(r.texture.grey / 255.0 >= cm.MIN_INTENSITY - cm.TONE_TOLERANCE)
    ink = image[..., 0][m] < 128
    assert abs(ink[shadow].mean() - darkest) < 0.06
    far_side = ndl < -0.5  # abs() gave these intensities above 0.5: few dots
    assert abs(ink[far_side].mean() - darkest) < 0.08


def test_shaded_sphere_lit_from_the_side_is_black_on_its_shadow_half(window, sphere):
    r, a = side_lit_sphere(sphere, "shade")
    image = window.render(r)[..., 0].astype(float)
    att = window.render_attributes(r)
    m = att["mask"]
    ndl = eye_normals(r, a, att["normal"][m]) @ r.light.unit_direction()
    grey = image[m]
    assert np.all(grey[ndl < -0.1] == 0)
    lit = ndl > 0.1
    assert np.abs(grey[lit] - 255 * ndl[lit]).max() < 6
    # the light comes from the right: the terminator is the picture's vertical centre line
    h, w = image.shape
    columns = np.broadcast_to(np.arange(w), (h, w))
    assert np.all(image[m & (columns < w // 2 - 2)] == 0)
    assert np.all(image[m & (columns > w // 2 + 2)] > 0)


def plane_from_behind(style, material, light):
    """A plane facing +z seen from -z: its back faces the camera."""
    r = Renderer(background=(0.5, 0.5, 0.5))
    a = r.add_actor(plane_mesh((0, 0, 1), half=3.0), style=style, material=material)
    r.light = Light(light)
    r.camera.position, r.camera.focal_point = np.array([0.0, 0.0, -5.0]), np.zeros(3)
    r.camera.view_up = np.array([0.0, 1.0, 0.0])
    return r, a


# Eye space: +z points to the camera, so (0, 0, 1) lights the side the camera sees (the back)
# and (0, 0, -1) lights the front, which faces away from the camera.
@pytest.mark.parametrize("two_sided, light, expected", [
    (True, (0.0, 0.0, 1.0), 0.9),    # the back faces the camera and the light: lit
    (True, (0.0, 0.0, -1.0), 0.0),   # the back faces the camera, the front the light: dark
    (True, (0.6, 0.0, 0.8), 0.72),   # oblique: n.l of the flipped normal
    (False, (0.0, 0.0, 1.0), 0.0),   # one-sided: the back is lit like the front
    (False, (0.0, 0.0, -1.0), 0.9),
])
def test_an_open_plane_seen_from_behind(window, two_sided, light, expected):
    material = Material(ambient=0.0, diffuse=0.9, two_sided=two_sided)
    r, a = plane_from_behind("shade", material, light)
    image = window.render(r)[..., 0]
    h, w = image.shape
    centre = image[h // 2 - 10:h // 2 + 10, w // 2 - 10:w // 2 + 10]
    assert np.all(np.abs(centre.astype(int) - round(255 * expected)) <= 1)
    att = window.render_attributes(r)
    m = att["mask"]
    assert m.mean() > 0.5
    twin = vertex_intensity(a.mesh.vertices - a.mapper.anchor, a.mesh.normals,
                            r.camera.view_matrix() @ a.model_matrix(), r.light, material, back=True)
    assert np.allclose(twin, expected, atol=1e-9)
    assert np.abs(att["intensity"][m] - expected).max() < 1e-5
    # The mapping keeps the surface's own normal on both sides: dots stay on the surface.
    assert np.allclose(att["normal"][m], [0.0, 0.0, 1.0], atol=1e-6)


def test_stipples_of_a_plane_seen_from_behind_agree_with_twin(window):
    r, a = plane_from_behind("stipple", Material(ambient=0.0, diffuse=0.9),
                             (0.3, 0.2, 0.9))
    r.camera.position = np.array([1.5, 1.0, -5.0])
    mask, differ, distance, image = compare_with_twin(window, r, a)
    assert mask.sum() > 2000
    assert differ.mean() <= 0.01 and np.all(distance[differ] < 0.05)


def hemisphere(sphere):
    from pystipple.geometry.mesh import Mesh

    keep = sphere.vertices[sphere.faces].mean(axis=1)[:, 2] > 0.0
    return Mesh(sphere.vertices, sphere.faces[keep], sphere.normals, name="hemisphere")


def fixed_function_image(window, renderer, mesh, two_sided):
    """The same mesh drawn by OpenGL's own lighting (glLightModel two-sided)."""
    from OpenGL import GL

    window.context.make_current()
    window._framebuffer.bind()
    GL.glUseProgram(0)
    GL.glViewport(0, 0, window.width, window.height)
    GL.glClearColor(*renderer.background, 1.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadMatrixd(renderer.camera.projection_matrix(window.width / window.height).T)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    GL.glEnable(GL.GL_LIGHTING)
    GL.glEnable(GL.GL_LIGHT0)
    GL.glEnable(GL.GL_NORMALIZE)
    GL.glShadeModel(GL.GL_SMOOTH)
    GL.glLightfv(GL.GL_LIGHT0, GL.GL_POSITION, (*renderer.light.unit_direction(), 0.0))
    for name, value in ((GL.GL_AMBIENT, 0.0), (GL.GL_DIFFUSE, 1.0), (GL.GL_SPECULAR, 0.0)):
        GL.glLightfv(GL.GL_LIGHT0, name, (value, value, value, 1.0))
        GL.glMaterialfv(GL.GL_FRONT_AND_BACK, name, (value, value, value, 1.0))
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, (0.0, 0.0, 0.0, 1.0))
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, GL.GL_TRUE if two_sided else GL.GL_FALSE)
    GL.glLoadMatrixd(renderer.camera.view_matrix().T)
    GL.glBegin(GL.GL_TRIANGLES)
    for face in mesh.faces:
        for index in face:
            GL.glNormal3dv(mesh.normals[index])
            GL.glVertex3dv(mesh.vertices[index])
    GL.glEnd()
    GL.glFinish()
    GL.glDisable(GL.GL_LIGHTING)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, GL.GL_FALSE)
    return window.read_pixels()[..., :3].astype(int)


@pytest.mark.parametrize("two_sided", [True, False])
def test_shading_matches_opengl_fixed_function_two_sided_lighting(window, sphere, two_sided):
    bowl = hemisphere(sphere)
    r = Renderer(background=(1.0, 0.0, 0.0))  # grey surface on red: coverage is R == G
    a = r.add_actor(bowl, style="shade", material=Material(ambient=0.0, diffuse=1.0,
                                                           two_sided=two_sided))
    r.light = Light((0.5, 0.7, 0.5))
    cam = r.camera  # from below the rim: the inside (back faces) and the outside in view
    cam.position, cam.focal_point = np.array([4.0, 0.5, -1.5]), np.array([0.0, 0.0, 0.4])
    cam.view_up = np.array([0.0, 0.0, 1.0])
    ours = window.render(r)[..., :3].astype(int)
    att = window.render_attributes(r)
    m = att["mask"]
    towards_eye = cam.position - (att["position"][m] + a.mapper.anchor)
    backs = np.einsum("ij,ij->i", att["normal"][m], towards_eye) < 0
    assert 0.3 < backs.mean() < 0.7 and m.sum() > 3000
    reference = fixed_function_image(window, r, bowl, two_sided)
    assert np.array_equal(ours[..., 0] == ours[..., 1], m)
    covered = reference[..., 0] == reference[..., 1]
    assert np.mean(covered != m) < 0.002  # edge pixels may round either way
    both = covered & m
    assert np.abs(ours[..., 0] - reference[..., 0])[both].max() <= 2


def draw_back_facing_quad(window, program, material):
    """A caller's own GL drawing: a quad whose normal faces the viewer, wound clockwise."""
    from OpenGL import GL

    window.context.make_current()
    window._framebuffer.bind()
    GL.glViewport(0, 0, window.width, window.height)
    GL.glClearColor(1.0, 0.0, 0.0, 1.0)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glDisable(GL.GL_CULL_FACE)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    GL.glOrtho(-1, 1, -1, 1, -1, 1)
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    with program:
        program.set_object_uniforms(light=Light((0.0, 0.0, 1.0)), material=material)
        GL.glBegin(GL.GL_QUADS)
        GL.glNormal3f(0.0, 0.0, 1.0)
        for x, y in ((-1, -1), (-1, 1), (1, 1), (1, -1)):  # clockwise on screen: a back face
            GL.glVertex3f(x, y, 0.0)
        GL.glEnd()
    GL.glFinish()
    return window.read_pixels()[..., :3].astype(int)


@pytest.mark.parametrize("made_with", [True, False])
def test_stipple_program_honours_the_material_for_a_callers_own_drawing(window, made_with):
    from pystipple.render.gl.stipple_program import StippleProgram

    program = StippleProgram("shade", two_sided=made_with, resources=window.resources)
    for two_sided, grey in ((True, 0), (False, 178), (True, 0)):
        # two-sided: the back is lit with the flipped normal, away from the light; one-sided:
        # the back is lit like the front, 0.7 * 255
        image = draw_back_facing_quad(window, program, Material(diffuse=0.7, two_sided=two_sided))
        assert np.all(image == grey), (two_sided, np.unique(image))
        assert ("TWO_SIDED" in program.defines) == two_sided
    made = StippleProgram("shade", resources=window.resources,
                          material=Material(diffuse=0.7, two_sided=False))
    assert "TWO_SIDED" not in made.defines


def test_normals_and_winding_are_made_to_agree(window, sphere):
    from pystipple.geometry.mesh import Mesh

    def shaded(mesh):
        r = Renderer(background=(1.0, 0.0, 0.0))
        r.add_actor(mesh, style="shade", material=Material(diffuse=1.0))
        r.light = Light((0.6, 0.3, 0.7))
        r.camera.position, r.camera.focal_point = np.array([4.0, 0.5, -1.5]), np.array([0, 0, 0.4])
        r.camera.view_up = np.array([0.0, 0.0, 1.0])
        return window.render(r)

    # A closed mesh wound inward (its computed normals point inward) is lit as its outside.
    outward = shaded(sphere)
    inward = shaded(Mesh(sphere.vertices, sphere.faces[:, ::-1], name="inward"))
    assert np.array_equal(inward, outward)
    # An open mesh whose normals disagree with its winding: the normals say which side is front.
    bowl = hemisphere(sphere)
    flipped = -bowl.normals
    disagreeing = shaded(Mesh(bowl.vertices, bowl.faces, flipped))
    agreeing = shaded(Mesh(bowl.vertices, bowl.faces[:, ::-1], flipped))
    assert np.array_equal(disagreeing, agreeing)
    # Two-sided lighting does not care which side is called the front (up to rounding).
    assert np.abs(agreeing.astype(int) - shaded(bowl)).max() <= 1
