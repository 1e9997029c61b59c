"""pystipple as a stage of a VTK pipeline: polydata in, an RGBA ``vtkImageData`` out.

    stipple = StippleImageFilter()
    stipple.SetInputConnection(0, liver.GetOutputPort())
    stipple.SetInputConnection(1, vessels.GetOutputPort())
    stipple.SetProperty(1, Property(style="shade", color=(0.8, 0.2, 0.2)))
    stipple.SetSize(512, 384)
    stipple.SetCamera(vtk_renderer.GetActiveCamera())
    png = vtkPNGWriter(); png.SetInputConnection(stipple.GetOutputPort())

Each input port is one structure with its own pystipple ``Property``.  The
filter runs only when VTK's modification times say an input, a setting or
the watched ``vtkCamera`` changed; its actors live on between runs, so the
cube levels stay coherent from frame to frame as the camera moves.

``import vtk`` here is VTK itself (imports are absolute); this module is
only ever imported as ``pystipple.vtk``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, overload

import numpy as np

from .errors import InputError
from .extras import require

FEATURE = "pystipple.vtk"
_algorithm = require("vtkmodules.util.vtkAlgorithm", FEATURE)
_model = require("vtkmodules.vtkCommonDataModel", FEATURE)
_execution = require("vtkmodules.vtkCommonExecutionModel", FEATURE)
_numpy_support = require("vtkmodules.util.numpy_support", FEATURE)
_core = require("vtkmodules.vtkCommonCore", FEATURE)

if TYPE_CHECKING:
    from vtkmodules.util.vtkAlgorithm import VTKPythonAlgorithmBase

    from .render.actor import Actor
    from .render.camera import Camera
    from .render.gl.window import OffscreenWindow
    from .render.lighting import Light
    from .render.property import Property
    from .render.renderer import Renderer
    from .texture.tone_texture import ToneTexture
else:
    VTKPythonAlgorithmBase = _algorithm.VTKPythonAlgorithmBase


def camera_from_vtk(vtk_camera: Any, aspect: float = 1.0) -> Camera:
    """The pystipple Camera that sees what ``vtk_camera`` sees in a viewport of ``aspect``.

    Position, focal point, view-up, view angle (VTK's horizontal angle is
    turned into pystipple's vertical one), parallel projection and scale.
    The clipping range is left to the renderer, which fits it to the scene.
    """
    from .render.camera import Camera

    angle = float(vtk_camera.GetViewAngle())
    if vtk_camera.GetUseHorizontalViewAngle():
        angle = math.degrees(2.0 * math.atan(math.tan(math.radians(angle) / 2.0) / aspect))
    camera = Camera(position=vtk_camera.GetPosition(), focal_point=vtk_camera.GetFocalPoint(),
                    view_up=vtk_camera.GetViewUp(), view_angle=angle,
                    orthographic=bool(vtk_camera.GetParallelProjection()))
    camera.parallel_scale = float(vtk_camera.GetParallelScale())
    return camera


class StippleImageFilter(VTKPythonAlgorithmBase):  # type: ignore[misc]  # VTK has no hints
    """Renders its ``vtkPolyData`` inputs (one structure per port) into an RGBA image.

    Settings: ``SetSize(width, height)``, ``SetProperty(port, Property)``,
    ``SetCamera(vtkCamera | pystipple Camera | None)`` (None: fit the scene,
    looking along -z), ``SetBackground(r, g, b)``, ``SetLight(Light)``,
    ``SetTexture(ToneTexture)``.  The output's point scalars are named
    ``RGBA``: unsigned char, four components, origin at the lower left as in
    every VTK image.  ``executions`` counts the runs.
    """

    def __init__(self, width: int = 256, height: int | None = None) -> None:
        VTKPythonAlgorithmBase.__init__(self, nInputPorts=1, inputType="vtkPolyData",
                                        nOutputPorts=1, outputType="vtkImageData")
        self._size = _checked_size(width, width if height is None else height)
        self._properties: dict[int, Property] = {}
        self._camera: Any = None  # a vtkCamera, a pystipple Camera or None
        self._camera_observer: int | None = None
        self._background: tuple[float, float, float] = (1.0, 1.0, 1.0)
        self._light: Light | None = None
        self._texture: ToneTexture | None = None
        # port -> (what the mesh was made from, Actor)
        self._actors: dict[int, tuple[tuple[str, int], Actor]] = {}
        self._renderer: Renderer | None = None
        self._window: OffscreenWindow | None = None
        self.executions = 0

    # -- inputs: one port per structure, made as they are connected ----------------
    def _ensure_ports(self, count: int) -> None:
        if count > self.GetNumberOfInputPorts():
            self.SetNumberOfInputPorts(count)

    def SetInputConnection(self, *args: Any) -> None:
        """``(port, output_port)`` or ``(output_port)`` for port 0; ports are added as needed."""
        if len(args) == 2:
            self._ensure_ports(int(args[0]) + 1)
        return VTKPythonAlgorithmBase.SetInputConnection(self, *args)

    def SetInputData(self, *args: Any) -> None:
        """``(port, polydata)`` or ``(polydata)`` for port 0; ports are added as needed."""
        if len(args) == 2:
            self._ensure_ports(int(args[0]) + 1)
        return self.SetInputDataObject(*args)

    def SetNumberOfStructures(self, count: int) -> None:
        """Keep the first ``count`` input ports (one structure each)."""
        if not (isinstance(count, int) and count >= 1):
            raise InputError(f"must be a positive integer, got {count!r}", "StippleImageFilter",
                             "structures")
        if count != self.GetNumberOfInputPorts():
            self.SetNumberOfInputPorts(count)
            self.Modified()

    # -- settings ---------------------------------------------------------------------
    def SetSize(self, width: int, height: int) -> None:
        size = _checked_size(width, height)
        if size != self._size:
            self._size = size
            self.Modified()

    def GetSize(self) -> tuple[int, int]:
        return self._size

    def SetProperty(self, port: int, property: Property) -> None:
        from .render.property import Property

        if not isinstance(property, Property):
            raise InputError(f"expected a pystipple Property, got {type(property).__name__}",
                             "StippleImageFilter", "property")
        if self._properties.get(port) is not property:
            self._properties[port] = property
            self.Modified()

    def GetProperty(self, port: int = 0) -> Property:
        from .render.property import Property

        return self._properties.setdefault(port, Property())

    def SetCamera(self, camera: Any) -> None:
        """A ``vtkCamera`` (watched: its changes re-run the filter), a pystipple Camera
        (call ``Modified()`` after changing it) or None (fit the scene)."""
        from .render.camera import Camera

        is_vtk = camera is not None and callable(getattr(camera, "IsA", None)) \
            and camera.IsA("vtkCamera")
        if not (camera is None or is_vtk or isinstance(camera, Camera)):
            raise InputError(f"expected a vtkCamera, a pystipple Camera or None, got "
                             f"{type(camera).__name__}", "StippleImageFilter", "camera")
        if camera is self._camera:
            return
        if self._camera_observer is not None:
            self._camera.RemoveObserver(self._camera_observer)
            self._camera_observer = None
        self._camera = camera
        if is_vtk:
            self._camera_observer = camera.AddObserver("ModifiedEvent", self._camera_changed)
        self.Modified()

    def _camera_changed(self, *args: Any) -> None:
        self.Modified()

    def GetCamera(self) -> Any:
        return self._camera

    @overload
    def SetBackground(self, rgb: Sequence[float], /) -> None: ...

    @overload
    def SetBackground(self, red: float, green: float, blue: float, /) -> None: ...

    def SetBackground(self, *values: Any) -> None:
        """The colour around the structures: ``(r, g, b)`` or ``r, g, b``, each in [0, 1]."""
        from .render.color import check_color

        rgb = check_color(values[0] if len(values) == 1 else values, "StippleImageFilter",
                          "background")
        if rgb != self._background:
            self._background = rgb
            self.Modified()

    def SetLight(self, light: Light) -> None:
        from .render.lighting import Light

        if not isinstance(light, Light):
            raise InputError(f"expected a pystipple Light, got {type(light).__name__}",
                             "StippleImageFilter", "light")
        if light is not self._light:
            self._light = light
            self.Modified()

    def SetTexture(self, texture: ToneTexture | None) -> None:
        """A ToneTexture for every structure without its own, or None (the default texture)."""
        from .texture.tone_texture import ToneTexture

        if texture is not None and not isinstance(texture, ToneTexture):
            raise InputError(f"expected a ToneTexture or None, got {type(texture).__name__}",
                             "StippleImageFilter", "texture")
        if texture is not self._texture:
            self._texture = texture
            self.Modified()

    def GetOutput(self) -> Any:
        """The rendered ``vtkImageData`` (after ``Update()``)."""
        return self.GetOutputDataObject(0)

    def ReleaseGraphicsResources(self) -> None:
        """Close the offscreen context (the next run makes a new one)."""
        if self._window is not None:
            self._window.close()
            self._window = None

    # -- the pipeline -------------------------------------------------------------------
    def RequestInformation(self, request: Any, in_info: Any, out_info: Any) -> int:
        width, height = self._size
        info = out_info.GetInformationObject(0)
        info.Set(_execution.vtkStreamingDemandDrivenPipeline.WHOLE_EXTENT(),
                 (0, width - 1, 0, height - 1, 0, 0), 6)
        _model.vtkDataObject.SetPointDataActiveScalarInfo(info, _core.VTK_UNSIGNED_CHAR, 4)
        return 1

    def RequestUpdateExtent(self, request: Any, in_info: Any, out_info: Any) -> int:
        # Whole polydata in, whatever part of the image is asked for: the
        # image's extent must not travel upstream (it would reach a label
        # volume before flying edges as a wrong request).
        sddp = _execution.vtkStreamingDemandDrivenPipeline
        for port in range(self.GetNumberOfInputPorts()):
            for index in range(in_info[port].GetNumberOfInformationObjects()):
                info = in_info[port].GetInformationObject(index)
                info.Remove(sddp.UPDATE_EXTENT())
                info.Set(sddp.UPDATE_PIECE_NUMBER(), 0)
                info.Set(sddp.UPDATE_NUMBER_OF_PIECES(), 1)
                info.Set(sddp.UPDATE_NUMBER_OF_GHOST_LEVELS(), 0)
        return 1

    def RequestData(self, request: Any, in_info: Any, out_info: Any) -> int:
        from .render.gl.context import preserve_current_context

        self.executions += 1
        inputs = [_model.vtkPolyData.GetData(in_info[port], 0)
                  for port in range(self.GetNumberOfInputPorts())]
        with preserve_current_context():
            image = self.render(inputs)
        width, height = self._size
        rgba = np.ascontiguousarray(image[::-1]).reshape(-1, 4)  # VTK's rows start at the bottom
        scalars = _numpy_support.numpy_to_vtk(rgba, deep=1, array_type=_core.VTK_UNSIGNED_CHAR)
        scalars.SetName("RGBA")
        output = _model.vtkImageData.GetData(out_info, 0)
        output.SetExtent(0, width - 1, 0, height - 1, 0, 0)
        output.SetSpacing(1.0, 1.0, 1.0)
        output.SetOrigin(0.0, 0.0, 0.0)
        output.GetPointData().SetScalars(scalars)
        return 1

    def render(self, inputs: Sequence[Any]) -> np.ndarray:
        """Draw ``inputs`` (vtkPolyData, one per port) now; (H, W, 4) uint8, top row first."""
        from .render.camera import Camera
        from .render.renderer import Renderer
        from .render.gl.window import OffscreenWindow

        width, height = self._size
        if self._renderer is None:
            self._renderer = Renderer()
        renderer = self._renderer
        renderer.background = self._background
        renderer.texture = self._texture
        if self._light is not None:
            renderer.light = self._light
        renderer.actors.clear()
        for port, data in enumerate(inputs):
            renderer.add_actor(self._actor(port, data))
        if self._camera is None:
            renderer.camera = Camera()
            renderer.reset_camera()
        elif isinstance(self._camera, Camera):
            renderer.camera = self._camera
        else:
            renderer.camera = camera_from_vtk(self._camera, width / height)
        if self._window is None or (self._window.width, self._window.height) != (width, height):
            self.ReleaseGraphicsResources()
            self._window = OffscreenWindow(width, height)
        return self._window.render(renderer)

    def _actor(self, port: int, data: Any) -> Actor:
        from .geometry.vtk_mesh import from_vtk
        from .scene.options import OptionGroups, OutputOptions
        from .scene.pipeline import build, mesh_scene, to_renderer

        if data is None:
            raise InputError("no input is connected", "StippleImageFilter", f"input port {port}")
        made_from = (data.GetAddressAsString("vtkPolyData"), data.GetMTime())
        cached = self._actors.get(port)
        if cached is None or cached[0] != made_from:
            # the pipeline's road from in-memory data: a one-structure scene, the port's
            # Property as its look, its actor (kept while the data stay, for the cube levels)
            mesh = from_vtk(data, name=f"input {port}", source=f"StippleImageFilter input {port}")
            prop = self.GetProperty(port)
            groups = OptionGroups(output=OutputOptions(progress=False))
            scene = mesh_scene(mesh, groups.style).with_properties(lambda _: prop)
            made, _ = to_renderer(build(scene, groups), groups)
            cached = (made_from, made.actors[0])
            self._actors[port] = cached
        actor = cached[1]
        actor.property = self.GetProperty(port)
        return actor


def _checked_size(width: int, height: int) -> tuple[int, int]:
    from .render.gl.window import MAX_SIZE

    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not (isinstance(value, (int, np.integer))
                                           and 1 <= value <= MAX_SIZE):
            raise InputError(f"must be an integer in [1, {MAX_SIZE}], got {value!r}",
                             "StippleImageFilter", name)
    return int(width), int(height)
