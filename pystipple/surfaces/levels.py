"""Levels of detail of one mesh: a chain of simplified copies, each with its measured error.

Level 0 is the mesh itself (error 0).  Level k has about ``ratio**k`` of its
faces, down to ``min_faces``.  The levels are prefixes of one sequence of
quadric edge collapses (fast-simplification, run once from the mesh to the
coarsest level, then replayed up to each level's face count), so every
level is simplified from the full mesh, as if on its own, at the cost of
one run.

Quadric collapse keeps the bulk of a surface close but leaves a few spots
far off (thin folds of the ears and nose), and one number per level has to
cover them.  So each level is also replayed without the collapses that
touch the full-mesh vertices around every spot farther than
``REPAIR_SPREAD`` times the level's 99th-percentile distance, and the
repaired level is kept where its vertices lie closer (on the head skin this
takes the quarter level from 0.24 to 0.14 mm).

A level's ``error`` is ``geometry.mesh_distance.fast_hausdorff`` against
level 0: the largest distance, either way, over samples of both surfaces as
dense as the full mesh's edges; the same number ``sampled_hausdorff``
measures, found with far fewer exact searches (the collapse map tells each
search where to start).  A level's errors are made not to decrease down the
chain.  The simplifier's own error estimate is not used (docs/lod.md).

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
from ..files.cache import ArrayStore, cache_key, default_cache_dir
from ..files.code_key import code_version
from ..geometry.mesh import Mesh
from ..geometry.mesh_distance import FastReference, fast_hausdorff, vertex_face, walk_starts
from ..geometry.nearest_triangle import NearestTriangles

DEFAULT_RATIO = 0.5  # faces of a level over the level before
DEFAULT_MIN_FACES = 2000  # no level below this (the cost of a frame is no longer faces)
MIN_LOD_FACES = 8000  # meshes with fewer faces get no levels (level 0 alone)
REPAIR_SPREAD = 3.0  # a spot is repaired when farther than this times the level's p99
REPAIR_RADIUS = 2.0  # vertices kept out of the collapses: within this many mean edges of a spot
REPAIR_MAX_KEPT = 0.02  # no repair when it would keep more than this share of the vertices
OFF_PLACEMENT = 4.0  # a level vertex farther than this many merged radii off their centroid
OFF_EXTENT = 0.05  # ... plus this share of the mesh's extent is moved (_placed_near_merged)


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


def _replay(fs, points, faces, collapses):
    """(vertices, faces, full vertex -> level vertex or -1) after ``collapses``.

    fast-simplification's own replay also merges vertices that lose all their faces
    into a neighbour, in Python, at 2-3 times the cost; here they are dropped (no face
    uses them) and map to -1.
    """
    core = getattr(fs, "_replay", None)
    if core is None or not all(hasattr(core, n) for n in ("load_int32", "replay", "return_points",
                                                          "compute_indice_mapping")):
        vertices, out, mapping = fs.replay_simplification(points, faces, collapses)
        return np.asarray(vertices, np.float64), np.asarray(out, np.int64), \
            np.asarray(mapping, np.int64)
    collapses = np.ascontiguousarray(collapses, dtype=np.int32)
    core.load_int32(len(points), len(faces), len(collapses), points, faces, collapses)
    core.replay()
    vertices = np.asarray(core.return_points(), dtype=np.float64)
    mapping = np.asarray(core.compute_indice_mapping(collapses, len(points)), dtype=np.int64)
    out = mapping[faces]
    keep = (out[:, 0] != out[:, 1]) & (out[:, 1] != out[:, 2]) & (out[:, 0] != out[:, 2])
    return vertices, out[keep], mapping


def _level(fs, mesh, points, faces, collapses, compact):
    """The level after ``collapses`` and its map full vertex -> level vertex (or -1);
    ``compact`` maps the full mesh's vertices to those of ``points`` (or -1)."""
    vertices, out, mapping = _replay(fs, points, faces, collapses)
    vertices = _placed_near_merged(vertices, points, mapping)
    mapping = np.where(compact >= 0, mapping[np.clip(compact, 0, None)], -1)
    out = _without_fins(out, len(vertices))
    used = np.unique(out)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    mapping = np.where(mapping >= 0, remap[np.clip(mapping, 0, None)], -1)
    return Mesh(vertices[used] + mesh.center, remap[out], name=mesh.name,
                source=mesh.source), mapping


def _placed_near_merged(vertices: np.ndarray, points: np.ndarray,
                        mapping: np.ndarray) -> np.ndarray:
    """``vertices`` with each one placed far off the full-mesh vertices merged into it
    (farther from their centroid than OFF_PLACEMENT times their radius plus OFF_EXTENT of
    the mesh's extent) moved to the merged vertex nearest that centroid.  A safety net:
    collapses that replay wrongly (fast-simplification 0.2.0's for float64 points, see
    ``_collapses``) put vessel vertices millions of units away, where a level is useless
    and its error samples do not fit in memory; sound collapses stay within a few edges."""
    ok = (mapping >= 0) & (mapping < len(vertices))
    target, src = mapping[ok], points[ok]
    count = np.bincount(target, minlength=len(vertices))
    merged = count > 0
    if not merged.any():
        return vertices
    centroid = np.zeros_like(vertices)
    for axis in range(3):
        centroid[:, axis] = np.bincount(target, weights=src[:, axis], minlength=len(vertices))
    centroid[merged] /= count[merged, None]
    radius = np.zeros(len(vertices))
    np.maximum.at(radius, target, np.linalg.norm(src - centroid[target], axis=1))
    span = float(np.ptp(points, axis=0).max()) if len(points) else 0.0
    off = merged & (np.linalg.norm(vertices - centroid, axis=1)
                    > OFF_PLACEMENT * radius + OFF_EXTENT * span)
    if not off.any():
        return vertices
    # The merged vertex nearest the centroid: on the surface (a tube's centroid is not).
    near = np.linalg.norm(src - centroid[target], axis=1)
    order = np.lexsort((near, target))
    first = order[np.concatenate([[True], target[order][1:] != target[order][:-1]])]
    vertices = vertices.copy()
    chosen = first[off[target[first]]]
    vertices[target[chosen]] = src[chosen]
    return vertices


def _vertex_distances(mesh: Mesh, level: Mesh, mapping: np.ndarray) -> np.ndarray:
    """Upper bounds of each full vertex's distance to the level (walks from the map; 0
    for a vertex no face uses)."""
    near = NearestTriangles(level, mesh.center)
    far = near.upper(mesh.vertices, walk_starts(near, mesh.vertices, mapping,
                                                vertex_face(level)))[0]
    far[mapping < 0] = 0.0
    return far


def _without_fins(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """``faces`` less those whose three corners another face has too, where that leaves
    every edge with two faces: a collapse can leave two coinciding faces back to back,
    whose edges four faces then share (the mesh is no longer closed, and culling turns
    off on the level)."""
    if not len(faces):
        return faces
    key = np.sort(faces, axis=1).astype(np.int64)
    n = np.int64(max(vertex_count, 1))
    if n ** 3 < np.iinfo(np.int64).max:
        flat = (key[:, 0] * n + key[:, 1]) * n + key[:, 2]
        _, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
    else:
        _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    single = counts[inverse.reshape(-1)] == 1
    if single.all():
        return faces
    kept = faces[single]
    # Only where that closes the mesh: a fin can also be a thin part folded flat, whose
    # removal would leave the full mesh's fold far from the level.
    edges = np.sort(kept[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2), axis=1).astype(np.int64)
    _, shared = np.unique(edges[:, 0] * n + edges[:, 1], return_counts=True)
    return kept if np.all(shared == 2) else faces


def _collapses(mesh: Mesh, counts: list[int], vertex_tree):  # tree: the used vertices
    """Each level of ``counts`` faces (decreasing) as a prefix of one collapse sequence,
    repaired where that is closer (module text): (level, full vertex -> level vertex or
    -1) per count, worked relative to the mesh's centre (the simplifier computes in
    float32)."""
    fs = require("fast_simplification", "levels of detail (simplification)")
    # Only the vertices a face uses go in (the replay's vertex map needs them dense).
    used = np.unique(mesh.faces)
    compact = np.full(len(mesh.vertices), -1, dtype=np.int64)
    compact[used] = np.arange(len(used))
    # float32, as the simplifier computes: the collapses fast-simplification 0.2.0 returns
    # for float64 points replay to vertices hundreds of thousands of units off (the Table 1
    # vessel, after ten collapses); for the same points in float32 they replay in place.
    points = np.ascontiguousarray(mesh.vertices[used] - mesh.center, dtype=np.float32)
    faces = np.ascontiguousarray(compact[mesh.faces], dtype=np.int32)
    _, _, collapses = fs.simplify(points, faces, target_count=int(counts[-1]),
                                  return_collapses=True)
    collapses = np.asarray(collapses, dtype=np.int64)
    repairing = True  # until a level has too many spots (coarser ones have more)
    for count in counts:
        # A collapse removes two faces (one on a border).
        n = min(len(collapses), max(0, (mesh.face_count - int(count)) // 2))
        level, mapping = _level(fs, mesh, points, faces, collapses[:n], compact)
        if not repairing:
            yield level, mapping
            continue
        # The repair: spots farther than REPAIR_SPREAD times the level's 99th percentile,
        # their neighbourhood kept out of the collapses.
        far = _vertex_distances(mesh, level, mapping)
        spots = mesh.vertices[far > REPAIR_SPREAD * float(np.percentile(far, 99))]
        keep = np.zeros(len(used), dtype=bool)  # in the collapses' numbering (the tree's)
        if len(spots):
            edge = float(np.sqrt(level.area() / max(level.face_count, 1)))
            for near in vertex_tree.query_ball_point(spots, REPAIR_RADIUS * edge):
                keep[near] = True
        repairing = keep.sum() <= REPAIR_MAX_KEPT * len(keep)
        if keep.any() and repairing:
            kept = collapses[~(keep[collapses[:, 0]] | keep[collapses[:, 1]])]
            repaired, repaired_mapping = _level(fs, mesh, points, faces, kept[:n], compact)
            if repaired.face_count <= 1.05 * level.face_count and \
                    _vertex_distances(mesh, repaired, repaired_mapping).max() < far.max():
                level, mapping = repaired, repaired_mapping
        yield level, mapping


def _hints(mapping: np.ndarray, level: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Walk starts from the collapse map: for each level vertex a full vertex merged into
    it, for each full vertex the level vertex it went to (-1: none, the tree's start)."""
    to_full = np.full(len(level.vertices), -1, dtype=np.int64)
    ok = mapping >= 0
    to_full[mapping[ok]] = np.flatnonzero(ok)
    return to_full, mapping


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
        from ..files.progress import progress_bar

        bar = progress_bar(total=len(counts), desc=f"levels of detail ({mesh.name})", unit="level")
    reference = FastReference(mesh)
    used = np.unique(mesh.faces)  # the vertices on the surface
    vertex_tree = require("scipy.spatial", "levels of detail").cKDTree(mesh.vertices[used])

    def measure(level, mapping):
        hints = _hints(mapping, level) if len(mapping) == len(mesh.vertices) else None
        return (fast_hausdorff(level, reference, hints=hints).distance,
                used[vertex_tree.query(level.vertices, workers=-1)[1]].astype(np.int64))

    # Levels are measured two at a time (the searches release the interpreter's lock)
    # while the next ones are replayed.
    from concurrent.futures import ThreadPoolExecutor

    made, previous = [], mesh.face_count
    try:
        with ThreadPoolExecutor(max_workers=2) as pool:
            for level, mapping in _collapses(mesh, counts, vertex_tree):
                if level.face_count >= 0.95 * previous:
                    break  # the simplifier stalls (thin parts, topology it must keep)
                made.append((level, pool.submit(measure, level, mapping)))
                previous = level.face_count
            error = 0.0
            for level, job in made:
                bound, source = job.result()
                error = max(error, bound)
                levels.append(Level(level, error, source))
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
        require("fast_simplification", "levels of detail (simplification)")
        # the code and the simplifier's version (it is imported here): code_key
        return cache_key({"mesh": _mesh_fingerprint(mesh), "ratio": ratio, "min_faces": min_faces,
                          "code": code_version(__name__)})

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
