"""Compact geometry for the page: quantized positions, coded triangles, 8-bit tone.

In the spirit of meshoptimizer's codecs (MIT licence; no code of it is used):
- faces in fan order (``fan_order``) and vertices numbered by first use;
- positions relative to the mapper's float64 anchor, on a grid per axis whose
  step is a fraction of a texel at rest (``position_bits``), each vertex
  predicted by the parallelogram across the edge its triangle shares (else the
  previous vertex), the residuals zigzagged and split into byte planes;
- triangles as one byte where they share a recent edge (an edge FIFO and a
  vertex FIFO), else a marker and three varints (``code_triangles``);
- normals are not sent where the page makes the same from the faces
  (area-weighted, as ``geometry.mesh.vertex_normals``); else octahedral 16-bit
  pairs;
- tone from shape: one byte per vertex over the actor's own range.
All arrays go into one buffer, deflated (the page inflates it with the
browser's ``DecompressionStream("deflate-raw")``); ``page`` embeds it as
byte text.  ``static/figure.js`` decodes it.
"""

from __future__ import annotations

import zlib
from dataclasses import dataclass, field

import numpy as np

POSITION_BITS = 16  # the most: residuals stay below 2**19 after zigzag (3 byte planes)
MIN_POSITION_BITS = 10
# The grid step, in texels of the cube at rest: a shift this small moves few dot edges
# across a pixel (the rest picture's agreement with render's; docs/guide/html-figure.md).
STEP_TEXELS = 1.0 / 16.0


def position_bits(local: np.ndarray, texel: float | None) -> int:
    """Bits per axis for a grid step of at most ``STEP_TEXELS`` texels over the box of
    ``local`` (``POSITION_BITS`` when the texel is unknown)."""
    p = np.asarray(local, dtype=np.float64)
    if texel is None or not texel > 0 or len(p) == 0:
        return POSITION_BITS
    span = float((p.max(axis=0) - p.min(axis=0)).max())
    wanted = int(np.ceil(np.log2(span / (STEP_TEXELS * texel) + 1.0))) if span > 0 else 0
    return int(min(max(wanted, MIN_POSITION_BITS), POSITION_BITS))
TONE_BITS = 8


@dataclass
class Packer:
    """Arrays appended to one buffer; ``sections`` says where each lies."""

    chunks: list[bytes] = field(default_factory=list)
    offset: int = 0

    def add(self, data: bytes) -> dict[str, int]:
        at = {"offset": self.offset, "length": len(data)}
        self.chunks.append(data)
        self.offset += len(data)
        return at

    def deflated(self) -> bytes:
        """Everything added, raw deflate (``DecompressionStream("deflate-raw")``)."""
        packer = zlib.compressobj(9, zlib.DEFLATED, -15, 9)
        return packer.compress(b"".join(self.chunks)) + packer.flush()


def zigzag(values: np.ndarray) -> np.ndarray:
    v = values.astype(np.int64)
    return ((v << 1) ^ (v >> 63)).astype(np.uint64)


def quantized_positions(local: np.ndarray, bits: int = POSITION_BITS):
    """(codes (N, 3) uint, low corner, step per axis): ``local`` = low + code * step."""
    p = np.asarray(local, dtype=np.float64)
    low = p.min(axis=0) if len(p) else np.zeros(3)
    high = p.max(axis=0) if len(p) else np.zeros(3)
    span = np.maximum(high - low, 1e-300)
    step = span / (2 ** bits - 1)
    codes = np.rint((p - low) / step).astype(np.int64)
    return codes, low, step


def position_bytes(residuals: np.ndarray) -> bytes:
    """Residuals (``predicted_residuals``), zigzagged, as byte planes (low bytes first)."""
    z = zigzag(residuals).astype(np.uint32)  # < 2**19
    planes = [((z[:, axis] >> (8 * b)) & 0xFF).astype(np.uint8)
              for b in range(3) for axis in range(3)]
    return b"".join(p.tobytes() for p in planes)


EDGES = 16  # edge FIFO: a triangle coded by a recent edge; 15 = "no edge"
VERTICES = 16  # vertex FIFO: a corner coded by a recent vertex (1..14), 15 = explicit
NO_EDGE = 0xFF


def code_triangles(indices: np.ndarray) -> tuple[bytes, np.ndarray, np.ndarray]:
    """Triangles as codes (meshoptimizer's idea of an edge and a vertex FIFO) and the
    parallelogram prediction of each vertex's position.

    A triangle sharing an edge with a recent one is one byte: the edge's place in
    the edge FIFO (high nibble) and its third corner (low nibble: 0 the next new
    vertex, 1..14 a recent vertex, 15 an explicit varint follows); its corners are
    turned (winding kept) to start on that edge.  Any other triangle is ``NO_EDGE``
    and three varints.  Returns (codes, (N, 3) int64 [a, b, opposite] per vertex:
    a new vertex across edge a-b from ``opposite`` is predicted at a + b - opposite;
    -1 rows: the previous vertex; (M,) the turn of each face: the page's corners are
    the face's from that one on).  ``static/figure.js`` decodes the same way."""
    tris = np.asarray(indices, dtype=np.int64).reshape(-1, 3).tolist()
    n = (max(max(t) for t in tris) + 1) if tris else 0
    predicted: dict[int, tuple[int, int, int]] = {}
    out = bytearray()
    turns = [0] * len(tris)
    # (x, y) -> (stamp, opposite) of the recent edges only: older ones can never be named
    edge_at: dict[tuple[int, int], tuple[int, int]] = {}
    ring: list[tuple[int, int]] = [(-1, -1)] * EDGES
    vertex_at: dict[int, int] = {}
    edges = vertices = 0
    nxt = 0

    def corner(v: int) -> int:
        nonlocal nxt, vertices
        if v == nxt:
            nxt += 1
            vertex_at[v] = vertices
            vertices += 1
            return 0
        stamp = vertex_at.get(v)
        if stamp is not None and vertices - 1 - stamp < VERTICES - 2:
            return 1 + vertices - 1 - stamp
        vertex_at[v] = vertices
        vertices += 1
        return 15

    def explicit(v: int, base: int) -> None:
        """``v`` as a zigzagged LEB128 varint of how far it lies below ``base``."""
        z = (base - v) << 1 if base >= v else ((v - base) << 1) - 1
        while True:
            byte = z & 0x7F
            z >>= 7
            out.append(byte | (0x80 if z else 0))
            if not z:
                return

    for face, t in enumerate(tris):
        found = None
        for r in range(3):
            a, b = t[r], t[(r + 1) % 3]
            hit = edge_at.get((b, a))
            if hit is not None and edges - 1 - hit[0] < EDGES - 1:
                found = (r, edges - 1 - hit[0], hit[1])
                break
        if found is not None:
            r, e, opposite = found
            turns[face] = r
            a, b, c = t[r], t[(r + 1) % 3], t[(r + 2) % 3]
            was_next = c == nxt
            code = corner(c)
            out.append((e << 4) | code)
            if code == 15:
                explicit(c, nxt)
            if was_next:
                predicted[c] = (a, b, opposite)
            new_edges = ((b, c, a), (c, a, b))
        else:
            out.append(NO_EDGE)
            for v in t:  # three explicit varints, against the counter before each corner
                before = nxt
                corner(v)
                explicit(v, before)
            a, b, c = t
            new_edges = ((a, b, c), (b, c, a), (c, a, b))  # type: ignore[assignment]
        for x, y, o in new_edges:
            slot = edges % EDGES
            gone = edge_at.get(ring[slot])
            if gone is not None and gone[0] == edges - EDGES:  # not pushed again since
                del edge_at[ring[slot]]
            ring[slot] = (x, y)
            edge_at[(x, y)] = (edges, o)
            edges += 1
    predict = np.full((n, 3), -1, dtype=np.int64)
    if predicted:
        keys = np.fromiter(predicted.keys(), dtype=np.int64, count=len(predicted))
        predict[keys] = np.array(list(predicted.values()), dtype=np.int64)
    return bytes(out), predict, np.asarray(turns, dtype=np.int64)


def predicted_residuals(codes: np.ndarray, predict: np.ndarray) -> np.ndarray:
    """Each vertex's grid position less its prediction (parallelogram where the coder
    gave one from earlier vertices, else the previous vertex)."""
    n = len(codes)
    idx = np.arange(n)
    usable = (predict[:, 0] >= 0) & (predict.max(axis=1) < idx)
    guess = np.zeros_like(codes)
    guess[1:] = codes[:-1]
    a, b, o = predict[usable].T
    guess[usable] = codes[a] + codes[b] - codes[o]
    return codes - guess


def octahedral(normals: np.ndarray) -> np.ndarray:
    """Unit normals as two signed 16-bit numbers each (octahedral map)."""
    n = np.asarray(normals, dtype=np.float64)
    n = n / np.maximum(np.abs(n).sum(axis=1, keepdims=True), 1e-300)
    x, y = n[:, 0].copy(), n[:, 1].copy()
    neg = n[:, 2] < 0
    x[neg], y[neg] = ((1 - np.abs(n[neg, 1])) * np.sign(n[neg, 0] + (n[neg, 0] == 0)),
                      (1 - np.abs(n[neg, 0])) * np.sign(n[neg, 1] + (n[neg, 1] == 0)))
    return np.rint(np.stack([x, y], axis=1) * 32767).astype("<i2")


def face_neighbours(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """(M, 3): the face across edge k (corners k, k+1) of each face; -1 at a boundary or
    where more than two faces share the edge."""
    from ..geometry.edges import Edges

    edges = Edges.of(faces, vertex_count)
    pair = edges.faces[edges.of_face]  # (M, 3, 2): the edge's first two faces
    mine = np.arange(len(faces))[:, None]
    other = np.where(pair[..., 0] == mine, pair[..., 1], pair[..., 0])
    return np.where(edges.face_count[edges.of_face] == 2, other, -1)


def fan_order(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """An order of ``faces`` the triangle code favours: fans about one vertex after
    another (as vertex-cache orderings such as Tipsify do), each fan walked across its
    edges, the next vertex one of the last faces' corners with faces left.  Triangles
    then share an edge with a recent one and reuse recent vertices."""
    f = np.asarray(faces, dtype=np.int64)
    m = len(f)
    if m == 0:
        return np.zeros(0, dtype=np.int64)
    across = face_neighbours(f, vertex_count).tolist()
    corners = f.tolist()
    by_vertex = np.argsort(f.reshape(-1), kind="stable")
    start = np.searchsorted(f.reshape(-1)[by_vertex], np.arange(vertex_count + 1)).tolist()
    fans = (by_vertex // 3).tolist()
    live = np.diff(start).tolist()  # faces not yet emitted, per vertex
    done = [False] * m
    out: list[int] = []
    waiting: list[int] = []
    cursor = 0

    def emit(t: int) -> None:
        done[t] = True
        out.append(t)
        for v in corners[t]:
            live[v] -= 1
            waiting.append(v)

    v = int(f[0, 0])
    while True:
        fan = {t for t in fans[start[v]:start[v + 1]] if not done[t]}
        if fan:
            last = out[-1] if out else -1
            t = next((u for u in across[last] if u in fan), -1) if last >= 0 else -1
            if t < 0:
                t = min(fan)
            while t >= 0:
                emit(t)
                fan.discard(t)
                k = corners[t].index(v)
                u = across[t][k]  # across the fan's two edges at v, else any face left
                if u not in fan:
                    u = across[t][(k + 2) % 3]
                    if u not in fan:
                        u = min(fan) if fan else -1
                t = u
        v = -1
        for t in out[-1:-4:-1]:  # a corner of the last faces with faces left
            for u in corners[t]:
                if live[u] > 0:
                    v = u
                    break
            if v >= 0:
                break
        while v < 0 and waiting:
            u = waiting.pop()
            if live[u] > 0:
                v = u
        while v < 0 and cursor < vertex_count:
            if live[cursor] > 0:
                v = cursor
            cursor += 1
        if v < 0:
            return np.asarray(out, dtype=np.int64)


def first_use(faces: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """(faces renumbered, old index of each new vertex): vertices numbered in order of
    first use (the triangle code's "next vertex"), unused ones last."""
    flat = np.asarray(faces, dtype=np.int64).reshape(-1)
    used, at = np.unique(flat, return_index=True)
    order = used[np.argsort(at, kind="stable")]
    unused = np.setdiff1d(np.arange(vertex_count), used)
    old = np.concatenate([order, unused]).astype(np.int64)
    new = np.empty(vertex_count, dtype=np.int64)
    new[old] = np.arange(vertex_count)
    return new[flat].reshape(-1, 3), old


MAX_COPIES = 254  # copies of one position the split codes can name (a byte, 0: new)


def welded_faces(local: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """(faces on the distinct positions, the first vertex of each position) where some
    used vertices share a position (an STL: each face its own corners) and no position
    is shared more than ``MAX_COPIES`` times; else None."""
    used = np.unique(faces)
    _, first, inverse, counts = np.unique(np.asarray(local)[used], axis=0, return_index=True,
                                          return_inverse=True, return_counts=True)
    if len(first) == len(used) or counts.max() > MAX_COPIES:
        return None
    of = np.full(len(local), -1, dtype=np.int64)
    of[used] = inverse.reshape(-1)
    return of[faces], used[first]


def split_codes(corners: np.ndarray, welded: np.ndarray) -> tuple[bytes, np.ndarray]:
    """Per corner (page order), which drawn vertex of its position it is: 0 a new one
    (numbered next), k the k-th made for that position.  Returns (codes, the drawn
    vertex behind each page vertex)."""
    made: dict[int, list[int]] = {}
    out = bytearray()
    order: list[int] = []
    for v, w in zip(corners.tolist(), welded.tolist()):
        copies = made.setdefault(w, [])
        if v in copies:
            out.append(copies.index(v) + 1)
        else:
            copies.append(v)
            order.append(v)
            out.append(0)
    return bytes(out), np.asarray(order, dtype=np.int64)


def pack_mapper(packer: Packer, local: np.ndarray, indices: np.ndarray,
                normals: np.ndarray | None, tone: np.ndarray | None,
                texel: float | None = None) -> dict:
    """One mesh into ``packer`` (positions on a grid fine for ``texel``, object units);
    returns what the page needs to decode it.

    Vertices that share a position are coded once, with a split code per corner
    saying which of the position's drawn vertices it is (the page makes each its own
    normal from its faces, as natively)."""
    # The page draws every face itself, in any order: the one that codes best.
    local = np.asarray(local)
    faces = np.asarray(indices, dtype=np.int64).reshape(-1, 3)
    weld = welded_faces(local, faces) if len(faces) else None
    shared, drawn = (faces, None) if weld is None else (weld[0], faces)
    count = len(local) if weld is None else len(weld[1])
    order = fan_order(shared, count)
    coded, old = first_use(shared[order], count)
    triangles, predict, turns = code_triangles(coded)
    out: dict = {"faces": int(len(faces))}
    if weld is None:
        page_vertex = old
        points = local[old]
    else:
        assert drawn is not None  # welded: the drawn faces are kept beside the shared ones
        rows = np.arange(len(coded))[:, None]
        turn = (turns[:, None] + np.arange(3)[None]) % 3
        corners = drawn[order][rows, turn].reshape(-1)
        codes, page_vertex = split_codes(corners, coded[rows, turn].reshape(-1))
        out["splits"] = packer.add(codes)
        out["drawn"] = int(len(page_vertex))
        points = local[weld[1]][old]
    normals = None if normals is None else np.asarray(normals)[page_vertex]
    tone = None if tone is None else np.asarray(tone)[page_vertex]
    codes, low, step = quantized_positions(points, position_bits(points, texel))
    if len(predict) < len(codes):  # vertices no triangle uses: the previous one predicts
        predict = np.vstack([predict, np.full((len(codes) - len(predict), 3), -1)])
    out.update({"vertices": int(len(points)),
                "position_low": low.tolist(), "position_step": step.tolist(),
                "positions": packer.add(position_bytes(predicted_residuals(codes, predict))),
                "triangles": packer.add(triangles)})
    if normals is not None:
        out["normals"] = packer.add(octahedral(normals).tobytes())
    if tone is not None:
        t = np.asarray(tone, dtype=np.float64)
        lo, hi = float(t.min()), float(t.max())
        scale = (hi - lo) / 255.0 if hi > lo else 1.0
        q = np.rint((t - lo) / scale).astype(np.uint8)
        delta = np.diff(q.astype(np.int16), prepend=np.int16(0)).astype(np.uint8)
        out["tone"] = {"low": lo, "step": scale, **packer.add(delta.tobytes())}
    return out
