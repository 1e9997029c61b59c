"""pystipple.pyvista.render: a pyvista mesh or MultiBlock in one call."""

import io

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh_files import as_mesh
from pystipple.render.actor import Actor
from pystipple.render.camera import Camera
from pystipple.render.renderer import Renderer
from pystipple.render.property import Property

pv = pytest.importorskip("pyvista", reason="the 'vtk' extra is not installed")
from pystipple.pyvista import StippleImage, render  # noqa: E402

CPOS = [(3.0, 2.0, 4.0), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0)]


def test_one_call_gives_an_array_that_jupyter_shows_as_png():
    from PIL import Image

    image = render(pv.Sphere(), width=96, height=64, camera=CPOS)
    assert isinstance(image, np.ndarray) and isinstance(image, StippleImage)
    assert image.shape == (64, 96, 4) and image.dtype == np.uint8
    with Image.open(io.BytesIO(image._repr_png_())) as png:
        assert png.format == "PNG" and np.array_equal(np.asarray(png), image)
    assert type(image.mean()) is not StippleImage and image[..., :3]._repr_png_() is not None
    assert image.astype(float)._repr_png_() is None  # not a picture any more: no PNG


def test_it_is_the_image_of_pystipples_own_path(window):
    mesh = pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.35)
    prop = Property(style="color-stipple", color=(0.2, 0.5, 0.9))
    image = render(mesh, width=window.width, height=window.height, camera=CPOS, property=prop)
    renderer = Renderer()
    renderer.add_actor(Actor(as_mesh(mesh), prop))
    renderer.camera = Camera(*CPOS)
    own = window.render(renderer)
    assert np.array_equal(image, own)
    # A pyvista camera at the same place gives the same picture.
    camera = pv.Camera()
    camera.position, camera.focal_point, camera.up = CPOS
    assert np.array_equal(render(mesh, width=window.width, height=window.height, camera=camera,
                                 property=prop), own)


def test_multiblocks_give_one_structure_per_named_block():
    liver = pv.Sphere(radius=1.0, theta_resolution=48, phi_resolution=24)
    tumour = pv.Cube(center=(0.0, 0.0, 0.0), x_length=0.7, y_length=0.7, z_length=0.7)
    vessels = pv.MultiBlock({"tumour": tumour})  # nested
    scene = pv.MultiBlock({"liver": liver, "inner": vessels})
    red = {"style": "shade", "color": (0.9, 0.1, 0.1)}
    kwargs = dict(width=96, height=96, camera=[(0, 0, 5), (0, 0, 0), (0, 1, 0)])
    hidden = render(scene, properties={"tumour": red}, **kwargs)
    seen = render(scene, properties={"tumour": red, "liver": {"opacity": 0.3, "dot_opacity": 0.3}},
                  **kwargs)

    def reddish(image):
        return (image[..., 0].astype(int) - image[..., 1] > 60).mean()

    assert reddish(hidden) == 0.0  # inside an opaque liver
    assert reddish(seen) > 0.05
    with pytest.raises(InputError, match="no block named 'tumor'; blocks: 'liver', 'tumour'"):
        render(scene, properties={"tumor": red}, **kwargs)


def test_volume_cells_and_bad_inputs():
    grid = pv.ImageData(dimensions=(3, 3, 3)).cast_to_unstructured_grid()
    image = render(grid, width=32, style="shade")
    assert (image[..., 0] < 250).mean() > 0.1  # the block's surface was drawn
    with pytest.raises(InputError, match="render: camera: expected"):
        render(pv.Sphere(), camera="front")
    with pytest.raises(InputError, match="block 'mesh1'"):
        render([pv.Sphere(), "sphere.stl"])


def test_save_writes_a_png_and_nothing_else(tmp_path):
    from PIL import Image

    image = render(pv.Sphere(), width=40)
    image.save(tmp_path / "sphere.png")
    with Image.open(tmp_path / "sphere.png") as png:
        assert png.format == "PNG" and np.array_equal(np.asarray(png), image)
    with pytest.raises(InputError, match="only PNG"):
        image.save(tmp_path / "sphere.jpg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sphere.png"]
