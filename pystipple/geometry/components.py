"""Connected components of a triangle mesh (faces joined through shared vertices)."""

import numpy as np

from .mesh import Mesh


def largest_component(mesh):
    """The connected part with the most faces (drops specks, a CT couch, a headrest)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    f = mesh.faces
    n = len(mesh.vertices)
    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    count, vertex_part = connected_components(graph, directed=False)
    if count == 1:
        return mesh
    face_part = vertex_part[f[:, 0]]
    keep = face_part == np.argmax(np.bincount(face_part))
    faces = f[keep]
    used = np.unique(faces)
    remap = np.full(n, -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(mesh.vertices[used], remap[faces], mesh.normals[used], name=mesh.name,
                source=mesh.source)
