"""StippleImageFilter: a VTK algorithm that renders polydata inputs into an RGBA image."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.geometry.mesh_files import as_mesh
from pystipple.render.actor import Actor
from pystipple.render.camera import Camera
from pystipple.render.renderer import Renderer
from pystipple.render.property import Property

vtk = pytest.importorskip("vtk", reason="the 'vtk' extra is not installed")
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

from pystipple.vtk import StippleImageFilter, camera_from_vtk  # noqa: E402

W, H = 160, 128
RED = Property(style="shade", color=(0.8, 0.2, 0.2))


def sources():
    sphere = vtk.vtkSphereSource()
    sphere.SetThetaResolution(32)
    sphere.SetPhiResolution(16)
    cone = vtk.vtkConeSource()
    cone.SetCenter(0.9, 0.1, 0.2)
    cone.SetResolution(24)
    return sphere, cone


def stipple_filter(*algorithms, camera=None):
    f = StippleImageFilter(W, H)
    for port, algorithm in enumerate(algorithms):
        f.SetInputConnection(port, algorithm.GetOutputPort())
    f.SetProperty(len(algorithms) - 1, RED)
    if camera is not None:
        f.SetCamera(camera)
    return f


def as_array(image):
    """(H, W, C) top row first, from a vtkImageData."""
    width, height, _ = image.GetDimensions()
    scalars = vtk_to_numpy(image.GetPointData().GetScalars())
    return scalars.reshape(height, width, -1)[::-1]


def own_render(window, algorithms, camera):
    """pystipple's own path: the same meshes, Renderer and OffscreenWindow directly."""
    renderer = Renderer()
    for index, algorithm in enumerate(algorithms):
        prop = RED if index == len(algorithms) - 1 else Property()
        renderer.add_actor(Actor(as_mesh(algorithm), prop))
    renderer.camera = camera
    return window.render(renderer)


def test_it_runs_only_when_an_input_or_a_setting_changed():
    sphere, cone = sources()
    camera = vtk.vtkCamera()
    camera.SetPosition(0.0, 0.0, 6.0)
    f = stipple_filter(sphere, cone, camera=camera)
    writer = vtk.vtkPNGWriter()  # downstream stages pull; they must not re-run it
    writer.SetInputConnection(f.GetOutputPort())
    writer.WriteToMemoryOn()
    steps = [
        ("first update", lambda: None, 1),
        ("nothing changed", lambda: None, 1),
        ("same size", lambda: f.SetSize(W, H), 1),
        ("same property object", lambda: f.SetProperty(1, RED), 1),
        ("same camera", lambda: f.SetCamera(camera), 1),
        ("input changed", lambda: sphere.SetThetaResolution(20), 2),
        ("other input changed", lambda: cone.SetHeight(1.5), 3),
        ("new size", lambda: f.SetSize(W // 2, H), 4),
        ("new property", lambda: f.SetProperty(0, Property(style="color-stipple")), 5),
        ("camera moved", lambda: camera.Azimuth(20.0), 6),
        ("background", lambda: f.SetBackground(0.5, 0.5, 0.5), 7),
        ("same background", lambda: f.SetBackground(0.5, 0.5, 0.5), 7),
    ]
    for what, change, expected in steps:
        change()
        writer.Write()
        f.Update()
        assert f.executions == expected, what
    assert f.GetOutput().GetDimensions() == (W // 2, H, 1)
    f.SetCamera(None)  # no longer watched: moving it changes nothing
    f.Update()
    camera.Azimuth(10.0)
    f.Update()
    assert f.executions == 8


def test_the_output_is_rgba_unsigned_char_of_the_set_size():
    sphere, cone = sources()
    f = stipple_filter(sphere, cone)
    f.SetSize(96, 40)
    f.Update()
    image = f.GetOutput()
    scalars = image.GetPointData().GetScalars()
    assert image.GetDimensions() == (96, 40, 1)
    assert scalars.GetDataType() == vtk.VTK_UNSIGNED_CHAR
    assert scalars.GetNumberOfComponents() == 4 and scalars.GetName() == "RGBA"
    assert np.all(vtk_to_numpy(scalars)[:, 3] == 255)


@pytest.mark.parametrize("parallel", [False, True])
def test_a_vtk_camera_and_the_same_pystipple_camera_give_the_same_image(window, parallel):
    sphere, cone = sources()
    vcam = vtk.vtkCamera()
    cam = Camera(position=(0.5, 0.0, 5.0), focal_point=(0.3, 0.0, 0.1), view_up=(0.0, 1.0, 0.0),
                 view_angle=35.0, orthographic=parallel)
    vcam.SetPosition(0.5, 0.0, 5.0)
    vcam.SetFocalPoint(0.3, 0.0, 0.1)
    vcam.SetViewUp(0.0, 1.0, 0.0)
    vcam.SetViewAngle(35.0)
    vcam.SetParallelProjection(parallel)
    vcam.SetParallelScale(1.3)
    cam.parallel_scale = 1.3
    vcam.Azimuth(25.0)  # the same moves, each camera its own way
    vcam.Elevation(-15.0)
    cam.azimuth(25.0).elevation(-15.0)
    if parallel:  # VTK's Zoom divides a view angle, pystipple's divides its tangent
        vcam.Zoom(1.25)
        cam.zoom(1.25)
    vcam.OrthogonalizeViewUp()
    mapped = camera_from_vtk(vcam)
    for name in ("position", "focal_point", "view_up"):
        assert np.allclose(getattr(mapped, name), getattr(cam, name), atol=1e-9), name
    assert mapped.view_angle == pytest.approx(cam.view_angle)
    f = stipple_filter(sphere, cone, camera=vcam)
    f.Update()
    through_vtk = as_array(f.GetOutput())
    own = own_render(window, (sphere, cone), cam)
    assert np.all(through_vtk == own, axis=-1).mean() >= 0.999
    red = own[..., 0].astype(int) > own[..., 1].astype(int) + 40
    assert red.mean() > 0.03  # the red cone is in view


def test_horizontal_view_angle_becomes_the_vertical_one():
    vcam = vtk.vtkCamera()
    vcam.SetViewAngle(60.0)
    vcam.UseHorizontalViewAngleOn()
    cam = camera_from_vtk(vcam, aspect=2.0)
    assert np.tan(np.radians(cam.view_angle) / 2) == pytest.approx(np.tan(np.radians(30.0)) / 2)


def test_png_written_by_vtk_is_pystipples_own_image(tmp_path, window):
    from PIL import Image

    sphere, cone = sources()
    cam = Camera(position=(0.0, 0.0, 5.0), view_angle=40.0)
    f = stipple_filter(sphere, cone, camera=cam)
    writer = vtk.vtkPNGWriter()
    writer.SetInputConnection(f.GetOutputPort())
    writer.SetFileName(str(tmp_path / "stipple.png"))
    writer.Write()
    with Image.open(tmp_path / "stipple.png") as png:
        assert png.format == "PNG" and png.mode == "RGBA" and png.size == (W, H)
        from_file = np.asarray(png)
    own = own_render(window, (sphere, cone), Camera(position=(0.0, 0.0, 5.0), view_angle=40.0))
    assert np.array_equal(from_file, own)
    # Any image filter can follow: the RGB channels through vtkImageExtractComponents.
    rgb = vtk.vtkImageExtractComponents()
    rgb.SetInputConnection(f.GetOutputPort())
    rgb.SetComponents(0, 1, 2)
    rgb.Update()
    assert np.array_equal(as_array(rgb.GetOutput()), own[..., :3])
    assert f.executions == 1


def test_bad_settings_are_one_line_errors():
    f = StippleImageFilter()
    for call, field in ((lambda: f.SetSize(0, 10), "width"), (lambda: f.SetSize(10, 1.5), "height"),
                        (lambda: f.SetProperty(0, "red"), "property"),
                        (lambda: f.SetCamera("front"), "camera"),
                        (lambda: f.SetLight((0, 0, 1)), "light"),
                        (lambda: f.SetTexture("bayer"), "texture"),
                        (lambda: f.SetNumberOfStructures(0), "structures"),
                        (lambda: f.SetBackground(2, 0, 0), "background")):
        with pytest.raises(InputError) as info:
            call()
        assert f"StippleImageFilter: {field}: " in str(info.value)


def test_fewer_structures_drop_the_last_ports(window):
    sphere, cone = sources()
    f = stipple_filter(sphere, cone, camera=Camera(position=(0.0, 0.0, 5.0)))
    f.SetNumberOfStructures(1)
    f.Update()
    assert f.GetNumberOfInputPorts() == 1
    renderer = Renderer()
    renderer.add_actor(Actor(as_mesh(sphere), Property()))
    renderer.camera = Camera(position=(0.0, 0.0, 5.0))
    assert np.array_equal(as_array(f.GetOutput()), window.render(renderer))
