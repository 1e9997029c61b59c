"""Levels of detail on the head CT's skin at marching-cubes step 1: faces, image error, speed.

For each epsilon (``--lod`` in pixels) and LOD off, at 512 x 512 from the
head scene's view (anterior, azimuth 30, elevation 10), stippled and shaded:

* faces drawn (the level the choice picks, and its projected error);
* dots within 1 px: the share of the full-mesh render's dots (4-connected
  groups at least half dark, ``analysis.coherence.find_dots``) that have a
  dot of the LOD render within 1 px per axis;
* silhouette: pixels whose coverage (the attribute pass's mask) differs,
  over the pixels the full mesh covers;
* tone error: mean absolute difference of the shaded images on covered pixels;
* seconds of a 36-frame turn (``render_sequence``, 10 degrees a frame, as
  ``pystipple animate`` draws it), every mode once per round, the fastest of
  three rounds (the modes share the machine's load alike).
* dot persistence across a level switch, measured like a 1-degree turn
  (``coherence.dot_persistence``, 2 px per texel): the same view drawn with
  the full mesh and with the chosen level.

    python -m bench.lod --out bench/results            # one command; a few minutes
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import numpy as np

EPSILONS = (0.1, 0.25, 0.5, 1.0, 2.0, 4.0)


def _renderer(mesh, style, lod, screen=None):
    import pystipple as ps
    from pystipple.scene.model import VIEWS

    prop = ps.Property(style=style, lod=lod, texture_screen_size=screen,
                       color=(0.85, 0.65, 0.55))
    renderer = ps.Renderer()
    renderer.add_actor(ps.Actor(mesh, prop, "skin"))
    cam = renderer.camera
    direction, up = VIEWS["anterior"]
    cam.focal_point = mesh.center
    cam.position = mesh.center - np.asarray(direction)
    cam.view_up = np.asarray(up)
    cam.reset(mesh.bounds)
    cam.azimuth(30.0)
    cam.elevation(10.0)
    return renderer


def _dots_within(full_image, lod_image, full_mask, lod_mask, radius=1.0):
    from scipy.spatial import cKDTree

    from pystipple.analysis.coherence import darkness, find_dots

    a = find_dots(darkness(full_image), full_mask).centroids
    b = find_dots(darkness(lod_image), lod_mask).centroids
    if not len(a):
        return None, 0
    if not len(b):
        return 0.0, len(a)
    d, _ = cKDTree(b).query(a, p=np.inf)
    return float(np.mean(d <= radius + 1e-9)), len(a)


def _frame(window, renderer):
    image = window.render(renderer)
    mask = window.render_attributes(renderer)["mask"]
    return image, mask, dict(renderer.actors[0].last_lod or {})


def _turn_seconds(window, mesh, style, lod, frames=36):
    from pystipple.analysis.animation import render_sequence

    renderer = _renderer(mesh, style, lod)
    window.render(renderer)  # levels built and uploaded before the clock starts
    start = time.perf_counter()
    for _ in render_sequence(renderer, window, frames, rotate=360.0):
        pass
    return time.perf_counter() - start


def _persistence(window, mesh, lod):
    """Full mesh then the chosen level, same view, 2 px per texel (a level switch)."""
    from pystipple.analysis.coherence import Frame, dot_persistence

    out = {}
    renderer = _renderer(mesh, "stipple", "off", screen=32.0)
    a = Frame.capture(window, renderer)
    renderer.actors[0].property = renderer.actors[0].property.replace(lod=lod)
    b = Frame.capture(window, renderer)
    tones = renderer.texture.tones
    r = dot_persistence(a, b, tones)
    out["switch"] = r["facing_persistence_unchanged"]
    # The same measure for a 1-degree turn of the full mesh, for comparison.
    renderer.actors[0].property = renderer.actors[0].property.replace(lod="off")
    a = Frame.capture(window, renderer)
    renderer.camera.azimuth(1.0)
    b = Frame.capture(window, renderer)
    out["turn_1deg"] = dot_persistence(a, b, tones)["facing_persistence_unchanged"]
    return out


def run(mesh, epsilons=EPSILONS, size=512, frames=36, rounds=3):
    import pystipple as ps

    rows = []
    with ps.OffscreenWindow(size, size) as window:
        full = {style: _frame(window, _renderer(mesh, style, "off"))
                for style in ("stipple", "shade")}
        turns = {mode: [] for mode in ("off", *epsilons)}
        for _ in range(rounds):
            for mode in turns:
                turns[mode].append(_turn_seconds(window, mesh, "stipple", mode, frames))
        base_seconds = min(turns["off"])
        for eps in epsilons:
            stip = _frame(window, _renderer(mesh, "stipple", eps))
            shade = _frame(window, _renderer(mesh, "shade", eps))
            covered = full["stipple"][1]
            share, dots = _dots_within(full["stipple"][0], stip[0], covered, stip[1])
            silhouette = float(np.count_nonzero(covered ^ stip[1]) / max(covered.sum(), 1))
            grey = lambda im: im[..., :3].astype(np.float64).mean(axis=-1) / 255.0  # noqa: E731
            tone = float(np.abs(grey(full["shade"][0]) - grey(shade[0]))[covered].mean())
            seconds = min(turns[eps])
            rows.append({"epsilon_px": eps, "faces": stip[2].get("faces", mesh.face_count),
                         "level": stip[2].get("level", 0), "error_px": stip[2].get("error_px"),
                         "dots_within_1px": share, "dots": dots,
                         "silhouette_differs": silhouette, "tone_error": tone,
                         "turn_seconds": round(seconds, 3),
                         "speedup": round(base_seconds / seconds, 3)})
            print(json.dumps(rows[-1]), flush=True)
        persistence = _persistence(window, mesh, 0.5)
    from pystipple.surfaces.levels import LevelCache

    chain, _ = LevelCache().get_or_build(mesh)
    return {"faces": mesh.face_count, "size": size, "frames": frames, "rounds": rounds,
            "off_turn_seconds": round(base_seconds, 3),
            "turn_seconds_all": {str(k): [round(x, 3) for x in v] for k, v in turns.items()},
            "rows": rows, "persistence_at_0.5": persistence,
            "chain": {"faces": chain.face_counts, "error_mm": [round(float(e), 4)
                                                               for e in chain.errors]}}


def plot(result, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = result["rows"]
    fps = [result["frames"] / r["turn_seconds"] for r in rows]
    off_fps = result["frames"] / result["off_turn_seconds"]
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
    for a, key, scale, label in (
            (ax[0], "dots_within_1px", 100.0, "dots within 1 px of the full mesh (%)"),
            (ax[1], "silhouette_differs", 100.0, "silhouette pixels differing (%)"),
            (ax[2], "tone_error", 1.0, "tone error (shaded, mean |diff|, 0-1)")):
        a.plot([scale * r[key] for r in rows], fps, "o-")
        for i, (r, f) in enumerate(zip(rows, fps)):
            a.annotate(f"{r['epsilon_px']:g}px", (scale * r[key], f), fontsize=8,
                       textcoords="offset points", xytext=(4, 4 if i % 2 else -11))
        a.axhline(off_fps, color="grey", ls="--", label="--lod off")
        a.set_xlabel(label)
        a.set_ylabel("frames per second (36-frame turn)")
    ax[0].legend()
    fig.suptitle(f"Head skin, {result['faces']:,} faces, {result['size']} px: fps against "
                 f"image error, epsilon 0.1-4 px ({result['cpu']}, {result['cores']} cores, "
                 f"load average {result['load'][0]:.1f}-{result['load'][1]:.1f})", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv=None):
    from .lod_simplifiers import head_skin_or_exit, machine

    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--out", type=Path, default=Path("bench/results"))
    parser.add_argument("--frames", type=int, default=36)
    args = parser.parse_args(argv)
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    mesh = head_skin_or_exit()
    load = os.getloadavg()[0]
    result = run(mesh, frames=args.frames)
    result.update(cpu=machine()["cpu"], cores=machine()["cores"],
                  load=[round(min(load, os.getloadavg()[0]), 2),
                        round(max(load, os.getloadavg()[0]), 2)])
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "lod.json").write_text(json.dumps(result, indent=1) + "\n")
    plot(result, args.out / "lod.png")
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
