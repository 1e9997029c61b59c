"""The paper's Table 1 reproduced on pystipple's offscreen renderer, beside peers.

For every row: a mesh with the row's polygon count, rendered at 512 x 512
with a camera that turns every frame, "only shading" and "with stippling"
interleaved in one process with the peers (a bare PyOpenGL loop, pyrender
where installed); ``glFinish`` ends every timed frame, warm-up frames are
discarded.  Writes table1.json / .csv / .md and plots to the output folder,
and then the dot-count sweep (see dot_count.py).

    python -m bench.table1 --out bench/results
"""

import argparse
import csv
import json
import os
import shlex
import sys
import time
from pathlib import Path

# As the command line does (pystipple/cli): one OpenBLAS thread, so its spinning threads
# leave the cores to llvmpipe; for every renderer of the run alike.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

OURS = ("shade", "stipple")
PEERS = ("plain", "plain_culled", "pyrender", "pyrender_flat")
LABELS = {"shade": "ours shading", "stipple": "ours stippling", "plain": "plain PyOpenGL",
          "plain_culled": "plain PyOpenGL culled", "pyrender": "pyrender default",
          "pyrender_flat": "pyrender FLAT", "stipple_lines": "ours stippling + lines",
          "stipple_lod": "ours stippling, --lod 0.5"}
LOD = "stipple_lod"
LOD_PX = 0.5


def build_parser(parser=None):
    p = parser or argparse.ArgumentParser(prog="bench.table1", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    p.add_argument("--cache", help="folder for the row meshes (default OUT/meshes)")
    p.add_argument("--size", type=int, default=512, help="viewport edge in pixels (default 512)")
    p.add_argument("--frames", type=int, default=40, help="timed frames per mode (default 40, >= 30)")
    p.add_argument("--warmup", type=int, default=5, help="discarded frames per mode (default 5)")
    p.add_argument("--degrees", type=float, default=2.0, help="camera turn per frame (default 2)")
    p.add_argument("--rows", nargs="*", help="models to run (default all)")
    p.add_argument("--polygons-scale", type=float, default=1.0,
                   help="multiply every row's polygon count (tests use tiny meshes)")
    p.add_argument("--synthetic", action="store_true",
                   help="synthetic stand-in meshes instead of the CT surfaces (quick smoke runs)")
    p.add_argument("--no-peers", action="store_true", help="skip the plain loop and pyrender")
    p.add_argument("--no-dot-count", action="store_true", help="skip the dot-count sweep")
    p.add_argument("--no-breakdown", action="store_true",
                   help="skip the per-row cost breakdown (frames at an 8 x 8 viewport, without "
                        "the triangle draw, with read-back)")
    p.add_argument("--no-lod", action="store_true",
                   help="skip the levels-of-detail column (stippling at --lod 0.5)")
    p.add_argument("--no-lines", action="store_true",
                   help="skip the lines on/off column (stippling with silhouettes and creases "
                        f"at {LINES_CREASE_ANGLE:g} degrees)")
    p.add_argument("--dot-row", default="Head stippling", help="row whose mesh the dot sweep uses")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p


def _our_mode(mesh, window, style, degrees, read=False, draw_triangles=True, front_to_back=True,
              lod=None):
    """One timed frame of ours: draw (and read back, with ``read``) then glFinish.

    ``lod``: the Property's level of detail (None: off, the paper's reproduction).

    ``draw_triangles=False`` leaves the triangle draw out: what remains is the
    Python and GL-state work of a frame.  ``front_to_back=False`` draws the
    clusters in their stored order instead of nearest first.
    """
    from OpenGL import GL

    from pystipple.render.gl import mapper as gl_mapper
    from pystipple.render.renderer import Renderer

    renderer = Renderer()
    renderer.add_actor(mesh, style=style, lod=lod)
    renderer.reset_camera()
    renderer.front_to_back = front_to_back
    if lod is not None:
        window.render(renderer)  # levels built (or read from disk) before the clock starts
        renderer.reset_camera()
    real_draw = gl_mapper.MeshBuffers.draw

    def draw(index):
        renderer.camera.azimuth(degrees)
        if not draw_triangles:
            gl_mapper.MeshBuffers.draw = lambda self, ranges=None, attribute=None: 0
        try:
            window.render(renderer, read=read)
        finally:
            gl_mapper.MeshBuffers.draw = real_draw
        GL.glFinish()
    return draw


BREAKDOWN = ("tiny", "no_draw", "read", "split", "unordered")
TINY = 8  # pixels: the frame's fragment work all but vanishes, its vertex work stays


def _split_mode(mesh, split_window, style, degrees):
    """A frame drawn in two slices by two contexts on two threads, merged by depth (read back)."""
    from pystipple.render.renderer import Renderer

    renderer = Renderer()
    renderer.add_actor(mesh, style=style)
    renderer.reset_camera()

    def draw(index):
        renderer.camera.azimuth(degrees)
        split_window.render(renderer)
    return draw


def _breakdown_modes(mesh, window, tiny_window, split_window, degrees):
    """Extra modes per style: the same frame at a tiny viewport, without the draw, with
    read-back, split over two contexts (with read-back: compare with ``_read``), and with
    the clusters in stored order rather than nearest first."""
    modes = {}
    for style in OURS:
        modes[f"{style}_tiny"] = _our_mode(mesh, tiny_window, style, degrees)
        modes[f"{style}_no_draw"] = _our_mode(mesh, window, style, degrees, draw_triangles=False)
        modes[f"{style}_read"] = _our_mode(mesh, window, style, degrees, read=True)
        modes[f"{style}_split"] = _split_mode(mesh, split_window, style, degrees)
        modes[f"{style}_unordered"] = _our_mode(mesh, window, style, degrees, front_to_back=False)
    return modes


LINES = "stipple_lines"
LINES_CREASE_ANGLE = 60.0


def _lines_mode(mesh, window, degrees):
    """Stippling with silhouettes and creases (issue 12's lines on; their per-mesh
    precomputation is done here, before the timed frames, as a render does once)."""
    from OpenGL import GL

    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.render.lines import Lines
    from pystipple.render.property import Property

    renderer = Renderer()
    actor = renderer.add_actor(Actor(mesh, Property(
        style="stipple", lines=Lines(crease_angle=LINES_CREASE_ANGLE))))
    renderer.reset_camera()
    actor.mapper.features().creases(LINES_CREASE_ANGLE)

    def draw(index):
        renderer.camera.azimuth(degrees)
        window.render(renderer, read=False)
        GL.glFinish()
    draw.renderer = renderer
    return draw


def _lod_agreement(mesh, window):
    """The first frame at --lod LOD_PX against --lod off: faces drawn, projected error,
    dots within 1 px, silhouette pixels differing (bench/lod.py's measures)."""
    from pystipple.render.renderer import Renderer

    from .lod import _dots_within

    out = {}
    for lod in (None, LOD_PX):
        renderer = Renderer()
        actor = renderer.add_actor(mesh, style="stipple", lod=lod)
        renderer.reset_camera()
        out[lod] = (window.render(renderer), window.render_attributes(renderer)["mask"],
                    actor.last_lod)
    (full, full_mask, _), (image, mask, lod) = out[None], out[LOD_PX]
    share, dots = _dots_within(full, image, full_mask, mask)
    return {"epsilon_px": LOD_PX, "faces": lod["faces"] if lod else mesh.face_count,
            "level": lod["level"] if lod else 0, "error_px": lod["error_px"] if lod else 0.0,
            "dots_within_1px": share, "dots": dots,
            "silhouette_differs": float((full_mask ^ mask).sum() / max(full_mask.sum(), 1))}


def lines_cost(stats):
    """Frame time added by the lines, as a fraction of the stippled frame's; None if not run."""
    if LINES not in stats:
        return None
    return stats[LINES]["ms"] / stats["stipple"]["ms"] - 1.0


def cost_breakdown(stats):
    """Per style, ms of a frame: Python and GL state, vertex stage, fragment stage, read-back."""
    out = {}
    for style in OURS:
        if f"{style}_tiny" not in stats:
            continue
        full, tiny = stats[style]["ms"], stats[f"{style}_tiny"]["ms"]
        python = stats[f"{style}_no_draw"]["ms"]
        out[style] = {"python_ms": python, "vertex_ms": tiny - python,
                      "fragment_ms": full - tiny,
                      "readback_ms": stats[f"{style}_read"]["ms"] - full, "frame_ms": full,
                      "split_speedup": stats[f"{style}_read"]["ms"] / stats[f"{style}_split"]["ms"],
                      # nearest-first cluster order against stored order, wall and process CPU
                      "front_to_back_speedup": stats[f"{style}_unordered"]["ms"] / full,
                      "front_to_back_cpu_speedup": stats[f"{style}_unordered"]["cpu_ms"]
                      / stats[style]["cpu_ms"]}
    return out


def _peer_mode(peer, degrees):
    return lambda index: peer.frame(index * degrees)


def run(args):
    from pystipple.render.gl import context as gl_context

    gl_context.gl_platform()  # bind PyOpenGL before pyrender imports it
    from tqdm import tqdm

    from pystipple.render.gl.split_window import SplitWindow
    from pystipple.render.gl.window import OffscreenWindow

    from . import dot_count, peers
    from .meshes import TABLE1, SceneMeshes, scene_loader, synthetic_loader
    from .timing import gl_strings, interleaved, llvmpipe_threads, machine, summary

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meshes = SceneMeshes(args.cache or out / "meshes", synthetic_loader if args.synthetic else scene_loader)
    rows = [r for r in TABLE1 if not args.rows or r.model in args.rows]
    if not rows:
        raise SystemExit(f"no rows match {args.rows}; choose from {[r.model for r in TABLE1]}")
    use_pyrender = not args.no_peers and peers.pyrender_available()
    if not args.no_peers and not use_pyrender:
        print("table1: pyrender is not installed (pip install --no-deps pyrender==0.1.45); "
              "its columns are left out", file=sys.stderr)
    results = []
    tiny_window = None if args.no_breakdown else OffscreenWindow(TINY)
    split_window = None if args.no_breakdown else SplitWindow(args.size, parts=2)
    with OffscreenWindow(args.size) as window:
        window.context.make_current()
        info = machine(gl_strings())
        info["pyrender"] = peers.pyrender_version() if use_pyrender else None
        modes_per_row = len(OURS) * (1 + (0 if args.no_breakdown else len(BREAKDOWN))) \
            + (0 if args.no_peers else 2 + 2 * use_pyrender) + (0 if args.no_lines else 1) \
            + (0 if args.no_lod else 1)
        total = len(rows) * modes_per_row * (args.frames + args.warmup)
        bar = tqdm(total=total, desc="table1", unit="frame", disable=args.quiet, file=sys.stderr)
        for row in rows:
            target = max(8, round(row.polygons * args.polygons_scale))
            bar.set_postfix_str(f"{row.model}: mesh")
            mesh, mesh_info = meshes.row_mesh(row, target)
            bar.set_postfix_str(row.model)
            modes = {style: _our_mode(mesh, window, style, args.degrees) for style in OURS}
            if tiny_window is not None:
                modes.update(_breakdown_modes(mesh, window, tiny_window, split_window,
                                              args.degrees))
            lod_agreement = None
            if not args.no_lod:
                bar.set_postfix_str(f"{row.model}: levels of detail")
                modes[LOD] = _our_mode(mesh, window, "stipple", args.degrees, lod=LOD_PX)
                lod_agreement = _lod_agreement(mesh, window)
                bar.set_postfix_str(row.model)
            if not args.no_lines:
                bar.set_postfix_str(f"{row.model}: line features")
                modes[LINES] = _lines_mode(mesh, window, args.degrees)
                bar.set_postfix_str(row.model)
            opened = []
            if not args.no_peers:
                opened += [("plain", peers.PlainLoop(mesh, args.size)),
                           ("plain_culled", peers.PlainLoop(mesh, args.size, cull=True))]
                if use_pyrender:
                    opened += [("pyrender", peers.PyrenderPeer(mesh, args.size)),
                               ("pyrender_flat", peers.PyrenderPeer(mesh, args.size, flat=True))]
            modes.update({name: _peer_mode(peer, args.degrees) for name, peer in opened})
            started = time.time()
            samples = interleaved(modes, args.frames, args.warmup, bar)
            for _, peer in opened:
                peer.close()
            stats = {name: summary(s) for name, s in samples.items()}
            results.append(_row_result(row, mesh, mesh_info, stats, started))
            results[-1]["lod"] = lod_agreement
        bar.close()
        # Counted after frames were drawn: llvmpipe starts its threads lazily.
        info["llvmpipe_threads"] = llvmpipe_threads()
        if tiny_window is not None:
            tiny_window.close()
            split_window.close()
            window.context.make_current()
        dots = None
        if not args.no_dot_count:
            dot_row = next((r for r in TABLE1 if r.model == args.dot_row), rows[0])
            mesh, _ = meshes.row_mesh(dot_row, max(8, round(dot_row.polygons * args.polygons_scale)))
            n = len(dot_count.DEFAULT_DIFFUSE) * (args.frames + args.warmup)
            with tqdm(total=n, desc="dot count", unit="frame", disable=args.quiet, file=sys.stderr) as b2:
                dots = dot_count.run(mesh, window, frames=args.frames, warmup=args.warmup,
                                     degrees=args.degrees, progress=b2)
            dots["model"] = dot_row.model
    report = {"command": command_line(), "machine": info,
              "settings": {"size": args.size, "frames": args.frames, "warmup": args.warmup,
                           "degrees_per_frame": args.degrees, "polygons_scale": args.polygons_scale},
              "rows": results, "dot_count": dots}
    report["goals"] = goals(results)
    write_outputs(out, report)
    print(format_table(report))
    return report


def _row_result(row, mesh, mesh_info, stats, started):
    result = {"model": row.model, "polygons_paper": row.polygons, "polygons": mesh.face_count,
              "mesh": mesh_info, "closed": mesh.is_closed(),
              "paper": {"shade": row.paper_shading_fps, "stipple": row.paper_stippling_fps,
                        "ratio": row.paper_stippling_fps / row.paper_shading_fps},
              "measured_at": time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(started)),
              "modes": stats, "breakdown": cost_breakdown(stats), "lines_cost": lines_cost(stats)}
    ours = stats["stipple"]["fps"]
    result["ratio"] = ours / stats["shade"]["fps"]
    result["stipple_over_paper"] = ours / row.paper_stippling_fps
    for peer in ("plain", "pyrender", "pyrender_flat"):
        if peer in stats:
            result[f"stipple_over_{peer}"] = ours / stats[peer]["fps"]
            result[f"shade_over_{peer}"] = stats["shade"]["fps"] / stats[peer]["fps"]
    return result


def goals(rows):
    """Issue 15's goals against this run: the lowest stippling/shading ratio (goal 0.95) and,
    for the Thorax row where it ran, its stippled fps (goal 40) and its ratio to the plain loop
    (goal 1.8)."""
    out = {"min_ratio": min(r["ratio"] for r in rows) if rows else None}
    out["ratio_met"] = out["min_ratio"] is not None and out["min_ratio"] >= 0.95
    thorax = next((r for r in rows if r["model"] == "Thorax"), None)
    if thorax is not None:
        out["thorax_stipple_fps"] = thorax["modes"]["stipple"]["fps"]
        out["thorax_fps_met"] = out["thorax_stipple_fps"] >= 40.0
        over = thorax.get("stipple_over_plain")
        out["thorax_over_plain"] = over
        out["thorax_over_plain_met"] = over is not None and over >= 1.8
    return out


def command_line():
    return "python -m bench.table1 " + " ".join(shlex.quote(a) for a in sys.argv[1:])


def _fmt(value, digits=1):
    return "-" if value is None else f"{value:.{digits}f}"


def format_table(report):
    head = ("| Model | Polygons | paper shading | paper stippling | paper ratio | ours shading "
            "| ours stippling | ours ratio | plain PyOpenGL | pyrender default | pyrender FLAT "
            "| ours shading / pyrender FLAT | ours stippling / pyrender FLAT |")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for r in report["rows"]:
        m = r["modes"]

        def fps(name):
            return m[name]["fps"] if name in m else None

        lines.append("| " + " | ".join([
            r["model"], f"{r['polygons']:,}", _fmt(r["paper"]["shade"]), _fmt(r["paper"]["stipple"]),
            _fmt(r["paper"]["ratio"], 2), _fmt(fps("shade")), _fmt(fps("stipple")), _fmt(r["ratio"], 2),
            _fmt(fps("plain")), _fmt(fps("pyrender")), _fmt(fps("pyrender_flat")),
            _fmt(r.get("shade_over_pyrender_flat"), 2), _fmt(r.get("stipple_over_pyrender_flat"), 2),
        ]) + " |")
    if any(r.get("breakdown") for r in report["rows"]):
        lines += ["", "Cost per frame in ms (Python and GL state / vertex stage, an 8 x 8 frame less "
                      "that / fragment stage, the full frame less the 8 x 8 one / read-back):", "",
                  "| Model | shading: Python / vertex / fragment / read-back "
                  "| stippling: Python / vertex / fragment / read-back "
                  "| split over two contexts: shading / stippling speed-up "
                  "| nearest-first clusters: shading / stippling speed-up (wall; CPU) |",
                  "|---|---|---|---|---|"]
        for r in report["rows"]:
            cells = []
            for style in OURS:
                b = r["breakdown"].get(style)
                cells.append(" / ".join(f"{b[k]:.2f}" for k in ("python_ms", "vertex_ms",
                                                               "fragment_ms", "readback_ms"))
                             if b else "-")
            split = " / ".join(f"{r['breakdown'][s]['split_speedup']:.2f}x" for s in OURS
                               if s in r["breakdown"])
            order = " / ".join(f"{r['breakdown'][s]['front_to_back_speedup']:.2f}x" for s in OURS
                               if s in r["breakdown"]) + "; " + " / ".join(
                f"{r['breakdown'][s]['front_to_back_cpu_speedup']:.2f}x" for s in OURS
                if s in r["breakdown"])
            lines.append(f"| {r['model']} | " + " | ".join(cells) + f" | {split} | {order} |")
    g = report.get("goals")
    if g and g.get("min_ratio") is not None:
        text = (f"Goals: stippling/shading >= 0.95 on every row: lowest {g['min_ratio']:.2f} "
                f"({'met' if g['ratio_met'] else 'missed'})")
        if "thorax_stipple_fps" in g:
            text += (f"; Thorax stippled >= 40 fps: {g['thorax_stipple_fps']:.1f} "
                     f"({'met' if g['thorax_fps_met'] else 'missed'})")
        if g.get("thorax_over_plain") is not None:
            text += (f"; Thorax >= 1.8x the plain loop: {g['thorax_over_plain']:.2f}x "
                     f"({'met' if g['thorax_over_plain_met'] else 'missed'})")
        lines += ["", text]
    if any(r.get("lod") for r in report["rows"]):
        lines += ["", f"Levels of detail (--lod {LOD_PX:g}; the columns above are --lod off, the "
                      f"paper's reproduction). Faces drawn on the first frame and the image "
                      f"agreement with --lod off there; rows whose mesh was subdivided up to "
                      f"the paper's count are stand-ins, not native resolution:", "",
                  "| Model | Polygons | mesh | faces drawn | projected error (px) "
                  "| ours stippling | with --lod | dots within 1 px | silhouette differs |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in report["rows"]:
            lod = r.get("lod")
            if not lod:
                continue
            src = r["mesh"].get("source_faces")
            kind = ("subdivided" if src is not None and src < r["polygons"] else "native"
                    if src == r["polygons"] else "decimated")
            share = "-" if lod["dots_within_1px"] is None else f"{lod['dots_within_1px']:.1%}"
            lines.append(f"| {r['model']} | {r['polygons']:,} | {kind} | {lod['faces']:,} | "
                         f"{lod['error_px']:.2f} | {_fmt(r['modes']['stipple']['fps'])} | "
                         f"{_fmt(r['modes'][LOD]['fps'])} | {share} | "
                         f"{lod['silhouette_differs']:.2%} |")
    if any(r.get("lines_cost") is not None for r in report["rows"]):
        lines += ["", f"Lines on/off: stippling with silhouettes and creases at "
                      f"{LINES_CREASE_ANGLE:g} degrees (width 1.5 px), in the same interleaved run:",
                  "", "| Model | ours stippling | + lines | frame time added by the lines |",
                  "|---|---|---|---|"]
        for r in report["rows"]:
            if r.get("lines_cost") is not None:
                lines.append(f"| {r['model']} | {_fmt(r['modes']['stipple']['fps'])} "
                             f"| {_fmt(r['modes'][LINES]['fps'])} | {r['lines_cost']:+.1%} |")
    mach = report["machine"]
    lines.append("")
    lines.append(f"{mach['cpu']}, {mach['cpu_count']} cores; {mach.get('gl_renderer')}; "
                 f"llvmpipe threads {mach['llvmpipe_threads']}; fps = 1 / median frame time over "
                 f"{report['settings']['frames']} frames")
    dots = report.get("dot_count")
    if dots:
        lines.append("")
        lines.append(f"Dot count ({dots['model']}, {dots['faces']:,} faces): "
                     + ", ".join(f"{d['dark_pixels']} dots {d['fps']:.1f} fps" for d in dots["rows"])
                     + f"; fps range {dots['fps_range_relative']:.1%} of the median, "
                       f"median IQR {dots['median_iqr_relative']:.1%}")
    return "\n".join(lines)


def write_outputs(out, report):
    (out / "table1.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "table1.md").write_text(format_table(report) + "\n")
    (out / "command.txt").write_text(report["command"] + "\n")
    with open(out / "table1.csv", "w", newline="") as handle:
        writer = csv.writer(handle)
        names = OURS + PEERS + (LINES,)
        writer.writerow(["model", "polygons", "paper_shade_fps", "paper_stipple_fps"]
                        + [f"{n}_{k}" for n in names for k in ("fps", "fps_q25", "fps_q75", "cpu_ms")]
                        + ["ratio", "stipple_over_plain", "stipple_over_pyrender_flat",
                           "shade_over_pyrender_flat", "lines_cost"])
        for r in report["rows"]:
            cells = [r["model"], r["polygons"], r["paper"]["shade"], r["paper"]["stipple"]]
            for n in names:
                s = r["modes"].get(n)
                cells += ([round(s["fps"], 2), round(s["fps_iqr"][0], 2), round(s["fps_iqr"][1], 2),
                           round(s["cpu_ms"], 2)] if s else ["", "", "", ""])
            cells += [round(r[k], 3) if k in r else "" for k in
                      ("ratio", "stipple_over_plain", "stipple_over_pyrender_flat", "shade_over_pyrender_flat")]
            cells.append("" if r.get("lines_cost") is None else round(r["lines_cost"], 4))
            writer.writerow(cells)
    dots = report.get("dot_count")
    if dots:
        with open(out / "dot_count.csv", "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["diffuse", "dark_pixels", "covered_pixels", "fps", "fps_q25", "fps_q75", "cpu_ms"])
            for d in dots["rows"]:
                writer.writerow([d["diffuse"], d["dark_pixels"], d["covered_pixels"], round(d["fps"], 2),
                                 round(d["fps_iqr"][0], 2), round(d["fps_iqr"][1], 2), round(d["cpu_ms"], 2)])
    plot(out, report)


def plot(out, report):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    rows = report["rows"]
    polygons = [r["polygons"] for r in rows]
    fig, ax = plt.subplots(figsize=(7.5, 5))
    styles = {"shade": ("C0", "o", "-"), "stipple": ("C1", "s", "-"), "plain": ("C2", "^", ":"),
              "plain_culled": ("C4", "v", ":"), "pyrender": ("C3", "D", "--"), "pyrender_flat": ("C5", "d", "--"),
              LINES: ("C6", "x", "-")}
    for name, (color, marker, line) in styles.items():
        if all(name in r["modes"] for r in rows):
            fps = [r["modes"][name]["fps"] for r in rows]
            low = [max(0.0, f - r["modes"][name]["fps_iqr"][0]) for f, r in zip(fps, rows)]
            high = [max(0.0, r["modes"][name]["fps_iqr"][1] - f) for f, r in zip(fps, rows)]
            ax.errorbar(polygons, fps, yerr=[low, high], color=color, marker=marker, ls=line,
                        capsize=2, label=LABELS[name])
    ax.plot(polygons, [r["paper"]["shade"] for r in rows], "k-o", mfc="white", label="paper shading (FX2000)")
    ax.plot(polygons, [r["paper"]["stipple"] for r in rows], "k--s", mfc="white", label="paper stippling (FX2000)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("polygons")
    ax.set_ylabel("frames per second (median, IQR bars)")
    mach = report["machine"]
    ax.set_title(f"Table 1 at {report['settings']['size']} px: {mach.get('gl_renderer', '')[:40]}, "
                 f"{mach['llvmpipe_threads']} threads", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "table1.png", dpi=110)
    plt.close(fig)
    dots = report.get("dot_count")
    if dots:
        fig, ax = plt.subplots(figsize=(6, 4))
        d = dots["rows"]
        x = [r["dark_pixels"] for r in d]
        y = [r["fps"] for r in d]
        ax.errorbar(x, y, yerr=[[max(0.0, f - r["fps_iqr"][0]) for f, r in zip(y, d)],
                                [max(0.0, r["fps_iqr"][1] - f) for f, r in zip(y, d)]],
                    marker="o", capsize=3)
        ax.set_ylim(0, max(r["fps_iqr"][1] for r in d) * 1.2)
        ax.set_xlabel("black dot pixels on screen")
        ax.set_ylabel("stippling fps (median, IQR bars)")
        ax.set_title(f"Dot count independence: {dots['model']} ({dots['faces']:,} faces)", fontsize=9)
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "dot_count.png", dpi=110)
        plt.close(fig)


def main(argv=None):
    args = build_parser().parse_args(argv)
    if args.frames < 1 or args.warmup < 0:
        raise SystemExit("--frames must be >= 1 and --warmup >= 0")
    run(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
