"""What a scene holds: camera and light settings, structure specs, built structures.

World coordinates are the patient frame (see ``scenes/README.md``).
"""

from __future__ import annotations

import builtins
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..render.camera import DEFAULT_VIEW, VIEWS  # noqa: F401  (VIEWS: the scene's named views)
from ..render.property import Property
from ..render.styles import check_style

if TYPE_CHECKING:
    from ..geometry.draw_preparation import DrawPreparation
    from ..geometry.mesh import Mesh
    from ..geometry.surface_terms import SurfaceTerms
    from ..volumes.data_sets import VolumeSource

Vec3 = tuple[float, float, float]

ROLES = ("focus", "context")
DEFAULT_STYLE = {"focus": "shade", "context": "stipple"}
DEFAULT_COLOR = (0.8, 0.8, 0.8)
MESH_FRAMES = ("LPS", "RAS")  # what a mesh file's x, y, z mean (the file does not say)
DEFAULT_FILTERS: dict[str, Any] = {"step": 1, "smooth": "none", "smooth_iterations": 10,
                                   "taubin_lambda": 0.5, "taubin_mu": -0.53, "decimate": 0}


# -- what a scene holds ---------------------------------------------------------------
@dataclass
class CameraSettings:
    direction: Vec3 = VIEWS[DEFAULT_VIEW][0]   # direction of projection (world)
    view_up: Vec3 = VIEWS[DEFAULT_VIEW][1]
    azimuth: float = 0.0
    elevation: float = 0.0
    zoom: float = 1.0
    view_angle: float = 30.0
    orthographic: bool = False
    pan: tuple[float, float] = (0.0, 0.0)  # shift along the image's right and up (world units)
    # box fitted in view ((low), (high)); None: the visible structures
    fit: tuple[Vec3, Vec3] | None = None


@dataclass
class LightSettings:
    direction: Vec3 = (-0.3, 0.4, 1.0)  # eye space, from the surface towards the light


@dataclass
class StructureSpec:
    """One structure of a scene: where its surface comes from and how it looks
    (``pystipple.Structure``).

    Parameters
    ----------
    name : str
        Unique in its scene.
    role : str, optional
        ``"focus"`` or ``"context"``.
    property : Property, optional
        How it is drawn.
    visible : bool, optional
        Drawn, or only listed (the viewer can show it).
    volume : str, optional
        The scene volume its surface is extracted from.
    mesh : pathlib.Path, optional
        A mesh file instead of a volume.
    frame : str, optional
        What the mesh file's x, y, z mean: ``"LPS"`` or ``"RAS"``.
    label : list of int or str, optional
        The label ids to extract (``"<rest>"`` until the loader resolves it).
    label_partial : bool, optional
        The ids came from a range, pattern or ``"<rest>"``: absent ones are dropped.
    threshold : float, optional
        An iso-value on an intensity volume, in its units (HU for CT), instead of labels.
    largest_component : bool, optional
        Keep only the largest connected piece.
    filters : dict, optional
        Sampling step, smoothing and decimation settings.
    caption : str, optional
        Its label's text; ``""``: its name; None: not labelled.

    Examples
    --------
    >>> import pystipple as ps
    >>> liver = ps.Structure("liver", role="focus", volume="ct", label=[1])
    >>> liver.name, liver.role, liver.visible
    ('liver', 'focus', True)
    """

    name: str
    role: str = "context"
    property: Property = field(default_factory=lambda: Property(color=DEFAULT_COLOR))
    visible: bool = True
    volume: str | None = None
    mesh: Path | None = None
    frame: str = "LPS"            # of the mesh file's coordinates
    label: list[int] | str | None = None  # label ids ("<rest>" until the loader resolves it)
    label_partial: bool = False   # ids from a range, pattern or "<rest>": absent ones dropped
    threshold: float | None = None
    largest_component: bool = False
    filters: dict[str, Any] = field(default_factory=lambda: dict(DEFAULT_FILTERS))
    caption: str | None = ""      # its label's text ("": the name; None: not labelled)

    @builtins.property  # the field "property" above hides the name
    def label_text(self) -> str | None:
        """What its label says: the caption, else its name; None when it has no label."""
        return self.name if self.caption == "" else self.caption


Structure = StructureSpec  # the public name (pystipple.Structure)


@dataclass
class BuiltStructure:
    """A structure's surface (None when it is hidden and was not built), the mapper's
    preparation of it and its lines' and tone's terms (None: made when it is drawn)."""

    spec: StructureSpec
    mesh: Mesh | None
    build_seconds: float = 0.0
    from_cache: bool = False
    prepared: DrawPreparation | None = None
    terms: SurfaceTerms | None = None

    def __getattr__(self, name: str) -> Any:  # name, role, property, ... read through to the spec
        if name == "spec":
            raise AttributeError(name)
        return getattr(self.spec, name)


BUILD_STAGES = ("read", "extract", "smooth", "decimate", "prepare", "terms", "cache")


@dataclass(frozen=True)
class BuildStages:
    """Seconds a scene's build spent per stage, and how it ran.

    ``read``: volumes and mesh files; ``extract``: label boxes, regions,
    marching cubes, the largest component; ``smooth``; ``decimate``;
    ``prepare``: the mapper's preparation (closedness, draw order, clusters);
    ``terms``: what the lines and tone precompute (edges, smoothed normals,
    contour culling, occlusion, curvature); ``cache``: keys, and reading and
    writing entries.  Stages on worker
    processes are summed over the workers, so with ``workers`` > 1 they can
    add up to more than ``wall``, the build's own time.
    """

    read: float = 0.0
    extract: float = 0.0
    smooth: float = 0.0
    decimate: float = 0.0
    prepare: float = 0.0
    terms: float = 0.0
    cache: float = 0.0
    wall: float = 0.0
    workers: int = 1
    built: int = 0
    from_cache: int = 0
    lines_and_tone: float = 0.0  # tone per vertex, made when the renderer is (scene.pipeline)

    def __post_init__(self) -> None:
        for name in BUILD_STAGES + ("wall", "lines_and_tone"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and np.isfinite(value) and value >= 0.0):
                raise InputError(f"must be a finite number of seconds >= 0, got {value!r}",
                                 "build stages", name)
        for name in ("workers", "built", "from_cache"):
            value = getattr(self, name)
            if not isinstance(value, int) or value < (1 if name == "workers" else 0):
                raise InputError(f"must be a whole number, got {value!r}", "build stages", name)

    def as_dict(self) -> dict[str, float | int]:
        """The stages as ``--json`` reports them: seconds to the millisecond."""
        out: dict[str, float | int] = {name: round(getattr(self, name), 3)
                                       for name in BUILD_STAGES + ("wall",)}
        out.update(workers=self.workers, built=self.built, from_cache=self.from_cache,
                   lines_and_tone=round(self.lines_and_tone, 3))
        return out


@dataclass
class Scene:
    """A scene: its structures (where each surface comes from and how it looks), camera,
    light and background, as a scene file (``.toml``) holds them; ``scene.build`` adds the
    built surfaces.

    Parameters
    ----------
    path : pathlib.Path
        The scene file (relative paths in it are read from its folder).
    title : str, optional
        What the picture shows (its metadata).
    background : tuple of 3 float, optional
        RGB in [0, 1].
    camera : CameraSettings, optional
        The named view or direction, turns, zoom, pan and fitted box.
    light : LightSettings, optional
        The light's direction in eye space.
    volumes : dict of str to VolumeSource, optional
        The volumes the structures are extracted from, by name.
    structures : list of Structure, optional
        In drawing order.
    built : list of BuiltStructure, optional
        The surfaces, after ``build_scene``.
    stages : BuildStages, optional
        Seconds the build spent per stage, after ``build_scene``.
    labels : bool, optional
        Its pictures name their structures.

    Examples
    --------
    >>> from pathlib import Path
    >>> import pystipple as ps
    >>> scene = ps.Scene(path=Path("organs.toml"), title="organs")
    >>> scene.structures.append(ps.Structure("ball", mesh=Path("ball.stl")))
    >>> [s.property.style for s in scene.with_style("shade").structures]
    ['shade']
    """

    path: Path
    title: str = ""
    background: Vec3 = (1.0, 1.0, 1.0)
    labels: bool = False  # its pictures name their structures (labels = true)
    camera: CameraSettings = field(default_factory=CameraSettings)
    light: LightSettings = field(default_factory=LightSettings)
    volumes: dict[str, VolumeSource] = field(default_factory=dict)  # by name
    structures: list[StructureSpec] = field(default_factory=list)
    built: list[BuiltStructure] = field(default_factory=list)  # after build_scene
    stages: BuildStages | None = None                          # after build_scene

    def with_style(self, style: str) -> Scene:
        """A copy where every structure is drawn in ``style`` (e.g. all dots: Figure 5a/b)."""
        check_style(style, "--style", None)
        return self.with_properties(lambda prop: prop.replace(style=style))

    def with_properties(self, change: Callable[[Property], Property]) -> Scene:
        """A copy where each structure's Property is ``change(property)`` (built ones too)."""
        def changed(spec: StructureSpec) -> StructureSpec:
            return replace(spec, property=change(spec.property))

        specs = {id(s): changed(s) for s in self.structures}
        built = [replace(b, spec=specs.get(id(b.spec)) or changed(b.spec)) for b in self.built]
        return replace(self, structures=list(specs.values()), built=built)

    def bounds(self) -> np.ndarray:
        boxes = [b.mesh.bounds for b in self.built if b.visible and b.mesh is not None]
        if not boxes:
            raise InputError("the scene has no visible structures", self.path, "structure")
        return np.array([np.min([b[0] for b in boxes], axis=0),
                         np.max([b[1] for b in boxes], axis=0)])

    def face_count(self) -> int:
        return sum(b.mesh.face_count for b in self.built if b.visible and b.mesh is not None)
