"""Tone from shape: precompute time against mesh size, occlusion against a ray count, tone
error of ``--tone ao`` against an occlusion-shaded reference, and the per-frame cost.

* precompute: ambient occlusion (voxel grid, ``geometry.occlusion``) and
  curvature (``geometry.shape_tone``, welding and edges included) on
  icospheres from 5,120 to 1.3M triangles, no cache (the best of three runs
  up to 327,680 triangles; the 1-minute load average is recorded per row);
* accuracy: the grid against an exact ray count (256 rays) on a dish in a
  plane and on a torus;
* tone error: the hit-rule benchmark's measure (``bench.hit_rules.measure``)
  of a stippled render with ``--tone ao`` against the shade style's
  intensity with the same tone (what the attributes pass carries), and of a
  stippled render without tone against that same reference;
* per frame: the median frame time of a 327,680-triangle sphere at 512 x 512
  with and without tone, after the precompute.

    python -m bench.tone --out bench/results
"""

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from bench.hit_rules import _cpu, measure  # noqa: E402


def sizes(quick):
    import trimesh

    levels = (4, 5, 6) if quick else (4, 5, 6, 7, 8)
    out = []
    for level in levels:
        m = trimesh.creation.icosphere(level)
        out.append((f"icosphere({level})", m.vertices, m.faces, m.vertex_normals))
    return out


def _load():
    import os

    return os.getloadavg()[0]


def precompute_rows(quick):
    from pystipple.geometry.mesh import Mesh
    from pystipple.geometry.occlusion import grid_occlusion
    from pystipple.render.mapper import StippleMapper

    rows = []
    for name, v, f, n in sizes(quick):
        repeats = 3 if len(f) <= 400_000 else 1  # the best of three: the CPU is shared
        ao_times, curvature_times = [], []
        for _ in range(repeats):
            start = time.perf_counter()
            grid_occlusion(v, f, n, closed=True)
            ao_times.append(time.perf_counter() - start)
            # time the computation, not the disk cache
            mapper = StippleMapper(Mesh(v, f, n, name=name), cache_features=False)
            start = time.perf_counter()
            mapper.shape_terms().curvature
            curvature_times.append(time.perf_counter() - start)
        ao_s, curvature_s = min(ao_times), min(curvature_times)
        rows.append({"mesh": name, "faces": int(len(f)), "vertices": int(len(v)),
                     "occlusion_s": round(ao_s, 3), "curvature_s": round(curvature_s, 3),
                     "occlusion_runs_s": [round(t, 3) for t in ao_times],
                     "curvature_runs_s": [round(t, 3) for t in curvature_times],
                     "load_average": round(_load(), 2)})
        print(f"{name:>14} {len(f):>8} faces  occlusion {ao_s:6.2f} s  curvature "
              f"{curvature_s:6.2f} s", flush=True)
    return rows


def accuracy_rows():
    import trimesh

    from bench.shapes import height_field

    from pystipple.geometry.occlusion import grid_occlusion, ray_occlusion

    torus = trimesh.creation.torus(1.0, 0.4, major_sections=48, minor_sections=24)
    dish = height_field(k=33)
    cases = [("dish in a plane", dish.vertices, dish.faces, dish.normals, 1.5, False),
             ("torus 1 / 0.4", torus.vertices, torus.faces, torus.vertex_normals, None, True)]
    rows = []
    for name, v, f, n, radius, closed in cases:
        fast = grid_occlusion(v, f, n, radius=radius, closed=closed)
        which = np.arange(0, len(v), max(1, len(v) // 120))
        slow = ray_occlusion(v, f, n, radius=radius, which=which)
        d = fast[which] - slow
        rows.append({"mesh": name, "vertices_checked": int(len(which)),
                     "mean_abs_error": round(float(np.abs(d).mean()), 4),
                     "max_abs_error": round(float(np.abs(d).max()), 4),
                     "bias": round(float(d.mean()), 4),
                     "correlation": round(float(np.corrcoef(fast[which], slow)[0, 1]), 4),
                     "reference_mean": round(float(slow.mean()), 4)})
        print(f"{name:>16}: mean |grid - rays| {np.abs(d).mean():.3f}, correlation "
              f"{rows[-1]['correlation']:.3f}", flush=True)
    return rows


def tone_error_rows(window, quick):
    from bench.hit_rules import meshes
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.render.property import Property
    from pystipple.render.tone import Tone
    from pystipple.texture.tone_texture import default_texture

    texture = default_texture()
    tone = Tone(ao=0.6)
    chosen = {k: v for k, v in meshes(quick=True).items() if k in ("torus", "capsule")}
    if not quick:
        from bench.hit_rules import _scene_mesh

        mesh, source = _scene_mesh("neck", "vertebrae")
        chosen["vertebrae"] = (mesh, source)
    rows = []
    for name, (mesh, source) in chosen.items():
        for view in ((0.0, 25.0), (40.0, 10.0)):
            renders = {}
            for label, t in (("tone", tone), ("plain", None)):
                r = Renderer(texture=texture)
                r.add_actor(Actor(mesh, Property(tone=t, texture_screen_size=2 * texture.size)))
                r.reset_camera()
                r.camera.azimuth(view[0]).elevation(view[1]).zoom(1.3)
                renders[label] = (window.render(r), window.render_attributes(r))
            reference = renders["tone"][1]  # the occlusion-shaded intensity
            toned = measure(renders["tone"][0], reference, texture, 2.0)
            plain = measure(renders["plain"][0], reference, texture, 2.0)
            rows.append({"mesh": name, "source": source, "view": list(view),
                         "tone_error_with_tone": round(toned["tone_error"], 4),
                         "tone_error_without_tone": round(plain["tone_error"], 4)})
            print(f"{name:>10} {view}: tone error --tone ao {100 * toned['tone_error']:.2f} %, "
                  f"plain stipple vs the same reference {100 * plain['tone_error']:.2f} %",
                  flush=True)
    return rows


def frame_rows(window, frames):
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.render.property import Property
    from pystipple.render.tone import Tone

    mesh = from_trimesh(trimesh.creation.icosphere(7), name="sphere")
    rows = []
    times = {}
    for label, tone in (("none", None), ("ao,curvature,depth", Tone(0.6, 0.4, 0.5)),
                        ("none again", None)):
        r = Renderer()
        r.add_actor(Actor(mesh, Property(tone=tone)))
        r.reset_camera()
        window.render(r)  # precompute, upload, compile
        samples = []
        for k in range(frames):
            r.camera.azimuth(1.0)
            start = time.perf_counter()
            window.render(r)
            samples.append(time.perf_counter() - start)
        times[label] = float(np.median(samples))
        rows.append({"tone": label, "faces": int(len(mesh.faces)), "frames": frames,
                     "median_ms": round(1000 * times[label], 1),
                     "min_ms": round(1000 * min(samples), 1)})
        print(f"frame at 512 x 512, tone {label}: median {1000 * times[label]:.1f} ms", flush=True)
    return rows


def run(args):
    from pystipple.render.gl.window import OffscreenWindow

    out = {"cpu": _cpu(), "note": "CPU shared with other jobs: timings are noisy"}
    out["precompute"] = precompute_rows(args.quick)
    out["accuracy"] = accuracy_rows()
    with OffscreenWindow(256, 256) as window:
        out["tone_error"] = tone_error_rows(window, args.quick)
    with OffscreenWindow(512, 512) as window:
        out["per_frame"] = frame_rows(window, 3 if args.quick else 9)
    if args.out:
        folder = Path(args.out)
        folder.mkdir(parents=True, exist_ok=True)
        from pystipple.files.atomic import atomic_output

        path = folder / "tone.json"
        with atomic_output(path) as tmp:
            Path(tmp).write_text(json.dumps(out, indent=1) + "\n")
        print(f"wrote {path}")
    return out


def build_parser(parser=None):
    parser = parser or argparse.ArgumentParser(description=__doc__,
                                               formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", help="folder for tone.json")
    parser.add_argument("--quick", action="store_true", help="small meshes only")
    return parser


def main(argv=None):
    return run(build_parser().parse_args(argv))


if __name__ == "__main__":
    main()
