"""A scene sets each structure's material (two-sided lighting included) and the light."""

import textwrap

import numpy as np
import pytest
from PIL import Image

from conftest import plane_mesh
from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.render.lighting import Material
from pystipple.scene import load_scene


def plane_scene(tmp_path, material, light=(0.0, 0.0, 1.0)):
    """A plane facing posterior (+y), seen from the anterior view: its back faces the camera."""
    import trimesh

    plane = plane_mesh((0.0, 1.0, 0.0), half=20.0, divisions=2)
    trimesh.Trimesh(plane.vertices, plane.faces, process=False).export(tmp_path / "plane.ply")
    path = tmp_path / "plane.toml"
    path.write_text(textwrap.dedent(f"""\
        background = [1.0, 0.0, 0.0]
        [camera]
        view = "anterior"
        [light]
        direction = {list(light)}
        [[structure]]
        name = "plane"
        mesh = "plane.ply"
        style = "shade"
        color = [1.0, 1.0, 1.0]
        material = {material}
        """))
    return path


def test_material_keys_reach_the_property(tmp_path):
    path = plane_scene(tmp_path, "{ ambient = 0.1, diffuse = 0.7, specular = 0.3, shininess = 12, "
                                 "two_sided = false }")
    material = load_scene(path).structures[0].property.material
    assert material == Material(ambient=0.1, diffuse=0.7, specular=0.3, shininess=12.0,
                                two_sided=False)


@pytest.mark.parametrize("material, field, message", [
    ("{ shine = 3 }", "material.shine", "unknown key"),
    ("{ two_sided = 1 }", "material.two_sided", "expected true or false"),
    ("{ ambient = -0.1 }", "material.ambient", r"must lie in [0.0, 1.0]"),
    ("{ shininess = 0 }", "material.shininess", r"must lie in [1.0, 1000.0]"),
    ('"shiny"', "material", "expected a table"),
])
def test_material_errors_are_one_line(tmp_path, material, field, message):
    path = plane_scene(tmp_path, material)
    with pytest.raises(InputError) as err:
        load_scene(path)
    text = str(err.value)
    assert "\n" not in text
    assert text.startswith(f"{path}: structure 'plane': {field}: "), text
    assert message in text, text


@pytest.mark.parametrize("two_sided, light, grey", [
    ("true", (0.0, 0.0, 1.0), 204),    # the back faces camera and light: lit, 0.8 * 255
    ("true", (0.0, 0.0, -1.0), 0),     # the front faces the light: the back we see is dark
    ("false", (0.0, 0.0, 1.0), 0),     # one-sided: the back is lit like the front
    ("false", (0.0, 0.0, -1.0), 204),
])
def test_a_scene_renders_its_material_and_light(tmp_path, capsys, two_sided, light, grey):
    path = plane_scene(tmp_path, f"{{ diffuse = 0.8, two_sided = {two_sided} }}", light)
    out = tmp_path / "plane.png"
    assert main(["render", str(path), "-o", str(out), "--size", "64"]) == 0
    image = np.asarray(Image.open(out)).astype(int)
    centre = image[24:40, 24:40]
    assert np.all(np.abs(centre - grey) <= 1), centre[..., 0]
