"""Surface smoothing: Taubin (lambda|mu), or HC Laplacian through pymeshlab.

Both keep a structure's volume, unlike plain Laplacian smoothing, which is
therefore not offered.  Taubin is MeshLab's filter written as one sparse
matrix (SciPy), the umbrella average over each vertex's face edges, applied
twice an iteration: the same weights and border rule as MeshLab's (vertices
agree to about 1e-9 of the extent), at a half to a third of its cost on a
segmentation (building MeshLab's mesh and topology cost more than the steps).
Taubin parameters are checked against the range in
which the filter can neither blow up (high frequencies amplified) nor grow
or shrink the surface noticeably; a volume check after the filter catches the rest.
"""

from __future__ import annotations

import numpy as np
from typing import Any

from ..errors import InputError
from ..extras import require
from ..geometry.mesh import Mesh

METHODS = ("taubin", "hc")
MAX_ITERATIONS = {"taubin": 200, "hc": 5}
# Most a smoothed closed surface may change its enclosed volume (fraction).
MAX_VOLUME_CHANGE = 0.15
# Most Taubin's transfer function may amplify any frequency over all iterations.
MAX_GAIN = 1.1


def taubin_gain(lam, mu, iterations):
    """Largest |f(k)|^n of Taubin's transfer function f(k) = (1 - lam k)(1 - mu k), k in [0, 2].

    k are eigenvalues of the umbrella Laplacian (MeshLab averages the
    neighbours with equal weights), which lie in [0, 2].
    """
    k = np.linspace(0.0, 2.0, 2001)
    return float(np.max(np.abs((1.0 - lam * k) * (1.0 - mu * k))) ** iterations)


def check_smoothing(method: str, iterations: int, lam: float = 0.5, mu: float = -0.53,
                    where: str | None = None) -> Any:
    """Reject parameters outside the stable range with a message that gives the range."""
    if method not in METHODS:
        raise InputError(f"unknown smoothing {method!r}; use one of {', '.join(METHODS)}",
                         where, "smooth")
    top = MAX_ITERATIONS[method]
    if not (isinstance(iterations, (int, np.integer)) and not isinstance(iterations, bool)
            and 1 <= iterations <= top):
        raise InputError(f"must be an integer in [1, {top}] for {method}, got {iterations!r}",
                         where, "smooth_iterations")
    if method != "taubin":
        return
    for value, field in ((lam, "taubin_lambda"), (mu, "taubin_mu")):
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not np.isfinite(value):
            raise InputError(f"must be a finite number, got {value!r}", where, field)
    if not 0.0 < lam < 1.0:
        raise InputError(f"must lie in (0, 1), got {lam}", where, "taubin_lambda")
    # mu < -lambda keeps the pass band 1/lambda + 1/mu positive (no shrinking);
    # |(1 - 2 lambda)(1 - 2 mu)| <= 1 keeps the highest frequency from growing.
    low = -1.0 if lam <= 0.5 else max(-1.0, 0.5 * (1.0 - 1.0 / (2.0 * lam - 1.0)))
    if not low <= mu < -lam:
        rng = f"[{low:.3g}, {-lam:.3g})" if low < -lam else "empty (lower taubin_lambda)"
        raise InputError(f"must lie in {rng} for taubin_lambda={lam}, got {mu}", where,
                         "taubin_mu")
    gain = taubin_gain(lam, mu, iterations)
    if gain > MAX_GAIN:
        raise InputError(f"lambda={lam}, mu={mu} over {iterations} iterations amplify some "
                         f"frequencies {gain:.3g}-fold (at most {MAX_GAIN} allowed); use fewer "
                         "iterations or mu closer to -lambda", where, "smooth_iterations")


def smooth(mesh, method="taubin", iterations=10, lam=0.5, mu=-0.53, where=None):
    """A smoothed copy of ``mesh``; raises InputError if the result blows up or shrinks away."""
    return smooth_known(mesh, method, iterations, lam, mu, where)[0]


def smooth_known(mesh, method="taubin", iterations=10, lam=0.5, mu=-0.53, where=None,
                 closed=None):
    """``(smoothed mesh, what is known of it)``, as ``smooth``: ``closed`` (known of
    ``mesh``, else found here) and, for a closed mesh, its ``volume``, each the value
    ``Mesh.is_closed`` and ``Mesh.volume`` give (the faces stay as they were)."""
    where = where or mesh.source or mesh.name
    check_smoothing(method, iterations, lam, mu, where)
    if method == "taubin":
        require("scipy.sparse", "smoothing a surface")
        average, moved, paired = umbrella_operator(mesh.faces, len(mesh.vertices))
        vertices = taubin(mesh.vertices, average, moved, lam, mu, iterations)
        faces = mesh.faces
        closed = paired if closed is None else bool(closed)
    else:
        pymeshlab = require("pymeshlab", "smoothing a surface")
        ms = pymeshlab.MeshSet()
        ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces.astype(np.int32)))
        for _ in range(int(iterations)):
            ms.apply_coord_hc_laplacian_smoothing()
        m = ms.current_mesh()
        vertices = np.asarray(m.vertex_matrix(), dtype=np.float64)
        faces = np.asarray(m.face_matrix(), dtype=np.int64)
    if not np.all(np.isfinite(vertices)):
        raise InputError(f"{method} smoothing produced non-finite vertices", where, "smooth")
    out = Mesh(vertices, faces, name=mesh.name, source=mesh.source)
    closed = mesh.is_closed() if closed is None else bool(closed)
    known = {}
    if faces is mesh.faces or (len(vertices) == len(mesh.vertices)
                               and np.array_equal(faces, mesh.faces)):
        known["closed"] = closed  # the same faces, so the same closedness
    if closed:
        before, after = mesh.volume(), out.volume()
        change = abs(after / before - 1.0) if before != 0 else 0.0
        if change > MAX_VOLUME_CHANGE:
            raise InputError(f"{method} smoothing changed the enclosed volume by "
                             f"{100 * change:.0f}% (at most {100 * MAX_VOLUME_CHANGE:.0f}% "
                             "allowed); use fewer iterations", where, "smooth_iterations")
        if "closed" in known:
            known["volume"] = after
    return out, known


def umbrella_operator(faces: np.ndarray, vertex_count: int) -> tuple[Any, np.ndarray, bool]:
    """``(average, moved, paired)``: the sparse (N, N) matrix whose product with the vertices
    is MeshLab's umbrella average (``vcg::tri::Smooth``'s Laplacian info), which vertices it
    moves (those on some edge), and whether every edge has exactly two faces
    (``Mesh.is_closed``).

    Each face edge adds each end to the other's sum once, so a vertex averages its
    edge neighbours weighted by how many faces share the edge.  A vertex on a border
    edge (one face) averages itself and its border neighbours only, so open borders
    keep their line.
    """
    from scipy import sparse  # the volumes extra

    from ..geometry.edges import edge_keys

    count = max(int(vertex_count), 1)
    keys = edge_keys(faces, count)
    keys.sort()
    first = np.empty(len(keys), dtype=bool)
    first[:1] = True
    np.not_equal(keys[1:], keys[:-1], out=first[1:])
    starts = np.flatnonzero(first)
    unique = keys[starts]
    faces_of_edge = np.diff(np.append(starts, len(keys)))
    paired = bool(np.all(faces_of_edge == 2))
    lo, hi = unique // count, unique % count
    weight = faces_of_edge.astype(np.float64)
    border = faces_of_edge == 1
    if border.any():
        on_border = np.zeros(count, dtype=bool)
        on_border[lo[border]] = on_border[hi[border]] = True
        itself = np.flatnonzero(on_border)
        # a border vertex's row: itself and its border neighbours (its other edges out)
        keep_lo, keep_hi = ~on_border[lo] | border, ~on_border[hi] | border
        rows = np.concatenate([lo[keep_lo], hi[keep_hi], itself])
        cols = np.concatenate([hi[keep_lo], lo[keep_hi], itself])
        data = np.concatenate([weight[keep_lo], weight[keep_hi], np.ones(len(itself))])
    else:
        rows, cols = np.concatenate([lo, hi]), np.concatenate([hi, lo])
        data = np.concatenate([weight, weight])
    total = np.bincount(rows, weights=data, minlength=count)
    moved = total > 0
    data = data / np.where(moved, total, 1.0)[rows]
    average = sparse.csr_matrix((data, (rows, cols)), shape=(count, count))
    return average, moved, paired


def taubin(vertices: np.ndarray, average: Any, moved: np.ndarray, lam: float, mu: float,
           iterations: int) -> np.ndarray:
    """Taubin's lambda|mu smoothing with ``average`` (``umbrella_operator``): each iteration
    p += lam (A p - p), then p += mu (A p - p), every vertex from the same positions."""
    p = np.array(vertices, dtype=np.float64)
    still = ~moved
    for _ in range(int(iterations)):
        for factor in (lam, mu):
            step = average @ p
            step -= p
            step[still] = 0.0
            step *= factor
            p += step
    return p
