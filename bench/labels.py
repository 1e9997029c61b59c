"""Issue 30's goals for labels, measured: overlaps, leader crossings, anchors on their own
visible pixels, motion over a turn, placement time, and text in the SVG and PDF.

    python -m bench.labels --out bench/results [--size 512] [--views 36] [--cases ...]

Cases: the shipped liver, neck and head scenes, and a many-label segmentation (the
117-label body phantom at 6 mm, TotalSegmentator's class names; the issue's 116-label
atlas where none is installed), each with its 20 structures of largest visible area
labelled.  Each case turns once about the view-up axis in ``--views`` frames, placed
as ``animate`` places them (``output.labels.LabelTrack``).  Per frame:

- overlaps: pairs of label boxes that intersect, and boxes past the canvas's edge or
  over the drawn silhouette's columns;
- crossings: pairs of leaders that cross;
- anchors: the share whose pixel in an id pass drawn apart from the placement, at the
  picture's size, shows the label's own structure (in front, or through a see-through
  structure: a second pass without those; how many are in front is counted too);
- motion: per label and pair of frames, the anchor's movement in pixels against the
  surface's own movement there (the previous anchor's surface point, projected into
  this frame), and side changes between frames that both show the label;
- placement time: ``plan_labels`` given the id pass (the pass itself is a draw, not
  placement), milliseconds.

Then one view of each case is written as SVG and PDF, and the label texts are found
again with an XML parse and cairosvg (SVG) and ``pdftotext`` (PDF).  Writes
``labels.json`` and ``labels.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import io
import itertools
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SCENES = ROOT / "scenes"
CASES = ("liver", "neck", "head", "phantom")
TOP = 20


def build_parser(p=None):
    p = p or argparse.ArgumentParser(prog="python -m bench.labels", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", type=Path, default=ROOT / "bench" / "results")
    p.add_argument("--size", type=int, default=512, help="picture side in pixels (512)")
    p.add_argument("--views", type=int, default=36, help="views in the turn (36)")
    p.add_argument("--cases", nargs="+", choices=CASES, default=list(CASES))
    p.add_argument("--note", default="", help="recorded in the JSON (say the machine was shared)")
    p.add_argument("--docs", action="store_true",
                   help="also write docs/guide/labels_neck.png (448 px) and "
                        "labels_phantom.png (the phantom's 4th view, 512 px)")
    return p


def case_renderer(name, work):
    """The renderer of one case and what it is."""
    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer

    if name == "phantom":
        from pystipple.volumes.body_phantom import LABELS, write_body_phantom

        seg = work / "body.nii.gz"
        write_body_phantom(seg, spacing=6.0)
        # one structure per label (scene init would group them past 30)
        rows = "".join(f'[[structure]]\nname = "{label}"\nvolume = "body"\nlabel = {k}\n'
                       f'style = "shade"\n\n' for k, label in LABELS.items())
        path = work / "body.toml"
        path.write_text(f'[volumes.body]\nsource = "{seg}"\n\n[camera]\nview = "anterior"\n\n'
                        + rows)
        what = "body phantom, 117 labels at 6 mm, one structure each (TotalSegmentator's names)"
    else:
        path = SCENES / f"{name}.toml"
        what = f"scenes/{name}.toml"
    renderer, _ = build_renderer(path, RenderOptions(progress=False))
    renderer.labels = True
    return renderer, what


def keep_largest(renderer, cameras, size, top=TOP):
    """Caption only the ``top`` structures of largest visible area over ``cameras``."""
    from pystipple.output.labels import draw_id_pass

    area = np.zeros(len(renderer.actors))
    for camera in cameras[::max(1, len(cameras) // 6)]:
        found = draw_id_pass(renderer, size, camera)
        ids = found.behind if found.behind is not None else found.ids
        counts = np.bincount(ids[ids >= 0].ravel(), minlength=len(area))
        for k in found.see_through:  # a see-through one shows where it is in front
            counts[k] = np.count_nonzero(found.ids == k)
        area += counts[:len(area)]
    keep = set(np.argsort(-area)[:top][area[np.argsort(-area)[:top]] > 0].tolist())
    for k, actor in enumerate(renderer.actors):
        if k not in keep:
            actor.caption = None
    return sorted(renderer.actors[k].name for k in keep)


def measure_turn(renderer, size, views):
    """Every frame's labels over one turn, and the goals' numbers."""
    from pystipple.analysis.animation import camera_path
    from pystipple.output.labels import (LabelTrack, label_font, plan_labels, read_id_pass,
                                         sequence_columns)
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.render.labels.placement import boxes_overlap, crossings
    from pystipple.render.projection import to_pixels

    cameras = list(camera_path(renderer.camera, views, 360.0 * (views - 1) / views))
    font = label_font(None, None)
    track = LabelTrack(renderer, (size, size), font, "names",
                       sequence_columns(renderer, cameras, (size, size)))
    place_ms, still_ms, place_cpu, still_cpu, passes = [], [], [], [], []
    kept = renderer.camera
    try:
        with OffscreenWindow(size, size) as window:
            for camera in cameras:
                renderer.camera = camera
                ids = read_id_pass(window, renderer)
                passes.append(ids)
                start, cpu = time.perf_counter(), time.thread_time()
                track.add(ids, camera)
                place_ms.append(1000.0 * (time.perf_counter() - start))
                place_cpu.append(1000.0 * (time.thread_time() - cpu))
                start, cpu = time.perf_counter(), time.thread_time()
                plan_labels(renderer, (size, size), font, ids=ids)
                still_ms.append(1000.0 * (time.perf_counter() - start))
                still_cpu.append(1000.0 * (time.thread_time() - cpu))
            # a separate id pass per frame, for the anchor check
            checks = []
            for camera in cameras:
                renderer.camera = camera
                checks.append(read_id_pass(window, renderer))
    finally:
        renderer.camera = kept
    start, cpu = time.perf_counter(), time.thread_time()
    layouts = track.layouts()
    per_frame_arrange = 1000.0 * (time.perf_counter() - start) / len(cameras)
    per_frame_cpu = 1000.0 * (time.thread_time() - cpu) / len(cameras)
    place_ms = [v + per_frame_arrange for v in place_ms]  # anchors, then their share
    place_cpu = [v + per_frame_cpu for v in place_cpu]
    overlaps = crossing_counts = 0
    edge = on_own = anchors = in_front = 0
    per_frame = []
    for layout, check in zip(layouts, checks):
        labels = layout.labels
        o = sum(boxes_overlap(a.box_px, b.box_px) for a, b in itertools.combinations(labels, 2))
        c = len(crossings([a.leader for a in labels]))
        e = sum(a.box_px[0] < 0 or a.box_px[2] > layout.canvas[0] or a.box_px[1] < 0
                or a.box_px[3] > layout.canvas[1] for a in labels)
        cols = np.flatnonzero(np.any(check.ids >= 0, axis=0))
        if len(cols):
            lo, hi = cols[0] + layout.offset, cols[-1] + 1 + layout.offset
            e += sum(a.box_px[0] < hi and a.box_px[2] > lo for a in labels)  # over the picture
        own = sum(check.shows(a.actor, (a.anchor_px[0] - layout.offset, a.anchor_px[1]))
                  for a in labels)
        front = sum(check.shows(a.actor, (a.anchor_px[0] - layout.offset, a.anchor_px[1]),
                                front=True) for a in labels)
        in_front += front
        overlaps, crossing_counts, edge = overlaps + o, crossing_counts + c, edge + e
        on_own, anchors = on_own + own, anchors + len(labels)
        per_frame.append({"labels": len(labels), "overlaps": o, "crossings": c,
                          "over_edge_or_picture": e, "anchors_on_own": own,
                          "left_out": dict(layout.left_out)})
    # motion: anchor steps against the surface's own step at the previous anchor
    steps, surface, ratios, sides = [], [], [], {}
    for k, layout in enumerate(layouts):
        for a in layout.labels:
            sides.setdefault(a.actor, []).append((k, a.side))
    for k in range(1, len(layouts)):
        before = {a.actor: a for a in layouts[k - 1].labels}
        clip = cameras[k].projection_matrix(1.0) @ cameras[k].view_matrix()
        for a in layouts[k].labels:
            b = before.get(a.actor)
            if b is None:
                continue
            bx, by = b.anchor_px[0] - layouts[k - 1].offset, b.anchor_px[1]
            ax, ay = a.anchor_px[0] - layouts[k].offset, a.anchor_px[1]
            world = passes[k - 1].world_at(a.actor, (bx, by))
            if not np.all(np.isfinite(world)):
                continue
            moved = to_pixels(clip, world[None], size, size)[0, :2]
            step = float(np.hypot(ax - bx, ay - by))
            own = float(np.hypot(moved[0] - bx, moved[1] - by))
            steps.append(step)
            surface.append(own)
            ratios.append(step / max(own, 0.5))  # under half a pixel counts as half
    changes = {}
    for actor, seen in sides.items():
        changes[renderer.actors[actor].name] = sum(
            s1 != s0 for (k0, s0), (k1, s1) in zip(seen, seen[1:]) if k1 == k0 + 1)
    counts = [len(f.labels) for f in layouts]
    return {
        "views": views, "size": [layouts[0].canvas[0], size], "picture": [size, size],
        "widened_by": layouts[0].offset + layouts[0].right,
        "labels_per_view": {"min": min(counts), "median": float(np.median(counts)),
                            "max": max(counts)},
        "overlaps": overlaps, "crossings": crossing_counts, "over_edge_or_picture": edge,
        "anchors_on_own_visible_pixel": on_own, "anchors": anchors,
        "anchors_on_own_share": on_own / anchors if anchors else None,
        "anchors_in_front": in_front,
        "anchors_in_front_note": "anchors whose pixel shows their structure in front of all "
                                 "else; the others show it through a see-through structure",
        "motion": {"pairs": len(steps),
                   "median_anchor_step_px": float(np.median(steps)) if steps else None,
                   "median_surface_step_px": float(np.median(surface)) if surface else None,
                   "median_step_ratio": float(np.median(ratios)) if ratios else None,
                   "p90_step_ratio": float(np.percentile(ratios, 90)) if ratios else None,
                   "steps_px": [round(s, 2) for s in steps],
                   "surface_steps_px": [round(s, 2) for s in surface]},
        "side_changes": changes, "max_side_changes": max(changes.values(), default=0),
        "placement_ms": {"median": float(np.median(place_ms)),
                         "p95": float(np.percentile(place_ms, 95)), "max": float(max(place_ms)),
                         "per_view": [round(v, 2) for v in place_ms],
                         "what": "a frame of the turn: its anchors (add) and its share of "
                                 "placing the sequence (layouts)"},
        "placement_cpu_ms": {"median": float(np.median(place_cpu)),
                             "p95": float(np.percentile(place_cpu, 95)),
                             "max": float(max(place_cpu)),
                             "per_view": [round(v, 2) for v in place_cpu],
                             "what": "the same, this thread's CPU time (a loaded machine's "
                                     "wall time counts other people's work)"},
        "still_placement_cpu_ms": {"median": float(np.median(still_cpu)),
                                   "p95": float(np.percentile(still_cpu, 95))},
        "still_placement_ms": {"median": float(np.median(still_ms)),
                               "p95": float(np.percentile(still_ms, 95)),
                               "max": float(max(still_ms)),
                               "what": "plan_labels given the id pass (a still picture)"},
        "per_view": per_frame,
    }


def text_found(renderer, size, work, name):
    """Write one view as SVG and PDF; which label texts an XML parse, cairosvg and
    pdftotext find again."""
    import xml.etree.ElementTree as ET

    from pystipple.output.print_size import print_layout
    from pystipple.output.write import render_to_file

    layout = print_layout((size, size))
    out = {}
    svg, pdf = work / f"{name}.svg", work / f"{name}.pdf"
    done = render_to_file(renderer, svg, layout)
    texts = [p["text"] for p in done["labels"]["placed"]]
    root = ET.parse(svg).getroot()
    group = root.find(".//{http://www.w3.org/2000/svg}g[@id='labels']")
    found = [t.text for t in group.iter("{http://www.w3.org/2000/svg}text")] if group is not None \
        else []
    out["svg"] = {"labels": len(texts), "found_by_xml": sum(t in found for t in texts)}
    try:
        import cairosvg

        png = cairosvg.svg2png(url=str(svg))
        from PIL import Image

        out["svg"]["cairosvg_png"] = list(Image.open(io.BytesIO(png)).size)
    except ImportError:
        out["svg"]["cairosvg_png"] = None
    render_to_file(renderer, pdf, layout)
    if shutil.which("pdftotext"):
        text = subprocess.run(["pdftotext", "-raw", str(pdf), "-"], capture_output=True,
                              text=True).stdout
        # the bundled font has ASCII (and a few signs): others become '?' in the PDF
        ascii_texts = [t for t in texts if t.isascii()]
        out["pdf"] = {"labels": len(texts), "ascii_labels": len(ascii_texts),
                      "found_by_pdftotext": sum(t in text for t in ascii_texts)}
    else:
        out["pdf"] = None
    return out


def figure(name, work, labelled, cameras):
    """The guide's labelled pictures (docs/guide/labels.md), from a fresh renderer (one
    that drew the turn has other cube levels)."""
    from pystipple.output.print_size import print_layout
    from pystipple.output.write import render_to_file

    renderer = case_renderer(name, work)[0]
    for actor in renderer.actors:
        if actor.name not in labelled:
            actor.caption = None
    side = 448 if name == "neck" else 512
    renderer.camera = cameras[0] if name == "neck" else cameras[3]
    render_to_file(renderer, ROOT / "docs" / "guide" / f"labels_{name}.png",
                   print_layout((side, side)))


def _plain(value):
    """NumPy numbers as Python's, for json."""
    return value.item() if hasattr(value, "item") else str(value)


def plot(path, result):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    cases = list(result["cases"])
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    ax = axes[0]
    for k, name in enumerate(cases):
        case = result["cases"][name]
        ax.plot(case["placement_cpu_ms"]["per_view"], marker=".", color=f"C{k}",
                label=f"{name} ({len(case['labelled'])} labels), CPU")
        ax.plot(case["placement_ms"]["per_view"], ls=":", color=f"C{k}", lw=0.8)
    ax.axhline(30, color="k", ls="--", lw=0.8, label="goal 30 ms")
    ax.set_xlabel(f"view ({360 // result['views']} degrees apart)")
    ax.set_ylabel("placement ms (dotted: wall clock)")
    ax.set_title("placement per frame")
    ax.legend(fontsize=8)
    ax = axes[1]
    for name in cases:
        m = result["cases"][name]["motion"]
        ax.scatter(m["surface_steps_px"], m["steps_px"], s=6, alpha=0.5, label=name)
    top = max([max(result["cases"][n]["motion"]["surface_steps_px"] or [1]) for n in cases])
    ax.plot([0, top], [0, 2 * top], "k--", lw=0.8, label="2 x the surface")
    ax.set_xlabel("surface's own step at the anchor (px)")
    ax.set_ylabel("anchor step (px)")
    ax.set_title("anchor motion per frame")
    ax.legend(fontsize=8)
    ax = axes[2]
    x = np.arange(len(cases))
    shares = [100 * (result["cases"][n]["anchors_on_own_share"] or 0) for n in cases]
    ratios = [result["cases"][n]["motion"]["median_step_ratio"] or 0 for n in cases]
    ax.bar(x - 0.2, shares, 0.4, label="anchors on own pixel (%)")
    ax2 = ax.twinx()
    ax2.bar(x + 0.2, ratios, 0.4, color="C1", label="median step ratio")
    ax2.axhline(2, color="C1", ls="--", lw=0.8)
    ax.set_xticks(x, cases)
    ax.set_ylabel("%")
    ax2.set_ylabel("anchor step / surface step")
    ax.set_title("overlaps {} / crossings {} in all views".format(
        sum(result["cases"][n]["overlaps"] for n in cases),
        sum(result["cases"][n]["crossings"] for n in cases)))
    ax.set_ylim(0, 135)
    ax2.set_ylim(0, max(2.7, 1.35 * max(ratios, default=0)))
    ax.legend(loc="upper left", fontsize=8)
    ax2.legend(loc="upper right", fontsize=8)
    fig.suptitle(f"labels over a {result['views']}-view turn at {result['size']} px; "
                 f"{result['machine']['cpu']}, shared machine")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def run(args):
    from bench.timing import machine

    args.out.mkdir(parents=True, exist_ok=True)
    result = {"command": "python -m bench.labels " + " ".join(sys.argv[1:]),
              "note": args.note, "size": args.size, "views": args.views,
              "machine": machine(), "load_before": os.getloadavg(), "cases": {}}
    with tempfile.TemporaryDirectory(prefix="pystipple-labels-") as folder:
        work = Path(folder)
        for name in args.cases:
            start = time.perf_counter()
            renderer, what = case_renderer(name, work)
            built = time.perf_counter() - start
            from pystipple.analysis.animation import camera_path

            cameras = list(camera_path(renderer.camera, args.views,
                                       360.0 * (args.views - 1) / args.views))
            labelled = keep_largest(renderer, cameras, (args.size, args.size))
            case = {"what": what, "structures": len(renderer.actors), "labelled": labelled,
                    "build_s": round(built, 2)}
            case.update(measure_turn(renderer, args.size, args.views))
            case["text"] = text_found(renderer, args.size, work, name)
            if args.docs and name in ("neck", "phantom"):
                figure(name, work, labelled, cameras)
            result["cases"][name] = case
            print(f"{name}: {case['overlaps']} overlaps, {case['crossings']} crossings, "
                  f"anchors {case['anchors_on_own_visible_pixel']}/{case['anchors']}, "
                  f"median step ratio {case['motion']['median_step_ratio']}, "
                  f"max side changes {case['max_side_changes']}, "
                  f"placement {case['placement_ms']['median']:.1f} ms "
                  f"({case['placement_cpu_ms']['median']:.1f} ms CPU)", file=sys.stderr)
    result["load_after"] = os.getloadavg()
    (args.out / "labels.json").write_text(json.dumps(result, indent=1, default=_plain))
    plot(args.out / "labels.png", result)
    return result


def main(argv=None):
    args = build_parser().parse_args(argv)
    run(args)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
