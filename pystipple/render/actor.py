"""Actor: a mapper (the prepared mesh) with a Property and its own cube levels across frames.

An actor holds data: what is drawn and how.  It reads no file (the input
step does, once) and runs no service: which level of detail it draws in a
frame is the renderer's ``LevelService`` (``render.level_service``).
"""

from __future__ import annotations

import builtins
import os
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry.mesh_files import mesh_from_data
from . import level_service
from .cube_size import CubeLevels
from .mapper import StippleMapper
from .property import Property

if TYPE_CHECKING:
    from ..surfaces.levels import LevelChain
    from .camera import Camera
    from .cube_size import CubeState

# the automatic level of detail's thresholds, where they are used (kept here for old imports)
AUTO_LOD = level_service.AUTO_LOD
AUTO_FACES_PER_PIXEL = level_service.AUTO_FACES_PER_PIXEL
AUTO_MIN_FACES = level_service.AUTO_MIN_FACES

_SHIM_SERVICE: level_service.LevelService | None = None


def _deprecated(old: str, new: str) -> level_service.LevelService:
    """Warn that ``old`` goes in the next release (use ``new``); the service the old
    Actor methods still reach meanwhile."""
    global _SHIM_SERVICE
    warnings.warn(f"Actor.{old} is deprecated and will be removed: use {new}",
                  DeprecationWarning, stacklevel=3)
    if _SHIM_SERVICE is None:
        _SHIM_SERVICE = level_service.LevelService()
    return _SHIM_SERVICE


class Actor:
    """One drawn object: a mesh, how it looks (its ``Property``) and its cube levels.

    An actor holds data; files are read before (``pystipple.read_mesh``), and
    the level of detail it draws in a frame is picked by the renderer's
    ``LevelService`` (``render.level_service``), which records it in
    ``drawn_mapper`` and ``last_lod``.  Actors made from one ``StippleMapper``
    share its upload.  The cube levels follow the frames this actor is drawn
    in; they start afresh when a new property changes what they are made from.

    Parameters
    ----------
    mesh : Mesh, StippleMapper or mesh data
        The surface: a ``Mesh``, a ``StippleMapper`` to share, or mesh data in memory
        (``mesh_from_data``: a ``trimesh.Trimesh``, a ``(vertices, faces)`` pair of arrays
        of shapes (V, 3) float and (F, 3) int, in world units (mm for medical data), a VTK
        or pyvista data set).  A file path is a TypeError: read it with ``read_mesh``.
    property : Property, optional
        How it is drawn; default ``Property(**property_fields)``.
    name : str, optional
        Its name in reports and vector layers; default the mesh's.
    **property_fields
        ``Property`` fields (``style``, ``color``, ``opacity``, ...), instead of
        ``property``.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> ball = trimesh.creation.icosphere(subdivisions=2)
    >>> actor = ps.Actor(ball, style="shade", color=(0.8, 0.3, 0.3), name="ball")
    >>> actor.name, actor.property.style, actor.mapper.face_count
    ('ball', 'shade', 320)
    >>> actor.property = actor.property.replace(opacity=0.5)  # a new frozen Property
    """

    def __init__(self, mesh: Any, property: Property | None = None, name: str | None = None,
                 **property_fields: Any) -> None:
        if isinstance(mesh, StippleMapper):
            self.mapper = mesh
        elif isinstance(mesh, (str, os.PathLike)):  # the input step reads files, not actors
            raise TypeError(f"Actor takes a mesh, not a file ({os.fspath(mesh)!r}): read it "
                            "first, Actor(pystipple.read_mesh(path))")
        else:
            self.mapper = StippleMapper(mesh_from_data(mesh))
        self.mesh = self.mapper.mesh
        self.name = name or self.mesh.name
        self.caption: str | None = self.name  # its label's text (None: not labelled)
        self.role = "context"  # or "focus": a scene structure's role
        if property is not None and property_fields:
            raise TypeError("give either a Property or property fields, not both")
        self._levels: CubeLevels | None = None
        self._levels_made_from: tuple[Any, ...] | None = None
        self.property = property if property is not None else Property(**property_fields)
        self.visible = True
        # what the last frame drew (set by the renderer): cube state, level's mapper, level
        self.last_state: CubeState | None = None
        self.drawn_mapper = self.mapper
        self.last_lod: dict[str, Any] | None = None  # {"level", "faces", "error_px"}; None: off

    # -- one release of the old level-of-detail methods (now the LevelService's) ------
    def lod_epsilon(self, camera: Camera, width: int, height: int) -> float | None:
        return _deprecated("lod_epsilon", "renderer.levels.epsilon(actor, ...)").epsilon(
            self, camera, width, height)

    def level_chain(self) -> LevelChain:
        return _deprecated("level_chain()", "renderer.levels.chain(actor)").chain(self)

    def level_mapper(self, index: int) -> StippleMapper:
        return _deprecated("level_mapper()", "renderer.levels.mapper(actor, index)").mapper(
            self, index)

    def start_levels(self) -> None:
        _deprecated("start_levels()", "renderer.levels.start(actor)").start(self)

    @builtins.property
    def levels_pending(self) -> bool:
        return _deprecated("levels_pending", "renderer.levels.pending(actor)").pending(self)

    @builtins.property
    def progress(self) -> bool | None:
        return _deprecated("progress", "Renderer(levels=LevelService(progress=...))").progress

    @progress.setter
    def progress(self, value: bool | None) -> None:
        _deprecated("progress", "Renderer(levels=LevelService(progress=...))").progress = value

    @builtins.property
    def levels_in_background(self) -> bool:
        return _deprecated("levels_in_background",
                           "Renderer(levels=LevelService(background=True))").background

    @levels_in_background.setter
    def levels_in_background(self, value: bool) -> None:
        _deprecated("levels_in_background",
                    "Renderer(levels=LevelService(background=True))").background = bool(value)

    def choose_detail(self, camera: Camera, width: int, height: int) -> StippleMapper:
        service = _deprecated("choose_detail()", "renderer.levels.choose(actor, ...)")
        self.drawn_mapper, self.last_lod = service.choose(self, camera, width, height)
        return self.drawn_mapper

    @property
    def bounds(self) -> np.ndarray:
        return self.mapper.bounds

    @property
    def center(self) -> np.ndarray:
        return self.mapper.anchor

    def levels(self, texture_size: int) -> CubeLevels:
        """The per-actor cube-level state, made anew when its settings change."""
        made_from = self._property.level_settings(texture_size)
        if self._levels is None or made_from != self._levels_made_from:
            screen_size, cube_size, blend, start = made_from
            self._levels = CubeLevels(texture_screen_size=screen_size, fixed_cube_size=cube_size,
                                      blend=blend, start_cube_size=start)
            self._levels_made_from = made_from
        return self._levels

    def reset_levels(self) -> None:
        """Forget the cube size, so the next frame sizes cubes afresh (inverse mapping)."""
        if self._levels is not None:
            self._levels.reset()

    @property
    def grid_shift(self) -> np.ndarray:
        """Anchor minus grid origin: what the shader's cube offset is taken of."""
        origin = self._property.grid_origin
        return np.zeros(3) if origin is None else self.mapper.anchor - np.asarray(origin, float)

    def model_matrix(self) -> np.ndarray:
        m = np.eye(4)
        m[:3, 3] = self.mapper.anchor
        return m

    # Defined last: inside the class body the name hides the builtin.
    @builtins.property
    def property(self) -> Property:
        """The actor's Property (frozen)."""
        return self._property

    @property.setter
    def property(self, value: Property) -> None:
        if not isinstance(value, Property):
            raise TypeError(f"an actor's property must be a Property, got {type(value).__name__}")
        self._property = value
