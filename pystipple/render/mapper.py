"""StippleMapper: a mesh made ready to draw, GL-free (winding, vertex order, clusters).

VTK's split: this is the abstract mapper that any back end can draw; the
OpenGL one (``render.gl.mapper``) only uploads these arrays and draws them.
One mapper can serve many actors, so a mesh is prepared and uploaded once.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from ..errors import InputError
from ..geometry.draw_preparation import draw_positions, prepare_for_drawing
from ..geometry.mesh import Mesh

if TYPE_CHECKING:
    from ..geometry.draw_preparation import DrawPreparation
    from ..geometry.feature_lines import FeatureGeometry
    from ..geometry.shape_tone import ShapeTerms
    from ..geometry.surface_terms import SurfaceTerms
    from .tone import Tone

# (first, count) triangle runs: what draw_ranges gives and MeshBuffers.draw takes
Ranges = tuple[np.ndarray, np.ndarray]

_serial = itertools.count(1)


class StippleMapper:
    """Vertex (position, normal) and index arrays of one mesh, ready for upload (GL-free).

    Positions are stored relative to ``anchor`` (the bounding-box centre, float64) so that
    float32 keeps full precision however far the mesh lies from the origin.  Closed meshes
    are wound outward, so that back-face culling and the back/front passes of transparency
    are correct, and their normals point the same way (outward); an open mesh is wound so
    that its front side is the one its normals point to, which two-sided lighting needs to
    tell the sides apart.  The triangles are in a cache-friendly order (see
    ``geometry.vertex_order``).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    cache_features : bool, optional
        Keep feature-line and tone precomputation on disk (``geometry.feature_cache``).
    anchor : array-like of 3 float, optional
        The point positions are stored relative to, in world units; None: the
        bounding-box centre.  A level of detail passes its full mesh's, so that it keeps
        the full mesh's cube grid (``surfaces.levels``).
    carried_from : (StippleMapper, array of int), optional
        A level of detail's full mapper and the source vertex of each vertex: its
        tone-from-shape terms are the full mesh's, carried to the nearest full-mesh vertex.
    prepared : DrawPreparation, optional
        The mesh's preparation when it was kept (the surface cache keeps it; made about
        the bounding-box centre, so used only without ``anchor``), else made here.
    terms : SurfaceTerms, optional
        The lines' and tone's terms when they were kept (likewise made about the centre),
        else each is made on first use.

    Examples
    --------
    >>> import trimesh
    >>> import pystipple as ps
    >>> mapper = ps.StippleMapper(ps.as_mesh(trimesh.creation.icosphere(subdivisions=2)))
    >>> mapper.face_count, mapper.vertex_data.shape, mapper.vertex_data.dtype.name
    (320, (162, 6), 'float32')
    """

    def __init__(self, mesh: Mesh, cache_features: bool = True,
                 anchor: npt.ArrayLike | None = None,
                 carried_from: tuple[StippleMapper, npt.ArrayLike] | None = None, *,
                 prepared: DrawPreparation | None = None,
                 terms: SurfaceTerms | None = None) -> None:
        if not isinstance(mesh, Mesh):
            raise TypeError("StippleMapper needs a pystipple.geometry.mesh.Mesh")
        self.mesh = mesh
        self.cache_features = bool(cache_features)
        self.uid = next(_serial)  # names this geometry in a context's resources
        # The arrays freeze the geometry, so its bounds are computed once too.
        self.bounds = mesh.bounds
        self.bounds.flags.writeable = False
        if anchor is None:
            self.anchor = 0.5 * (self.bounds[0] + self.bounds[1])
        else:
            self.anchor = np.asarray(anchor, dtype=np.float64).reshape(3).copy()
            if not np.all(np.isfinite(self.anchor)):
                raise InputError(f"must be three finite numbers, got {anchor!r}",
                                 mesh.source or mesh.name, "anchor")
        if prepared is None or anchor is not None:
            prepared = prepare_for_drawing(mesh, self.anchor)
        elif not prepared.fits(mesh):
            raise ValueError("the DrawPreparation is of another mesh")
        self.prepared = prepared
        self.closed = prepared.closed
        normals = -mesh.normals if prepared.flip_normals else mesh.normals
        self._lit_normals = normals  # the lit side, in the Mesh's numbering (tone terms)
        self.vertex_order = prepared.vertex_order
        self.vertex_order.flags.writeable = False
        local = draw_positions(mesh, self.vertex_order, self.anchor)
        self.vertex_data = np.ascontiguousarray(
            np.hstack([local, normals[self.vertex_order].astype(np.float32)]), dtype=np.float32)
        self.index_data = prepared.index_data
        for array in (self.vertex_data, self.index_data):
            array.flags.writeable = False
        self.clusters = prepared.clusters
        self._features: FeatureGeometry | None = None
        self._local: Mesh | None = None
        self._shape_terms: ShapeTerms | _CarriedTerms | None = None
        self._tone_shapes: dict[tuple[float, float], np.ndarray] = {}
        self._carried_from = carried_from
        if terms is not None and (anchor is not None or not terms.fits(mesh)):
            terms = None
        self._terms = terms

    def _local_mesh(self) -> Mesh:
        if self._local is None:
            # start-up: on the path of every command
            from ..geometry.surface_terms import local_mesh

            self._local = local_mesh(self.mesh, self.anchor)
        return self._local

    def features(self) -> FeatureGeometry:
        """The mesh's FeatureGeometry (anchor-relative, float64): the kept one, else made on
        first use."""
        if self._features is None:
            # start-up: on the path of every command
            from ..geometry.feature_cache import FeatureCache
            from ..geometry.feature_lines import FeatureGeometry

            cache = FeatureCache() if self.cache_features else None
            if self._terms is not None and self._terms.lines is not None:
                self._features = FeatureGeometry.kept(self._local_mesh(), self._terms.lines,
                                                      cache)
            else:
                self._features = FeatureGeometry(self._local_mesh(), cache=cache)
        return self._features

    def shape_terms(self) -> ShapeTerms | _CarriedTerms:
        """The mesh's ShapeTerms (occlusion, curvature per vertex), each made on first use."""
        if self._shape_terms is None and self._carried_from is not None:
            self._shape_terms = _CarriedTerms(*self._carried_from)
        if self._shape_terms is None:
            # start-up: on the path of every command
            from ..geometry.feature_cache import FeatureCache
            from ..geometry.shape_tone import ShapeTerms

            kept = self._terms
            self._shape_terms = ShapeTerms(self._local_mesh(), self._lit_normals, self.closed,
                                           cache=FeatureCache() if self.cache_features else None,
                                           occlusion=kept.occlusion if kept else None,
                                           curvature=kept.curvature if kept else None)
        return self._shape_terms

    def tone_shape(self, tone: Tone) -> np.ndarray:
        """The ``tone_shape`` attribute (``render.tone.shape_factor``) per vertex in draw
        order, float32, read-only; made once per pair of ao and curvature weights."""
        # circle: it loads pystipple.render, whose __init__ imports this one
        from .tone import shape_factor

        key = tone.shape_key
        if key not in self._tone_shapes:
            terms = self.shape_terms()
            n = len(self.mesh.vertices)
            o = terms.occlusion if tone.ao > 0.0 else np.zeros(n)
            c = terms.curvature if tone.curvature > 0.0 else np.zeros(n)
            values = np.ascontiguousarray(shape_factor(o, c, tone)[self.vertex_order],
                                          dtype=np.float32)
            values.flags.writeable = False
            self._tone_shapes[key] = values
        return self._tone_shapes[key]

    @property
    def face_count(self) -> int:
        return self.mesh.face_count

    @property
    def name(self) -> str:
        return self.mesh.name

    def draw_ranges(self, cull_eye: npt.ArrayLike | None = None,
                    cull_direction: npt.ArrayLike | None = None,
                    nearest_first: bool = False) -> Ranges | None:
        """(first, count) triangle ranges to draw, or None for all of them.

        With ``cull_eye`` (the eye relative to the anchor) or
        ``cull_direction`` (an orthographic view direction), clusters whose
        triangles all face away are left out; the caller must cull back
        faces, so the picture is the same.  ``nearest_first`` puts the kept
        clusters in front-to-back order (for opaque drawing with a depth test).
        """
        if self.clusters is None or (cull_eye is None and cull_direction is None):
            return None
        culled = self.clusters.back_facing(cull_eye, cull_direction)
        if nearest_first:
            return self.clusters.nearest_first_ranges(culled, cull_eye, cull_direction)
        return self.clusters.visible_ranges(culled)

    def part_ranges(self, ranges: Ranges | None, part: int, parts: int) -> Ranges:
        """``ranges`` (None: every triangle) limited to slice ``part`` of ``parts``.

        Slices are contiguous runs of whole clusters, so each stays compact in
        space (the triangle order is local) and the slices together hold every
        triangle exactly once.
        """
        if not 0 <= part < parts:
            raise ValueError(f"part {part} of {parts}")
        size = self.clusters.size if self.clusters is not None else 1
        blocks = -(-self.face_count // size)
        lo = min(self.face_count, (blocks * part // parts) * size)
        hi = min(self.face_count, (blocks * (part + 1) // parts) * size)
        if ranges is None:
            first, count = np.array([0]), np.array([self.face_count])
        else:
            first, count = ranges
        start = np.clip(first, lo, hi)
        stop = np.clip(first + count, lo, hi)
        keep = stop > start
        return start[keep], stop[keep] - start[keep]


class _CarriedTerms:
    """A level's tone terms: the full mesh's, read at each vertex's source vertex."""

    def __init__(self, full: StippleMapper, source_vertex: npt.ArrayLike) -> None:
        self.full = full
        self.source_vertex = np.asarray(source_vertex, dtype=np.int64)

    @property
    def occlusion(self) -> np.ndarray:
        return self.full.shape_terms().occlusion[self.source_vertex]

    @property
    def curvature(self) -> np.ndarray:
        return self.full.shape_terms().curvature[self.source_vertex]
