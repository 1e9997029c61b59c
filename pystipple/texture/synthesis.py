"""Generators of tone textures: Bayer, void-and-cluster, and a self-similar annealer.

The self-similar generator ("self-similar", the default) builds the tones
one at a time, each keeping the dots of the brighter ones, and anneals each
tone's new dots: a move exchanges a new dot with a candidate texel, so the
tone ramp is met exactly and tone nesting comes free.  A tone's energy is
Gaussian repulsion sized to its dot spacing, a hard core that keeps ``rho``
above its goal, a hinge on periodogram values (no lattice peaks), and a
penalty for every new dot without a black successor.  The penalties start
soft and end hard, and a last zero-temperature sweep tries every move.

Why this can work at all: the successors of ``(i, j)`` are ``(2i + a, 2j + b)``
mod ``n``, which on each axis drops the top bit of the index and appends a
free bit.  So persistence asks each tone's dot set to be closed in a
product of two de Bruijn graphs: each dot needs one of four successors,
which one is free, and the successors of nearby dots lie far apart.  That
leaves room for blue noise, unlike a greedy dot-by-dot order, which must
start from a dot that is its own successor and grows lattices from it.
Annealing a whole tone at once escapes that; building tone by tone (in the
order of :func:`stage_order`) keeps each search small.
"""

import dataclasses
import math

import numpy as np

from ..errors import InputError
from .metrics import hex_distance, predecessors, successors
from .tone_texture import NEVER, ToneTexture, bayer_texture, levels_from_ranks, linear_ramp

SIZES = (4, 8, 16, 32, 64)


def _check(size, tones):
    if size not in SIZES:
        raise InputError(f"the size must be one of {', '.join(map(str, SIZES))}, got {size}",
                         "texture", "size")
    if not 2 <= tones <= 255:
        raise InputError(f"tones must lie in [2, 255], got {tones}", "texture", "tones")


def _offsets(size):
    """Toroidal distance (texels) from texel 0 to every texel, as an ``n x n`` table."""
    d = np.minimum(np.arange(size), size - np.arange(size)).astype(np.float64)
    return np.sqrt(d[:, None] ** 2 + d[None, :] ** 2)


def _gaussian_field(mask, sigma):
    """Sum of toroidal Gaussians centred on the True texels (by FFT: exact on the torus)."""
    kernel = np.exp(-_offsets(mask.shape[0]) ** 2 / (2.0 * sigma * sigma))
    return np.real(np.fft.ifft2(np.fft.fft2(mask.astype(np.float64)) * np.fft.fft2(kernel)))


def void_and_cluster_ranks(size, seed=0, sigma=1.5, start=0.1):
    """Ulichney's void-and-cluster ranks ``0 .. n*n - 1`` (rank 0 turns black first)."""
    n2 = size * size
    rng = np.random.default_rng(seed)
    kernel = np.exp(-_offsets(size) ** 2 / (2.0 * sigma * sigma)).ravel()

    def shifted(p):
        # Kernel centred on flat texel p.
        return np.roll(kernel.reshape(size, size), divmod(p, size), axis=(0, 1)).ravel()

    ones = max(1, int(round(start * n2)))
    mask = np.zeros(n2, dtype=bool)
    mask[rng.choice(n2, ones, replace=False)] = True
    field = _gaussian_field(mask.reshape(size, size), sigma).ravel()
    # Relocate the tightest cluster into the largest void until they coincide.
    for _ in range(10 * n2):
        cluster = int(np.argmax(np.where(mask, field, -np.inf)))
        mask[cluster] = False
        field -= shifted(cluster)
        void = int(np.argmin(np.where(mask, np.inf, field)))
        mask[void] = True
        field += shifted(void)
        if void == cluster:
            break
    ranks = np.empty(n2, dtype=np.int64)
    proto, proto_field = mask.copy(), field.copy()
    # Phase 1: rank the prototype's dots by removing the tightest cluster.
    for rank in range(ones - 1, -1, -1):
        cluster = int(np.argmax(np.where(mask, field, -np.inf)))
        ranks[cluster] = rank
        mask[cluster] = False
        field -= shifted(cluster)
    # Phases 2 and 3: fill the largest void (with a linear filter the
    # minority-pixel rule past one half picks the same texel).
    mask, field = proto, proto_field
    for rank in range(ones, n2):
        void = int(np.argmin(np.where(mask, np.inf, field)))
        ranks[void] = rank
        mask[void] = True
        field += shifted(void)
    return ranks.reshape(size, size)


def void_and_cluster(size=16, tones=8, seed=0, ramp=None, progress=False):
    """Plain void-and-cluster texture: good blue noise, no persistence rule."""
    _check(size, tones)
    ramp = linear_ramp(tones) if ramp is None else np.asarray(ramp)
    levels = levels_from_ranks(void_and_cluster_ranks(size, seed), ramp)
    return ToneTexture.from_levels(levels, tones, name=f"void-and-cluster-{size}-seed{seed}")


def bayer(size=16, tones=8, seed=0, ramp=None, progress=False):
    """Ordered-dither texture: persistent but a regular lattice (``seed`` is unused)."""
    _check(size, tones)
    if ramp is None:
        return bayer_texture(size, tones)
    from .tone_texture import bayer_matrix

    levels = levels_from_ranks(bayer_matrix(size), np.asarray(ramp))
    return ToneTexture.from_levels(levels, tones, name=f"bayer-{size}")


class _Stage:
    """One tone's annealing: place that tone's new dots among the candidate texels.

    Brighter tones are fixed; a move exchanges one new dot with one
    candidate texel, so the dot count stays exact.  Energy: Gaussian
    repulsion over the tone's dots, ``core`` per pair closer than the hard
    core, a hinge on periodogram values above ``peak_cap``, and ``lam`` per
    new dot without a black successor.
    """

    def __init__(self, level, size, tone, free_level, params):
        self.n, self.n2 = size, size * size
        self.tone, self.free = tone, free_level
        self.level = level
        self.succ = successors(size).tolist()
        self.pred = predecessors(size).tolist()
        count = sum(1 for v in level if v <= tone)
        self.count = count
        dist = _offsets(size)
        spacing = math.sqrt(self.n2 / count)
        gauss = np.exp(-dist ** 2 / (2.0 * (params["alpha"] * spacing) ** 2))
        core = np.zeros_like(gauss)
        if count >= 2:
            core = (dist < params["rho_core"] * size * hex_distance(count) - 1e-9) * 1.0
        self.tables = np.stack([gauss, core])
        self.flat = [gauss.ravel().tolist(), core.ravel().tolist()]
        mask = (np.array(level) <= tone).reshape(size, size).astype(np.float64)
        spec = np.fft.fft2(mask)
        self.fields = np.stack([np.real(np.fft.ifft2(spec * np.fft.fft2(t))).ravel()
                                for t in self.tables])
        self.field_lists = self.fields.tolist()
        # Spectrum of the tone's dots at every integer frequency of the window.
        # Separable waves: exp(-2 pi i (f.x)) = axis[i, fx] * axis[j, fy].
        f = np.fft.fftfreq(size, 1.0 / size)
        self.axis = np.exp(-2j * np.pi * np.outer(np.arange(size), f) / size)
        self.nonzero = np.ones((size, size), dtype=bool)
        self.nonzero[0, 0] = False
        dots = np.argwhere(mask > 0)
        self.spectrum = self.axis[dots[:, 0]].T @ self.axis[dots[:, 1]]
        self.peak_cap, self.peak_weight = params["peak_cap"], params["peak_weight"]
        self.peak_energy = self._peak_energy(self.spectrum)

    def _peak_energy(self, spectrum):
        if self.peak_weight == 0.0:
            return 0.0
        s = spectrum[self.nonzero]
        over = (s.real ** 2 + s.imag ** 2) / self.count - self.peak_cap
        over = over[over > 0]
        return self.peak_weight * float((over * over).sum())

    def violation(self, x):
        lx = self.level[x]
        if lx > self.tone:
            return 0
        lv, s = self.level, self.succ[x]
        return 1 if min(lv[s[0]], lv[s[1]], lv[s[2]], lv[s[3]]) > lx else 0

    def local_violation(self, p, q):
        xs = set(self.pred[p]) | set(self.pred[q]) | {p, q}
        return sum(self.violation(x) for x in xs)

    def move(self, p, q, lam, core, temp, u):
        """Try moving dot ``p`` to candidate ``q``; True when accepted."""
        n = self.n
        qi, qj = divmod(q, n)
        pi, pj = divmod(p, n)
        off = ((qi - pi) % n) * n + (qj - pj) % n
        (fg, fc), (tg, tc) = self.field_lists, self.flat
        delta = (fg[q] - tg[off] - fg[p] + tg[0]) + core * (fc[q] - tc[off] - fc[p] + tc[0])
        before = self.local_violation(p, q)
        lv = self.level
        lv[p], lv[q] = self.free, self.tone
        delta += lam * (self.local_violation(p, q) - before)
        spectrum = None
        if self.peak_weight:
            ax = self.axis
            spectrum = self.spectrum + (np.outer(ax[qi], ax[qj]) - np.outer(ax[pi], ax[pj]))
            peak = self._peak_energy(spectrum)
            delta += peak - self.peak_energy
        if delta <= 0 or u < math.exp(-delta / temp):
            self.fields += (np.roll(self.tables, (qi, qj), axis=(1, 2))
                            - np.roll(self.tables, (pi, pj), axis=(1, 2))).reshape(2, -1)
            self.field_lists = self.fields.tolist()
            if spectrum is not None:
                self.spectrum, self.peak_energy = spectrum, peak
            return True
        lv[p], lv[q] = self.tone, self.free
        return False


def _fill_voids(level, size, tone, free_level, count, alpha):
    """Start a stage: give ``count`` free texels the tone, each in the largest void."""
    lv = np.array(level).reshape(size, size)
    mask = lv <= tone
    sigma = alpha * math.sqrt(size * size / max(int(mask.sum()) + count, 1))
    field = _gaussian_field(mask, sigma).ravel()
    kernel = np.exp(-_offsets(size) ** 2 / (2.0 * sigma * sigma))
    for _ in range(count):
        open_ = np.array(level) == free_level
        void = int(np.argmin(np.where(open_, field, np.inf)))
        level[void] = tone
        field += np.roll(kernel, divmod(void, size), axis=(0, 1)).ravel()


def _anneal_stage(stage, rng, iterations, params, bar):
    tone, free = stage.tone, stage.free
    dots = [x for x in range(stage.n2) if stage.level[x] == tone]
    open_ = [x for x in range(stage.n2) if stage.level[x] == free]
    if not dots or not open_:
        return
    pick_dot = rng.integers(0, len(dots), size=iterations).tolist()
    pick_open = rng.integers(0, len(open_), size=iterations).tolist()
    uniform = rng.random(iterations).tolist()
    t0, t1 = params["t0"], params["t1"]
    lam0, lam1 = params["lam0"], params["lam1"]
    core0, core1 = params["core0"], params["core_weight"]
    update = max(iterations // 50, 1)
    # Both penalties start soft, so dots can pass each other and
    # successors can move, and end hard (geometric schedules).
    for k in range(iterations):
        frac = k / max(iterations - 1, 1)
        temp = t0 * (t1 / t0) ** frac
        lam = lam0 * (lam1 / lam0) ** frac
        core = core0 * (core1 / core0) ** frac
        a, b = pick_dot[k], pick_open[k]
        if stage.move(dots[a], open_[b], lam, core, temp, uniform[k]):
            dots[a], open_[b] = open_[b], dots[a]
        if bar is not None and (k + 1) % update == 0:
            bar.update(update / iterations)  # the bar counts tone levels
    # Zero temperature: sweep every move (a sample of them on big
    # textures) until none lowers the energy.
    total = len(dots) * len(open_)
    for _ in range(params["sweeps"]):
        changed = False
        moves = range(total)
        if total > SWEEP_LIMIT:
            moves = rng.choice(total, SWEEP_LIMIT, replace=False).tolist()
        for k in moves:
            a, b = divmod(k, len(open_))
            if stage.move(dots[a], open_[b], lam1, core1, 1e-12, 1.0):
                dots[a], open_[b] = open_[b], dots[a]
                changed = True
        if not changed:
            break


SWEEP_LIMIT = 20000

DEFAULTS = {"alpha": 0.5, "rho_core": 0.6, "core0": 0.5, "core_weight": 10.0, "peak_cap": 5.0,
            "peak_weight": 0.5, "t0": 0.5, "t1": 0.005, "lam0": 0.5, "lam1": 30.0, "sweeps": 3}


def _stage_score(level, size, tone):
    """Misses of the goals at one tone: (dots without successor, rho short, peak over)."""
    from .metrics import GOAL_PEAK, GOAL_PEAK_MIN_DOTS, GOAL_RHO, dot_points, \
        periodogram_peak, radius_stats

    lv = np.array(level)
    mask = (lv <= tone).reshape(size, size)
    best = lv[successors(size)].min(axis=1)
    broken = int(np.count_nonzero((lv <= tone) & (best > lv)))
    pts = dot_points(mask)
    rho = radius_stats(pts)["rho"]
    short = 0.0 if rho is None else max(GOAL_RHO - rho, 0.0)
    over = 0.0
    if len(pts) >= GOAL_PEAK_MIN_DOTS:
        over = max(periodogram_peak(pts, size) - GOAL_PEAK, 0.0)
    return (broken, round(short, 9), round(over, 9))


def stage_order(counts, size, rho_core):
    """Order in which to build the tones (each ``counts[t]`` dots, tone 0 white).

    On a texel grid the hard core ``rho_core * d_hex`` only matters through
    the smallest squared distance it allows, so tones fall into classes of
    equal exclusion.  Within a class the densest tone is the hard one to
    pack (a random fill jams near one third coverage under 4-neighbour
    exclusion), so it is built first and the class's brighter tones are
    then chosen as nested subsets of it, inheriting its spacing.
    """
    squares = sorted({a * a + b * b for a in range(size) for b in range(size)} - {0})

    def exclusion(tone):
        if counts[tone] < 2:
            return squares[-1]
        core = rho_core * size * hex_distance(int(counts[tone]))
        return next((d for d in squares if d >= core * core - 1e-9), squares[-1])

    order = []
    dark = [t for t in range(1, len(counts))]
    for cls in sorted({exclusion(t) for t in dark}, reverse=True):
        members = [t for t in dark if exclusion(t) == cls]
        order += [members[-1]] + members[:-1]
    return order


def self_similar(size=16, tones=8, seed=0, ramp=None, progress=True, iterations=None, retries=2,
                 restarts=None, **params):
    """Self-similar tonal texture: tone by tone, by annealing (see the module notes).

    Each tone keeps the dots of the brighter ones (:class:`_Stage`); the
    order of the tones is :func:`stage_order`.  A run that misses a goal is
    started again from a new seed drawn from ``seed`` (up to ``restarts``
    more times) and the best run is kept, so the result is deterministic
    for a given ``seed``; ``restarts`` defaults to 3 up to 16x16 (where the
    goals are set) and 0 above.  ``iterations`` (proposals per stage) defaults to
    200 per texel; ``retries`` reruns a stage that misses a goal at its tone.
    """
    from .metrics import goals, measure

    _check(size, tones)
    unknown = set(params) - set(DEFAULTS)
    if unknown:
        raise TypeError(f"unknown parameters {sorted(unknown)}")
    params = {**DEFAULTS, **params}
    ramp = linear_ramp(tones) if ramp is None else np.asarray(ramp, dtype=np.float64)
    counts = np.round(ramp * size * size).astype(int)
    if len(ramp) != tones or counts[0] != 0 or np.any(np.diff(counts) < 0):
        raise InputError("the ramp must have one entry per tone, start at 0 and never fall",
                         "texture", "ramp")
    if iterations is None:
        iterations = 200 * size * size
    if restarts is None:
        restarts = 3 if size <= 16 else 0
    streams = np.random.SeedSequence(seed).spawn(restarts + 1)
    bar = None
    if progress:
        from ..files.progress import progress_bar

        # counted in tone levels (a move is a 200*size^2-th of one): no 358,400-step count
        bar = progress_bar(total=tones - 1, desc=f"self-similar {size}x{size}", unit="level",
                           bar_format="{l_bar}{bar}| [{elapsed}<{remaining}]")
    best = None
    try:
        for run, stream in enumerate(streams):
            if bar is not None and run:
                bar.reset()
                bar.set_description(f"self-similar {size}x{size} (restart {run})")
            level = _build(size, tones, counts, np.random.default_rng(stream), iterations,
                           retries, params, bar)
            levels = np.array(level, dtype=np.int32).reshape(size, size)
            levels[levels >= tones] = NEVER
            tex = ToneTexture.from_levels(levels, tones, name=f"self-similar-{size}-seed{seed}")
            missed = [g for g in goals(measure(tex, ramp)) if not g["met"]]
            score = (len(missed), sum(g["shortfall"] for g in missed))
            if best is None or score < best[0]:
                best = (score, tex, run)
            if not missed:
                break
    finally:
        if bar is not None:
            bar.close()
    return dataclasses.replace(best[1], restarts=best[2])


def _build(size, tones, counts, rng, iterations, retries, params, bar):
    """One run of the stages; returns the internal level list (``tones`` = never)."""
    level = [tones] * (size * size)
    order = stage_order(counts, size, params["rho_core"])
    built = []
    for tone in order:
        lower = max([t for t in built if t < tone], default=0)
        upper = min([t for t in built if t > tone], default=tones)
        new = int(counts[tone] - counts[lower])
        if not built:
            # Seeded random start of the first stage.
            for x in rng.choice(size * size, size=new, replace=False).tolist():
                level[x] = tone
        else:
            _fill_voids(level, size, tone, upper, new, params["alpha"])
        built.append(tone)
        if not new:
            if bar is not None:
                bar.update(1)
            continue
        # A stage that misses a goal at its tone is run again from the
        # same start with fresh random moves; the best attempt is kept.
        start, best = list(level), None
        for attempt in range(retries + 1):
            trial = list(start)
            stage = _Stage(trial, size, tone, upper, params)
            _anneal_stage(stage, rng, iterations, params, bar if attempt == 0 else None)
            score = _stage_score(trial, size, tone)
            if best is None or score < best[0]:
                best = (score, trial)
            if score == (0, 0.0, 0.0):
                break
        level[:] = best[1]
    return level


METHODS = {
    "self-similar": self_similar,
    "bayer": bayer,
    "void-and-cluster": void_and_cluster,
}
DEFAULT_METHOD = "self-similar"


def texture_by_name(name):
    """The renderer's textures by name: the shipped default or a comparison.

    ``"self-similar"`` (or ``"default"``) is the shipped PNG made by this
    module; ``"bayer"`` and ``"void-and-cluster"`` (seed 0) are the
    alternatives, at the same 16x16 size and 8 tones.
    """
    from .tone_texture import default_texture

    if name in ("default", DEFAULT_METHOD):
        return default_texture()
    return generate(name, size=16, tones=8, seed=0, progress=False)


def generate(method=DEFAULT_METHOD, size=16, tones=8, seed=0, ramp=None, progress=True, **options):
    """Texture made by the named method (see ``METHODS``)."""
    try:
        make = METHODS[method]
    except KeyError:
        raise InputError(f"unknown method {method!r} (one of {', '.join(METHODS)})",
                         "texture", "method") from None
    return make(size=size, tones=tones, seed=seed, ramp=ramp, progress=progress, **options)
