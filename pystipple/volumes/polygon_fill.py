"""Planar polygons filled on a pixel grid: even-odd inside, plus the pixels the edges cross.

Contour-based formats (DICOM RTSTRUCT) store a structure on each slice as
closed polygons; holes and islands are nested polygons, read by the even-odd
rule (a pixel inside an odd number of polygons is in the structure).  A
pixel belongs to the structure when its centre is strictly inside by that
rule, or when an edge of any polygon passes through its centre: contour
writers that trace the boundary pixels' centres (rt-utils, OpenCV's
``findContours``) then read back exactly, as rt-utils reads them.
"""

from collections.abc import Sequence

import numpy as np


ON_CENTRE = 1e-3  # pixels: how near an edge passes a pixel centre to take the pixel


def fill_polygons(polygons: Sequence[np.ndarray], shape: tuple[int, int]) -> np.ndarray:
    """A bool mask of ``shape`` (columns, rows) from polygons in pixel coordinates.

    Parameters
    ----------
    polygons
        (N, 2) arrays of (column, row) positions, pixel centres at integers; each is
        closed (its last point joins its first).  Nested ones make holes and islands.
    shape
        (columns, rows) of the grid.

    Returns
    -------
    numpy.ndarray
        Indexed ``mask[column, row]``.

    Examples
    --------
    >>> square = np.array([(1, 1), (4, 1), (4, 4), (1, 4)], dtype=float)
    >>> int(fill_polygons([square], (6, 6)).sum())
    16
    """
    cols, rows = shape
    parity = np.zeros((rows, cols + 1), dtype=np.int32)
    # a one-point polygon is one edge from the point to itself: the pixel it marks
    edges = [np.column_stack([p, np.roll(p, -1, axis=0)]) for p in polygons if len(p)]
    mask = np.zeros((cols, rows), dtype=bool)
    if not edges:
        return mask
    e = np.concatenate(edges).astype(np.float64)  # x0, y0, x1, y1
    x0, y0, x1, y1 = e.T
    # Crossings of each edge with the rows y = r, half-open in y so that a vertex on a
    # row counts once: r in [min(y0, y1), max(y0, y1)).
    low, high = np.minimum(y0, y1), np.maximum(y0, y1)
    first = np.clip(np.ceil(low), 0, rows).astype(np.int64)
    last = np.clip(np.ceil(high), 0, rows).astype(np.int64)  # exclusive
    counts = last - first
    keep = counts > 0
    if np.any(keep):
        edge = np.repeat(np.flatnonzero(keep), counts[keep])
        r = np.arange(counts[keep].sum()) - np.repeat(np.cumsum(counts[keep]) - counts[keep],
                                                      counts[keep]) + first[edge]
        t = (r - y0[edge]) / (y1[edge] - y0[edge])
        x = x0[edge] + t * (x1[edge] - x0[edge])
        # a crossing at x flips every pixel centre c > x
        start = np.clip(np.floor(x) + 1, 0, cols).astype(np.int64)
        np.add.at(parity, (r, start), 1)
    inside = (np.cumsum(parity, axis=1)[:, :cols] % 2).astype(bool)
    mask |= inside.T
    # the pixel centres the edges pass through (boundary pixels traced centre to centre)
    steps = np.ceil(np.maximum(np.abs(x1 - x0), np.abs(y1 - y0)) - ON_CENTRE).astype(np.int64) + 1
    edge = np.repeat(np.arange(len(e)), steps)
    t = (np.arange(steps.sum()) - np.repeat(np.cumsum(steps) - steps, steps)) / np.maximum(
        steps[edge] - 1, 1)
    fx = x0[edge] + t * (x1[edge] - x0[edge])
    fy = y0[edge] + t * (y1[edge] - y0[edge])
    px, py = np.rint(fx).astype(np.int64), np.rint(fy).astype(np.int64)
    # within ON_CENTRE of a centre: writers round positions (rt-utils in float32, which
    # at 200 mm from the origin is 1e-5 mm off)
    on = (np.abs(fx - px) < ON_CENTRE) & (np.abs(fy - py) < ON_CENTRE) & (px >= 0) & (
        px < cols) & (py >= 0) & (py < rows)
    mask[px[on], py[on]] = True
    return mask

