"""Segments joined into polylines at the end points they share exactly.

Feature lines come as loose segments whose ends are bit-identical where
two meet (points on mesh edges, or mesh vertices).  A vector file wants
them as chains: one path per curve, so a closed silhouette is one closed
path and a stroke joins without caps at every vertex.
"""

import numpy as np


def chain(segments):
    """[(points (N, D) float64, closed)] for (S, 2, D) segments.

    A chain ends where a point has one segment or more than two (a
    junction); a closed chain repeats no point (``closed`` says it loops).
    Zero-length and repeated segments are dropped.
    """
    seg = np.asarray(segments, dtype=np.float64)
    if seg.ndim != 3 or seg.shape[1] != 2:
        raise ValueError(f"segments must be (S, 2, D), got shape {seg.shape}")
    seg = seg[np.any(seg[:, 0] != seg[:, 1], axis=1)]
    if len(seg) == 0:
        return []
    dim = seg.shape[2]
    points, ends = np.unique(seg.reshape(-1, dim), axis=0, return_inverse=True)
    ends = np.unique(np.sort(ends.reshape(-1, 2), axis=1), axis=0)  # a segment given twice is one
    count = len(points)
    # adjacency as CSR: for each point its incident segments
    incident = np.concatenate([ends[:, 0], ends[:, 1]])
    order = np.argsort(incident, kind="stable")
    seg_of = (order % len(ends)).tolist()
    degree = np.bincount(incident, minlength=count)
    start = np.r_[0, np.cumsum(degree)].tolist()
    a, b = ends[:, 0].tolist(), ends[:, 1].tolist()
    used = [False] * len(ends)
    deg = degree.tolist()

    def walk(p, s):
        path = [p]
        while True:
            used[s] = True
            q = b[s] if a[s] == p else a[s]
            path.append(q)
            if deg[q] != 2:
                return path, False
            nxt = [t for t in seg_of[start[q]:start[q + 1]] if not used[t]]
            if not nxt:
                return path, path[0] == q
            p, s = q, nxt[0]

    out = []
    # open chains first, from every end or junction, then the loops that remain
    for p in np.flatnonzero(degree != 2).tolist():
        for s in seg_of[start[p]:start[p + 1]]:
            if not used[s]:
                path, _ = walk(p, s)
                out.append((points[path], False))
    for s in range(len(ends)):
        if not used[s]:
            path, closed = walk(a[s], s)
            if closed:
                path = path[:-1]
            out.append((points[path], closed))
    return out
