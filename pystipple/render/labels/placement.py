"""Boundary labelling, GL-free and NumPy-only: anchors on visible pixels, labels in the margins.

Input is an actor-id image (which structure each pixel shows, -1 where
none) and one request per structure (its text's box size).  Each anchor is
the visible pixel of its structure deepest inside the structure's visible
region (the larger of its row and column runs' inner distances, so a thin
sliver never wins over a broad part).  Labels go into two columns outside
the box of the scene's drawn silhouette, one each side; a label's side
follows its anchor's x (with hysteresis, when a previous layout is given),
the labels of a side are stacked in anchor-y order by a 1-D stacking that
moves each as little as it can, and leaders that still cross are untangled
by swapping their slots (equal-height slots: each swap shortens the total
leader length, so it ends).  Where a margin is too narrow the canvas is
widened on that side (the picture keeps its pixels); labels for
which no column has room are left out, with the reason.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ...errors import InputError

SIDES = ("left", "right")
Point = tuple[float, float]
Box = tuple[float, float, float, float]  # left, top, right, bottom (pixels, y down)


@dataclass(frozen=True)
class LabelRequest:
    """One structure to label: its actor index (the id image's value), text and text box
    size in pixels (``width``, ``height``)."""

    actor: int
    text: str
    size: tuple[float, float]
    name: str = ""  # the structure's name, for reports (default: the text)

    def __post_init__(self) -> None:
        w, h = self.size
        if not (np.isfinite(w) and np.isfinite(h) and w >= 0 and h > 0):
            raise InputError(f"a text box needs a finite size, got {self.size!r}", "labels",
                             self.text)
        if not self.name:
            object.__setattr__(self, "name", self.text)


@dataclass(frozen=True)
class Label:
    """A placed label, in pixels of the (possibly widened) canvas, y down.

    Parameters
    ----------
    text : str
        What the label says.
    anchor_px : tuple of 2 float
        The point on its structure (a pixel centre), x and y in pixels.
    box_px : tuple of 4 float
        The text's box: left, top, right, bottom, in pixels.
    leader : tuple of 2 points
        The line from the box to the anchor, as (start, end), in pixels.
    side : str
        ``"left"`` or ``"right"``: the margin the label sits in.
    actor : int
        The index of the labelled actor in its renderer (-1 where unknown).
    name : str
        The structure's name, for reports.
    opacity : float
        In [0, 1]; below 1 while the label fades in or out (animations).

    Examples
    --------
    >>> from pystipple.render.labels.placement import Label
    >>> label = Label("liver", (200.5, 180.5), (10, 170, 60, 190), ((60, 180), (200.5, 180.5)))
    >>> label.as_dict()["box"]
    [10, 170, 60, 190]
    """

    text: str
    anchor_px: Point
    box_px: Box
    leader: tuple[Point, Point]
    side: str = "left"
    actor: int = -1
    name: str = ""
    opacity: float = 1.0

    def as_dict(self) -> dict[str, object]:
        return {"name": self.name, "text": self.text, "side": self.side,
                "anchor": [round(v, 2) for v in self.anchor_px],
                "box": [round(v, 2) for v in self.box_px],
                "leader": [[round(v, 2) for v in p] for p in self.leader],
                "opacity": round(self.opacity, 3)}


@dataclass(frozen=True)
class KeyLine:
    """One line of a numbers-style key (``3  Liver``), its box in canvas pixels."""

    text: str
    box_px: Box


@dataclass(frozen=True)
class LabelLayout:
    """A whole placement: the labels, the canvas they were placed for, and what was left out.

    ``offset``: the columns added on the left (how far right the picture
    moved in the canvas), ``right``: those added on the right; ``left_out``:
    structure name -> reason (not visible, no room).
    """

    labels: tuple[Label, ...]
    canvas: tuple[int, int]
    offset: int = 0
    left_out: Mapping[str, str] = field(default_factory=dict)
    key: tuple[KeyLine, ...] = ()
    right: int = 0

    @property
    def widened(self) -> bool:
        return self.offset > 0 or self.right > 0

    def as_dict(self) -> dict[str, object]:
        """What ``--json`` reports of the labels."""
        return {"canvas": list(self.canvas), "widened_by": self.offset + self.right,
                "widened_left": self.offset, "widened_right": self.right,
                "placed": [label.as_dict() for label in self.labels],
                "left_out": dict(self.left_out),
                "key": [line.text for line in self.key]}


@dataclass(frozen=True)
class Spacing:
    """Distances of the layout in pixels: ``gap`` between silhouette and column, ``pad`` to
    the picture's edge, ``between`` two stacked labels, ``hysteresis`` (a fraction of the
    silhouette's width) that an anchor must cross the middle by before its label changes
    side, ``keep`` the fraction of the deepest depth a tracked anchor may fall to before a
    new one is chosen."""

    gap: float = 8.0
    pad: float = 4.0
    between: float = 3.0
    hysteresis: float = 0.15
    keep: float = 0.3

    @classmethod
    def for_text(cls, height: float) -> Spacing:
        """Spacing that grows with the text: gaps of about half a line."""
        return cls(gap=max(4.0, 0.7 * height), pad=max(2.0, 0.35 * height),
                   between=max(1.0, 0.25 * height))


# -- anchors ---------------------------------------------------------------------------
def _row_run_depth(ids: np.ndarray) -> np.ndarray:
    """Per pixel, the distance (in pixels, >= 1) to the nearer end of its run of equal ids
    along its row; the picture's edge ends a run.  Run starts and lengths, repeated over
    the runs' pixels: a few passes over the image, no loop."""
    h, w = ids.shape
    flat = np.ascontiguousarray(ids).ravel()
    change = np.empty(flat.size, dtype=bool)
    change[0] = True
    np.not_equal(flat[1:], flat[:-1], out=change[1:])
    change[::w] = True
    starts = np.flatnonzero(change).astype(np.int32)
    lengths = np.diff(np.r_[starts, np.int32(flat.size)])
    first = np.repeat(starts, lengths)
    last = np.repeat(starts + lengths - 1, lengths)
    index = np.arange(flat.size, dtype=np.int32)
    return (np.minimum(index - first, last - index) + 1).reshape(h, w)


def inner_depth(ids: np.ndarray) -> np.ndarray:
    """How deep each pixel lies inside its region of equal ids: the smaller of its row and
    column run depths (int32).  A pure-NumPy stand-in for a distance transform: positive
    only inside, largest in the broad middle of a region."""
    ids = np.asarray(ids)
    if ids.ndim != 2:
        raise InputError(f"expected an (H, W) id image, got shape {ids.shape}", "labels", "ids")
    return np.minimum(_row_run_depth(ids), _row_run_depth(ids.T).T).astype(np.int32)


ANCHOR_SIDE = 256  # anchors are searched on every k-th pixel of a bigger picture


def choose_anchors(ids: np.ndarray, actors: Sequence[int],
                   hints: Mapping[int, Point] | None = None,
                   keep: float = Spacing.keep) -> dict[int, Point]:
    """Anchor (pixel centre, x y) of each of ``actors`` that is visible in ``ids``.

    Without a hint, the anchor is the actor's visible pixel deepest inside its
    region (``inner_depth``; the first in row order among ties).  ``hints``:
    where each anchor was (a tracked surface point's projection this frame).
    A hint is kept where the pixel under it shows its own actor at a depth of
    at least ``keep`` times the deepest one; otherwise the anchor moves to the
    nearest pixel at least half as deep as the deepest (a short step, on the
    same side).  A picture over ``ANCHOR_SIDE`` pixels is searched on the centre
    pixel of each k x k block (depths in blocks): an anchor is always one of the
    picture's own pixels, so it shows its structure.
    """
    ids = np.asarray(ids)
    if not len(actors):
        return {}
    h, w = ids.shape
    step = max(1, -(-max(h, w) // ANCHOR_SIDE))
    first = step // 2
    coarse = ids[first::step, first::step]
    depth = inner_depth(coarse)
    cw = coarse.shape[1]
    # the drawn pixels grouped by actor (a stable sort keeps each group in row order)
    drawn = np.flatnonzero(coarse.ravel() >= 0)
    owner = coarse.ravel()[drawn]
    order = np.argsort(owner, kind="stable")
    drawn, owner = drawn[order], owner[order]
    deep = depth.ravel()[drawn]
    out: dict[int, Point] = {}
    wanted = np.asarray(list(actors), dtype=np.int64)
    bounds = np.searchsorted(owner, np.r_[wanted, wanted + 1]).reshape(2, -1).T
    for actor, (lo, hi) in zip(wanted.tolist(), bounds.tolist()):
        if lo == hi:
            continue
        mine, mine_depth = drawn[lo:hi], deep[lo:hi]
        k = int(np.argmax(mine_depth))
        deepest = mine_depth[k]
        y, x = divmod(int(mine[k]), cw)
        hint = (hints or {}).get(actor)
        if hint is not None and np.all(np.isfinite(hint)):
            hx, hy = int(np.floor(hint[0])), int(np.floor(hint[1]))
            cx, cy = min(hx // step, cw - 1), min(hy // step, coarse.shape[0] - 1)
            if 0 <= hx < w and 0 <= hy < h and ids[hy, hx] == actor \
                    and coarse[cy, cx] == actor and depth[cy, cx] >= keep * deepest:
                out[actor] = (float(hint[0]), float(hint[1]))
                continue
            near = mine[mine_depth >= 0.5 * deepest]
            rows, cols = np.divmod(near, cw)
            k = int(np.argmin((cols * step + first + 0.5 - hint[0]) ** 2
                              + (rows * step + first + 0.5 - hint[1]) ** 2))
            y, x = int(rows[k]), int(cols[k])
        out[actor] = (x * step + first + 0.5, y * step + first + 0.5)
    return out


# -- stacking and leaders ----------------------------------------------------------------
def stack(desired: Sequence[float], height: float, low: float, high: float) -> np.ndarray:
    """Tops of boxes of ``height`` wanted at ``desired`` tops (ascending), moved as little as
    possible (least squares per cluster) so that none overlap and all lie in [low, high]."""
    clusters: list[list[float]] = []  # [first index, count, sum of wanted tops less offsets]
    tops: list[float] = []

    def top_of(c: list[float]) -> float:
        return min(max(c[2] / c[1], low), high - c[1] * height)

    for i, y in enumerate(desired):
        clusters.append([i, 1, float(y)])
        while len(clusters) > 1:
            prev, cur = clusters[-2], clusters[-1]
            if top_of(prev) + prev[1] * height <= top_of(cur) + 1e-9:
                break
            # merged: the later boxes sit count * height below the cluster's top
            prev[2] += cur[2] - prev[1] * height * cur[1]
            prev[1] += cur[1]
            clusters.pop()
    for c in clusters:
        top = top_of(c)
        tops.extend(top + k * height for k in range(int(c[1])))
    return np.asarray(tops, dtype=np.float64)


def segments_cross(p1: Point, p2: Point, q1: Point, q2: Point) -> bool:
    """Whether segments p1-p2 and q1-q2 cross (touching at an end point does not count)."""
    def orient(a: Point, b: Point, c: Point) -> float:
        return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])

    d1, d2 = orient(q1, q2, p1), orient(q1, q2, p2)
    d3, d4 = orient(p1, p2, q1), orient(p1, p2, q2)
    return ((d1 > 0 > d2) or (d1 < 0 < d2)) and ((d3 > 0 > d4) or (d3 < 0 < d4))


def crossings(leaders: Sequence[tuple[Point, Point]]) -> list[tuple[int, int]]:
    """Pairs (i, j) of leaders that cross."""
    return [(i, j) for i in range(len(leaders)) for j in range(i + 1, len(leaders))
            if segments_cross(*leaders[i], *leaders[j])]


def boxes_overlap(a: Box, b: Box) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def silhouette_columns(ids: np.ndarray) -> tuple[float, float] | None:
    """(left, right) pixel edges of the box of every drawn pixel, or None if none is drawn."""
    cols = np.flatnonzero(np.any(np.asarray(ids) >= 0, axis=0))
    if not len(cols):
        return None
    return float(cols[0]), float(cols[-1] + 1)


# -- the layout --------------------------------------------------------------------------
def place_labels(ids: np.ndarray, requests: Sequence[LabelRequest],
                 spacing: Spacing | None = None, *,
                 widen: bool = True,
                 hints: Mapping[int, Point] | None = None,
                 sides: Mapping[int, str] | None = None,
                 columns: tuple[float, float] | None = None,
                 key: Sequence[tuple[str, tuple[float, float]]] = ()) -> LabelLayout:
    """Place ``requests`` for the picture whose actor ids are ``ids`` ((H, W), -1: none).

    Parameters
    ----------
    ids
        Actor index per pixel, top row first.
    requests
        One per structure to label; structures not visible are left out.
    spacing
        Gaps and hysteresis (``Spacing.for_text`` of the text height by default).
    widen
        Widen the canvas on the side where a margin is too narrow; without,
        labels that do not fit are left out.
    hints
        Anchors to keep where still valid (actor -> x, y; see ``choose_anchors``).
    sides
        Each actor's side in the previous frame: kept unless its anchor crossed
        the middle by more than the hysteresis.
    columns
        The x edges the label columns keep clear of (default: the silhouette's box);
        an animation gives one box for all its frames.
    key
        Lines of a key (numbers style) with their sizes, set right of the right column.

    Returns
    -------
    LabelLayout
        Labels in canvas pixels, the canvas, and what was left out.
    """
    ids = np.asarray(ids)
    if spacing is None:
        text_h = max((r.size[1] for r in requests), default=12.0)
        spacing = Spacing.for_text(text_h)
    anchors = choose_anchors(ids, [r.actor for r in requests], hints, spacing.keep)
    extent = columns if columns is not None else silhouette_columns(ids)
    return arrange(anchors, requests, (ids.shape[1], ids.shape[0]), extent, spacing,
                   widen=widen, sides=sides, key=key)


def arrange(anchors: Mapping[int, Point], requests: Sequence[LabelRequest],
            size: tuple[int, int], extent: tuple[float, float] | None, spacing: Spacing, *,
            widen: bool = True, sides: Mapping[int, str] | None = None,
            key: Sequence[tuple[str, tuple[float, float]]] = ()) -> LabelLayout:
    """The labels of ``requests`` whose anchors are ``anchors`` (actor -> x, y; the others
    are not visible) in a ``size`` (W, H) picture, in columns clear of the x range
    ``extent``; ``place_labels`` without the anchor search (see it for the rest)."""
    width_px, height_px = size
    left_out: dict[str, str] = {}
    visible = []
    for r in requests:
        if r.actor in anchors:
            visible.append(r)
        else:
            left_out[r.name] = "not visible"
    if not visible or extent is None:
        return LabelLayout((), (width_px, height_px), 0, left_out)
    x_low, x_high = extent
    middle = 0.5 * (x_low + x_high)
    band = spacing.hysteresis * max(x_high - x_low, 1.0)

    def natural(r: LabelRequest) -> str:
        return "left" if anchors[r.actor][0] < middle else "right"

    side_of: dict[int, str] = {}
    for r in visible:
        before = (sides or {}).get(r.actor)
        x = anchors[r.actor][0]
        if before == "left" and x < middle + band or before == "right" and x > middle - band:
            side_of[r.actor] = before
        else:
            side_of[r.actor] = natural(r)
    slot = max(r.size[1] for r in visible) + spacing.between
    low, high = spacing.pad, height_px - spacing.pad
    capacity = max(int((high - low) // slot), 0)
    # too many on one side: the anchors nearest the middle go over, then the smallest go
    for side, other in (("left", "right"), ("right", "left")):
        on = sorted((r for r in visible if side_of[r.actor] == side),
                    key=lambda r: abs(anchors[r.actor][0] - middle))
        while len(on) > capacity:
            r = on.pop(0)
            if sum(1 for v in visible if side_of[v.actor] == other) < capacity:
                side_of[r.actor] = other
            else:
                left_out[r.name] = "no room"
                visible = [v for v in visible if v is not r]
    # A kept side whose leader crosses the other side's goes back to its natural side.  Two
    # natural sides' leaders lie either side of the middle and cannot cross, and a side
    # changes only to its natural one, so this ends within one pass per label.
    by_actor = {r.actor: r for r in visible}
    for _ in range(len(visible) + 1):
        placed = _columns(visible, anchors, side_of, slot, low, high, x_low, x_high, spacing)
        by_side = {s: [p for p in placed if p.side == s] for s in SIDES}
        # of a crossing pair, the label whose anchor lies further past the middle goes
        # back (one at a time: the other may then be free)
        unnatural = [p for a in by_side["left"] for b in by_side["right"]
                     if segments_cross(*a.leader, *b.leader)
                     for p in (a, b) if side_of[p.actor] != natural(by_actor[p.actor])]
        if not unnatural:
            break
        worst = max(unnatural, key=lambda p: abs(anchors[p.actor][0] - middle))
        side_of[worst.actor] = natural(by_actor[worst.actor])
    widths = {s: max((p.box_px[2] - p.box_px[0] for p in placed if p.side == s), default=0.0)
              for s in SIDES}
    key_width = max((size[0] for _, size in key), default=0.0)
    need_left = spacing.pad + widths["left"] + spacing.gap - x_low if widths["left"] else 0.0
    right_room = widths["right"] + (spacing.gap if widths["right"] else 0.0) \
        + (key_width + spacing.gap if key else 0.0)
    need_right = x_high + right_room + spacing.pad - width_px if right_room else 0.0
    # each side widened as far as it needs: a long key or long names on one side do not
    # widen the other
    offset = int(np.ceil(max(need_left, 0.0)))
    right = int(np.ceil(max(need_right, 0.0)))
    if (offset or right) and not widen:
        offset = right = 0

        def fits(p: Label) -> bool:
            return p.box_px[0] >= 0 and p.box_px[2] <= width_px

        # a label with no room on its side goes over where it fits there, the other side
        # has a free slot, and no leaders cross
        for p in [p for p in placed if not fits(p)]:
            other = "right" if p.side == "left" else "left"
            if sum(1 for v in side_of.values() if v == other) >= capacity:
                continue
            trial = {**side_of, p.actor: other}
            again = _columns(visible, anchors, trial, slot, low, high, x_low, x_high, spacing)
            kept = [q for q in again if fits(q)]
            if any(q.actor == p.actor for q in kept) and not crossings([q.leader for q in kept]):
                side_of, placed = trial, again
        for p in placed:  # what does not fit is left out
            if not fits(p):
                left_out[p.name] = "no room"
        placed = [p for p in placed if p.name not in left_out]
    labels = tuple(shifted(p, offset) for p in placed)
    key_lines = _key_lines(key, x_high + offset + (widths["right"] + 2 * spacing.gap
                                                    if widths["right"] else spacing.gap),
                           low, high, slot)
    if key_lines and max(k.box_px[2] for k in key_lines) > width_px + offset + right:
        # not widened: the key goes into the left margin, past the left column, or out
        left_edge = x_low - spacing.gap - (widths["left"] + spacing.gap if widths["left"] else 0)
        key_lines = _key_lines(key, spacing.pad, low, high, slot)
        if max(k.box_px[2] for k in key_lines) > left_edge:
            key_lines, left_out = (), {**left_out, "(key)": "no room"}
    return LabelLayout(labels, (width_px + offset + right, height_px), offset, left_out,
                       key_lines, right)


FORCED_CHANGE = 1e9  # a second change costs this: made only where frames force it


def steady_sides(frames: Sequence[Mapping[int, Point]], extent: tuple[float, float],
                 change_cost: float | None = None,
                 forced: Sequence[Mapping[int, str]] | None = None) -> list[dict[int, str]]:
    """Each actor's side in each of a sequence's ``frames`` (actor -> anchor), changing
    at most once over the whole sequence where it can: the sides with the least total
    leader length (anchor to column edge, summed over the frames that show the actor),
    the first change costing ``change_cost`` pixels (default: the width of ``extent``)
    so that it has to pay for itself, each further one ``FORCED_CHANGE``.  ``forced``:
    per frame, sides some actors must take there (a placement found the other side's
    leader crossing)."""
    x_low, x_high = extent
    cost = (x_high - x_low) if change_cost is None else change_cost
    out: list[dict[int, str]] = [{} for _ in frames]
    for actor in sorted({a for f in frames for a in f}):
        shown = [k for k, f in enumerate(frames) if actor in f]
        x = np.array([frames[k][actor][0] for k in shown])
        length = np.stack([x - x_low, x_high - x], axis=1)  # per frame: left, right
        for i, k in enumerate(shown):
            must = (forced[k] if forced is not None else {}).get(actor)
            if must is not None:
                length[i, SIDES.index(must) ^ 1] = np.inf
        # Viterbi over (side, changes so far: 0, 1, more)
        total = np.full((len(shown), 2, 3), np.inf)
        back = np.zeros((len(shown), 2, 3, 2), dtype=np.int64)
        total[0, :, 0] = length[0]
        for i in range(1, len(shown)):
            for side in range(2):
                for used in range(3):
                    stay = total[i - 1, side, used]
                    if used == 0:
                        move, step, came = np.inf, 0.0, (0, 0)
                    else:
                        came = (side ^ 1, used - 1) if used == 1 else \
                            min(((side ^ 1, 1), (side ^ 1, 2)), key=lambda c: total[i - 1][c])
                        step = cost if used == 1 else FORCED_CHANGE
                        move = total[i - 1][came] + step
                    if stay <= move:
                        total[i, side, used] = stay + length[i, side]
                        back[i, side, used] = (side, used)
                    else:
                        total[i, side, used] = move + length[i, side]
                        back[i, side, used] = came
        at, now = divmod(int(np.argmin(total[-1])), 3)  # (side, changes) of the best end
        for i in range(len(shown) - 1, -1, -1):
            out[shown[i]][actor] = SIDES[at]
            at, now = (int(v) for v in back[i, at, now])
    return out


def _columns(visible: Sequence[LabelRequest], anchors: Mapping[int, Point],
             side_of: Mapping[int, str], slot: float, low: float, high: float,
             x_low: float, x_high: float, spacing: Spacing) -> list[Label]:
    """The labels of each side stacked by anchor y, their crossing leaders untangled; x in
    the unwidened picture (the left column may start below 0)."""
    out: list[Label] = []
    for side in SIDES:
        on = sorted((r for r in visible if side_of[r.actor] == side),
                    key=lambda r: (anchors[r.actor][1], anchors[r.actor][0]))
        if not on:
            continue
        centres = [anchors[r.actor][1] for r in on]
        tops = stack([c - 0.5 * slot for c in centres], slot, low, high)
        edge = x_low - spacing.gap if side == "left" else x_high + spacing.gap

        def leader(i: int, top: float) -> tuple[Point, Point]:
            return (edge, top + 0.5 * slot), anchors[on[i].actor]

        order = list(range(len(on)))  # order[i]: the slot label i sits in
        for _ in range(len(on) ** 2 + 1):
            lines = [leader(i, tops[order[i]]) for i in range(len(on))]
            pairs = crossings(lines)
            if not pairs:
                break
            i, j = pairs[0]
            order[i], order[j] = order[j], order[i]
        for i, r in enumerate(on):
            top = float(tops[order[i]])
            w, h = r.size
            y0 = top + 0.5 * (slot - h)
            box = (edge - w, y0, edge, y0 + h) if side == "left" else (edge, y0, edge + w, y0 + h)
            start = (edge + 0.5 * spacing.between, top + 0.5 * slot) if side == "left" \
                else (edge - 0.5 * spacing.between, top + 0.5 * slot)
            out.append(Label(r.text, anchors[r.actor], box, (start, anchors[r.actor]), side,
                             r.actor, r.name))
    return out


def shifted(label: Label, dx: float) -> Label:
    """``label`` moved ``dx`` pixels right (on a canvas widened by ``dx`` on the left)."""
    if not dx:
        return label
    (sx, sy), (ax, ay) = label.leader
    left, top, right, bottom = label.box_px
    return replace(label, anchor_px=(label.anchor_px[0] + dx, label.anchor_px[1]),
                   box_px=(left + dx, top, right + dx, bottom),
                   leader=((sx + dx, sy), (ax + dx, ay)))


def _key_lines(key: Sequence[tuple[str, tuple[float, float]]], x: float, low: float,
               high: float, slot: float) -> tuple[KeyLine, ...]:
    """Key lines top down from ``low``, in further columns where one is full."""
    out = []
    per_column = max(int((high - low) // slot), 1)
    width = max((size[0] for _, size in key), default=0.0)
    for i, (text, (w, h)) in enumerate(key):
        column, row = divmod(i, per_column)
        left = x + column * (width + slot)
        top = low + row * slot + 0.5 * (slot - h)
        out.append(KeyLine(text, (left, top, left + w, top + h)))
    return tuple(out)
