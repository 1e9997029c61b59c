"""The HTML figure in the browser, beside ``pystipple render`` and the view's frame stream.

    python -m bench.html_figure [--size 256] [--out bench/results] [--skip-head-skin]

Issue 33's goals, each measured in Debian's chromium (WebGL through SwiftShader on this
machine's CPU cores, the page opened from file:// with every other request blocked):

- the picture at rest agrees with ``pystipple render`` at the same camera and size on
  >= 97 % of pixels (within 8 grey levels), for the liver, neck and head scenes;
- dot persistence over a 1-degree turn (``pystipple.analysis.coherence``, the facing,
  tone-unchanged share) in the browser is within 2 points of the native frames; both
  are measured with the native attribute pass of the same cameras;
- the file is <= 4 bytes per triangle drawn, page and geometry included (head skin at
  full resolution; trimesh's ``scene_to_html`` and pyvista's ``export_html`` of the
  same mesh beside it where they work);
- the stippled page draws >= 0.9 x the frames per second of the plain shaded page of
  the same geometry (``pystippleFigure.plain``), beside ``pystipple view``'s frame
  stream (``--server-render``) and its WebGL page while dragging;
- the liver figure opens to its first drawn frame in <= 2 s.

Writes ``html_figure.json`` and ``html_figure.png`` to ``--out``.  Needs the view,
bench and test extras, Debian's chromium, and the packaged data for each scene (a scene
whose data is missing is reported as skipped).
"""

import argparse
import base64
import io
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from PIL import Image

from bench.tiled_png import cpu_model

REPO = Path(__file__).resolve().parents[1]
RESULTS = Path(__file__).parent / "results"
CHROMIUM = "/usr/bin/chromium"
WEBGL = ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader"]
SCENES = ("liver", "neck", "head")
STUDIES = ("rest", "first-frame", "persistence", "bytes", "fps")
AGREE_GREY = 8
GOALS = {"agreement": 0.97, "persistence_points": 2.0, "bytes_per_triangle": 4.0,
         "fps_ratio": 0.9, "first_frame_s": 2.0}
ANCHORS = {"trimesh scene_to_html, 327,680-face sphere (issue 33)": 26.0,
           "glTF + meshopt (issue 33)": 2.0}


def env():
    return dict(os.environ, PYTHONPATH=str(REPO))


def agreement(a, b):
    """Share of pixels whose channels all differ by at most AGREE_GREY levels."""
    diff = np.abs(a[..., :3].astype(np.int16) - b[..., :3].astype(np.int16)).max(axis=2)
    return float((diff <= AGREE_GREY).mean())


def pystipple(*args):
    """Run the CLI; returns (the --json object, seconds)."""
    t0 = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "pystipple", *map(str, args), "--no-progress",
                          "--json"], capture_output=True, text=True, cwd=REPO, env=env())
    if out.returncode != 0:
        raise RuntimeError(out.stderr.strip().splitlines()[-1] if out.stderr else "failed")
    return json.loads(out.stdout), time.perf_counter() - t0


def launch(p):
    return p.chromium.launch(executable_path=CHROMIUM, args=WEBGL)


def open_figure(browser, path, timeout=300000):
    """The figure from file://, every other request aborted; returns (page, requests)."""
    url = Path(path).resolve().as_uri()
    context = browser.new_context()
    requests = []

    def route(r):
        requests.append(r.request.url)
        r.continue_() if r.request.url == url else r.abort()

    context.route("**/*", route)
    page = context.new_page()
    page.goto(url)
    page.wait_for_function("window.pystippleFigure && (pystippleFigure.frames >= 1 || "
                           "pystippleFigure.mode === 'fallback')", timeout=timeout)
    return page, requests


def canvas(page):
    url = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    return np.array(Image.open(io.BytesIO(base64.b64decode(url.split(",")[1]))).convert("RGB"))


# -- the picture at rest, the first frame ---------------------------------------------
def rest_study(browser, size, folder):
    out = []
    for name in SCENES:
        scene = REPO / "scenes" / f"{name}.toml"
        row = {"scene": name, "size": size}
        try:
            facts, html_s = pystipple("render", scene, "-o", folder / f"{name}.html",
                                      "--size", size)
            _, png_s = pystipple("render", scene, "-o", folder / f"{name}.png", "--size", size)
        except RuntimeError as exc:
            row["skipped"] = str(exc)
            out.append(row)
            print(f"rest {name}: skipped ({exc})", flush=True)
            continue
        page, requests = open_figure(browser, folder / f"{name}.html")
        shown = canvas(page)
        native = np.array(Image.open(folder / f"{name}.png").convert("RGB"))
        row.update({
            "mode": page.evaluate("pystippleFigure.mode"),
            "agreement": agreement(shown, native),
            "first_frame_ms": page.evaluate("pystippleFigure.firstFrameMs"),
            "requests": len(requests), "faces": facts["faces"], "bytes": facts["bytes"],
            "bytes_per_triangle": facts["bytes_per_triangle"],
            "render_html_s": round(html_s, 2), "render_png_s": round(png_s, 2)})
        Image.fromarray(np.hstack([shown, native])).save(folder / f"{name}_browser_native.png")
        page.context.close()
        out.append(row)
        print(f"rest {name}: {100 * row['agreement']:.2f} % within {AGREE_GREY} grey levels, "
              f"first frame {row['first_frame_ms']:.0f} ms, {row['bytes_per_triangle']} B/face",
              flush=True)
    return out


def first_frame(browser, size, folder, runs=3):
    """Time from navigation to the first drawn frame of the liver figure, ``runs`` times."""
    path = folder / f"liver_{size}.html"
    try:
        pystipple("render", REPO / "scenes" / "liver.toml", "-o", path, "--size", size)
    except RuntimeError as exc:
        return {"skipped": str(exc)}
    times = []
    for _ in range(runs):
        page, _ = open_figure(browser, path)
        times.append(page.evaluate("pystippleFigure.firstFrameMs"))
        page.context.close()
    print(f"first frame liver at {size} px: {times} ms", flush=True)
    return {"size": size, "first_frame_ms": times, "median_ms": statistics.median(times),
            "bytes": path.stat().st_size}


# -- persistence over a 1-degree turn -------------------------------------------------
def torus_renderer(size):
    """bench.coherence's tilted torus, stippled with 2-pixel texels (no lines, no tone)."""
    from bench.coherence import meshes, scene
    from pystipple.texture.tone_texture import default_texture

    texture = default_texture()
    r = scene(meshes()["torus"], texture, 2 * texture.size, size, zoom=1.0)
    r.camera.elevation(20.0)
    return r


def persistence_study(browser, size, folder, name="liver"):
    from pystipple.analysis import coherence as C
    from pystipple.output.html import write_figure
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer

    try:
        renderer = torus_renderer(size) if name == "torus" else build_renderer(
            REPO / "scenes" / f"{name}.toml", RenderOptions())[0]
    except Exception as exc:  # the data set is missing
        return {"scene": name, "skipped": str(exc)}
    path = folder / f"{name}_turn.html"
    write_figure(path, renderer, size, size)  # the figure of the camera before the turn
    with OffscreenWindow(size, size) as window:
        a = C.Frame.capture(window, renderer)
        renderer.camera.azimuth(1.0)
        b = C.Frame.capture(window, renderer)
    page, _ = open_figure(browser, path)
    first = canvas(page)
    page.evaluate("pystippleFigure.turn(1)")
    turned = canvas(page)
    page.context.close()
    tones = renderer.texture.tones
    native = C.dot_persistence(a, b, tones)
    web = C.dot_persistence(a.with_image(first), b.with_image(turned), tones)
    key = "facing_persistence_unchanged"
    row = {"scene": name, "size": size, "native": native[key], "browser": web[key],
           "native_dots": native["facing_unchanged"], "browser_dots": web["facing_unchanged"],
           "native_all": native["persistence_unchanged"], "browser_all": web["persistence_unchanged"],
           "chance_native": native["chance_unchanged"], "chance_browser": web["chance_unchanged"],
           "turned_agreement": agreement(turned, b.image[..., :3])}
    row["points_apart"] = 100 * abs(row["native"] - row["browser"])
    print(f"persistence {name}: native {100 * row['native']:.1f} %, browser "
          f"{100 * row['browser']:.1f} % ({row['points_apart']:.1f} points apart)", flush=True)
    return row


# -- frames per second ----------------------------------------------------------------
# Each turn is drawn and read back (one pixel), so the time is the frame's, finished.
TURNS_JS = """(n) => { const gl = document.getElementById('view').getContext('webgl');
  const px = new Uint8Array(4), t0 = performance.now();
  for (let k = 0; k < n; k++) {
    pystippleFigure.turn(1);
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, px);
  }
  return (performance.now() - t0) / n; }"""


def page_fps(browser, path, turns, rounds=2):
    """(stippled, plain) frames per second of the figure at ``path``: ``turns`` turns of one
    degree each (drawn and finished), the two pages interleaved ``rounds`` times."""
    page, _ = open_figure(browser, path)
    if page.evaluate("pystippleFigure.mode") != "webgl":
        raise RuntimeError(f"{path.name}: {page.evaluate('pystippleFigure.reason')}")
    stipple, plain = [], []
    for _ in range(rounds):
        page.evaluate("pystippleFigure.plain = false")
        stipple.append(1000.0 / page.evaluate(TURNS_JS, turns))
        page.evaluate("pystippleFigure.plain = true")
        plain.append(1000.0 / page.evaluate(TURNS_JS, turns))
    errors = page.evaluate("pystippleFigure.errors")
    if errors or page.evaluate("pystippleFigure.mode") != "webgl":
        raise RuntimeError(f"{path.name}: {errors}")
    page.context.close()
    return statistics.median(stipple), statistics.median(plain)


def view_fps(playwright, scene, size, seconds, server_render):
    """Frames per second of ``pystipple view`` while dragging: the server's frames
    (``--server-render``) or the WebGL page's own."""
    from bench.view import drag, start_server  # noqa: F401 (drag: the view bench's)

    folder = Path(tempfile.mkdtemp(prefix="pystipple-bench-html-view-"))
    proc, url = start_server(scene, size, folder, ("--server-render",) if server_render else ())
    try:
        browser = launch(playwright)
        page = browser.new_page()
        page.goto(url, timeout=600000)  # the page waits for its data (the payload's coding)
        page.wait_for_function("window.pystippleView && (pystippleView.stills >= 1 || "
                               "pystippleView.rests >= 1)", timeout=600000)
        counter = "pystippleView.moving" if server_render else "pystippleFigure.frames"
        before = page.evaluate(counter)
        start, end = drag(page, seconds, radius=0.3 * size)
        fps = (page.evaluate(counter) - before) / ((end - start) / 1000.0)
        browser.close()
    except Exception as exc:  # reported in the results; the other measurements go on
        print(f"view fps of {Path(scene).name} failed: {exc}", file=sys.stderr)
        fps = None
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=180)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
    return fps


def fps_study(playwright, browser, size, folder, skin_html, turns, seconds):
    out = []
    models = [("liver scene", REPO / "scenes" / "liver.toml", folder / "liver.html")]
    if skin_html is not None:
        models.append(("head skin (full)", skin_html[0], skin_html[1]))
    for name, source, html_path in models:
        if not Path(html_path).exists():
            continue
        stipple, plain = page_fps(browser, html_path, turns)
        row = {"model": name, "size": size, "stippled_fps": stipple, "plain_fps": plain,
               "ratio": stipple / plain}
        if Path(source).suffix == ".toml":  # the same without lines: the shaders' share
            bare = folder / f"{Path(source).stem}_no_lines.html"
            pystipple("render", source, "-o", bare, "--size", size, "--lines", "none")
            row["stippled_no_lines_fps"], row["plain_no_lines_fps"] = page_fps(browser, bare,
                                                                               turns)
            row["ratio_no_lines"] = row["stippled_no_lines_fps"] / row["plain_no_lines_fps"]
        if Path(source).suffix == ".toml" or Path(source).suffix in (".ply", ".stl"):
            row["view_stream_fps"] = view_fps(playwright, source, size, seconds, True)
            row["view_webgl_fps"] = view_fps(playwright, source, size, seconds, False)
        out.append(row)
        print(f"fps {name}: {row}", flush=True)
    return out


# -- bytes per triangle ---------------------------------------------------------------
def bytes_study(size, folder):
    """The head skin at full resolution as a figure, and as other tools write it."""
    from bench.lod_simplifiers import native_head_skin
    from pystipple.output.html import write_figure
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer

    mesh = native_head_skin()
    if mesh is None:
        return {"skipped": "the head CT (invesalius-examples) is not installed"}, None
    skin = folder / "head_skin.ply"
    import trimesh

    tm = trimesh.Trimesh(mesh.vertices, mesh.faces, process=False)
    tm.export(skin)
    renderer = Renderer()
    renderer.add_actor(Actor(mesh, style="color-stipple", color=(0.85, 0.65, 0.55)))
    renderer.reset_camera()
    path = folder / "head_skin.html"
    t0 = time.perf_counter()
    facts = write_figure(path, renderer, size, size)
    row = {"faces": facts["faces"], "pystipple_bytes": facts["bytes"],
           "pystipple_bytes_per_triangle": facts["bytes_per_triangle"],
           "payload_bytes": facts["payload_bytes"],
           "write_s": round(time.perf_counter() - t0, 2)}
    try:
        from trimesh.viewer.notebook import scene_to_html

        page = scene_to_html(trimesh.Scene(tm))
        row["trimesh_scene_to_html_bytes_per_triangle"] = len(page.encode()) / len(tm.faces)
    except Exception as exc:
        row["trimesh_scene_to_html"] = f"failed: {exc}"
    try:
        import pyvista as pv

        plotter = pv.Plotter(off_screen=True)
        plotter.add_mesh(pv.wrap(tm))
        plotter.export_html(str(folder / "pyvista.html"))
        row["pyvista_export_html_bytes_per_triangle"] = (
            (folder / "pyvista.html").stat().st_size / len(tm.faces))
    except Exception as exc:
        row["pyvista_export_html"] = f"failed: {type(exc).__name__}: {str(exc)[:200]}"
    print(f"bytes head skin: {row['pystipple_bytes_per_triangle']} B/face "
          f"({row['faces']} faces)", flush=True)
    return row, (skin, path)


def plot(results, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 4, figsize=(17, 4.2))
    rest = [r for r in results["rest"] if "agreement" in r]
    ax = axes[0]
    ax.bar([r["scene"] for r in rest], [100 * r["agreement"] for r in rest], color="#888")
    ax.axhline(100 * GOALS["agreement"], color="r", ls="--", label="goal 97 %")
    ax.set_ylim(80, 100)
    ax.set_ylabel(f"% pixels within {AGREE_GREY} grey levels")
    ax.set_title("rest picture: browser vs render")
    ax.legend(loc="lower right")
    ax = axes[1]
    rows = [p for p in results["persistence"] if "native" in p]
    x = np.arange(len(rows))
    ax.bar(x - 0.2, [100 * p["native"] for p in rows], 0.4, label="native", color="#555")
    ax.bar(x + 0.2, [100 * p["browser"] for p in rows], 0.4, label="browser", color="#aaa")
    ax.set_xticks(x, [p["scene"] for p in rows])
    ax.set_ylim(0, 100)
    ax.set_ylabel("% dots found after 1° (facing, same tone)")
    ax.set_title("dot persistence over a 1° turn")
    ax.legend(loc="lower right")
    ax = axes[2]
    rows = results["fps"]
    labels = ["stippled page", "plain page", "view WebGL", "view stream"]
    keys = ["stippled_fps", "plain_fps", "view_webgl_fps", "view_stream_fps"]
    width = 0.8 / max(len(rows), 1)
    for k, row in enumerate(rows):
        ax.bar(np.arange(4) + k * width, [row.get(key, 0) for key in keys], width,
               label=row["model"])
    ax.set_xticks(np.arange(4) + 0.4 - width / 2, labels, rotation=15)
    ax.set_ylabel("frames per second (SwiftShader, 2 shared cores)")
    ax.set_title("frame rate")
    ax.legend()
    ax = axes[3]
    b = results["bytes"]
    bars = {}
    if "pystipple_bytes_per_triangle" in b:
        bars["pystipple\nfigure"] = b["pystipple_bytes_per_triangle"]
    if "trimesh_scene_to_html_bytes_per_triangle" in b:
        bars["trimesh\nto_html"] = b["trimesh_scene_to_html_bytes_per_triangle"]
    if "pyvista_export_html_bytes_per_triangle" in b:
        bars["pyvista\nexport_html"] = b["pyvista_export_html_bytes_per_triangle"]
    bars["glTF+\nmeshopt*"] = ANCHORS["glTF + meshopt (issue 33)"]
    ax.bar(list(bars), list(bars.values()), color="#888")
    ax.axhline(GOALS["bytes_per_triangle"], color="r", ls="--", label="goal 4")
    ax.set_ylabel("file bytes per triangle")
    ax.set_title("file size, head skin (371,532 faces)\n* the issue's anchor, not measured",
                 fontsize=10)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--first-frame-size", type=int, default=512)
    parser.add_argument("--turns", type=int, default=6, help="turns per fps measurement")
    parser.add_argument("--drag-seconds", type=float, default=6.0)
    parser.add_argument("--skip-head-skin", action="store_true")
    parser.add_argument("--studies", nargs="+", default=list(STUDIES), choices=STUDIES)
    parser.add_argument("--out", type=Path, default=RESULTS)
    parser.add_argument("--work", type=Path, help="folder for the figures and meshes made "
                        "(default: a new temporary one); a later run reuses the head skin")
    args = parser.parse_args(argv)
    from playwright.sync_api import sync_playwright

    folder = args.work or Path(tempfile.mkdtemp(prefix="pystipple-bench-html-"))
    folder.mkdir(parents=True, exist_ok=True)
    results = {"cpu": cpu_model(), "cores": os.cpu_count(), "machine": "shared, loaded",
               "load_average_at_start": os.getloadavg(), "size": args.size,
               "browser": subprocess.run([CHROMIUM, "--version"], capture_output=True,
                                         text=True).stdout.strip(),
               "browser_flags": WEBGL, "goals": GOALS, "anchors": ANCHORS,
               "atlas": "skipped: no 116-label atlas among the packaged data sets "
                        "(pystipple.volumes.data_sets.BUILTIN_SOURCES)"}
    with sync_playwright() as p:
        browser = launch(p)
        run = set(args.studies)
        results["runs"] = {key: {"load_average_at_start": os.getloadavg(),
                                 "started": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())}
                           for key in ("rest", "first_frame", "persistence", "bytes", "fps")
                           if key.replace("_", "-") in run}
        if "fps" in run and "rest" not in run:  # the liver figure the fps study turns
            pystipple("render", REPO / "scenes" / "liver.toml", "-o", folder / "liver.html",
                      "--size", args.size)
        results["rest"] = rest_study(browser, args.size, folder) if "rest" in run else []
        results["first_frame"] = (first_frame(browser, args.first_frame_size, folder)
                                  if "first-frame" in run else {})
        results["persistence"] = [persistence_study(browser, args.size, folder, name)
                                  for name in ("torus", "liver")] if "persistence" in run else []
        if args.skip_head_skin or "bytes" not in run:
            results["bytes"], skin = {"skipped": "not measured in this run"}, None
            if (folder / "head_skin.html").exists() and not args.skip_head_skin:
                skin = (folder / "head_skin.ply", folder / "head_skin.html")  # an earlier run's
        else:
            results["bytes"], skin = bytes_study(args.size, folder)
        results["fps"] = fps_study(p, browser, args.size, folder, skin, args.turns,
                                   args.drag_seconds) if "fps" in run else []
        browser.close()
    results["load_average_at_end"] = os.getloadavg()
    path = args.out / "html_figure.json"
    if path.exists() and set(args.studies) != set(STUDIES):  # a partial run: keep the others
        kept = json.loads(path.read_text())
        keys = {"rest": "rest", "first-frame": "first_frame", "persistence": "persistence",
                "bytes": "bytes", "fps": "fps"}
        for study, key in keys.items():
            if study not in args.studies and key in kept:
                results[key] = kept[key]
                results.setdefault("runs", {})[key] = kept.get("runs", {}).get(key, kept.get(
                    "load_average_at_start"))
    rest = [r for r in results["rest"] if "agreement" in r]
    met = {f"rest agreement >= 97 % ({r['scene']})": r["agreement"] >= GOALS["agreement"]
           for r in rest}
    for row in results["persistence"]:
        if "points_apart" in row:
            met[f"persistence within 2 points ({row['scene']})"] = bool(row["points_apart"] <= 2.0)
    if "pystipple_bytes_per_triangle" in results["bytes"]:
        met["<= 4 bytes per triangle (head skin)"] = (
            results["bytes"]["pystipple_bytes_per_triangle"] <= GOALS["bytes_per_triangle"])
    for row in results["fps"]:
        met[f"stippled >= 0.9 x plain fps ({row['model']})"] = row["ratio"] >= GOALS["fps_ratio"]
    if "median_ms" in results["first_frame"]:
        met["liver first frame <= 2 s"] = results["first_frame"]["median_ms"] <= 2000
    results["goals_met"] = {k: bool(v) for k, v in met.items()}
    args.out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=2) + "\n")
    plot(results, args.out / "html_figure.png")
    print(json.dumps(met, indent=2))


if __name__ == "__main__":
    main()
