"""Surface smoothing through pymeshlab: Taubin (lambda|mu) or HC Laplacian.

Both keep a structure's volume, unlike plain Laplacian smoothing, which is
therefore not offered.  Taubin parameters are checked against the range in
which the filter can neither blow up (high frequencies amplified) nor grow
or shrink the surface noticeably; a volume check after the filter catches the rest.
"""

import numpy as np

from ..errors import InputError
from ..geometry.mesh import Mesh
from ..extras import require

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


def check_smoothing(method, iterations, lam=0.5, mu=-0.53, where=None):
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
    pymeshlab = require("pymeshlab", "smoothing a surface")

    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(mesh.vertices, mesh.faces.astype(np.int32)))
    if method == "taubin":
        ms.apply_coord_taubin_smoothing(lambda_=float(lam), mu=float(mu),
                                        stepsmoothnum=int(iterations))
    else:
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
    if len(vertices) == len(mesh.vertices) and np.array_equal(faces, mesh.faces):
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
