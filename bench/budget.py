"""Calibrate the render estimate of ``pystipple.output.budget``: seconds per pixel, per face
drawn and per dot, and bytes per pixel of each format.

    python -m bench.budget --out bench/results          # about 3 minutes on 2 cores

Renders spheres of 1280, 20480 and 327680 triangles through the command line
(in this process, warm) at several sizes and formats, subtracts the same
command at 64 px (reading the mesh and preparing it, which the estimate does
not cover: it is made once the renderer is built), and fits the model's
coefficients by least squares.  Writes budget.json with every run, the
fitted coefficients, the estimate of each run under the module's current
constants, and the ratio measured / estimated.  Copy the fitted numbers into
``pystipple/output/budget.py`` when they move.
"""

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def meshes(folder):
    import trimesh

    paths = {}
    for level in (3, 5, 7):
        mesh = trimesh.creation.icosphere(level)
        path = Path(folder) / f"sphere{len(mesh.faces)}.ply"
        mesh.export(path)
        paths[len(mesh.faces)] = path
    return paths


def timed(argv, repeats=1):
    """The best wall time of ``repeats`` runs of the command (in this process) and its --json."""
    import contextlib
    import io

    from pystipple.cli import main

    best, report = None, {}
    for _ in range(repeats):
        out = io.StringIO()
        start = time.perf_counter()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(io.StringIO()):
            code = main([*map(str, argv), "--yes"])
        seconds = time.perf_counter() - start
        if code != 0:
            raise SystemExit(f"failed ({code}): {' '.join(map(str, argv))}")
        text = out.getvalue().strip()
        report = json.loads(text.splitlines()[-1]) if text.startswith("{") else {}
        best = seconds if best is None else min(best, seconds)
    return best, report


def render_runs(paths, folder, sizes, suffixes, styles=("stipple",), texel_px=(1,), repeats=2):
    rows = []
    for faces, mesh in paths.items():
        for suffix in suffixes:
            for style in styles:
                for texel in texel_px:
                    out = Path(folder) / f"out{suffix}"
                    extra = ["--style", style, "--texture-screen-size", 16 * texel,
                             "--no-progress", "--json"]
                    base, _ = timed(["render", mesh, "-o", out, "--size", 64, *extra], repeats)
                    for size in sizes:
                        seconds, report = timed(["render", mesh, "-o", out, "--size", size,
                                                 *extra], repeats)
                        rows.append({"kind": "render", "suffix": suffix, "style": style,
                                     "faces": faces, "width": size, "height": size,
                                     "texel_px": texel, "seconds": round(seconds - base, 4),
                                     "baseline": round(base, 4), "bytes": out.stat().st_size,
                                     "dots": report.get("dots")})
                        print(rows[-1], flush=True)
    return rows


def animation_runs(paths, folder, sizes, outputs, frames=12):
    rows = []
    for faces in sorted(paths)[:2]:
        for name in outputs:
            out = Path(folder) / name
            for size in sizes:
                _remove(out)
                seconds, _ = timed(["animate", paths[faces], "-o", out, "--size", size,
                                    "--frames", frames, "--no-progress"])
                size_bytes = _bytes(out)
                _remove(out)
                base, _ = timed(["animate", paths[faces], "-o", out, "--size", 16,
                                 "--frames", 1, "--no-progress"])
                _remove(out)
                rows.append({"kind": "animate", "suffix": Path(name).suffix, "style": "stipple",
                             "faces": faces, "width": size, "height": size, "frames": frames,
                             "seconds": round(seconds - base, 4), "baseline": round(base, 4),
                             "bytes": size_bytes})
                print(rows[-1], flush=True)
    return rows


def batch_runs(paths, sizes):
    """A batch case as a worker draws it: one window, Pillow's PNG, bytes back."""
    from pystipple.batch.tasks import render_case
    from pystipple.scene.options import RenderOptions

    rows = []
    for faces, mesh in paths.items():
        base = render_case(str(mesh), RenderOptions(size=(64, 64)))["seconds"]
        for size in sizes:
            result = render_case(str(mesh), RenderOptions(size=(size, size)))
            if result["status"] != "done":
                raise SystemExit(result["message"])
            rows.append({"kind": "batch", "suffix": ".png", "style": "stipple", "faces": faces,
                         "width": size, "height": size,
                         "seconds": round(result["seconds"] - base, 4), "baseline": round(base, 4),
                         "bytes": len(result["png"])})
            print(rows[-1], flush=True)
    return rows


def _remove(path):
    import shutil

    path = Path(path)
    if path.is_dir():
        shutil.rmtree(path)
    elif path.exists():
        path.unlink()


def _bytes(path):
    path = Path(path)
    return sum(p.stat().st_size for p in path.iterdir()) if path.is_dir() else path.stat().st_size


def fit(rows):
    """Least-squares coefficients of the budget model from the runs."""
    from pystipple.output import budget

    def lstsq(columns, target):  # non-negative least squares
        from scipy.optimize import nnls

        coef, _ = nnls(np.array(columns, dtype=float).T, np.array(target, dtype=float))
        return [float(c) for c in coef]

    tiled = [r for r in rows if r["kind"] == "render" and r["suffix"] == ".png"
             and r["style"] == "stipple"]
    px_s, face_s = lstsq([[r["width"] * r["height"] for r in tiled],
                          [r["faces"] * budget.tile_count(r["width"], r["height"])
                           for r in tiled]], [r["seconds"] for r in tiled])
    result = {"tiled_s_per_pixel": px_s, "s_per_face_draw": face_s}
    for suffix in (".svg", ".pdf"):
        vector = [r for r in rows if r["kind"] == "render" and r["suffix"] == suffix]
        if not vector:
            continue
        rest = [r["seconds"] - face_s * budget.VECTOR_PASSES * r["faces"] *
                budget.tile_count(r["width"], r["height"]) for r in vector]
        vpx, vdot = lstsq([[r["width"] * r["height"] for r in vector],
                           [r["dots"] for r in vector]], rest)
        result[f"vector_s_per_pixel{suffix}"], result[f"s_per_dot{suffix}"] = vpx, vdot
        result[f"bytes_per_dot{suffix}"] = max(r["bytes"] / r["dots"] for r in vector)
        result["dots_per_pixel"] = max([result.get("dots_per_pixel", 0.0)] + [
            r["dots"] * r["texel_px"] ** budget.DOT_EXPONENT / (r["width"] * r["height"])
            for r in vector])
    image = {}
    for r in rows:  # JPEG, TIFF, WebP, BMP: tiles into one array, then Pillow
        if r["kind"] == "render" and r["style"] == "stipple" and \
                r["suffix"] not in (".png", ".svg", ".pdf"):
            drawn = face_s * r["faces"] * budget.tile_count(r["width"], r["height"])
            image.setdefault(r["suffix"], []).append(
                max(0.0, r["seconds"] - drawn) / (r["width"] * r["height"]))
    result["image_s_per_pixel"] = {k: max(v) for k, v in image.items()}
    window = [r for r in rows if r["kind"] == "batch"]
    if window:  # one window, Pillow's PNG
        result["window_png_s_per_pixel"] = max(
            max(0.0, r["seconds"] - face_s * r["faces"]) / (r["width"] * r["height"])
            for r in window)
    per_px = {}
    for r in rows:
        if r["kind"] == "render" and r["suffix"] not in (".svg", ".pdf"):
            key = f"{r['suffix']} {r['style']}"
            per_px.setdefault(key, []).append(r["bytes"] / (r["width"] * r["height"]))
        if r["kind"] == "animate":
            key = f"animate {r['suffix'] or 'folder'}"
            per_px.setdefault(key, []).append(r["bytes"] / (r["width"] * r["height"]
                                                            * r["frames"]))
    result["bytes_per_pixel_max"] = {k: max(v) for k, v in per_px.items()}
    anim = [r for r in rows if r["kind"] == "animate"]
    if anim:
        frame_px = [r["width"] * r["height"] * r["frames"] for r in anim]
        frame_faces = [r["faces"] * r["frames"] for r in anim]
        result["animate_s_per_frame_pixel"], result["animate_s_per_frame_face"] = lstsq(
            [frame_px, frame_faces], [r["seconds"] for r in anim])
    return result


def with_estimates(rows):
    from pystipple.output import budget

    for r in rows:
        if r["kind"] == "render":
            est = budget.estimate(r["width"], r["height"], r["suffix"], faces=r["faces"],
                                  style=r["style"], texel_px=r.get("texel_px", 1))
        elif r["kind"] == "batch":
            est = budget.estimate_batch_case(r["width"], r["height"], faces=r["faces"])
        else:
            est = budget.estimate_animation(r["width"], r["height"], r["frames"],
                                            r["suffix"] or "", faces=r["faces"])
        r["estimated_seconds"] = round(est.seconds, 3)
        r["estimated_bytes"] = est.bytes
        r["seconds_ratio"] = round(r["seconds"] / est.seconds, 3) if est.seconds else None
        r["bytes_ratio"] = round(r["bytes"] / est.bytes, 3) if est.bytes else None
    return rows


def build_parser(parser=None):
    parser = parser or argparse.ArgumentParser(prog="python -m bench.budget",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("--out", required=True, help="folder for budget.json")
    parser.add_argument("--quick", action="store_true", help="small sizes only (a smoke run)")
    return parser


def main(argv=None):
    return run(build_parser().parse_args(argv))


def run(args):
    from bench.timing import cpu_model

    quick = args.quick
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="bench_budget_") as folder:
        paths = meshes(folder)
        if quick:
            paths = {f: p for f, p in paths.items() if f <= 20480}
        big = (256, 512) if quick else (1024, 4096, 8192)
        rows = render_runs(paths, folder, big, (".png",))  # every mesh: the cost per face
        small = {f: p for f, p in paths.items() if f <= 20480}
        rows += render_runs(small, folder, big[:1] if quick else (2048,),
                            (".png",), styles=("shade", "color-stipple"))
        rows += render_runs(small, folder, big[-1:] if quick else (4096,),
                            (".jpg", ".tif", ".webp", ".bmp"))
        rows += render_runs(small, folder, big[:2] if quick else (2048, 4096), (".svg", ".pdf"),
                            texel_px=(1, 2))
        rows += batch_runs(small, (256,) if quick else (1024, 4096))
        rows += animation_runs(paths, folder, (64,) if quick else (256, 512),
                               ("out.gif", "frames"), frames=4 if quick else 12)
    report = {"machine": {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
                          "load_before": load_before, "load_after": os.getloadavg()},
              "fitted": fit(rows), "runs": with_estimates(rows)}
    ratios = [r["seconds_ratio"] for r in report["runs"] if r["seconds_ratio"]
              and r["estimated_seconds"] > 0.5]
    report["seconds_ratio_range_over_half_a_second"] = [min(ratios), max(ratios)] if ratios else None
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "budget.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "runs"}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
