"""Actor: a mapper (the prepared mesh) with a Property and its own cube levels across frames,
and the level of detail it draws."""

from __future__ import annotations

import builtins
import importlib.util
from typing import TYPE_CHECKING, Any

import numpy as np

from ..geometry.mesh_files import as_mesh
from .cube_size import CubeLevels
from .mapper import StippleMapper
from .property import Property

if TYPE_CHECKING:
    from concurrent.futures import Future

    from ..surfaces.levels import LevelChain
    from .camera import Camera
    from .cube_size import CubeState
    from .lod import LevelChoice

# lod="auto": AUTO_LOD pixels for meshes of AUTO_MIN_FACES faces or more with
# AUTO_FACES_PER_PIXEL or more faces per covered pixel, when the levels' packages
# (fast-simplification and scipy, the volumes extra) are installed.
AUTO_LOD = 0.5
AUTO_FACES_PER_PIXEL = 2.0
AUTO_MIN_FACES = 100_000


class Actor:
    """One drawn object: a mesh, how it looks (its ``Property``) and its cube levels.

    Actors made from one ``StippleMapper`` share its upload.  The cube levels follow the
    frames this actor is drawn in; they start afresh when a new property changes what they
    are made from.  With a level of detail (``Property.lod``) each frame draws the coarsest
    simplified level whose error projects to at most that many pixels (``render.lod``),
    through its own mapper with this actor's anchor, cube levels and tone terms; levels are
    built once, on first use, and kept on disk (``surfaces.levels``).  With
    ``levels_in_background`` (the viewer's) the first use starts the build on a thread of
    its own and frames draw the full mesh until the levels are ready, so no frame waits.

    Parameters
    ----------
    mesh : Mesh, StippleMapper or mesh-like
        The surface: a ``Mesh``, a ``StippleMapper`` to share, or anything ``as_mesh``
        takes (a ``trimesh.Trimesh``, a ``(vertices, faces)`` pair of arrays of shapes
        (V, 3) float and (F, 3) int, in world units (mm for medical data), a VTK or pyvista
        data set, a mesh file path).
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
        else:
            self.mapper = StippleMapper(as_mesh(mesh))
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
        self.last_state: CubeState | None = None  # the CubeState of the last frame drawn
        self.drawn_mapper = self.mapper  # the mapper of the level the last frame drew
        # {"level", "faces", "error_px"} of that frame; None: LOD off
        self.last_lod: dict[str, Any] | None = None
        # the level build's bar: None on a terminal only, False never
        self.progress: bool | None = None
        # build levels on a thread, the full mesh meanwhile (the viewer's)
        self.levels_in_background = False
        self._chain: LevelChain | None = None
        self._building: Future[tuple[LevelChain, bool]] | None = None  # while it runs
        self._level_mappers: dict[int, StippleMapper] = {}
        self._choice: LevelChoice | None = None

    # -- levels of detail --------------------------------------------------
    def lod_epsilon(self, camera: Camera, width: int, height: int) -> float | None:
        """The pixel error allowed this frame, or None (LOD off)."""
        lod = self._property.lod
        if lod is None or lod == "off":
            return None
        if lod != "auto":
            return lod
        if self.mapper.face_count < AUTO_MIN_FACES or \
                any(importlib.util.find_spec(m) is None for m in ("fast_simplification", "scipy")):
            return None
        from .lod import covered_pixels

        covered = covered_pixels(camera, self.bounds, width, height)
        return AUTO_LOD if self.mapper.face_count >= AUTO_FACES_PER_PIXEL * covered else None

    def level_chain(self) -> LevelChain:
        """The LevelChain of this actor's mesh (built, or read from disk, on first use)."""
        if self._chain is None:
            from ..surfaces.levels import LevelCache

            import sys

            bar = sys.stderr.isatty() if self.progress is None else bool(self.progress)
            self._chain, _ = LevelCache().get_or_build(self.mesh, progress=bar)
        return self._chain

    def start_levels(self) -> None:
        """With ``levels_in_background``, start building the levels now where a frame may
        use them (a pixel count, or ``auto`` on a mesh of ``AUTO_MIN_FACES`` faces or
        more with the packages installed)."""
        lod = self._property.lod
        if not self.levels_in_background or lod is None or lod == "off" or \
                self._chain is not None or self._building is not None:
            return
        if lod == "auto" and (self.mapper.face_count < AUTO_MIN_FACES or any(
                importlib.util.find_spec(m) is None for m in ("fast_simplification", "scipy"))):
            return
        self._chain_or_none()

    @property
    def levels_pending(self) -> bool:
        """True while a background build of this actor's levels runs."""
        return self._building is not None and not self._building.done()

    def _chain_or_none(self) -> LevelChain | None:
        """The chain if it is at hand; with ``levels_in_background`` None while it is being
        built (the build started on first call)."""
        if self._chain is not None or not self.levels_in_background:
            return self.level_chain()
        if self._building is None:
            from concurrent.futures import ThreadPoolExecutor

            from ..surfaces.levels import LevelCache

            pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="pystipple-levels")
            self._building = pool.submit(LevelCache().get_or_build, self.mesh, progress=False)
            pool.shutdown(wait=False)
        if not self._building.done():
            return None
        self._chain, _ = self._building.result()  # a failed build raises here, once done
        return self._chain

    def level_mapper(self, index: int) -> StippleMapper:
        """The mapper of level ``index`` (0: the actor's own)."""
        if index == 0:
            return self.mapper
        if index not in self._level_mappers:
            level = self.level_chain()[index]
            self._level_mappers[index] = StippleMapper(
                level.mesh, cache_features=self.mapper.cache_features, anchor=self.mapper.anchor,
                carried_from=(self.mapper, level.source_vertex))
        return self._level_mappers[index]

    def choose_detail(self, camera: Camera, width: int, height: int) -> StippleMapper:
        """Pick this frame's level (``drawn_mapper``, ``last_lod``)."""
        epsilon = self.lod_epsilon(camera, width, height)
        if epsilon is None:
            self.drawn_mapper, self.last_lod = self.mapper, None
            return self.drawn_mapper
        from .lod import LevelChoice

        chain = self._chain_or_none()
        if chain is None:  # being built in the background: the full mesh meanwhile
            self.drawn_mapper, self.last_lod = self.mapper, None
            return self.drawn_mapper
        if self._choice is None or self._choice.epsilon != epsilon:
            self._choice = LevelChoice(chain.errors, epsilon)
        pick = self._choice.update(camera, self.bounds, width, height)
        self.drawn_mapper = self.level_mapper(pick.index)
        self.last_lod = {"level": pick.index, "faces": chain[pick.index].faces,
                         "error_px": pick.error_px, "epsilon_px": epsilon}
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
