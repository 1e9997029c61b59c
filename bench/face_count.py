"""Bring a triangle mesh to a given number of faces (within a tolerance).

Too many faces: quadric edge collapse (pymeshlab).  Too few: midpoint
subdivision (each pass quadruples the count) and then quadric edge collapse
down to the target.  Edge collapse sometimes stops a little short, so the
collapse is repeated until the count lies within the tolerance.
"""

import numpy as np

TOLERANCE = 0.005  # the issue asks for the paper's counts within 0.5 %


class FaceCountError(RuntimeError):
    pass


def _meshset(vertices, faces):
    import pymeshlab

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(np.asarray(vertices, dtype=np.float64),
                               np.asarray(faces, dtype=np.int32)))
    return ms


def _collapse(ms, target, preserve_topology=True):
    ms.meshing_decimation_quadric_edge_collapse(targetfacenum=int(target), preservenormal=True,
                                                preservetopology=preserve_topology,
                                                optimalplacement=True, qualitythr=0.3,
                                                autoclean=True)


def within(count, target, tolerance=TOLERANCE):
    """Within the relative tolerance, or one face off (tiny test meshes)."""
    return abs(count - target) <= max(tolerance * target, 1.0)


def _make_manifold(ms):
    """Drop the few non-manifold faces marching cubes leaves where voxels touch at an
    edge, then close the small holes left: subdivision needs a manifold, culling a
    closed surface."""
    ms.meshing_repair_non_manifold_edges()
    ms.meshing_repair_non_manifold_vertices()
    ms.meshing_close_holes(maxholesize=30)
    ms.set_selection_none()  # closing leaves the new faces selected; collapse must see all
    ms.meshing_repair_non_manifold_edges()  # a closed hole can touch itself at a vertex
    ms.meshing_repair_non_manifold_vertices()


def to_face_count(vertices, faces, target, tolerance=TOLERANCE, attempts=6):
    """(vertices, faces) with ``target`` faces within ``tolerance`` (relative)."""
    if target < 4:
        raise FaceCountError(f"a target of {target} faces is too small")
    ms = _meshset(vertices, faces)
    _make_manifold(ms)
    count = ms.current_mesh().face_number()
    if within(count, target, tolerance):
        m = ms.current_mesh()
        return m.vertex_matrix(), m.face_matrix()
    for attempt in range(attempts):
        while count < target:  # refine until decimation can reach the target from above
            ms.meshing_surface_subdivision_midpoint(iterations=1, threshold=_tiny_edge(ms))
            new = ms.current_mesh().face_number()
            if new <= count:
                raise FaceCountError(f"subdivision stalled at {count} faces (target {target})")
            count = new
        # Keeping the topology can stall above tiny targets; the last tries let it go.
        _collapse(ms, target, preserve_topology=attempt < attempts // 2)
        count = ms.current_mesh().face_number()
        if within(count, target, tolerance):
            m = ms.current_mesh()
            return m.vertex_matrix(), m.face_matrix()
    raise FaceCountError(f"reached {count} faces, wanted {target} within {tolerance:.1%}")


def _tiny_edge(ms):
    """An absolute edge threshold below every edge, so midpoint subdivision splits all."""
    import pymeshlab

    return pymeshlab.PureValue(0.0)  # noqa: ARG001 (ms kept for a relative threshold later)
