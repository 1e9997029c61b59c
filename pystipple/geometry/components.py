"""Connected components of a triangle mesh (faces joined through shared vertices)."""

import numpy as np

from .mesh import Mesh
from ..extras import require


def face_components(mesh):
    """(number of components, component index of each face)."""
    coo_matrix = require("scipy.sparse", "connected components").coo_matrix
    connected_components = require("scipy.sparse.csgraph", "connected components").connected_components

    f = mesh.faces
    n = len(mesh.vertices)
    rows = np.concatenate([f[:, 0], f[:, 1], f[:, 2]])
    cols = np.concatenate([f[:, 1], f[:, 2], f[:, 0]])
    graph = coo_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(n, n))
    count, vertex_part = connected_components(graph, directed=False)
    return count, vertex_part[f[:, 0]]


def _keep_faces(mesh, keep):
    faces = mesh.faces[keep]
    used = np.unique(faces)
    remap = np.full(len(mesh.vertices), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return Mesh(mesh.vertices[used], remap[faces], mesh.normals[used], name=mesh.name,
                source=mesh.source)


def largest_component(mesh):
    """The connected part with the most faces (drops specks, a CT couch, a headrest)."""
    count, part = face_components(mesh)
    if count == 1:
        return mesh
    return _keep_faces(mesh, part == np.argmax(np.bincount(part)))


def large_components(mesh, keep_fraction=0.01):
    """Every part with at least ``keep_fraction`` of the faces (at least the largest one)."""
    count, part = face_components(mesh)
    if count == 1:
        return mesh
    sizes = np.bincount(part)
    big = sizes >= keep_fraction * len(mesh.faces)
    big[np.argmax(sizes)] = True
    return _keep_faces(mesh, big[part])
