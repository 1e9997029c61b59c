"""Measure the paper's visual claims: dots stick to the surface, keep size and density.

Writes bench/results/coherence.json and bench/results/coherence_*.png; with
--docs also the figures of the docs pages under docs/ (rotation and zoom GIFs, a
stippled scene, copies of the plots).

    python bench/coherence.py [--size 384] [--texture tone.png] [--docs] [--quick]

Variants, all measured with the same definitions (pystipple.analysis.coherence):
object space with cube splitting (the paper), object space with one fixed
cube size (no splitting), and the screen-space baseline (the same texture
fixed in window coordinates, same tones per pixel).
"""

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pystipple.analysis import coherence as C  # noqa: E402
from pystipple.analysis.animation import SEQUENCE_TEXEL_PX, ZOOM_BLEND  # noqa: E402
from pystipple.render.styles import DEFAULT_HIT  # noqa: E402
from pystipple.render.actor import Actor  # noqa: E402
from pystipple.render.lighting import Material  # noqa: E402
from pystipple.geometry.mesh import Mesh  # noqa: E402
from pystipple.render.renderer import Renderer  # noqa: E402
from pystipple.texture.tone_texture import ToneTexture, default_texture  # noqa: E402
from pystipple.render.gl.window import OffscreenWindow  # noqa: E402
from pystipple.output.images import write_image  # noqa: E402

RESULTS = ROOT / "bench" / "results"
DOCS = ROOT / "docs"


def meshes():
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh

    torus = trimesh.creation.torus(1.0, 0.4, major_sections=96, minor_sections=48)
    # Tilted, so that turning about the view-up axis moves the ring across the screen.
    torus.apply_transform(trimesh.transformations.rotation_matrix(np.radians(60), [1, 0, 0]))
    return {"sphere": from_trimesh(trimesh.creation.icosphere(4), name="sphere"),
            "torus": from_trimesh(torus, name="torus")}


def plane(half=1.0, divisions=16):
    """A square facing +z, tilted a little so no axis tie decides the cube side."""
    n = np.array([0.2, 0.1, 1.0])
    n /= np.linalg.norm(n)
    u = np.cross(n, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(n, u)
    s = np.linspace(-half, half, divisions + 1)
    vertices = np.array([a * u + b * v for b in s for a in s])
    k = divisions + 1
    faces = [[j * k + i, j * k + i + 1, (j + 1) * k + i + 1] for j in range(divisions)
             for i in range(divisions)]
    faces += [[j * k + i, (j + 1) * k + i + 1, (j + 1) * k + i] for j in range(divisions)
              for i in range(divisions)]
    return Mesh(vertices, np.array(faces), np.tile(n, (len(vertices), 1)), name="plane")


def scene(mesh, texture, ts, height, zoom=1.0, fixed=False, blend=None, material=None):
    r = Renderer(texture=texture)
    actor = r.add_actor(Actor(mesh, texture_screen_size=ts, blend=blend,
                              material=material or Material()))
    r.reset_camera()
    r.camera.zoom(zoom)
    if fixed:  # the cube edge inverse mapping gives the first frame, kept for good
        actor.property = actor.property.replace(
            cube_size=ts * r.camera.world_per_pixel(actor.center, height))
    return r


def rotation_study(window, texture, args):
    """Persistence at 1 degree of azimuth per frame, headlight, several texel sizes."""
    out = []
    n = texture.size
    for name, mesh in meshes().items():
        for texel in args.texels:
            ts = texel * n
            r = scene(mesh, texture, ts, window.height, zoom=args.fill)
            r.camera.elevation(20.0)
            frames = C.capture_sequence(r, window, args.rotation_frames,
                                        rotate=float(args.rotation_frames - 1))
            variants = {"object": frames,
                        "screen": [C.screen_space_frame(f, texture.grey, ts) for f in frames]}
            r = scene(mesh, texture, ts, window.height, zoom=args.fill, fixed=True)
            r.camera.elevation(20.0)
            variants["no-split"] = C.capture_sequence(r, window, args.rotation_frames,
                                                      rotate=float(args.rotation_frames - 1))
            for variant, fr in variants.items():
                pooled = C.pool(C.dot_persistence(a, b, texture.tones) for a, b in zip(fr, fr[1:]))
                dots = C.find_dots(fr[0].darkness, fr[0].mask).centroids
                q, vis, _ = C.warp(fr[0], fr[1], dots)
                pooled.update(mesh=name, variant=variant, texel_px=texel, texture_screen_size=ts,
                              motion_px=float(np.median(np.linalg.norm(q - dots, axis=1)[vis])))
                out.append(pooled)
                print(f"rotation {name:6s} texel {texel} px {variant:8s} facing unchanged "
                      f"{_pct(pooled['facing_persistence_unchanged'])}  all unchanged "
                      f"{_pct(pooled['persistence_unchanged'])}  motion "
                      f"{pooled['motion_px']:.1f} px", flush=True)
                light, chance, count = C.tone_share(pooled, C.light_tones(texture))
                pooled.update(light_persistence=light, light_chance=chance, light_dots=count)
                by_tone = pooled["facing_unchanged_by_tone"]
                print(f"    light tones {_pct(light)} (chance {_pct(chance)}, {count} dots); by tone: "
                      + "  ".join(f"{t}: {_pct(f / n if n else None)}/{_pct(c / n if n else None)}"
                                  for t, (n, f, c) in sorted(by_tone.items())))
    return out


def _pct(x):
    return "  -  " if x is None else f"{100 * x:5.1f}%"


def zoom_study(window, texture, args):
    """Density and dot size over a 16x zoom of a plane of constant tone; level switches."""
    zooms = 16.0 ** np.linspace(0.0, 1.0, args.zoom_frames)
    ts = args.zoom_texel * texture.size
    out = {"zoom": zooms.tolist(), "texture_screen_size": ts, "tones": {}}
    for tone_name, ambient in (("light", 0.8), ("mid", 0.55)):
        material = Material(ambient=ambient, diffuse=0.0)  # constant tone everywhere
        rows = {}
        # "object" is what a zoom gets by default (animation.sequence_property).
        for variant, kw in (("object", {}), ("object, split blend", {"blend": True}),
                            ("object, no blend", {"blend": False}),
                            ("no-split", {"fixed": True})):
            r = scene(plane(), texture, ts, window.height, material=material, **kw)
            frames = C.capture_sequence(r, window, args.zoom_frames, zoom=(1.0, 16.0))
            rows[variant] = _zoom_row(frames, texture)
            if variant == "object":
                rows["screen"] = _zoom_row([C.screen_space_frame(f, texture.grey, ts)
                                            for f in frames], texture, persistence=False)
                back = C.capture_sequence(r, window, args.zoom_frames, zoom=(16.0, 1.0))
                rows["object, zoom out"] = _zoom_row(back, texture, measures=False)
        out["tones"][tone_name] = {"ambient": ambient, "variants": rows}
        for variant, row in rows.items():
            if "density" in row:
                print(f"zoom {tone_name:5s} {variant:17s} density x{row['density_spread']['ratio']:.1f} "
                      f"(+-{100 * row['density_spread']['deviation']:.0f}%)  dot area "
                      f"x{row['area_spread']['ratio']:.1f} (+-{100 * row['area_spread']['deviation']:.0f}%)"
                      f"  ink +-{100 * row['ink_spread']['deviation']:.0f}%  weighted density "
                      f"+-{100 * row['weighted_density_spread']['deviation']:.0f}%", flush=True)
            if row.get("switches"):
                print(f"     {variant}: changed at switches {_pct(row['change_at_switch'])}, "
                      f"ordinary median {_pct(row['change_ordinary_median'])}, "
                      f"largest {_pct(row['change_max'])} at frame {row['change_max_frame']}")
    return out


def _zoom_row(frames, texture, persistence=True, measures=True):
    row = {}
    if measures:
        stats = [C.density_and_size(f.darkness, f.mask) for f in frames]
        for key in ("density", "dot_area", "ink", "dots", "weighted_density"):
            row[key] = [s[key] for s in stats]
        row["density_spread"] = C.spread(row["density"])
        row["area_spread"] = C.spread(row["dot_area"])
        row["ink_spread"] = C.spread(row["ink"])
        row["weighted_density_spread"] = C.spread(row["weighted_density"])
    if persistence and frames[0].states is not None:
        row["levels"] = [f.states[0].level for f in frames]
        row["blend_weight"] = [f.states[0].blend_weight for f in frames]
        switches = C.level_switches(frames)
        # Share of frame t's dots not found in t + 1 (the tone is constant, so all should stay).
        change = [1.0 - (p["persistence_unchanged"] or 0.0)
                  for p in (C.dot_persistence(a, b, texture.tones) for a, b in zip(frames, frames[1:]))]
        row["change"] = change
        row["switches"] = switches
        ordinary = [c for t, c in enumerate(change) if t not in switches]
        row["change_at_switch"] = max((change[t] for t in switches), default=None)
        row["change_ordinary_median"] = float(np.median(ordinary)) if ordinary else None
        row["change_max"] = float(max(change))
        row["change_max_frame"] = int(np.argmax(change))
    return row


def plots(results, folder):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    written = []
    rot = results["rotation"]
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8), sharey=True)
    for ax, key, title in ((axes[0], "light_persistence", "light tones, facing"),
                           (axes[1], "facing_persistence_unchanged", "all tones, facing")):
        names = sorted({(r["mesh"], r["texel_px"]) for r in rot})
        x = np.arange(len(names))
        for k, variant in enumerate(("object", "no-split", "screen")):
            values = [next((r[key] or 0.0) for r in rot if (r["mesh"], r["texel_px"]) == nm
                           and r["variant"] == variant) for nm in names]
            ax.bar(x + (k - 1) * 0.27, np.array(values) * 100, 0.27, label=variant)
            if key == "light_persistence":  # what a dot that does not stick would score
                chance = [next((r["light_chance"] or 0.0) for r in rot
                               if (r["mesh"], r["texel_px"]) == nm and r["variant"] == variant)
                          for nm in names]
                ax.plot(x + (k - 1) * 0.27, np.array(chance) * 100, "k_", ms=10,
                        label="chance level" if k == 2 else None)
        ax.axhline(95, color="k", lw=0.8, ls="--")
        ax.set_xticks(x, [f"{m}\n{t:g} px/\ntexel" for m, t in names], fontsize=7)
        ax.set_title(f"dots found again, 1 deg/frame, tone unchanged: {title}", fontsize=9)
    axes[0].set_ylabel("dots found again (%)")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    written.append(folder / "coherence_persistence.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    zoom = results["zoom"]
    z = np.array(zoom["zoom"])
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    rows = zoom["tones"]["light"]["variants"]
    for variant in ("object", "object, split blend", "object, no blend", "no-split", "screen"):
        row = rows[variant]
        label = "object (default: octave blend)" if variant == "object" else variant
        axes[0].loglog(z, np.array(row["density"]) * 1000, label=label)
        axes[1].semilogx(z, row["dot_area"], label=label)
    axes[0].loglog(z, np.array(rows["object"]["weighted_density"]) * 1000, "k--", lw=1,
                   label="default, ink-weighted")
    axes[0].set_title("dots per 1000 covered pixels (constant tone)", fontsize=9)
    axes[1].set_title("mean dot area (pixels)", fontsize=9)
    axes[1].set_yscale("log")
    for ax in axes[:2]:
        ax.set_xlabel("zoom")
    axes[0].legend(fontsize=8)
    row = rows["object, split blend"]
    axes[2].plot(np.arange(len(row["change"])), np.array(row["change"]) * 100, ".-",
                 label="split + blend")
    octave = rows["object"]
    axes[2].plot(np.arange(len(octave["change"])), np.array(octave["change"]) * 100, ".-",
                 label="octave blend (default)")
    nb = rows["object, no blend"]
    axes[2].plot(np.arange(len(nb["change"])), np.array(nb["change"]) * 100, ".-", label="split, no blend")
    for t in row["switches"]:
        axes[2].axvline(t, color="k", lw=0.6, ls=":")
    axes[2].set_title("dots of frame t lost in t+1 (%); dotted: level switch", fontsize=9)
    axes[2].set_xlabel("frame t")
    axes[2].legend(fontsize=8)
    fig.tight_layout()
    written.append(folder / "coherence_zoom.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    return written


def bean():
    """A kidney-like closed surface: a squashed sphere bent about its short axis."""
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh

    tm = trimesh.creation.icosphere(5)
    v = tm.vertices * [1.5, 0.8, 0.7]
    v[:, 1] += 0.35 * v[:, 0] ** 2 - 0.25 * np.exp(-4.0 * v[:, 0] ** 2) * (v[:, 1] < 0)
    return from_trimesh(trimesh.Trimesh(v, tm.faces, process=False), name="bean")


def docs_figures(texture, args):
    """Small GIFs of a rotation and a zoom, and a two-structure picture, under docs/."""
    import trimesh

    from pystipple.analysis.animation import render_sequence, write_animation
    from pystipple.geometry.mesh_files import from_trimesh

    DOCS.mkdir(exist_ok=True)
    size, ts = 256, 2.0 * texture.size
    organ = bean()
    with OffscreenWindow(size, size) as window:
        r = scene(organ, texture, ts, size, zoom=1.2)
        r.camera.elevation(20.0)
        images = [im for im, _ in render_sequence(r, window, 60, rotate=360.0 * 59 / 60)]
        write_animation(DOCS / "rotation.gif", images, fps=15)
        r = scene(organ, texture, ts, size, zoom=1.0)
        r.camera.elevation(20.0)
        images = [im for im, _ in render_sequence(r, window, 40, zoom=(1.0, 8.0))]
        write_animation(DOCS / "zoom.gif", images + images[::-1], fps=15)
    vessel = trimesh.creation.torus(0.45, 0.1, major_sections=64, minor_sections=24)
    vessel.apply_transform(trimesh.transformations.rotation_matrix(np.radians(70), [1, 0, 0]))
    with OffscreenWindow(384, 384) as window:
        r = Renderer(texture=texture)
        r.add_actor(Actor(from_trimesh(vessel, name="vessel"), texture_screen_size=ts))
        r.add_actor(Actor(organ, style="color-stipple", color=(0.9, 0.6, 0.5), opacity=0.45,
                          texture_screen_size=ts, material=Material(specular=0.3)))
        r.reset_camera()
        r.camera.elevation(20.0)
        r.camera.zoom(1.2)
        write_image(DOCS / "scene.png", window.render(r))
    for name in ("rotation.gif", "zoom.gif", "scene.png"):
        print(f"wrote docs/{name} ({(DOCS / name).stat().st_size / 1024:.0f} KiB)")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--size", type=int, default=512,
                   help="window size in pixels (default 512, the paper's viewport)")
    p.add_argument("--texture", help="tone texture PNG (default: the shipped one)")
    p.add_argument("--quick", action="store_true", help="fewer frames, for a smoke run")
    p.add_argument("--docs", action="store_true", help="also write the docs pages' figures to docs/")
    p.add_argument("--docs-only", action="store_true", help="only write the docs pages' figures")
    args = p.parse_args(argv)
    texture = ToneTexture.load(args.texture) if args.texture else default_texture()
    args.texels = (1, 1.5, 2, 3)  # texel edge in pixels at the first frame
    args.fill = 1.6  # zoom that makes the meshes fill most of the window
    args.rotation_frames = 4 if args.quick else 11
    args.zoom_frames = 17 if args.quick else 41
    args.zoom_texel = SEQUENCE_TEXEL_PX
    if args.docs_only:
        return docs_figures(texture, args)
    RESULTS.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    with OffscreenWindow(args.size, args.size) as window:
        results = {"texture": Path(texture.name).name, "texture_size": texture.size, "tones": texture.tones,
                   "window": args.size, "hit": DEFAULT_HIT,
                   "defaults": {"sequence_texel_px": SEQUENCE_TEXEL_PX, "zoom_blend": ZOOM_BLEND,
                                "rotation_blend": "split (True)"},
                   "frames": {"rotation": args.rotation_frames, "zoom": args.zoom_frames}, "rotation": rotation_study(window, texture, args),
                   "zoom": zoom_study(window, texture, args)}
    results["seconds"] = round(time.perf_counter() - start, 1)
    (RESULTS / "coherence.json").write_text(json.dumps(results, indent=1))
    written = plots(results, RESULTS)
    print(f"wrote bench/results/coherence.json and {len(written)} plots in {results['seconds']} s")
    if args.docs:
        docs_figures(texture, args)
        for path in written:
            shutil.copy(path, DOCS / path.name)


if __name__ == "__main__":
    main()
