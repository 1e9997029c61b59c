"""Quality of a tone texture: persistence across a split, blue noise, coverage.

Everything works on a :class:`~pystipple.texture.tone_texture.ToneTexture`, so any
PNG texture can be measured, whichever program made it.

Conventions.  Dots are texel centres on the unit torus, ``(p + 0.5) / n``.
Tone ``t`` (1 .. tones-1) shows the dots of level ``<= t``; tone 0 is white.
After a split, coarse texel ``p = (i, j)`` covers the fine texels
``((2i + a) mod n, (2j + b) mod n)``, ``a, b in {0, 1}``: its *successors*.
"""

import math

import numpy as np

from .tone_texture import linear_ramp

# The goals of issue 3, checked at the default 16x16 / 8 tones.
GOAL_PERSISTENCE = 1.0
GOAL_PEAK = 8.0
GOAL_PEAK_MIN_DOTS = 8
GOAL_RHO = 0.6
GOAL_COVERAGE_TEXELS = 1.0


def successors(size):
    """``(size*size, 4)`` flat indices of the fine texels inside each coarse texel."""
    i, j = np.divmod(np.arange(size * size), size)
    out = [((2 * i + a) % size) * size + (2 * j + b) % size for a in (0, 1) for b in (0, 1)]
    return np.stack(out, axis=1)


def predecessors(size):
    """``(size*size, 4)`` flat indices of the coarse texels whose footprint holds each texel."""
    k, m = np.divmod(np.arange(size * size), size)
    half = size // 2
    out = [((k // 2 + a * half) % size) * size + (m // 2 + b * half) % size
           for a in (0, 1) for b in (0, 1)]
    return np.stack(out, axis=1)


def persisting(levels):
    """Boolean array: texel ``p`` is black somewhere and a successor is black by its tone."""
    lv = np.asarray(levels, dtype=np.int64).ravel()
    best = lv[successors(int(math.isqrt(lv.size)))].min(axis=1)
    return best <= lv


def hex_distance(count):
    """Nearest-neighbour distance of the densest packing of ``count`` dots on the unit torus."""
    return math.sqrt(2.0 / (math.sqrt(3.0) * count))


def nearest_distances(points):
    """Toroidal nearest-neighbour distance of each point of an ``(k, 2)`` array in [0, 1)."""
    pts = np.asarray(points, dtype=np.float64)
    d = np.abs(pts[:, None, :] - pts[None, :, :])
    d = np.minimum(d, 1.0 - d)
    dist = np.sqrt((d * d).sum(axis=2))
    np.fill_diagonal(dist, np.inf)
    return dist.min(axis=1)


def radius_stats(points):
    """Lagae and Dutre's relative radius ``rho = d_min / d_hex`` and the mean NN distance.

    Both distances are on the unit torus; ``mean_nn_rel`` is the mean over ``d_hex``.
    """
    count = len(points)
    if count < 2:
        return {"rho": None, "d_min": None, "mean_nn": None, "mean_nn_rel": None}
    nn = nearest_distances(points)
    d_hex = hex_distance(count)
    return {"rho": float(nn.min() / d_hex), "d_min": float(nn.min()),
            "mean_nn": float(nn.mean()), "mean_nn_rel": float(nn.mean() / d_hex)}


def periodogram(points, resolution):
    """``P(f) = |sum_k exp(-2 pi i f.x_k)|^2 / N`` for integer ``f`` in ``[-r/2, r/2)^2``.

    Points on a grid of ``resolution`` cells per unit repeat their spectrum
    with that period, so this window holds every distinct value.
    """
    pts = np.asarray(points, dtype=np.float64)
    f = np.fft.fftfreq(resolution, 1.0 / resolution)
    # Separable: exp(-2 pi i (fx x + fy y)) = ex[k, fx] * ey[k, fy].
    ex = np.exp(-2j * np.pi * pts[:, :1] * f[None, :])
    ey = np.exp(-2j * np.pi * pts[:, 1:] * f[None, :])
    s = ex.T @ ey
    return (np.abs(s) ** 2) / max(len(pts), 1)


def periodogram_peak(points, resolution):
    """Largest periodogram value over the non-zero frequencies (``None`` without dots)."""
    if len(points) == 0:
        return None
    p = periodogram(points, resolution)
    p[0, 0] = -np.inf
    return float(p.max())


def dot_points(mask):
    """Unit-torus centres of the black texels of a square boolean mask."""
    n = mask.shape[0]
    ij = np.argwhere(mask)
    return (ij + 0.5) / n


def split_points(mask, merge=False):
    """Dots seen while a coarse tile blends into the 2x2 patch of itself.

    The coarse tile's dots and the fine patch's dots (the texture at half
    scale, four times) together, on a grid of ``4n`` cells per unit.  With
    ``merge``, a fine dot inside the footprint of a black coarse texel is
    dropped: it is that dot, moved by under one fine texel, not a new one.
    """
    n = mask.shape[0]
    coarse = np.argwhere(mask)
    fine = np.argwhere(np.tile(mask, (2, 2)))
    if merge:
        keep = ~mask[fine[:, 0] // 2, fine[:, 1] // 2]
        fine = fine[keep]
    # Coarse centres (2p + 1) / 2n and fine centres (q + 0.5) / 2n never coincide.
    pts = np.concatenate([(coarse + 0.5) / n, (fine + 0.5) / (2 * n)])
    return pts


def _blue(points, resolution):
    stats = radius_stats(points)
    stats["peak"] = periodogram_peak(points, resolution)
    stats["dots"] = int(len(points))
    return stats


def measure(texture, ramp=None):
    """All metrics of ``texture`` as a JSON-ready dict (``ramp``: target coverage per tone)."""
    n, tones = texture.size, texture.tones
    if ramp is None:
        ramp = linear_ramp(tones)
    ramp = np.asarray(ramp, dtype=np.float64)
    lv = texture.levels.astype(np.int64)
    flat = lv.ravel()
    succ_best = flat[successors(n)].min(axis=1)
    per_tone = []
    for tone in range(1, tones):
        mask = lv <= tone
        dots = int(mask.sum())
        ok = int(np.count_nonzero(mask.ravel() & (succ_best <= tone)))
        entry = {
            "tone": tone,
            "dots": dots,
            "persistence": 1.0 if dots == 0 else ok / dots,
            "broken": dots - ok,
            "coverage": dots / lv.size,
            "target_coverage": float(ramp[tone]),
            "coverage_error_texels": float(dots - ramp[tone] * lv.size),
        }
        entry.update({k: v for k, v in _blue(dot_points(mask), n).items() if k != "dots"})
        # The fine texel grid's band: beyond it the periodogram only sees the
        # half-texel offset between the two levels' grids, not the dots.
        entry["split"] = _blue(split_points(mask), 2 * n)
        entry["split_merged"] = _blue(split_points(mask, merge=True), 2 * n)
        per_tone.append(entry)
    black = flat < tones
    persist = (succ_best <= flat) & black
    return {
        "name": texture.name,
        "size": n,
        "tones": tones,
        "ramp": [float(r) for r in ramp],
        "persistence": 1.0 if not black.any() else float(persist.sum() / black.sum()),
        "broken_dots": int(black.sum() - persist.sum()),
        "per_tone": per_tone,
    }


def goals(metrics):
    """Each goal of issue 3, per tone: value, target, met, and by how much it is missed."""
    out = []

    def add(goal, tone, value, target, met, shortfall):
        out.append({"goal": goal, "tone": tone, "value": value, "target": target,
                    "met": bool(met), "shortfall": float(max(shortfall, 0.0))})

    for t in metrics["per_tone"]:
        tone = t["tone"]
        add("persistence", tone, t["persistence"], GOAL_PERSISTENCE,
            t["persistence"] >= GOAL_PERSISTENCE, GOAL_PERSISTENCE - t["persistence"])
        if t["dots"] >= GOAL_PEAK_MIN_DOTS:
            add("peak", tone, t["peak"], GOAL_PEAK, t["peak"] <= GOAL_PEAK, t["peak"] - GOAL_PEAK)
        if t["rho"] is not None:
            add("rho", tone, t["rho"], GOAL_RHO, t["rho"] >= GOAL_RHO, GOAL_RHO - t["rho"])
        err = abs(t["coverage_error_texels"])
        add("coverage", tone, err, GOAL_COVERAGE_TEXELS, err <= GOAL_COVERAGE_TEXELS,
            err - GOAL_COVERAGE_TEXELS)
    return out


def goals_met(metrics):
    return all(g["met"] for g in goals(metrics))


def format_goals(metrics):
    """Human-readable goal report: one line per goal, naming each miss and its size."""
    lines = []
    by_goal = {}
    for g in goals(metrics):
        by_goal.setdefault(g["goal"], []).append(g)
    for name, rows in by_goal.items():
        missed = [r for r in rows if not r["met"]]
        values = " ".join(f"{r['tone']}:{r['value']:.3g}" for r in rows)
        target = rows[0]["target"]
        relation = {"persistence": ">=", "rho": ">=", "peak": "<=", "coverage": "<="}[name]
        if missed:
            worst = max(missed, key=lambda r: r["shortfall"])
            lines.append(f"{name}: MISSED at tones {[r['tone'] for r in missed]} "
                         f"(target {relation} {target:g}; worst tone {worst['tone']} "
                         f"by {worst['shortfall']:.3g}) [{values}]")
        else:
            lines.append(f"{name}: met (target {relation} {target:g}) [{values}]")
    return "\n".join(lines)
