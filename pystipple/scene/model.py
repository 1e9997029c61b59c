"""What a scene holds: camera and light settings, structure specs, built structures.

World coordinates are the patient frame (see ``scenes/README.md``).
"""

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..render.camera import DEFAULT_VIEW, VIEWS  # noqa: F401  (VIEWS: the scene's named views)
from ..render.property import Property
from ..render.styles import check_style

ROLES = ("focus", "context")
DEFAULT_STYLE = {"focus": "shade", "context": "stipple"}
DEFAULT_COLOR = (0.8, 0.8, 0.8)
MESH_FRAMES = ("LPS", "RAS")  # what a mesh file's x, y, z mean (the file does not say)
DEFAULT_FILTERS = {"step": 1, "smooth": "none", "smooth_iterations": 10, "taubin_lambda": 0.5,
                   "taubin_mu": -0.53, "decimate": 0}


# -- what a scene holds ---------------------------------------------------------------
@dataclass
class CameraSettings:
    direction: tuple = VIEWS[DEFAULT_VIEW][0]   # direction of projection (world)
    view_up: tuple = VIEWS[DEFAULT_VIEW][1]
    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    view_angle: float = 30.0
    orthographic: bool = False
    pan: tuple = (0.0, 0.0)       # shift along the image's right and up (world units)
    fit: tuple = None             # box fitted in view ((low), (high)); None: the visible structures


@dataclass
class LightSettings:
    direction: tuple = (-0.3, 0.4, 1.0)  # eye space, from the surface towards the light


@dataclass
class StructureSpec:
    """One structure of a scene file: where its surface comes from and how it looks."""

    name: str
    role: str = "context"
    property: Property = field(default_factory=lambda: Property(color=DEFAULT_COLOR))
    visible: bool = True
    volume: str = None
    mesh: Path = None
    frame: str = "LPS"            # of the mesh file's coordinates
    label: object = None          # list of label ids
    label_partial: bool = False   # ids from a range, pattern or "<rest>": absent ones dropped
    threshold: float = None
    largest_component: bool = False
    filters: dict = field(default_factory=lambda: dict(DEFAULT_FILTERS))


@dataclass
class BuiltStructure:
    spec: StructureSpec
    mesh: object
    build_seconds: float = 0.0
    from_cache: bool = False

    def __getattr__(self, name):  # name, role, property, ... read through to the spec
        if name == "spec":
            raise AttributeError(name)
        return getattr(self.spec, name)


@dataclass
class Scene:
    path: Path
    title: str = ""
    background: tuple = (1.0, 1.0, 1.0)
    camera: CameraSettings = field(default_factory=CameraSettings)
    light: LightSettings = field(default_factory=LightSettings)
    volumes: dict = field(default_factory=dict)     # name -> VolumeSource
    structures: list = field(default_factory=list)  # StructureSpec
    built: list = field(default_factory=list)       # BuiltStructure, after build_scene

    def with_style(self, style):
        """A copy where every structure is drawn in ``style`` (e.g. all dots: Figure 5a/b)."""
        check_style(style, "--style", None)

        def restyled(spec):
            return replace(spec, property=spec.property.replace(style=style))

        copy = replace(self, structures=[restyled(s) for s in self.structures])
        copy.built = [replace(b, spec=restyled(b.spec)) for b in self.built]
        return copy

    def bounds(self):
        boxes = [b.mesh.bounds for b in self.built if b.visible]
        if not boxes:
            raise InputError("the scene has no visible structures", self.path, "structure")
        return np.array([np.min([b[0] for b in boxes], axis=0),
                         np.max([b[1] for b in boxes], axis=0)])

    def face_count(self):
        return sum(b.mesh.face_count for b in self.built if b.visible)
