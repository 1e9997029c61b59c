"""What a surface's lines and tone precompute, view-independent, made once with the surface.

The feature lines' ``FeatureGeometry`` (edges, smoothed outward normals,
contour-culling groups, curvature tensors for suggestive contours) and the
tone's ``ShapeTerms`` (ambient occlusion, curvature) cost seconds on a
multi-million-face scene: made in the first frame, they were most of a cold
render, and finding them again in the feature cache (welding, hashing the
mesh) most of a warm one.  The build makes them on its workers beside the
mapper's preparation and the surface cache keeps them in the surface's entry.
They are made about the mapper's anchor (the bounding-box centre) from the
same anchor-relative mesh ``StippleMapper`` uses, so a picture drawn with them
is byte for byte the one drawn without.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..files.code_key import code_version
from .draw_preparation import DrawPreparation, anchor_of
from .mesh import Mesh

# Bump when the terms change for the same mesh (stored ones are then made again).
TERMS_FORMAT = 1


@dataclass(frozen=True)
class WantedTerms:
    """Which terms a structure's look needs: ``lines`` (any feature lines), ``tensors``
    (suggestive contours), ``occlusion`` and ``curvature`` (tone from shape)."""

    lines: bool = False
    tensors: bool = False
    occlusion: bool = False
    curvature: bool = False

    def __post_init__(self):
        for name in ("lines", "tensors", "occlusion", "curvature"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(f"must be true or false, got {getattr(self, name)!r}",
                                 "wanted terms", name)
        if self.tensors and not self.lines:
            raise InputError("tensors are part of the lines' terms", "wanted terms", "tensors")

    def __bool__(self):
        return self.lines or self.occlusion or self.curvature

    def missing_from(self, terms: SurfaceTerms | None) -> WantedTerms:
        """What of this ``terms`` does not hold."""
        if terms is None:
            return self
        lines = self.lines and terms.lines is None
        tensors = self.tensors and (terms.lines is None or "tensors" not in terms.lines)
        return WantedTerms(lines or tensors, tensors, self.occlusion and terms.occlusion is None,
                           self.curvature and terms.curvature is None)


@dataclass(frozen=True, eq=False)
class SurfaceTerms:
    """``lines``: ``FeatureGeometry.arrays()`` (None: not made); ``occlusion`` and
    ``curvature``: per vertex of the mesh, in its numbering (None: not made)."""

    lines: dict | None = None
    occlusion: np.ndarray | None = None
    curvature: np.ndarray | None = None

    def __post_init__(self):
        for name in ("occlusion", "curvature"):
            v = getattr(self, name)
            if v is not None and not (isinstance(v, np.ndarray) and v.ndim == 1
                                      and v.dtype == np.float64):
                raise InputError("expected a 1-D float64 array", "surface terms", name)
        if self.lines is not None and not isinstance(self.lines, dict):
            raise InputError("expected the feature geometry's arrays", "surface terms", "lines")

    def fits(self, mesh) -> bool:
        """True when these can be of ``mesh`` (its vertex and face counts)."""
        n = len(mesh.vertices)
        if any(v is not None and len(v) != n for v in (self.occlusion, self.curvature)):
            return False
        return self.lines is None or len(self.lines["of_face"]) == len(mesh.faces)

    def merged(self, other: SurfaceTerms | None) -> SurfaceTerms:
        """These, with what ``other`` holds and these lack."""
        if other is None:
            return self
        lines = self.lines
        if lines is None or ("tensors" not in lines and other.lines is not None
                             and "tensors" in other.lines):
            lines = other.lines if other.lines is not None else lines
        return SurfaceTerms(lines,
                            self.occlusion if self.occlusion is not None else other.occlusion,
                            self.curvature if self.curvature is not None else other.curvature)

    def arrays(self) -> dict[str, np.ndarray]:
        """The terms as named arrays (for the on-disk cache)."""
        out = {"format": np.array([TERMS_FORMAT]), "code": np.array(code_stamp())}
        if self.lines is not None:
            out.update({f"lines_{k}": v for k, v in self.lines.items()})
        for name in ("occlusion", "curvature"):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out

    @classmethod
    def from_arrays(cls, arrays) -> SurfaceTerms | None:
        """The terms ``arrays()`` stored, or None when they are of another format or code."""
        try:
            if int(arrays["format"][0]) != TERMS_FORMAT or str(arrays["code"]) != code_stamp():
                return None
            lines = {k[len("lines_"):]: v for k, v in arrays.items() if k.startswith("lines_")}
            return cls(lines or None, arrays.get("occlusion"), arrays.get("curvature"))
        except (KeyError, ValueError, TypeError, IndexError, InputError):
            return None


def code_stamp() -> str:
    """The code the terms depend on (``files.code_key``): stored ones from other code are
    made again."""
    return code_version(__name__)


def local_mesh(mesh: Mesh, anchor: np.ndarray) -> Mesh:
    """``mesh`` relative to ``anchor``: the float64 mesh the mapper's lines and tone use.

    The arrays are those ``Mesh(mesh.vertices - anchor, mesh.faces, mesh.normals)``
    makes (normals renormalised the same way), without checking again what ``mesh``
    was checked for; the faces are shared."""
    from .mesh import _normalized

    local = Mesh.__new__(Mesh)
    local.vertices = np.asarray(mesh.vertices, dtype=np.float64) - anchor
    local.faces = mesh.faces
    n = np.asarray(mesh.normals, dtype=np.float64)
    local.normals = _normalized(np.where(np.isfinite(n), n, 0.0))
    local.name, local.source = mesh.name, None
    return local


def lit_normals(mesh: Mesh, prepared: DrawPreparation) -> np.ndarray:
    """The normals on the lit side (outward for a closed mesh), in the mesh's numbering."""
    return -mesh.normals if prepared.flip_normals else mesh.normals


def make_terms(mesh: Mesh, prepared: DrawPreparation, wanted: WantedTerms,
               have: SurfaceTerms | None = None) -> SurfaceTerms | None:
    """The terms of ``wanted`` that ``have`` lacks, made as ``StippleMapper`` would make them
    (about the bounding-box centre), merged with ``have``; None when nothing is wanted."""
    from .feature_lines import FeatureGeometry
    from .shape_tone import ShapeTerms

    todo = wanted.missing_from(have)
    if not todo:
        return have
    local = local_mesh(mesh, anchor_of(mesh))
    lines = occlusion = curvature = None
    if todo.lines:
        features = FeatureGeometry(local)
        if todo.tensors:
            features.tensors  # noqa: B018  (made now, to be kept)
        lines = features.arrays()
    if todo.occlusion or todo.curvature:
        terms = ShapeTerms(local, lit_normals(mesh, prepared), prepared.closed)
        occlusion = terms.occlusion if todo.occlusion else None
        curvature = terms.curvature if todo.curvature else None
    made = SurfaceTerms(lines, occlusion, curvature)
    return made.merged(have)
