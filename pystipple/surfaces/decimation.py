"""Decimation to a target face count by quadric edge collapse (pymeshlab)."""

import numpy as np

from ..errors import InputError
from ..geometry.mesh import Mesh
from ..extras import require

MIN_FACES = 8


def decimate(mesh, target_faces, where=None):
    """A copy of ``mesh`` with about ``target_faces`` triangles; unchanged if it has fewer."""
    where = where or mesh.source or mesh.name
    if isinstance(target_faces, bool) or not isinstance(target_faces, (int, np.integer)) \
            or target_faces < MIN_FACES:
        raise InputError(f"must be an integer >= {MIN_FACES}, got {target_faces!r}", where,
                         "decimate")
    if mesh.face_count <= target_faces:
        return mesh
    pymeshlab = require("pymeshlab", "decimating a surface")

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces.astype(np.int32)))
    # Keep the topology (no holes, no merged sheets) and avoid flipped normals.
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(target_faces),
                                                preservenormal=True, preservetopology=True,
                                                optimalplacement=True, planarquadric=True,
                                                qualitythr=0.3, autoclean=True)
    m = ms.current_mesh()
    vertices = np.asarray(m.vertex_matrix(), dtype=np.float64)
    faces = np.asarray(m.face_matrix(), dtype=np.int64)
    # autoclean can leave unreferenced vertices; drop them so normals stay defined.
    used = np.unique(faces)
    remap = np.full(len(vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(vertices[used], remap[faces], name=mesh.name, source=mesh.source)
