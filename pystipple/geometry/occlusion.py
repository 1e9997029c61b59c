"""Per-vertex ambient occlusion: the cosine-weighted share of the normal's hemisphere that
some nearby part of the surface blocks within a radius.

The fast method marches a voxel occupancy grid in NumPy: per direction of a
fixed set, one boolean grid says which voxels see surface within the radius
that way (shifted copies of the occupancy OR-ed together, whole-grid
operations; further out on max-pooled coarser grids, a widening cone), and
each vertex reads it one and a half voxels off its surface.  Where the
vertices' look-up cells are few against the grid (a small structure), only
those cells are read at each shift instead: the same bits.  Cost follows
the grid more than the triangle count (300,000 triangles cost about three
times what 5,000 do), and it needs no GL context (it runs where the mesh is
prepared, before any window exists).  ``ray_occlusion`` counts exact ray-triangle hits
instead: the slow reference the tests hold the grid to.
"""

import numpy as np

from .mesh import column_bounds

DIRECTIONS = 48        # rays per vertex on the grid (half of them face away and weigh 0)
GRID = 112             # voxels along the mesh's longest side (plus the radius around it)
TOP_LEVEL = 2          # the coarsest grid a ray reads: voxels 4 fine voxels wide
RADIUS = 0.2           # occluders count within this share of the bounding-box diagonal
# A look-up cell's gathered read costs about this many voxels of a whole-grid shifted OR
# (measured on a 2-core Xeon/EPYC: 22 ns against 0.54 ns): the cheaper of the two is used.
GATHER_COST = 40


def sphere_directions(count):
    """``count`` unit vectors spread evenly over the sphere (a Fibonacci spiral), fixed."""
    k = np.arange(count) + 0.5
    z = 1.0 - 2.0 * k / count
    phi = k * np.pi * (3.0 - np.sqrt(5.0))
    r = np.sqrt(np.maximum(0.0, 1.0 - z * z))
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def default_radius(vertices):
    extent = np.ptp(np.asarray(vertices, dtype=np.float64), axis=0)
    diagonal = float(np.linalg.norm(extent))
    return RADIUS * diagonal if diagonal > 0 else 1.0


def _unit(normals):
    n = np.asarray(normals, dtype=np.float64)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.where(length > 0, n / np.where(length > 0, length, 1.0), 0.0)


def occupancy(vertices, faces, origin, voxel, shape):
    """Boolean grid of the voxels the triangles pass through (points at <= half a voxel apart)."""
    grid = np.zeros(shape, dtype=bool)
    flat = grid.reshape(-1)
    strides = np.array([shape[1] * shape[2], shape[2], 1], dtype=np.int64)
    top = np.array(shape) - 1
    # In voxel units, float32: the grid is far coarser than its rounding.
    q = ((np.asarray(vertices, dtype=np.float64) - origin) / voxel).astype(np.float32)
    t = q[faces]
    longest = np.sqrt(np.max([np.einsum("ij,ij->i", e, e) for e in
                              (t[:, 1] - t[:, 0], t[:, 2] - t[:, 1], t[:, 0] - t[:, 2])], axis=0))
    steps = np.maximum(1, np.ceil(2.0 * longest)).astype(np.int64)
    # A triangle under half a voxel samples its three corners only (the lattice of m = 1
    # is w, u, v = 1, 0, 0 and its turns, whose sums are the corners exactly): the
    # corners' cells, looked up per vertex.
    one = steps == 1
    if one.any():
        cell_of_vertex = np.clip(q.astype(np.int32), 0, top) @ strides
        flat[cell_of_vertex[np.asarray(faces)[one]].reshape(-1)] = True
    # Triangles by subdivision count, so each group samples one barycentric lattice.
    for m in np.unique(steps[~one]):
        group = t[steps == m]
        i, j = np.meshgrid(np.arange(m + 1), np.arange(m + 1), indexing="ij")
        keep = i + j <= m
        u, v = (i[keep] / m).astype(np.float32), (j[keep] / m).astype(np.float32)
        w = 1.0 - u - v
        for chunk in range(0, len(group), max(1, 2_000_000 // len(u))):
            g = group[chunk:chunk + max(1, 2_000_000 // len(u))]
            points = (w[None, :, None] * g[:, None, 0] + u[None, :, None] * g[:, None, 1]
                      + v[None, :, None] * g[:, None, 2]).reshape(-1, 3)
            cell = np.clip(points.astype(np.int32), 0, top)
            flat[cell @ strides] = True
    return grid


def _filled(grid):
    """Closed surfaces: the inside is solid too, so no ray slips through a thin diagonal wall.
    With SciPy: the free voxels whose face-connected component touches no side of the grid
    (one labelling pass; the voxels ``ndimage.binary_fill_holes`` gives, at a fifth of its
    cost on the 112-voxel grids), else ``filled_numpy`` (the same voxels)."""
    try:
        from scipy import ndimage  # the volumes extra
    except ImportError:
        return filled_numpy(grid)
    labels, count = ndimage.label(~grid)
    if count == 0:
        return grid.copy()
    outside = np.zeros(count + 1, dtype=bool)
    for axis in range(3):
        for end in (0, -1):
            outside[np.take(labels, end, axis=axis)] = True
    outside[0] = False  # label 0: the surface's own voxels
    return ~outside[labels]


def filled_numpy(grid, sweeps=64):
    """``grid`` with its enclosed free voxels set: the outside is what the grid's border
    reaches without crossing the surface, spread along x, y and z in turn (a whole run
    between two walls at once) until it stops growing."""
    outside = np.zeros_like(grid)
    for axis in range(3):
        border = [slice(None)] * 3
        for end in (0, -1):
            border[axis] = end
            outside[tuple(border)] = True
    outside &= ~grid
    count = -1
    for _ in range(sweeps):
        for axis in range(3):
            outside = _spread(outside, grid, axis)
        now = int(outside.sum())
        if now == count:
            break
        count = now
    return ~outside


def _spread(reached, walls, axis):
    """Every run of free voxels along ``axis`` that holds a reached voxel, reached."""
    r = np.moveaxis(reached, axis, -1)
    w = np.moveaxis(walls, axis, -1)
    run = np.cumsum(w, axis=-1, dtype=np.int64)  # a wall starts a new run
    line = np.arange(r.shape[0] * r.shape[1], dtype=np.int64).reshape(r.shape[:2], order="C")
    ids = (line[..., None] * (r.shape[2] + 1) + run).reshape(-1)
    any_reached = np.bincount(ids, weights=r.reshape(-1), minlength=int(ids.max()) + 1) > 0
    out = any_reached[ids].reshape(r.shape) & ~w
    return np.moveaxis(out, -1, axis)


def _seen_from(grid, cells, dirs, distances):
    """(cells, directions) bool: whether the voxel ``cells`` (flat indices into ``grid``)
    sees an occupied voxel ``t * d`` away (rounded), for ``t`` of ``distances``; a voxel
    beyond the grid is free.

    Only the look-up cells are read, not whole shifted grids (which cost the grid's size
    for every direction and distance, whatever the mesh): the grid is padded by the
    longest shift with free voxels, so each shift is one offset into its flat array.
    """
    shifts = [[tuple(int(v) for v in np.rint(t * d)) for t in distances] for d in dirs]
    reach = max((max(abs(v) for v in s) for row in shifts for s in row), default=0)
    padded = np.pad(grid, reach) if reach else grid
    flat = padded.reshape(-1)
    strides = np.array([padded.shape[1] * padded.shape[2], padded.shape[2], 1], dtype=np.int64)
    base = (np.stack(np.unravel_index(cells, grid.shape), axis=1) + reach) @ strides
    seen = np.zeros((len(cells), len(dirs)), dtype=bool)
    for k, row in enumerate(shifts):
        offsets = np.array(sorted({s for s in row if any(s)}), dtype=np.int64).reshape(-1, 3)
        if not len(offsets):
            continue
        seen[:, k] = flat[base[:, None] + (offsets @ strides)[None, :]].any(axis=1)
    return seen


def _seen_whole(grid, cells, dirs, distances):
    """What ``_seen_from`` gives, through whole shifted grids: cheaper where the look-up
    cells are many against the grid's voxels (see ``GATHER_COST``)."""
    seen = np.empty(grid.shape, dtype=bool)
    per_cell = np.empty((len(cells), len(dirs)), dtype=bool)
    for k, d in enumerate(dirs):
        seen[...] = False
        done = set()
        for t in distances:
            shift = tuple(int(v) for v in np.rint(t * d))
            if shift not in done and any(shift):
                _shifted_or(seen, grid, shift)
                done.add(shift)
        per_cell[:, k] = seen.reshape(-1)[cells]
    return per_cell


def _shifted_or(target, source, shift):
    """target |= source moved by ``shift`` voxels (target[x] sees source[x + shift])."""
    dst, src = [], []
    for s, n in zip(shift, source.shape):
        if abs(s) >= n:
            return
        dst.append(slice(max(0, -s), n - max(0, s)))
        src.append(slice(max(0, s), n - max(0, -s)))
    target[tuple(dst)] |= source[tuple(src)]


def max_pooled(grid):
    """Half the resolution: a coarse voxel is occupied when any of its eight is."""
    pad = [(0, n % 2) for n in grid.shape]
    g = np.pad(grid, pad) if any(p for _, p in pad) else grid
    out = g[0::2, 0::2, 0::2].copy()
    for i in (0, 1):
        for j in (0, 1):
            for k in (0, 1):
                if i or j or k:
                    out |= g[i::2, j::2, k::2]
    return out


def march_plan(steps, top=None):
    """(level, distances in that level's voxels) of one ray out to ``steps`` fine voxels.

    Near the start every fine voxel is sampled; further out the ray reads
    coarser max-pooled grids (level L: voxels 2**L wide) two and three of
    their voxels out, so no thin wall slips between two samples; from the
    ``top`` level on (voxels 4 wide) it steps one voxel at a time, since
    wider voxels would shade a gently curved surface by its own bulge.
    """
    top = TOP_LEVEL if top is None else top
    plan = [(0, [t for t in (1, 2, 3) if t <= steps] or [1])]
    level = 1
    while level < top and 4 * 2 ** level <= steps:
        plan.append((level, [2, 3]))
        level += 1
    size = 2 ** level
    if steps >= 2 * size:
        far = list(np.arange(2, steps / size, 1.0)) + [steps / size]
        plan.append((level, far))
    return plan


def grid_occlusion(vertices, faces, normals, radius=None, directions=DIRECTIONS, grid=GRID,
                   closed=False):
    """Ambient occlusion per vertex in [0, 1] (0: open sky) from a voxel grid, float64.

    ``closed``: the mesh bounds a solid, whose inside is filled.  Each
    vertex looks from one and a half voxels along its normal, so its own
    surface does not shade it; occluders nearer than that are missed.
    """
    p = np.asarray(vertices, dtype=np.float64)
    n = _unit(normals)
    if len(p) == 0 or len(faces) == 0:
        return np.zeros(len(p))
    radius = default_radius(p) if radius is None else float(radius)
    lo, hi = column_bounds(p)
    extent = float(np.max(hi - lo))
    voxel = max(extent, radius, 1e-300) / grid
    if not (np.isfinite(voxel) and voxel > 0 and radius > 0):
        return np.zeros(len(p))
    # Room around the mesh for the look-up offset; rays leaving the grid see open sky.
    origin = lo - 2.0 * voxel
    shape = tuple(int(v) for v in np.ceil((hi - origin) / voxel) + 3)
    occupied = occupancy(p, faces, origin, voxel, shape)
    if closed:
        occupied = _filled(occupied)
    steps = max(1.0, radius / voxel)
    plan = march_plan(steps)
    grids = [occupied]
    while len(grids) < len(plan):
        grids.append(max_pooled(grids[-1]))
    # Each level looks from one and a half of its voxels off the surface, so a coarse
    # voxel holding the vertex's own surface never shades it.  Vertices share look-up
    # voxels, so each direction is read once per voxel and spread by the cosines.
    fine = (p - origin) / voxel
    dirs = sphere_directions(directions)
    hit = np.zeros((len(p), (len(dirs) + 7) // 8), dtype=np.uint8)  # bits: one per direction
    for (level, distances), g in zip(plan, grids):
        look = np.floor(fine / 2 ** level + 1.5 * n).astype(np.int64)
        look = np.clip(look, 0, np.array(g.shape) - 1)
        cells, which = _distinct_cells(np.ravel_multi_index(look.T, g.shape), g.size)
        if GATHER_COST * len(cells) < g.size:
            per_cell = _seen_from(g, cells, dirs, distances)
        else:
            per_cell = _seen_whole(g, cells, dirs, distances)
        hit |= np.packbits(per_cell, axis=1)[which]
    return _blocked_share(n, dirs, hit)


def _distinct_cells(flat: np.ndarray, size: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(flat, return_inverse=True)`` of cell indices below ``size``, by a mark per
    cell of the grid (no sort of the vertices: the grid is small against them)."""
    marked = np.zeros(size, dtype=bool)
    marked[flat] = True
    cells = np.flatnonzero(marked)
    number = np.zeros(size, dtype=np.int64)
    number[cells] = np.arange(len(cells))
    return cells, number[flat]


def _blocked_share(n: np.ndarray, dirs: np.ndarray, hit: np.ndarray,
                   chunk: int = 16384) -> np.ndarray:
    """Per vertex, the cosine-weighted share of the directions whose bit is set in ``hit``;
    a block of vertices at a time, so the (vertices, directions) terms stay in cache."""
    out = np.zeros(len(n))
    for start in range(0, len(n), chunk):
        part = slice(start, start + chunk)
        cosine = np.maximum(n[part] @ dirs.T, 0.0).astype(np.float32)
        weight = cosine.sum(axis=1, dtype=np.float64)
        bits = np.unpackbits(hit[part], axis=1, count=len(dirs)).astype(np.float32)
        blocked = np.einsum("vd,vd->v", cosine, bits, dtype=np.float64)
        out[part] = np.where(weight > 0, blocked / np.where(weight > 0, weight, 1.0), 0.0)
    return out


def ray_occlusion(vertices, faces, normals, radius=None, directions=256, which=None,
                  offset=1e-4, chunk=4096):
    """The reference: cosine-weighted share of ``directions`` rays (over the sphere, those in
    the normal's hemisphere) hitting a triangle within ``radius``; exact intersections, slow.
    ``which``: indices of the vertices to measure (default all)."""
    p = np.asarray(vertices, dtype=np.float64)
    n = _unit(normals)
    radius = default_radius(p) if radius is None else float(radius)
    t = p[faces]
    a, e1, e2 = t[:, 0], t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    dirs = sphere_directions(directions)
    which = np.arange(len(p)) if which is None else np.asarray(which)
    out = np.zeros(len(which))
    for slot, k in enumerate(which):
        cosine = dirs @ n[k]
        rays = dirs[cosine > 0]
        c = cosine[cosine > 0]
        if len(rays) == 0:
            continue
        start = p[k] + offset * radius * n[k]
        hit = np.zeros(len(rays), dtype=bool)
        for f0 in range(0, len(faces), chunk):
            A, E1, E2 = a[f0:f0 + chunk], e1[f0:f0 + chunk], e2[f0:f0 + chunk]
            # Moller-Trumbore for every ray against every triangle of the chunk.
            pv = np.cross(rays[:, None, :], E2[None])
            det = np.einsum("rfi,fi->rf", pv, E1)
            ok = np.abs(det) > 1e-30
            inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
            s = start - A
            u = np.einsum("rfi,fi->rf", pv, s) * inv
            q = np.cross(s, E1)
            v = np.einsum("ri,fi->rf", rays, q) * inv
            dist = np.einsum("fi,fi->f", E2, q)[None] * inv
            hit |= np.any(ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (dist > 0)
                          & (dist <= radius), axis=1)
        out[slot] = float(np.sum(c * hit) / np.sum(c))
    return out
