"""Error against run time: the stippling's tone error, and the surface pipeline's error.

Renderer: for texture sizes 16/32/64, tone counts 4/8/16, two texture
screen sizes T_s and level blending on/off, the frame time (all
configurations interleaved) and the tone reproduction error: the mean
absolute difference, on covered pixels, between the stippled image
low-pass filtered at the dot spacing and the shaded intensity image.  The
camera turns and dollies in and out so cube levels split and blend.

Surface pipeline: marching cubes (voxel step 1/2/3) and decimation to a face
count, against the mean distance of the full-resolution surface's vertices
to the result; build time against that error.

    python -m bench.error_vs_time --out bench/results
"""

import argparse
import csv
import json
import sys
import time
from pathlib import Path

import numpy as np

SIZES = (16, 32, 64)
TONES = (4, 8, 16)
TS_TEXELS_PER_PIXEL = (1.0, 0.5)  # T_s = size / k: dots of one and of two pixels
DOLLY = 1.02  # per frame; 12 frames in, 12 out: the ratio reaches the blend band


def build_parser(parser=None):
    p = parser or argparse.ArgumentParser(prog="bench.error_vs_time", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", default="bench/results", help="output folder (default bench/results)")
    p.add_argument("--cache", help="folder for meshes (default OUT/meshes)")
    p.add_argument("--size", type=int, default=512, help="viewport edge (default 512)")
    p.add_argument("--frames", type=int, default=24, help="timed frames per configuration")
    p.add_argument("--warmup", type=int, default=3)
    p.add_argument("--every", type=int, default=4, help="measure the error every N-th frame")
    p.add_argument("--row", default="Head stippling", help="Table 1 row whose mesh is rendered")
    p.add_argument("--polygons-scale", type=float, default=1.0)
    p.add_argument("--synthetic", action="store_true", help="synthetic meshes (smoke runs)")
    p.add_argument("--surface-targets", type=int, nargs="*", default=[20000, 50000, 100000, 200000],
                   help="face counts of the surface pipeline study")
    p.add_argument("--no-surface", action="store_true", help="skip the surface pipeline study")
    p.add_argument("--quiet", action="store_true")
    return p


def dot_spacing_pixels(texture_size, tones, texture_screen_size):
    """Screen extent over which a tone is defined: sqrt(tones) texels (ordered dither)."""
    return max(1.0, np.sqrt(tones) * texture_screen_size / texture_size)


def tone_error(stippled, intensity, mask, width):
    """Mean |low-pass(stippled) - intensity| on covered pixels; the filter ignores the background."""
    from scipy import ndimage

    m = mask.astype(np.float64)
    size = max(1, int(round(width)))
    blurred = ndimage.uniform_filter(stippled * m, size) / np.maximum(ndimage.uniform_filter(m, size), 1e-9)
    return float(np.mean(np.abs(blurred - intensity)[mask]))


def _camera_step(camera, index, degrees=2.0):
    camera.azimuth(degrees)
    camera.dolly(DOLLY if (index // 12) % 2 == 0 else 1.0 / DOLLY)


def renderer_study(mesh, window, frames, warmup, every, progress=None):
    from OpenGL import GL

    from pystipple.render.renderer import Renderer
    from pystipple.texture.tone_texture import bayer_texture

    from .timing import interleaved, summary

    configs = [(s, t, k, b) for s in SIZES for t in TONES for k in TS_TEXELS_PER_PIXEL for b in (True, False)]
    renderers = {}
    for size, tones, k, blend in configs:
        # The full ramp (to all black) makes the tone comparable to the intensity.
        texture = bayer_texture(size, tones, max_coverage=1.0)
        r = Renderer(texture=texture)
        r.add_actor(mesh, style="stipple", texture_screen_size=size / k, blend=blend)
        r.reset_camera()
        renderers[(size, tones, k, blend)] = r

    def draw_with(key):
        r = renderers[key]

        def draw(index):
            _camera_step(r.camera, index)
            window.render(r)
            GL.glFinish()
        return draw

    samples = interleaved({key: draw_with(key) for key in configs}, frames, warmup, progress)
    rows = []
    for key in configs:  # replay each camera path, untimed, to measure the error
        size, tones, k, blend = key
        r = renderers[key]
        r.reset_camera()
        shade = Renderer()
        shade.add_actor(mesh, style="shade")
        shade.camera = r.camera
        shade.light = r.light
        errors, blends = [], []
        for index in range(warmup + frames):
            _camera_step(r.camera, index)
            image = window.render(r)
            if index % every == 0:
                blends.append(r.actors[0].last_state.blend_weight)
                intensity = window.render(shade)[..., 0] / 255.0
                mask = window.read_depth() < 1.0
                width = dot_spacing_pixels(size, tones, size / k)
                errors.append(tone_error(image[..., 0] / 255.0, intensity, mask, width))
        stats = summary(samples[key])
        rows.append({"texture_size": size, "tones": tones, "texture_screen_size": size / k,
                     "blend": blend, "error": float(np.mean(errors)), "error_max": float(np.max(errors)),
                     "frames_blending": int(np.count_nonzero(np.array(blends) > 0)),
                     "frame_ms": stats["ms"], "fps": stats["fps"], "fps_iqr": stats["fps_iqr"],
                     "cpu_ms": stats["cpu_ms"]})
    return rows


def surface_study(scene, structure, targets, cache=None):
    """Marching cubes step x face count: build time and mean distance to the full surface."""
    import pymeshlab
    from skimage import measure
    from scipy import ndimage

    from .face_count import to_face_count
    from .meshes import structure_mask

    mask, spacing, source = structure_mask(scene, structure)
    smooth = ndimage.gaussian_filter(np.pad(mask.astype(np.float32), 2), 1.0)
    reference, ref_faces, _, _ = measure.marching_cubes(smooth, 0.5, spacing=spacing)
    rows = []
    for step in (1, 2, 3):
        t0 = time.perf_counter()
        v, f, _, _ = measure.marching_cubes(smooth, 0.5, spacing=spacing, step_size=step)
        t_mc = time.perf_counter() - t0
        for target in [None] + list(targets):
            t1 = time.perf_counter()
            if target is not None:
                if target >= len(f):
                    continue
                dv, df = to_face_count(v, f, target)
            else:
                dv, df = v, f
            t_dec = time.perf_counter() - t1
            ms = pymeshlab.MeshSet()
            ms.add_mesh(pymeshlab.Mesh(reference.astype(np.float64), ref_faces.astype(np.int32)))
            ms.add_mesh(pymeshlab.Mesh(np.asarray(dv, dtype=np.float64), np.asarray(df, dtype=np.int32)))
            d = ms.get_hausdorff_distance(sampledmesh=0, targetmesh=1, samplevert=True,
                                          samplenum=len(reference))
            rows.append({"step": step, "target_faces": target, "faces": int(len(df)),
                         "build_s": t_mc + t_dec, "marching_cubes_s": t_mc, "decimation_s": t_dec,
                         "mean_distance_mm": float(d["mean"]), "rms_distance_mm": float(d["RMS"]),
                         "max_distance_mm": float(d["max"])})
    return {"scene": scene, "structure": structure, "source": source,
            "reference_faces": int(len(ref_faces)), "rows": rows}


def pareto(points):
    """Indices of the points no other point beats in both time and error (lower is better)."""
    best, front = np.inf, []
    for i in sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1])):
        if points[i][1] < best:
            best = points[i][1]
            front.append(i)
    return front


def run(args):
    from pystipple.render.gl import context as gl_context

    gl_context.gl_platform()
    from tqdm import tqdm

    from pystipple.render.gl.window import OffscreenWindow

    from .meshes import TABLE1, SceneMeshes, synthetic_loader
    from .table1 import command_line
    from .timing import gl_strings, llvmpipe_threads, machine

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    meshes = SceneMeshes(args.cache or out / "meshes", synthetic_loader if args.synthetic else None)
    row = next(r for r in TABLE1 if r.model == args.row)
    mesh, mesh_info = meshes.row_mesh(row, max(8, round(row.polygons * args.polygons_scale)))
    n_configs = len(SIZES) * len(TONES) * len(TS_TEXELS_PER_PIXEL) * 2
    with OffscreenWindow(args.size) as window:
        info = machine(gl_strings())
        with tqdm(total=n_configs * (args.frames + args.warmup), desc="error vs time", unit="frame",
                  disable=args.quiet, file=sys.stderr) as bar:
            render_rows = renderer_study(mesh, window, args.frames, args.warmup, args.every, bar)
        info["llvmpipe_threads"] = llvmpipe_threads()  # started lazily, so counted after drawing
    surface = None
    if not args.no_surface:
        scene, structure = ("head-ct", "skin") if not args.synthetic else ("vessel-phantom", "vessels")
        surface = surface_study(scene, structure, args.surface_targets)
    report = {"command": command_line().replace("bench.table1", "bench.error_vs_time"),
              "machine": info, "mesh": {"model": row.model, "faces": mesh.face_count, **mesh_info},
              "renderer": render_rows, "surface": surface}
    write_outputs(out, report)
    print(format_tables(report))
    return report


def format_tables(report):
    lines = ["| texture | tones | T_s px | blend | tone error | frame ms | fps |", "|---|---|---|---|---|---|---|"]
    for r in sorted(report["renderer"], key=lambda r: r["error"]):
        lines.append(f"| {r['texture_size']} | {r['tones']} | {r['texture_screen_size']:g} | "
                     f"{'on' if r['blend'] else 'off'} | {r['error']:.4f} | {r['frame_ms']:.1f} | {r['fps']:.1f} |")
    surface = report.get("surface")
    if surface:
        lines += ["", f"Surface pipeline ({surface['source']}; reference {surface['reference_faces']:,} faces)", "",
                  "| MC step | faces | build s | mean distance mm | max distance mm |", "|---|---|---|---|---|"]
        for r in surface["rows"]:
            lines.append(f"| {r['step']} | {r['faces']:,} | {r['build_s']:.2f} | {r['mean_distance_mm']:.4f} | "
                         f"{r['max_distance_mm']:.3f} |")
    return "\n".join(lines)


def write_outputs(out, report):
    (out / "error_vs_time.json").write_text(json.dumps(report, indent=2) + "\n")
    (out / "error_vs_time.md").write_text(format_tables(report) + "\n")
    with open(out / "error_vs_time_renderer.csv", "w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(["texture_size", "tones", "texture_screen_size", "blend", "error", "error_max",
                    "frames_blending", "frame_ms", "fps", "cpu_ms"])
        for r in report["renderer"]:
            w.writerow([r["texture_size"], r["tones"], r["texture_screen_size"], int(r["blend"]),
                        round(r["error"], 5), round(r["error_max"], 5), r["frames_blending"],
                        round(r["frame_ms"], 3), round(r["fps"], 2), round(r["cpu_ms"], 3)])
    if report.get("surface"):
        with open(out / "error_vs_time_surface.csv", "w", newline="") as handle:
            w = csv.writer(handle)
            keys = ["step", "target_faces", "faces", "build_s", "marching_cubes_s", "decimation_s",
                    "mean_distance_mm", "rms_distance_mm", "max_distance_mm"]
            w.writerow(keys)
            for r in report["surface"]["rows"]:
                w.writerow([r[k] for k in keys])
    plot(out, report)


def plot(out, report):
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib import pyplot as plt

    panels = 2 if report.get("surface") else 1
    fig, axes = plt.subplots(1, panels, figsize=(6.2 * panels, 4.6), squeeze=False)
    ax = axes[0][0]
    rows = report["renderer"]
    pts = [(r["frame_ms"], r["error"]) for r in rows]
    markers = {16: "o", 32: "s", 64: "^"}
    colors = {4: "C0", 8: "C1", 16: "C2"}
    for r in rows:
        ax.scatter(r["frame_ms"], r["error"], marker=markers[r["texture_size"]], color=colors[r["tones"]],
                   facecolors="none" if not r["blend"] else colors[r["tones"]], s=36)
    front = pareto(pts)
    ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "k-", lw=1, label="Pareto front")
    for size, m in markers.items():
        ax.scatter([], [], marker=m, color="grey", label=f"texture {size}")
    for tones, c in colors.items():
        ax.scatter([], [], marker="o", color=c, label=f"{tones} tones")
    ax.scatter([], [], marker="o", facecolors="none", color="grey", label="blend off (hollow)")
    ax.set_xlabel("frame time, ms (median)")
    ax.set_ylabel("tone error (mean |low-pass - intensity|)")
    ax.set_title(f"Renderer: {report['mesh']['model']} ({report['mesh']['faces']:,} faces)", fontsize=9)
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)
    if panels == 2:
        ax = axes[0][1]
        rows = report["surface"]["rows"]
        pts = [(r["build_s"], r["mean_distance_mm"]) for r in rows]
        for step, c in zip((1, 2, 3), ("C0", "C1", "C2")):
            sel = [r for r in rows if r["step"] == step]
            ax.scatter([r["build_s"] for r in sel], [r["mean_distance_mm"] for r in sel], color=c,
                       label=f"marching cubes step {step}")
            for r in sel:
                ax.annotate(f"{r['faces'] // 1000}k", (r["build_s"], r["mean_distance_mm"]), fontsize=6)
        front = pareto(pts)
        ax.plot([pts[i][0] for i in front], [pts[i][1] for i in front], "k-", lw=1, label="Pareto front")
        ax.set_xlabel("build time, s")
        ax.set_ylabel("mean distance to the full surface, mm")
        ax.set_title(f"Surface pipeline: {report['surface']['source'][:60]}", fontsize=8)
        ax.legend(fontsize=7)
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "error_vs_time.png", dpi=110)
    plt.close(fig)


def main(argv=None):
    run(build_parser().parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
