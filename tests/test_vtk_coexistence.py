"""VTK's own offscreen rendering and pystipple's contexts in one process.

The VTK wheel picks its window class at run time; offscreen it can use EGL
or OSMesa (``VTK_DEFAULT_OPENGL_WINDOW``), both tested here, while
pystipple draws with its own platform (OSMesa by default).
"""

import numpy as np
import pytest

from pystipple.render.property import Property

vtk = pytest.importorskip("vtk", reason="the 'vtk' extra is not installed")
from vtkmodules import vtkRenderingOpenGL2 as opengl2  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402

from pystipple.vtk import StippleImageFilter  # noqa: E402

W, H = 96, 80
WINDOWS = {"osmesa": opengl2.vtkOSOpenGLRenderWindow, "egl": opengl2.vtkEGLRenderWindow}
BLACK = Property(style="shade", color=(0.0, 0.0, 0.0))


def sphere_source():
    sphere = vtk.vtkSphereSource()
    sphere.SetThetaResolution(48)
    sphere.SetPhiResolution(24)
    sphere.SetCenter(0.2, -0.1, 0.0)
    return sphere


def view(camera, parallel=False):
    camera.SetPosition(2.0, 1.0, 4.0)
    camera.SetFocalPoint(0.0, 0.0, 0.0)
    camera.SetViewUp(0.0, 1.0, 0.0)
    camera.OrthogonalizeViewUp()
    camera.SetViewAngle(28.0)
    camera.SetParallelProjection(parallel)
    camera.SetParallelScale(0.8)
    return camera


class VtkScene:
    """A black, unlit sphere on white, drawn by VTK itself into an offscreen window."""

    def __init__(self, backend, parallel=False):
        self.source = sphere_source()  # VTK does not keep a port's producer alive
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputConnection(self.source.GetOutputPort())
        actor = vtk.vtkActor()
        actor.SetMapper(mapper)
        actor.GetProperty().SetColor(0.0, 0.0, 0.0)
        actor.GetProperty().LightingOff()
        self.renderer = vtk.vtkRenderer()
        self.renderer.SetBackground(1.0, 1.0, 1.0)
        self.renderer.AddActor(actor)
        view(self.renderer.GetActiveCamera(), parallel)
        self.renderer.ResetCameraClippingRange()
        self.window = WINDOWS[backend]()
        self.window.SetOffScreenRendering(1)
        self.window.SetSize(W, H)
        self.window.AddRenderer(self.renderer)

    def image(self):
        self.window.Render()
        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.window)
        grab.ReadFrontBufferOff()
        grab.Update()
        out = grab.GetOutput()
        width, height, _ = out.GetDimensions()
        return vtk_to_numpy(out.GetPointData().GetScalars()).reshape(height, width, -1)[::-1].copy()

    def close(self):
        self.window.Finalize()


def stipple_image(camera, prop=BLACK):
    f = StippleImageFilter(W, H)
    f.source = sphere_source()  # VTK does not keep a port's producer alive
    f.SetInputConnection(0, f.source.GetOutputPort())
    f.SetProperty(0, prop)
    f.SetCamera(camera)
    f.Update()
    out = f.GetOutput()
    return f, vtk_to_numpy(out.GetPointData().GetScalars()).reshape(H, W, 4)[::-1].copy()


@pytest.mark.parametrize("backend", sorted(WINDOWS))
def test_vtk_renders_the_same_before_and_after_pystipple(backend):
    scene = VtkScene(backend)
    before = scene.image()
    f, first = stipple_image(view(vtk.vtkCamera()), Property(style="stipple"))
    again = scene.image()  # VTK's window and context, after pystipple drew
    fresh = VtkScene(backend)
    new_window = fresh.image()
    f.Modified()
    f.Update()
    second = vtk_to_numpy(f.GetOutput().GetPointData().GetScalars()).reshape(H, W, 4)[::-1]
    assert scene.window.GetClassName() == WINDOWS[backend].__name__
    assert np.array_equal(before, again) and np.array_equal(before, new_window)
    assert np.array_equal(first, second)
    # The pictures mean something: a sphere of about this size, dots inside it.
    covered = (before[..., 0] < 128).mean()
    assert 0.1 < covered < 0.5
    assert 0.02 < (first[..., 0] < 128).mean() < covered
    scene.close()
    fresh.close()


@pytest.mark.parametrize("parallel", [False, True])
def test_pystipple_sees_through_a_vtk_camera_what_vtk_sees(parallel):
    scene = VtkScene("egl", parallel)
    by_vtk = scene.image()[..., 0] < 128
    _, ours = stipple_image(scene.renderer.GetActiveCamera())
    by_pystipple = ours[..., 0] < 128
    agree = (by_vtk == by_pystipple).mean()
    # Only silhouette pixels may differ (coverage rules at edges).
    assert agree >= 0.99, agree
    assert abs(int(by_vtk.sum()) - int(by_pystipple.sum())) <= 0.02 * by_vtk.sum()
    scene.close()


@pytest.mark.parametrize("backend", sorted(WINDOWS))
def test_a_vtk_texture_fed_by_the_filter_in_the_middle_of_vtks_frame(backend):
    """VTK updates the texture's input while its own context is current."""
    f = StippleImageFilter(W, H)
    source = sphere_source()
    f.SetInputConnection(0, source.GetOutputPort())
    f.SetCamera(view(vtk.vtkCamera()))
    texture = vtk.vtkTexture()
    texture.SetInputConnection(f.GetOutputPort())
    texture.InterpolateOff()
    plane = vtk.vtkPlaneSource()  # exactly the viewport, one texel per pixel
    plane.SetOrigin(0.0, 0.0, 0.0)
    plane.SetPoint1(W, 0.0, 0.0)
    plane.SetPoint2(0.0, H, 0.0)
    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputConnection(plane.GetOutputPort())
    actor = vtk.vtkActor()
    actor.SetMapper(mapper)
    actor.SetTexture(texture)
    actor.GetProperty().LightingOff()
    scene = VtkScene(backend)
    scene.renderer.RemoveAllViewProps()
    scene.renderer.AddActor(actor)
    camera = scene.renderer.GetActiveCamera()
    camera.SetParallelProjection(True)
    camera.SetFocalPoint(W / 2, H / 2, 0.0)
    camera.SetPosition(W / 2, H / 2, 10.0)
    camera.SetViewUp(0.0, 1.0, 0.0)
    camera.SetParallelScale(H / 2)
    scene.renderer.ResetCameraClippingRange()
    shown = scene.image()
    assert f.executions == 1
    stippled = vtk_to_numpy(f.GetOutput().GetPointData().GetScalars()).reshape(H, W, 4)[::-1]
    close = np.all(np.abs(shown.astype(int) - stippled[..., :3]) <= 2, axis=-1)
    assert close.mean() >= 0.99, close.mean()
    scene.close()


@pytest.mark.parametrize("backend", sorted(WINDOWS))
def test_pystipples_own_window_left_open_between_vtk_frames(backend):
    from pystipple.geometry.mesh_files import as_mesh
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.window import OffscreenWindow

    scene = VtkScene(backend)
    before = scene.image()
    window = OffscreenWindow(W, H)  # stays open, its context last made current
    renderer = Renderer()
    renderer.add_actor(Actor(as_mesh(scene.source), style="stipple"))
    renderer.reset_camera()
    ours = window.render(renderer)
    after = scene.image()
    assert np.array_equal(before, after)
    assert np.array_equal(window.render(renderer)[..., :3] < 128, ours[..., :3] < 128)
    window.close()
    scene.close()


def test_closing_one_context_leaves_the_current_one_current():
    from pystipple.render.gl.context import create_context, current_context_key

    keep = create_context()
    other = create_context()
    keep.make_current()
    other.close()  # as garbage collection may do in the middle of a frame
    assert current_context_key() == keep.key
    keep.close()


def test_a_context_closed_inside_a_preserved_block_is_not_bound_again():
    from pystipple.render.gl.context import (create_context, current_context_key,
                                             preserve_current_context)

    doomed = create_context()
    other = create_context()
    doomed.make_current()
    with preserve_current_context():  # saves doomed as the one to restore
        doomed.close()  # as garbage collection may do meanwhile
        other.make_current()
    assert current_context_key() == other.key  # doomed was not bound again (that would crash)
    other.close()
