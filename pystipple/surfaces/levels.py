"""Levels of detail of one mesh: a chain of simplified copies, each with its measured error.

Level 0 is the mesh itself (error 0).  Level k has about ``ratio**k`` of its
faces, made from level k - 1 by pymeshlab's quadric edge collapse with the
settings of ``decimation.decimate`` (topology and normals kept, optimal
placement), down to ``min_faces``.

Quadric collapse keeps the bulk of a surface close (on the head CT's skin,
99 % of the vertices of the quarter level lie within 0.05 mm) but leaves a
few spots far off (thin folds of the ears and nose: 0.9 mm there), and one
number per level has to cover those.  So each level is repaired once: where
it lies farther than ``REPAIR_SPREAD`` times its 99th-percentile distance
from the mesh, in either direction, the faces around are kept out of the
collapse and the level is made again.

A level's ``error`` is ``geometry.mesh_distance.sampled_hausdorff`` against
level 0: the largest distance, either way, over samples of both surfaces as
dense as the full mesh's edges, with exact point-to-surface distances (a
level's errors are made not to decrease down the chain).  The simplifier's
own error estimate is not used: meshoptimizer's reported 60 times less than
the distance measured on the head skin (docs/lod.md).

``source_vertex`` maps each level vertex to the nearest full-mesh vertex, so
per-vertex values of the full mesh (tone terms, normals) can be carried to
a level.  Chains are kept on disk (``LevelCache``), keyed by the mesh's
arrays, the parameters, the code and the simplifier's version.
"""

from __future__ import annotations

import hashlib
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..extras import require
from ..files.cache import ArrayStore, cache_key, default_cache_dir, file_fingerprint
from ..geometry.mesh import Mesh
from ..geometry.mesh_distance import distance_target, sampled_hausdorff

DEFAULT_RATIO = 0.5  # faces of a level over the level before
DEFAULT_MIN_FACES = 2000  # no level below this (the cost of a frame is no longer faces)
MIN_LOD_FACES = 8000  # meshes with fewer faces get no levels (level 0 alone)
REPAIR_SPREAD = 3.0  # a spot is repaired when farther than this times the level's p99
REPAIR_RADIUS = 2.0  # faces kept out of the collapse: within this many mean edges of a spot


@dataclass(frozen=True)
class Level:
    """One level: its mesh, its error bound (object units) and its vertices' sources."""

    mesh: Mesh
    error: float
    source_vertex: np.ndarray  # (n,) nearest full-mesh vertex of each vertex

    @property
    def faces(self) -> int:
        return self.mesh.face_count


@dataclass(frozen=True)
class LevelChain:
    """Level 0 (the full mesh) and its simplified levels, errors not decreasing."""

    levels: tuple

    def __post_init__(self):
        if not self.levels:
            raise InputError("a level chain needs at least the full mesh", "levels", "levels")
        errors = [lv.error for lv in self.levels]
        if errors[0] != 0.0 or any(b < a for a, b in zip(errors, errors[1:])):
            raise InputError(f"level errors must start at 0 and not decrease, got {errors}",
                             "levels", "error")

    @property
    def full(self) -> Mesh:
        return self.levels[0].mesh

    @property
    def errors(self) -> np.ndarray:
        return np.array([lv.error for lv in self.levels])

    @property
    def face_counts(self) -> list[int]:
        return [lv.faces for lv in self.levels]

    def __len__(self) -> int:
        return len(self.levels)

    def __getitem__(self, index: int) -> Level:
        return self.levels[index]


def _simplify(mesh: Mesh, target_faces: int, origin: np.ndarray,
              keep: np.ndarray | None = None) -> Mesh:
    """Quadric edge collapse of ``mesh`` to about ``target_faces``, faces in ``keep`` untouched
    (worked relative to ``origin``, so a mesh far from 0 simplifies as one at 0)."""
    pymeshlab = require("pymeshlab", "levels of detail (simplification)")
    ms = pymeshlab.MeshSet()
    faces = mesh.faces.astype(np.int32)
    local = mesh.vertices - origin
    if keep is None:
        ms.add_mesh(pymeshlab.Mesh(local, faces))
    else:
        ms.add_mesh(pymeshlab.Mesh(local, faces,
                                   f_scalar_array=(~keep).astype(np.float64)))
        ms.compute_selection_by_condition_per_face(condselect="fq > 0.5")
    # The settings of decimation.decimate: topology and normals kept, optimal placement.
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(target_faces),
                                                preservenormal=True, preservetopology=True,
                                                optimalplacement=True, planarquadric=True,
                                                qualitythr=0.3, autoclean=True,
                                                selected=keep is not None)
    m = ms.current_mesh()
    vertices = np.asarray(m.vertex_matrix(), dtype=np.float64) + origin
    out = np.asarray(m.face_matrix(), dtype=np.int64)
    used = np.unique(out)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(vertices[used], remap[out], name=mesh.name, source=mesh.source)


def _probes(mesh: Mesh) -> np.ndarray:
    """Vertices, centroids and edge midpoints: where a level bulges off shows there."""
    v, f = mesh.vertices, mesh.faces
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return np.concatenate([v, (a + b + c) / 3.0, 0.5 * (a + b), 0.5 * (b + c), 0.5 * (c + a)])


def _repaired(source: Mesh, target_faces: int, full: Mesh, full_target) -> Mesh:
    """A level made from ``source``, made again with its far spots kept out of the collapse."""
    cKDTree = require("scipy.spatial", "levels of detail").cKDTree
    origin = full_target.origin
    level = _simplify(source, target_faces, origin)
    to_full = distance_target(level, origin).distance(full.vertices)
    probes = _probes(level)
    from_level = full_target.distance(probes)
    limit = REPAIR_SPREAD * float(np.percentile(to_full, 99))
    spots = np.concatenate([full.vertices[to_full > limit], probes[from_level > limit]])
    if not len(spots):
        return level
    edge = float(np.sqrt(level.area() / level.face_count))
    centres = source.vertices[source.faces].mean(axis=1)
    keep = np.zeros(source.face_count, dtype=bool)
    for near in cKDTree(centres).query_ball_point(spots, REPAIR_RADIUS * edge):
        keep[near] = True
    # The kept faces are not collapsed: ask the rest for the same share.
    return _simplify(source, target_faces + int(keep.sum() * target_faces / source.face_count),
                     origin, keep)


def _nearest_vertex(points: np.ndarray, mesh: Mesh) -> np.ndarray:
    cKDTree = require("scipy.spatial", "levels of detail").cKDTree
    return cKDTree(mesh.vertices).query(points)[1].astype(np.int64)


def build_levels(mesh: Mesh, ratio: float = DEFAULT_RATIO, min_faces: int = DEFAULT_MIN_FACES,
                 progress: bool = False) -> LevelChain:
    """The level chain of ``mesh`` (see the module text); no cache."""
    where = mesh.source or mesh.name
    if not (isinstance(ratio, float) and 0.05 <= ratio <= 0.9):
        raise InputError(f"must be a number in [0.05, 0.9], got {ratio!r}", where, "lod.ratio")
    if isinstance(min_faces, bool) or not isinstance(min_faces, (int, np.integer)) \
            or min_faces < 8:
        raise InputError(f"must be an integer >= 8, got {min_faces!r}", where, "lod.min_faces")
    levels = [Level(mesh, 0.0, np.arange(len(mesh.vertices)))]
    if mesh.face_count < max(MIN_LOD_FACES, 2 * min_faces):
        return LevelChain(tuple(levels))
    counts = []
    n = mesh.face_count * ratio
    while n >= min_faces:
        counts.append(int(n))
        n *= ratio
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(counts), desc=f"levels of detail ({mesh.name})", unit="level",
                   leave=False)
    full_target = distance_target(mesh)
    source = mesh
    error = 0.0
    try:
        for count in counts:
            level = _repaired(source, count, mesh, full_target)
            if level.face_count >= 0.95 * source.face_count:
                break  # the simplifier stalls (thin parts, topology it must keep)
            bound = sampled_hausdorff(level, mesh, reference_target=full_target).distance
            error = max(error, bound)
            levels.append(Level(level, error, _nearest_vertex(level.vertices, mesh)))
            source = level
            if bar is not None:
                bar.update()
    finally:
        if bar is not None:
            bar.close()
    return LevelChain(tuple(levels))


# -- the cache -------------------------------------------------------------------
def _mesh_fingerprint(mesh: Mesh) -> str:
    digest = hashlib.sha256()
    for array in (mesh.vertices, mesh.faces):
        a = np.ascontiguousarray(array)
        digest.update(str((a.dtype.str, a.shape)).encode())
        digest.update(a.data)
    return digest.hexdigest()


def _code_fingerprint() -> list[str]:
    here = Path(__file__).resolve()
    geometry = here.parents[1] / "geometry"
    return [file_fingerprint(p) for p in (here, geometry / "mesh_distance.py",
                                          geometry / "surface_error.py")]


class LevelCache:
    """Level chains as ``KEY.arrays`` under ``folder`` (default: the cache folder's ``levels/``)."""

    def __init__(self, folder: str | os.PathLike | None = None) -> None:
        self.arrays = ArrayStore(folder if folder is not None else default_cache_dir() / "levels")
        self.folder = self.arrays.folder

    @property
    def hits(self) -> int:
        return self.arrays.hits

    @property
    def misses(self) -> int:
        return self.arrays.misses

    def key(self, mesh: Mesh, ratio: float, min_faces: int) -> str:
        pymeshlab = require("pymeshlab", "levels of detail (simplification)")
        return cache_key({"mesh": _mesh_fingerprint(mesh), "ratio": ratio, "min_faces": min_faces,
                          "code": _code_fingerprint(),
                          "simplifier": ["pymeshlab", getattr(pymeshlab, "__version__", "?")]})

    def get_or_build(self, mesh: Mesh, ratio: float = DEFAULT_RATIO,
                     min_faces: int = DEFAULT_MIN_FACES,
                     progress: bool = False) -> tuple[LevelChain, bool]:
        """``(chain, hit)``: the stored chain, else one built and stored under the key's lock.

        Level 0 is ``mesh`` itself (its own normals and name), never a copy.
        """
        if mesh.face_count < max(MIN_LOD_FACES, 2 * min_faces):
            return build_levels(mesh, ratio, min_faces), True
        key = self.key(mesh, ratio, min_faces)
        chain = self._read(key, mesh)
        if chain is not None:
            return chain, True
        with self.arrays.locked(key):
            chain = self._read(key, mesh)
            if chain is not None:
                return chain, True
            chain = build_levels(mesh, ratio, min_faces, progress)
            arrays = {"errors": chain.errors}
            for k, level in enumerate(chain.levels[1:], start=1):
                arrays[f"vertices{k}"] = level.mesh.vertices
                arrays[f"faces{k}"] = level.mesh.faces
                arrays[f"source{k}"] = level.source_vertex
            self.arrays.store(key, arrays)
            return chain, False

    def _read(self, key: str, mesh: Mesh) -> LevelChain | None:
        stored = self.arrays.load(key)
        if stored is None:
            return None
        try:
            errors = stored["errors"]
            levels = [Level(mesh, 0.0, np.arange(len(mesh.vertices)))]
            for k in range(1, len(errors)):
                lv = Mesh(stored[f"vertices{k}"], stored[f"faces{k}"], name=mesh.name,
                          source=mesh.source)
                source = stored[f"source{k}"].astype(np.int64)
                if source.shape != (len(lv.vertices),) or source.min() < 0 \
                        or source.max() >= len(mesh.vertices):
                    return None
                levels.append(Level(lv, float(errors[k]), source))
            return LevelChain(tuple(levels))
        except Exception:  # a damaged or foreign entry: rebuild it
            return None
