"""Which hit rule draws no bars or blotches: clamp (the paper), wrap and bisector, measured.

    python -m bench.hit_rules [--size 384] [--rules clamp wrap bisector] [--quick]

Writes bench/results/hit_rules.json and hit_rules.png; with --docs also
docs/hit_rules.png (clamp beside the default on the capsule and a CT surface).

Every mesh is drawn at T_s = 1, 2 and 3 px per texel (Property.texture_screen_size
= T_s * texture size) from three views, default light, material and texture
otherwise.  Measures, from the stippled image and the attribute pass:

* ink: the dark pixels (darkness >= 0.5) on the surface.
* components: 4-connected groups of dark pixels.  Each one's principal axes
  (eigenvectors of its pixel coordinates' covariance) give its length and
  width: the spread of its pixel centres along each axis plus one pixel.
  fill = area / (length * width).
* bar ink: pixels of components with length >= 6 T_s and width <= 2 T_s.
* blob ink: pixels of the other components with area >= 16 T_s^2 and fill > 0.7.
  (The shipped texture's own groups of dots, tiled, are at most 4 texels and
  3.2 texels long at its darkest tone, so texels mapped faithfully never form either.)
* tone error: pixels binned by the tone their intensity selects; per bin, the
  ink fraction (mean darkness) against the share of texels the texture turns
  black at that intensity (its target coverage); the pixel-weighted mean of
  |difference| over bins.  Local tone error: the same difference in a sliding
  window one texture tile wide (16 T_s px), averaged over windows that lie
  wholly on the surface.
"""

import argparse
import json
import platform
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from pystipple.render.styles import DEFAULT_HIT, HITS  # noqa: E402  (GL-free)

RESULTS = ROOT / "bench" / "results"
DOCS = ROOT / "docs"
TEXELS = (1, 2, 3)
VIEWS = ((0.0, 25.0), (40.0, 10.0), (75.0, 40.0))  # (azimuth, elevation) in degrees
BLOB_AREA, BLOB_FILL = 16.0, 0.7  # area in T_s^2 px
BAR_LENGTH, BAR_WIDTH = 6.0, 2.0  # in T_s px


# -- meshes ---------------------------------------------------------------------
def _scene_mesh(scene, structure):
    from pystipple.scene import build_scene, load_scene

    built = build_scene(load_scene(ROOT / "scenes" / f"{scene}.toml"), progress=False)
    mesh = next(b.mesh for b in built.built if b.spec.name == structure)
    return mesh, f"scenes/{scene}.toml: {structure} ({len(mesh.faces)} faces)"


def meshes(quick=False):
    """name -> (Mesh, source) for the curved surfaces of the benchmark."""
    import trimesh

    from pystipple.geometry.mesh import Mesh
    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.surfaces.decimation import decimate

    out = {}
    capsule = trimesh.creation.capsule(height=2.0, radius=0.6, count=[64, 64])
    out["capsule"] = (from_trimesh(capsule, name="capsule"), "trimesh capsule, axis z")
    torus = trimesh.creation.torus(1.0, 0.4, major_sections=96, minor_sections=48)
    torus.apply_transform(trimesh.transformations.rotation_matrix(np.radians(60), [1, 0, 0]))
    out["torus"] = (from_trimesh(torus, name="torus"), "trimesh torus 1 / 0.4, tilted 60 deg")
    out["sphere"] = (from_trimesh(trimesh.creation.icosphere(4), name="sphere"), "icosphere(4)")
    if quick:
        return out
    kidney, source = _scene_mesh("kidney", "kidney")
    out["kidney"] = (kidney, source)
    skull, source = _scene_mesh("head", "skull")
    out["skull"] = (skull, source)
    coarse = decimate(kidney, 1500)
    coarse = Mesh(coarse.vertices, coarse.faces, name="kidney-decimated")
    out["kidney-decimated"] = (coarse, f"the kidney decimated to {len(coarse.faces)} faces")
    return out


# -- measures -------------------------------------------------------------------
def components(dark):
    """(labels, area, length, width) of the 4-connected dark groups."""
    from scipy import ndimage

    labels, count = ndimage.label(dark)
    if count == 0:
        z = np.zeros(0)
        return labels, z, z, z
    rows, cols = np.nonzero(labels)
    lab = labels[rows, cols] - 1
    area = np.bincount(lab, minlength=count).astype(np.float64)
    mr = np.bincount(lab, rows, count) / area
    mc = np.bincount(lab, cols, count) / area
    dr, dc = rows - mr[lab], cols - mc[lab]
    srr = np.bincount(lab, dr * dr, count) / area
    scc = np.bincount(lab, dc * dc, count) / area
    src = np.bincount(lab, dr * dc, count) / area
    # Principal axis angle of each component (closed form for 2x2 covariance).
    angle = 0.5 * np.arctan2(2.0 * src, srr - scc)
    ca, sa = np.cos(angle)[lab], np.sin(angle)[lab]
    major = dr * ca + dc * sa
    minor = -dr * sa + dc * ca
    length = (_ptp(lab, major, count) + 1.0)
    width = (_ptp(lab, minor, count) + 1.0)
    return labels, area, np.maximum(length, width), np.minimum(length, width)


def _ptp(lab, x, count):
    hi = np.full(count, -np.inf)
    lo = np.full(count, np.inf)
    np.maximum.at(hi, lab, x)
    np.minimum.at(lo, lab, x)
    return hi - lo


def target_coverage(intensity, grey):
    """Share of texels the shader turns black at each intensity."""
    from pystipple.render.cube_mapping import TONE_TOLERANCE, clamp_intensity

    g = np.sort(grey.reshape(-1).astype(np.float64) / 255.0)
    reach = clamp_intensity(intensity) - TONE_TOLERANCE
    return 1.0 - np.searchsorted(g, reach, side="left") / g.size


def measure(image, attributes, texture, ts_texel):
    from scipy import ndimage

    from pystipple.analysis.coherence import darkness, tone_index

    mask = attributes["mask"]
    dk = darkness(image)
    dark = (dk >= 0.5) & mask
    labels, area, length, width = components(dark)
    fill = area / np.maximum(length * width, 1.0)
    bar = (length >= BAR_LENGTH * ts_texel) & (width <= BAR_WIDTH * ts_texel)
    blob = ~bar & (area >= BLOB_AREA * ts_texel ** 2) & (fill > BLOB_FILL)
    ink = float(dark.sum())
    intensity = np.where(mask, attributes["intensity"], 1.0).astype(np.float64)
    target = np.where(mask, target_coverage(intensity, texture.grey), 0.0)
    tones = tone_index(intensity, texture.tones)
    by_tone = {}
    for t in range(1, texture.tones):
        m = mask & (tones == t)
        if m.sum():
            by_tone[t] = (int(m.sum()), float(dk[m].mean()), float(target[m].mean()))
    covered = sum(c for c, _, _ in by_tone.values())
    tone_error = sum(c * abs(i - e) for c, i, e in by_tone.values()) / max(covered, 1)
    window = int(16 * ts_texel)
    box = ndimage.uniform_filter
    full = box(mask.astype(np.float64), window, mode="constant") > 1.0 - 1e-9
    local = np.abs(box(np.where(mask, dk, 0.0), window, mode="constant")
                   - box(target, window, mode="constant"))
    return {"ink": ink, "blob_ink": float(area[blob].sum()), "bar_ink": float(area[bar].sum()),
            "blobs": int(blob.sum()), "bars": int(bar.sum()), "covered": int(mask.sum()),
            "tone_error": float(tone_error), "local_tone_error":
            float(local[full].mean()) if full.any() else None,
            "by_tone": {str(t): v for t, v in by_tone.items()}}


def tilt_distortion(rule, tilts=(0, 10, 20, 30, 40, 45, 54.7)):
    """How each rule maps a tilted plane onto the cube side (float64 twin, no rendering).

    For a plane through a point near the +z side, tilted by each angle
    towards the x axis (azimuth 0) or the xy diagonal (45, the cube's
    diagonal at 54.7 degrees), the Jacobian of uv against surface length:
    ``stretch`` = its larger over its smaller singular value (1: round dots
    stay round), ``scale`` = texels per surface area relative to the untilted
    plane (1: dot density on the surface independent of tilt).
    """
    from pystipple.render.cube_mapping import side_coordinates

    out = []
    for azimuth in (0.0, 45.0):
        for tilt in tilts:
            if azimuth == 0.0 and tilt > 45.0:
                continue
            th, ph = np.radians(tilt), np.radians(azimuth)
            n = np.array([np.sin(th) * np.cos(ph), np.sin(th) * np.sin(ph), np.cos(th)])
            e1 = np.cross(n, [0.0, 1.0, 0.0] if azimuth == 0.0 else [-1.0, 1.0, 0.0])
            e1 /= np.linalg.norm(e1)
            e2 = np.cross(n, e1)
            p = np.array([0.5, 0.5, 0.9])
            h = 1e-6
            pts = np.array([p, p + h * e1, p + h * e2])
            uv, _ = side_coordinates(pts, np.tile(n, (3, 1)), 1.0, rule)
            jac = np.stack([uv[1] - uv[0], uv[2] - uv[0]], axis=1) / h
            sv = np.linalg.svd(jac, compute_uv=False)
            # None: the clamp holds uv still along one direction (a bar).
            stretch = float(sv[0] / sv[1]) if sv[1] > 1e-9 else None
            out.append({"azimuth": azimuth, "tilt": tilt, "stretch": stretch,
                        "scale": float(sv[0] * sv[1])})
    return out


def seams(attributes, rule, cube_size, offset, texture_size):
    """Neighbouring surface pixels whose texels jump: seams, per 1000 covered pixels.

    From the attribute pass and the float64 twin: a pair of 4-neighbours on
    the surface (less than 3 mean pixel footprints apart in object space) is
    a seam where the texture coordinate jumps by more than 4 times the
    image's median step between neighbours (steps measured on the tiling
    torus, in texels), or the cube side changes.  ``clamped`` is the share
    of covered pixels whose hit the clamp rule moves (0 for the wrapping rules).
    """
    from pystipple.render.cube_mapping import reference_position, side_coordinates

    m = attributes["mask"]
    p = attributes["position"].astype(np.float64)
    n = attributes["normal"].astype(np.float64)
    uv = np.full(m.shape + (2,), np.nan)
    side = np.full(m.shape, -1)
    p_c = reference_position(p[m], cube_size, offset)
    uv[m], side[m] = side_coordinates(p_c, n[m], cube_size, rule)
    raw, _ = side_coordinates(p_c, n[m], cube_size, "wrap")
    clamped = float(np.mean(np.any(np.abs(raw - uv[m]) > 1e-9, axis=-1))) if rule == "clamp" else 0.0
    steps, jumps, near = [], [], []
    for axis in (0, 1):
        a = [slice(None)] * 2
        b = [slice(None)] * 2
        a[axis], b[axis] = slice(0, -1), slice(1, None)
        a, b = tuple(a), tuple(b)
        both = m[a] & m[b]
        d = (uv[b] - uv[a])[both] * texture_size
        d = np.abs(d - texture_size * np.round(d / texture_size))
        steps.append(np.max(d, axis=-1))
        jumps.append(side[a][both] != side[b][both])
        near.append(np.linalg.norm(p[b][both] - p[a][both], axis=-1))
    step, jump, dist = np.concatenate(steps), np.concatenate(jumps), np.concatenate(near)
    same_surface = dist < 3.0 * np.median(dist)
    seam = same_surface & ((step > 4.0 * np.median(step)) | jump)
    return {"seams_per_1000": 1000.0 * float(seam.sum()) / max(int(m.sum()), 1),
            "median_step_texels": float(np.median(step)), "clamped": clamped}


def render(window, mesh, rule, ts_texel, view, texture, zoom=1.3, with_seams=False):
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.render.property import Property

    r = Renderer(texture=texture)
    actor = r.add_actor(Actor(mesh, Property(hit=rule, texture_screen_size=ts_texel * texture.size)))
    r.reset_camera()
    r.camera.azimuth(view[0])
    r.camera.elevation(view[1])
    r.camera.zoom(zoom)
    image = window.render(r)
    attributes = window.render_attributes(r)
    if not with_seams:
        return image, attributes
    from pystipple.render.cube_mapping import cube_offset

    size = actor.last_state.cube_size
    return image, attributes, seams(attributes, rule, size, cube_offset(actor.grid_shift, size),
                                    texture.size)


def measure_all(args):
    from tqdm import tqdm

    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.texture.tone_texture import default_texture

    texture = default_texture()
    shapes = meshes(args.quick)
    rows = []
    jobs = [(name, rule, ts, view) for name in shapes for ts in TEXELS for rule in args.rules
            for view in (VIEWS[:1] if args.quick else VIEWS)]
    with OffscreenWindow(args.size, args.size) as window:
        for name, rule, ts, view in tqdm(jobs, desc="renders", unit="render"):
            image, att, seam = render(window, shapes[name][0], rule, ts, view, texture,
                                      with_seams=True)
            row = measure(image, att, texture, ts)
            row.update(seam)
            row.update(mesh=name, rule=rule, texel_px=ts, azimuth=view[0], elevation=view[1])
            rows.append(row)
    summary = summarise(rows, args.rules)
    return {"texture": Path(texture.name).name, "texture_size": texture.size, "window": args.size,
            "default_rule": DEFAULT_HIT, "cpu": _cpu(), "views": VIEWS, "texel_px": TEXELS,
            "meshes": {k: v[1] for k, v in shapes.items()},
            "definitions": __doc__.split("otherwise.  Measures, ")[1].strip(),
            "goals": {"blob_share_max": 0.005, "bar_share_max": 0.01,
                      "tone_error": "no worse than clamp's"},
            "summary": summary,
            "tilt_distortion": {rule: tilt_distortion(rule) for rule in args.rules},
            "renders": rows}


def summarise(rows, rules):
    """Per rule: ink shares over all renders, and per mesh x T_s."""
    out = {}
    for rule in rules:
        mine = [r for r in rows if r["rule"] == rule]
        ink = sum(r["ink"] for r in mine)
        cells = {}
        for r in mine:
            c = cells.setdefault(f"{r['mesh']} T_s={r['texel_px']}", {"ink": 0.0, "blob_ink": 0.0,
                                                                      "bar_ink": 0.0, "tone": []})
            c["ink"] += r["ink"]
            c["blob_ink"] += r["blob_ink"]
            c["bar_ink"] += r["bar_ink"]
            c["tone"].append(r["tone_error"])
        per_cell = {k: {"blob_share": c["blob_ink"] / max(c["ink"], 1),
                        "bar_share": c["bar_ink"] / max(c["ink"], 1),
                        "tone_error": float(np.mean(c["tone"]))} for k, c in cells.items()}
        local = [r["local_tone_error"] for r in mine if r["local_tone_error"] is not None]
        out[rule] = {"blob_share": sum(r["blob_ink"] for r in mine) / max(ink, 1),
                     "bar_share": sum(r["bar_ink"] for r in mine) / max(ink, 1),
                     "worst_blob_share": max(c["blob_share"] for c in per_cell.values()),
                     "worst_bar_share": max(c["bar_share"] for c in per_cell.values()),
                     "tone_error": float(np.mean([r["tone_error"] for r in mine])),
                     "local_tone_error": float(np.mean(local)) if local else None,
                     "seams_per_1000": float(np.mean([r["seams_per_1000"] for r in mine])),
                     "clamped": float(np.mean([r["clamped"] for r in mine])),
                     "cells": per_cell}
    return out


def _cpu():
    model = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import os

    return {"model": model, "cores": os.cpu_count()}


def plot(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    summary = results["summary"]
    rules = list(summary)
    cells = list(next(iter(summary.values()))["cells"])
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    x = np.arange(len(cells))
    w = 0.8 / len(rules)
    for k, rule in enumerate(rules):
        c = summary[rule]["cells"]
        label = rule + (" (default)" if rule == results["default_rule"] else "")
        for ax, key in zip(axes, ("blob_share", "bar_share", "tone_error")):
            ax.bar(x + (k - (len(rules) - 1) / 2) * w, [100 * c[n][key] for n in cells], w,
                   label=label)
    axes[0].axhline(0.5, color="k", lw=0.8, ls="--")
    axes[1].axhline(1.0, color="k", lw=0.8, ls="--")
    axes[0].set_ylabel("ink in blobs (%)")
    axes[1].set_ylabel("ink in bars (%)")
    axes[2].set_ylabel("tone error (% coverage)")
    axes[0].set_yscale("symlog", linthresh=0.5)
    axes[1].set_yscale("symlog", linthresh=1.0)
    axes[2].set_xticks(x, [c.replace(" ", "\n").replace("-d", "-\nd") for c in cells], fontsize=7)
    axes[0].legend(fontsize=8, ncol=len(rules))
    axes[0].set_title(f"hit rules over {len(results['meshes'])} meshes, 3 views, "
                      f"{results['window']} px; dashed: goal", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def docs_figure(path, size=320):
    """Clamp beside the default rule on the capsule and the kidney, T_s = 1 and 3 px."""
    from PIL import Image, ImageDraw

    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.texture.tone_texture import default_texture

    texture = default_texture()
    shapes = meshes()
    tiles = []
    with OffscreenWindow(size, size) as window:
        for name, view in (("capsule", VIEWS[1]), ("kidney", VIEWS[0])):
            for ts in (1, 3):
                row = []
                for rule in ("clamp", DEFAULT_HIT):
                    image, _ = render(window, shapes[name][0], rule, ts, view, texture)
                    im = Image.fromarray(np.ascontiguousarray(image[..., :3]))
                    ImageDraw.Draw(im).text((6, 4), f"{name}, {ts} px/texel, --hit {rule}",
                                            fill=(200, 0, 0))
                    row.append(np.asarray(im))
                tiles.append(np.concatenate(row, axis=1))
    top = np.concatenate(tiles[:2], axis=1)
    bottom = np.concatenate(tiles[2:], axis=1)
    Image.fromarray(np.concatenate([top, bottom], axis=0)).save(path, optimize=True)


def build_parser(parser=None):
    p = parser or argparse.ArgumentParser(prog="bench.hit_rules",
                                          description=__doc__.split("\n")[0])
    p.add_argument("--size", type=int, default=384, help="window size in pixels (default 384)")
    p.add_argument("--rules", nargs="+", choices=HITS, default=list(HITS))
    p.add_argument("--quick", action="store_true", help="synthetic meshes, one view")
    p.add_argument("--out", type=Path, default=RESULTS)
    p.add_argument("--docs", action="store_true", help="also write docs/hit_rules.png")
    return p


def run(args):
    start = time.perf_counter()
    results = measure_all(args)
    results["seconds"] = round(time.perf_counter() - start, 1)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "hit_rules.json").write_text(json.dumps(results, indent=1))
    plot(results, args.out / "hit_rules.png")
    for rule, s in results["summary"].items():
        print(f"{rule:9s} blobs {100 * s['blob_share']:.2f}% (worst {100 * s['worst_blob_share']:.2f}%)"
              f"  bars {100 * s['bar_share']:.2f}% (worst {100 * s['worst_bar_share']:.2f}%)"
              f"  tone error {100 * s['tone_error']:.2f}%  local {100 * (s['local_tone_error'] or 0):.2f}%"
              f"  seams {s['seams_per_1000']:.1f}/1000 px  clamped {100 * s['clamped']:.1f}%")
    for rule, rows in results["tilt_distortion"].items():
        finite = [r["stretch"] for r in rows if r["stretch"] is not None]
        print(f"{rule:9s} tilted plane: stretch up to {max(finite):.2f}"
              f"{', and collapsed at some tilt' if len(finite) < len(rows) else ''}, texel density"
              f" x{min(r['scale'] for r in rows):.2f}..x{max(r['scale'] for r in rows):.2f}")
    if args.docs:
        docs_figure(DOCS / "hit_rules.png")
    return results


def main(argv=None):
    return run(build_parser().parse_args(argv))


if __name__ == "__main__":
    main()
