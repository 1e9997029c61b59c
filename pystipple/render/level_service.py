"""Levels of detail, as a service: the chains, their disk cache, the thread that builds them
in the background, and each actor's choice of level across frames.

An ``Actor`` holds data (a mapper, a Property); which level it draws in a
frame is worked out here.  A ``Renderer`` holds one ``LevelService``
(``Renderer.levels``); whoever runs the renderer sets how the service
behaves: the command line shows a bar on a terminal, the viewer builds the
levels on a thread of its own so that no frame waits (the full mesh is
drawn meanwhile).  Chains are built once per mapper, on first use, and kept
on disk (``surfaces.levels``); the choice per frame is ``render.lod``'s.
"""

from __future__ import annotations

import builtins
import importlib.util
import sys
import weakref
from concurrent.futures import Future, ThreadPoolExecutor
from typing import TYPE_CHECKING, Any, Protocol

from .lod import LevelChoice, covered_pixels
from .mapper import StippleMapper

if TYPE_CHECKING:
    import numpy as np

    from ..surfaces.levels import LevelCache, LevelChain
    from .camera import Camera
    from .property import Property


class Actor(Protocol):
    """What the service reads of an actor (``render.actor.Actor``, which imports this
    module: a Protocol, not an import, keeps the two out of a circle)."""

    mapper: StippleMapper
    property: Property

    @builtins.property
    def bounds(self) -> np.ndarray: ...

# lod="auto": AUTO_LOD pixels for meshes of AUTO_MIN_FACES faces or more with
# AUTO_FACES_PER_PIXEL or more faces per covered pixel, when the levels' packages
# (fast-simplification and scipy, the volumes extra) are installed.
AUTO_LOD = 0.5
AUTO_FACES_PER_PIXEL = 2.0
AUTO_MIN_FACES = 100_000
_PACKAGES = ("fast_simplification", "scipy")


def _levels_installed() -> bool:
    return all(importlib.util.find_spec(m) is not None for m in _PACKAGES)


class LevelService:
    """Levels of detail of the actors one renderer draws.

    ``background``: the first use of an actor's levels starts their build on
    the service's thread and frames draw the full mesh until it is done (the
    viewer's); otherwise the first frame that needs them builds them.
    ``progress``: the build's bar, None on a terminal only, False never.
    ``cache``: the levels' disk cache (None: the default folder's).

    Examples
    --------
    >>> from pystipple.render.level_service import LevelService
    >>> service = LevelService(progress=False)
    >>> service.background, service.pending_count
    (False, 0)
    >>> service.close()
    """

    def __init__(self, background: bool = False, progress: bool | None = None,
                 cache: LevelCache | None = None) -> None:
        self.background = bool(background)
        self.progress = progress
        self._cache = cache
        self._pool: ThreadPoolExecutor | None = None
        # per mapper: its chain, the build under way, its levels' mappers
        self._chains: weakref.WeakKeyDictionary[StippleMapper, LevelChain] = \
            weakref.WeakKeyDictionary()
        self._building: weakref.WeakKeyDictionary[
            StippleMapper, Future[tuple[LevelChain, bool]]] = weakref.WeakKeyDictionary()
        self._mappers: weakref.WeakKeyDictionary[StippleMapper, dict[int, StippleMapper]] = \
            weakref.WeakKeyDictionary()
        # per actor: its choice of level across frames
        self._choices: weakref.WeakKeyDictionary[Actor, LevelChoice] = \
            weakref.WeakKeyDictionary()

    @property
    def cache(self) -> LevelCache:
        if self._cache is None:
            from ..surfaces.levels import LevelCache  # start-up: on the path of every command

            self._cache = LevelCache()
        return self._cache

    @property
    def pending_count(self) -> int:
        """Builds still running in the background."""
        return sum(1 for f in list(self._building.values()) if not f.done())

    # -- what a frame allows -----------------------------------------------
    def epsilon(self, actor: Actor, camera: Camera, width: int, height: int) -> float | None:
        """The pixel error ``actor`` may draw with this frame, or None (LOD off)."""
        lod = actor.property.lod
        if lod is None or lod == "off":
            return None
        if lod != "auto":
            return lod
        if actor.mapper.face_count < AUTO_MIN_FACES or not _levels_installed():
            return None
        covered = covered_pixels(camera, actor.bounds, width, height)
        return AUTO_LOD if actor.mapper.face_count >= AUTO_FACES_PER_PIXEL * covered else None

    # -- the chains ----------------------------------------------------------
    def chain(self, actor: Actor) -> LevelChain:
        """The LevelChain of ``actor``'s mesh: built, or read from disk, now if need be."""
        mapper = actor.mapper
        if mapper not in self._chains:
            building = self._building.pop(mapper, None)
            if building is not None:
                self._chains[mapper] = building.result()[0]
            else:
                bar = sys.stderr.isatty() if self.progress is None else bool(self.progress)
                self._chains[mapper] = self.cache.get_or_build(mapper.mesh, progress=bar)[0]
        return self._chains[mapper]

    def start(self, actor: Actor) -> None:
        """In the background, start building ``actor``'s levels now where a frame may use
        them (a pixel count, or ``auto`` on a mesh of ``AUTO_MIN_FACES`` faces or more with
        the packages installed)."""
        lod = actor.property.lod
        if not self.background or lod is None or lod == "off":
            return
        if lod == "auto" and (actor.mapper.face_count < AUTO_MIN_FACES or
                              not _levels_installed()):
            return
        self._chain_or_none(actor)

    def pending(self, actor: Actor) -> bool:
        """True while a background build of ``actor``'s levels runs."""
        building = self._building.get(actor.mapper)
        return building is not None and not building.done()

    def _chain_or_none(self, actor: Actor) -> LevelChain | None:
        """The chain if it is at hand; in the background None while it is being built
        (the build started on first call)."""
        mapper = actor.mapper
        if mapper in self._chains or not self.background:
            return self.chain(actor)
        building = self._building.get(mapper)
        if building is None:
            if self._pool is None:
                self._pool = ThreadPoolExecutor(max_workers=1,
                                                thread_name_prefix="pystipple-levels")
            building = self._pool.submit(self.cache.get_or_build, mapper.mesh, progress=False)
            self._building[mapper] = building
        if not building.done():
            return None
        return self.chain(actor)  # a failed build raises here, once done

    def mapper(self, actor: Actor, index: int) -> StippleMapper:
        """The mapper of ``actor``'s level ``index`` (0: the actor's own): the full mesh's
        anchor (its cube grid) and tone terms carried to the level's vertices."""
        if index == 0:
            return actor.mapper
        full = actor.mapper
        made = self._mappers.setdefault(full, {})
        if index not in made:
            level = self.chain(actor)[index]
            made[index] = StippleMapper(level.mesh, cache_features=full.cache_features,
                                        anchor=full.anchor,
                                        carried_from=(full, level.source_vertex))
        return made[index]

    # -- each frame ------------------------------------------------------------
    def choose(self, actor: Actor, camera: Camera, width: int,
               height: int) -> tuple[StippleMapper, dict[str, Any] | None]:
        """``(mapper, lod)``: the level ``actor`` draws this frame and its record
        (``{"level", "faces", "error_px", "epsilon_px"}``; None: LOD off or the levels
        still being built)."""
        epsilon = self.epsilon(actor, camera, width, height)
        if epsilon is None:
            return actor.mapper, None
        chain = self._chain_or_none(actor)
        if chain is None:  # being built in the background: the full mesh meanwhile
            return actor.mapper, None
        choice = self._choices.get(actor)
        if choice is None or choice.epsilon != epsilon:
            choice = self._choices[actor] = LevelChoice(chain.errors, epsilon)
        pick = choice.update(camera, actor.bounds, width, height)
        return self.mapper(actor, pick.index), {
            "level": pick.index, "faces": chain[pick.index].faces,
            "error_px": pick.error_px, "epsilon_px": epsilon}

    def close(self) -> None:
        """Stop the background thread once its builds are done (idempotent)."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
