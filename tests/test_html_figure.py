"""``render -o figure.html`` opened as a reader would: Debian's chromium under Playwright,
from file://, WebGL through SwiftShader, every network request blocked.

Small meshes only (SwiftShader draws a few frames a second at 300k triangles).  One
browser for the module; the WebGL-less one is launched by its own test.
"""

import base64
import io
import json
import os

import numpy as np
import pytest
import trimesh
from PIL import Image

from conftest import CHROMIUM
from pystipple.cli import main

W, H = 160, 128
FAR = 1.0e5  # the scene sits this far from the origin on each axis
MARKUP = '<img src=x onerror="window.pwned=1"><script>window.pwned=2</script> & more'
AGREE = 0.97  # the rest picture: share of pixels within 8 grey levels of the native one


def write_scene(folder):
    """A colour-stippled translucent torus with silhouettes around an opaque ball, far
    from the origin; the torus's name holds markup."""
    torus = trimesh.creation.torus(1.0, 0.35, major_sections=40, minor_sections=20)
    torus.apply_translation([FAR, FAR, -FAR])
    torus.export(folder / "torus.stl")
    ball = trimesh.creation.icosphere(3, radius=0.4)
    ball.apply_translation([FAR + 0.2, FAR - 0.1, -FAR + 0.3])
    ball.export(folder / "ball.stl")
    name = MARKUP.replace("\\", "\\\\").replace('"', '\\"')
    (folder / "parts.toml").write_text(
        f'title = "{name}"\n[camera]\nview = "left"\nazimuth = 10\nelevation = 25\n\n'
        f'[[structure]]\nname = "{name}"\nmesh = "torus.stl"\nstyle = "color-stipple"\n'
        'color = [0.8, 0.5, 0.4]\nopacity = 0.6\nlines = true\n\n'
        '[[structure]]\nname = "ball"\nmesh = "ball.stl"\nrole = "focus"\n')
    return folder / "parts.toml"


def render(source, out, *extra):
    assert main(["render", str(source), "--size", str(W), str(H), "-o", str(out),
                 "--no-progress", *extra]) == 0
    return out


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("figure")
    os.environ.setdefault("PYSTIPPLE_CACHE", str(folder / "cache"))
    scene = write_scene(folder)
    sphere = folder / "sphere.stl"
    trimesh.creation.icosphere(3).export(sphere)
    return {"folder": folder, "scene": scene, "sphere": sphere,
            "scene_html": render(scene, folder / "parts.html"),
            "scene_png": render(scene, folder / "parts.png"),
            "sphere_html": render(sphere, folder / "sphere.html"),
            "sphere_png": render(sphere, folder / "sphere.png")}


@pytest.fixture(scope="module")
def browser(webgl_browser):  # conftest: chromium with SwiftShader (and ``playwright``)
    return webgl_browser


def open_figure(browser, path):
    """The page at ``path`` with every request but the file itself refused; returns the
    page and the lists of requests and console messages it made."""
    context = browser.new_context()
    requests, messages = [], []
    url = path.resolve().as_uri()
    context.route("**/*", lambda route: route.continue_() if route.request.url == url
                  else route.abort())
    page = context.new_page()
    page.on("request", lambda r: requests.append(r.url))
    page.on("console", lambda m: messages.append((m.type, m.text)))
    page.on("pageerror", lambda e: messages.append(("pageerror", str(e))))
    page.goto(url)
    wait_until(page, "window.pystippleFigure !== undefined && (pystippleFigure.frames >= 1 || "
               "pystippleFigure.mode === 'fallback')", timeout=60.0)
    return page, requests, messages


def wait_until(page, expression, timeout=20.0):
    """Poll ``expression`` (the page's CSP refuses wait_for_function's eval once running)."""
    import time

    end = time.monotonic() + timeout
    while not page.evaluate(expression):
        assert time.monotonic() < end, f"timed out waiting for {expression}"
        page.wait_for_timeout(50)


def shown(page):
    """The canvas's pixels, read back losslessly, in grey."""
    data = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    return grey(base64.b64decode(data.split(",")[1]))


def grey(png):
    return np.asarray(Image.open(io.BytesIO(png)).convert("L"), dtype=np.int16)


def page_parts(path):
    """(data, the bytes of the page's byte text) of a figure file, read as a browser
    would not need to: straight from the file's bytes."""
    text = path.read_bytes().decode("latin-1")
    data = json.loads(text.split('id="figure-data">', 1)[1].split("</script>", 1)[0])
    raw = text.split('id="figure-bytes">', 1)[1].split("</script>", 1)[0].encode("latin-1")
    return data, unescape(raw)


def unescape(raw):
    """Byte text's bytes: "=" and the byte plus 64 for the escaped ones."""
    out, k = bytearray(), 0
    while k < len(raw):
        if raw[k] == 0x3D:
            out.append((raw[k + 1] - 64) & 255)
            k += 2
        else:
            out.append(raw[k])
            k += 1
    return bytes(out)


def embedded(path, name):
    data, raw = page_parts(path)
    s = data["bytes"][name]
    return raw[s["offset"]:s["offset"] + s["length"]]


def agreement(a, b):
    assert a.shape == b.shape
    return float((np.abs(a - b) <= 8).mean())


def native_at(scene, camera_sets):
    """Native pictures of ``scene`` (grey), one per camera of ``camera_sets`` (dicts as
    the page's ``pystippleFigure.camera()``), drawn in order by one renderer (so its cube
    levels follow the same path as the page's)."""
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer

    renderer, _ = build_renderer(scene, RenderOptions(size=(W, H), progress=False))
    out = []
    with OffscreenWindow(W, H) as window:
        for cam in camera_sets:
            c = renderer.camera
            c.position = np.array(cam["position"])
            c.focal_point = np.array(cam["focal_point"])
            c.view_up = np.array(cam["view_up"])
            c.view_angle, c.parallel_scale = cam["view_angle"], cam["parallel_scale"]
            image = window.render(renderer)
            out.append(np.asarray(Image.fromarray(image[..., :3]).convert("L"), dtype=np.int16))
    return out


def test_every_generated_shader_variant_compiles_and_links_in_chromium(files, browser):
    from pystipple.web.shaders import every_variant

    variants = every_variant()
    assert len(variants) > 10  # every style, each feature once at least, both line programs
    page, _, _ = open_figure(browser, files["sphere_html"])
    errors = page.evaluate("(list) => pystippleFigure.compileAll(list)", variants)
    failed = {v["name"]: e for v, e in zip(variants, errors) if e}
    assert failed == {}
    # and a broken text is reported, so the check can fail
    broken = [{"name": "broken", "vertex": variants[0]["vertex"],
               "fragment": variants[0]["fragment"].replace("void main()", "void main(")}]
    assert page.evaluate("(list) => pystippleFigure.compileAll(list)", broken)[0]


@pytest.mark.parametrize("which", ["sphere", "scene"])
def test_the_figure_loads_offline_with_nothing_requested_and_no_console_errors(
        files, browser, which):
    path = files[f"{which}_html"]
    page, requests, messages = open_figure(browser, path)
    assert page.evaluate("pystippleFigure.mode") == "webgl"
    assert requests == [path.resolve().as_uri()]  # the file itself, nothing else
    assert [m for m in messages if m[0] in ("error", "pageerror", "warning")] == []
    assert page.evaluate("pystippleFigure.errors") == []
    assert page.locator("#view").evaluate("e => e.tagName") == "CANVAS"
    # the rest picture stood over the canvas until WebGL drew; now it is hidden
    assert page.evaluate("pystippleFigure.restDecoded") is True
    assert page.evaluate("document.getElementById('rest').hidden") is True


@pytest.mark.parametrize("which", ["sphere", "scene"])
def test_the_rest_picture_agrees_with_pystipple_render(files, browser, which):
    page, _, _ = open_figure(browser, files[f"{which}_html"])
    native = grey(files[f"{which}_png"].read_bytes())
    drawn = shown(page)
    assert (drawn < 128).mean() > 0.01  # something dark was drawn: dots, lines
    assert agreement(drawn, native) >= AGREE


def test_a_drag_turns_the_picture_and_the_dots_stay_on_the_surface(files, browser):
    page, _, _ = open_figure(browser, files["scene_html"])
    start_camera = page.evaluate("pystippleFigure.camera()")
    before = shown(page)
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + W / 2, box["y"] + H / 2
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, 6):
        page.mouse.move(x + 3 * k, y + k)
        page.wait_for_timeout(20)
    page.mouse.up()
    page.evaluate("pystippleFigure.draw()")
    after = shown(page)
    moved_camera = page.evaluate("pystippleFigure.camera()")
    assert moved_camera["position"] != start_camera["position"]
    assert agreement(before, after) < 0.97  # the picture changed
    # The dots moved with the surface: the native renderer at the dragged camera draws
    # the same picture (a screen-space pattern would not follow the turn).
    native_start, native_moved = native_at(files["scene"], [start_camera, moved_camera])
    assert agreement(after, native_moved) >= AGREE
    assert agreement(after, native_moved) > agreement(after, native_start) + 0.02


def test_cubes_split_and_merge_with_the_zoom_blended_as_natively(files, browser):
    from pystipple.scene.options import RenderOptions
    from pystipple.scene.pipeline import build_renderer

    page, _, _ = open_figure(browser, files["sphere_html"])
    factors = [1.3] * 6 + [0.7] * 8  # in (the cubes split), then out (they merge)
    drawn = []
    for f in factors:
        page.evaluate(f"pystippleFigure.zoom({f})")
        drawn.append(page.evaluate("pystippleFigure.states[0]"))
    renderer, _ = build_renderer(files["sphere"], RenderOptions(size=(W, H), progress=False))
    renderer.advance_levels(H, W)  # the rest frame, as the page's first
    native = []
    for f in factors:
        renderer.camera.zoom(f)
        native.append(next(iter(renderer.advance_levels(H, W).values())))
    levels = [d["level"] for d in drawn]
    assert max(levels) > levels[0] and levels[-1] < max(levels)  # split, then merged
    assert any(0 < d["blend_weight"] < 1 for d in drawn)  # blended between levels
    for d, n in zip(drawn, native):
        assert d["level"] == n.level
        assert d["cube_size"] == pytest.approx(n.cube_size, rel=1e-9)
        assert d["blend_cube_size"] == pytest.approx(n.blend_cube_size, rel=1e-9)
        assert d["blend_weight"] == pytest.approx(n.blend_weight, abs=1e-9)


def test_the_wheel_zooms_and_shift_drag_pans(files, browser):
    page, _, _ = open_figure(browser, files["sphere_html"])
    first = page.evaluate("pystippleFigure.camera()")
    page.locator("#view").hover()
    page.mouse.wheel(0, -200)
    page.evaluate("pystippleFigure.draw()")
    assert page.evaluate("pystippleFigure.camera().view_angle") < first["view_angle"]
    box = page.locator("#view").bounding_box()
    page.keyboard.down("Shift")
    page.mouse.move(box["x"] + 50, box["y"] + 50)
    page.mouse.down()
    page.mouse.move(box["x"] + 70, box["y"] + 60, steps=4)
    page.mouse.up()
    page.keyboard.up("Shift")
    moved = page.evaluate("pystippleFigure.camera()")
    shift = np.subtract(moved["focal_point"], first["focal_point"])
    assert np.linalg.norm(shift) > 0  # the focal point moved ...
    np.testing.assert_allclose(np.subtract(moved["position"], first["position"]), shift,
                               atol=1e-9)  # ... and the eye with it: a pan, no turn


def test_keys_give_the_named_views(files, browser):
    page, _, _ = open_figure(browser, files["scene_html"])
    page.locator("#view").click()
    page.keyboard.press("a")
    page.evaluate("pystippleFigure.draw()")
    cam = page.evaluate("pystippleFigure.camera()")
    views = json.loads(page.evaluate(
        "document.getElementById('figure-data').textContent"))["views"]
    direction = np.subtract(cam["focal_point"], cam["position"])
    direction /= np.linalg.norm(direction)
    np.testing.assert_allclose(direction, views["anterior"]["direction"], atol=1e-9)


def test_a_name_with_markup_is_shown_as_text_and_runs_nothing(files, browser):
    page, _, messages = open_figure(browser, files["scene_html"])
    names = page.locator("#structures .name").all_text_contents()
    assert MARKUP in names
    assert page.locator("#title").text_content() == MARKUP
    assert page.title() == MARKUP
    assert page.evaluate(
        "document.querySelectorAll('img, #panel script, #stage script').length") == 0
    assert page.evaluate("window.pwned") is None
    raw = files["scene_html"].read_bytes().decode("latin-1")
    assert "<img src=x" not in raw and "<script>window.pwned" not in raw


def test_the_structure_panel_hides_a_structure_and_sets_its_opacity(files, browser):
    page, _, _ = open_figure(browser, files["scene_html"])
    before = shown(page)
    row = page.locator("#structures tbody tr", has_text="ball")
    row.locator("input.visible").uncheck()
    page.evaluate("pystippleFigure.draw()")
    hidden = shown(page)
    assert agreement(before, hidden) < 0.99
    row.locator("input.visible").check()
    row.locator("input.opacity").fill("0.3")
    page.evaluate("pystippleFigure.draw()")
    faded = shown(page)
    assert page.evaluate("pystippleFigure.state().structures[1].opacity") == 0.3
    assert agreement(faded, before) < 0.995 and agreement(faded, hidden) < 0.995


def test_without_webgl_the_rest_picture_shows_with_one_line_saying_why(files, playwright):
    browser = playwright.chromium.launch(
        executable_path=CHROMIUM, args=["--no-sandbox", "--disable-webgl", "--disable-3d-apis"])
    try:
        page, requests, messages = open_figure(browser, files["scene_html"])
        wait_until(page, "pystippleFigure.restShown === true")
        assert page.evaluate("pystippleFigure.mode") == "fallback"
        note = page.locator("#note")
        assert note.is_visible()
        assert "WebGL" in note.text_content() and "\n" not in note.text_content().strip()
        np.testing.assert_array_equal(shown(page), grey(embedded(files["scene_html"], "rest")))
        native = grey(files["scene_png"].read_bytes())
        assert agreement(shown(page), native) >= 0.999  # the rest picture is render's own
        assert requests == [files["scene_html"].resolve().as_uri()]
    finally:
        browser.close()


def test_far_from_the_origin_the_dots_do_not_shimmer(files, browser):
    # The scene sits 1e5 from the origin: float32 positions there are 0.008 apart, a
    # tenth of a texel of these cubes.  The page keeps anchor and cube offset in float64,
    # so tiny turns move the picture as the native renderer's does, not in jumps.
    page, _, _ = open_figure(browser, files["scene_html"])
    cameras, pictures = [], []
    for _ in range(3):
        page.evaluate("pystippleFigure.turn(0.05)")
        cameras.append(page.evaluate("pystippleFigure.camera()"))
        pictures.append(shown(page))
    natives = native_at(files["scene"], cameras)
    for drawn, native in zip(pictures, natives):
        assert agreement(drawn, native) >= AGREE
    # consecutive frames a twentieth of a degree apart stay nearly the same
    assert min(agreement(a, b) for a, b in zip(pictures, pictures[1:])) > 0.97


def test_byte_text_keeps_every_byte_and_nothing_the_parser_would_change():
    from pystipple.web.page import byte_text

    data = bytes(range(256)) * 3 + b"</script><!--\r\n=="
    text = byte_text(data)
    raw = text.encode("latin-1")
    assert not set(raw) & {0x00, 0x0D, 0x3C}  # NUL, CR, "<" never reach the page
    assert len(raw) == len(data) + sum(data.count(b) for b in (b"\0", b"\r", b"<", b"="))
    assert unescape(raw) == data


def test_the_position_grid_follows_the_texel_at_rest():
    from pystipple.web.geometry import (MIN_POSITION_BITS, POSITION_BITS, STEP_TEXELS,
                                        position_bits, quantized_positions)

    box = np.array([[0.0, 0.0, 0.0], [100.0, 50.0, 1.0]])
    bits = position_bits(box, texel=0.3)
    assert MIN_POSITION_BITS < bits < POSITION_BITS
    _, _, step = quantized_positions(box, bits)
    assert step.max() <= STEP_TEXELS * 0.3  # the grid is finer than asked
    assert position_bits(box, texel=None) == POSITION_BITS
    assert position_bits(box, texel=1e-9) == POSITION_BITS  # never more than the codec holds
    assert position_bits(box, texel=1e6) == MIN_POSITION_BITS


def stiff_mesh():
    """A grid far from the origin with the cases a codec trips on: a zero-area triangle,
    an edge of three faces, a vertex no face uses, a sliver, and vertices that share a
    position with others but not their normals (as an STL's)."""
    from pystipple.geometry.mesh import Mesh

    n = 12
    s = np.linspace(0.0, 1.0, n)
    grid = np.array([[x, y, 0.1 * np.sin(3 * x + 2 * y)] for y in s for x in s])
    faces = []
    for j in range(n - 1):
        for i in range(n - 1):
            a = j * n + i
            faces += [[a, a + 1, a + n + 1], [a, a + n + 1, a + n]]
    extra = len(grid)
    points = np.vstack([grid, [[0.5, 0.5, 0.5], [0.25, 0.25, 0.25], [9.0, 9.0, 9.0],
                               [0.0, 1e-7, 0.0]], grid[n + 1:n + 3]])
    faces += [[0, 1, extra],            # a third face on edge 0-1: non-manifold
              [2, 2 + 1, 2],            # zero area: a corner repeated
              [0, extra + 3, 1],        # a sliver 1e-7 wide
              [extra + 4, extra + 5, 2 * n + 2]]  # corners at the grid's positions, apart
    return Mesh(points + 2.0e5, np.array(faces), name="stiff")


def test_the_decoded_geometry_is_the_native_mesh(tmp_path, browser):
    from pystipple.render.actor import Actor
    from pystipple.render.renderer import Renderer
    from pystipple.web.page import figure_page

    renderer = Renderer()
    actor = Actor(stiff_mesh())
    renderer.add_actor(actor)
    renderer.reset_camera()
    page_text, facts = figure_page(renderer, W, H, np.full((H, W, 3), 255, np.uint8))
    path = tmp_path / "stiff.html"
    path.write_bytes(page_text.encode("latin-1"))
    assert "splits" in page_parts(path)[0]["actors"][0]["geometry"]  # shared positions coded once
    page, _, messages = open_figure(browser, path)
    assert page.evaluate("pystippleFigure.errors") == []
    got = page.evaluate("pystippleFigure.geometry(0)")
    mapper = actor.mapper
    local = mapper.mesh.vertices[mapper.vertex_order] - mapper.anchor
    native_faces = np.asarray(mapper.index_data).reshape(-1, 3)
    pos = np.asarray(got["positions"]).reshape(-1, 3)
    tris = np.asarray(got["index"]).reshape(-1, 3)
    assert len(tris) == facts["faces"] == len(native_faces)
    # every native triangle is drawn once, its corners within the position grid's step
    unit = 1e-3 * np.ptp(local, axis=0).max()

    def canonical(p, f):  # each face's corners in units, sorted (rotation is free), rows sorted
        c = np.round(p[f] / unit).astype(np.int64)  # (M, 3, 3)
        c = np.take_along_axis(c, np.lexsort(c.transpose(2, 0, 1)[::-1])[..., None], axis=1)
        rows = c.reshape(len(f), 9)
        return rows[np.lexsort(rows.T[::-1])]
    assert np.abs(canonical(local, native_faces) - canonical(pos, tris)).max() <= 1
    # the winding is kept: each face's normal points the native way

    def normals(p, f):
        c = np.cross(p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]])
        return c[np.linalg.norm(c, axis=1) > 1e-6]
    assert np.allclose(np.sort(normals(pos, tris), axis=0),
                       np.sort(normals(local, native_faces), axis=0), atol=1e-3)


def test_the_fan_order_is_a_permutation_and_first_use_keeps_the_faces():
    from pystipple.web.geometry import fan_order, first_use

    mesh = stiff_mesh()
    order = fan_order(mesh.faces, len(mesh.vertices))
    assert sorted(order.tolist()) == list(range(len(mesh.faces)))
    faces, old = first_use(mesh.faces[order], len(mesh.vertices))
    assert sorted(old.tolist()) == list(range(len(mesh.vertices)))
    np.testing.assert_array_equal(old[faces], mesh.faces[order])
    seen = []  # each new vertex appears first as the next number
    for v in faces.reshape(-1):
        if v not in seen:
            assert v == len(seen)
            seen.append(v)


def test_the_level_of_detail_is_picked_per_frame_by_projected_error(tmp_path, browser, capsys):
    sphere = tmp_path / "ball.ply"  # a welded mesh: its levels simplify it
    trimesh.creation.icosphere(5).export(sphere)
    options = ["--lod", "1", "--zoom", "0.4"]
    out = render(sphere, tmp_path / "ball.html", *options, "--json")
    report = json.loads(capsys.readouterr().out)
    native_level = report["actors"][0]["lod"]["level"]
    assert native_level > 0  # far away: a coarser level than the full mesh
    png = render(sphere, tmp_path / "ball.png", *options)
    page, _, _ = open_figure(browser, out)
    lod = page.evaluate("pystippleFigure.states[0].lod")
    assert lod["level"] == native_level and lod["epsilon_px"] == 1
    assert agreement(shown(page), grey(png.read_bytes())) >= AGREE
    page.locator("#view").hover()
    for _ in range(6):  # nearer: finer levels, down to the full mesh
        page.mouse.wheel(0, -300)
        page.evaluate("pystippleFigure.draw()")
    assert page.evaluate("pystippleFigure.states[0].lod.level") < native_level


def red_pixels(rgb):
    x = np.asarray(rgb, dtype=np.int16)
    return (x[..., 0] > 150) & (x[..., 1] < 80) & (x[..., 2] < 80)


def test_silhouettes_creases_and_suggestive_contours_lie_where_render_draws_them(
        tmp_path, browser):
    from scipy.ndimage import binary_dilation

    ring = tmp_path / "ring.ply"
    trimesh.creation.torus(1.0, 0.45, major_sections=24, minor_sections=10).export(ring)
    options = ["--style", "shade", "--lines", "silhouette,crease,suggestive",
               "--crease-angle", "30", "--line-color", "1,0,0", "--elevation", "35"]
    html_path = render(ring, tmp_path / "ring.html", *options)
    png = render(ring, tmp_path / "ring.png", *options)
    page, _, _ = open_figure(browser, html_path)
    kinds = {kind: n for _, kind, n in page.evaluate("pystippleFigure.lines")}
    assert set(kinds) == {"silhouette", "crease", "suggestive"} and min(kinds.values()) > 0
    data = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    drawn = red_pixels(Image.open(io.BytesIO(base64.b64decode(data.split(",")[1]))).convert("RGB"))
    native = red_pixels(Image.open(png).convert("RGB"))
    assert native.sum() > 200 and drawn.sum() > 0.5 * native.sum()
    # each picture's line pixels lie within a pixel of the other's (WebGL's lines are
    # one pixel wide, with discs of the line's width at their ends: a little thinner)
    assert (drawn & binary_dilation(native)).sum() >= 0.95 * drawn.sum()
    assert (native & binary_dilation(drawn)).sum() >= 0.90 * native.sum()


@pytest.mark.parametrize("options", [
    ["--ortho"], ["--tone", "ao,curvature,depth"],
    ["--dots", "round", "--texture-screen-size", "96"],
    ["--style", "color-stipple", "--opacity", "0.5", "--color", "0.8,0.4,0.3",
     "--hit", "bisector"]])
def test_the_options_render_takes_draw_the_same_in_the_page(tmp_path, browser, options):
    ring = tmp_path / "ring.ply"
    trimesh.creation.torus(1.0, 0.4, major_sections=32, minor_sections=16).export(ring)
    page, _, messages = open_figure(browser, render(ring, tmp_path / "ring.html", *options))
    assert [m for m in messages if m[0] in ("error", "pageerror")] == []
    native = grey(render(ring, tmp_path / "ring.png", *options).read_bytes())
    assert agreement(shown(page), native) >= AGREE


def test_a_lost_context_shows_the_rest_picture_with_one_line(files, browser):
    page, _, _ = open_figure(browser, files["sphere_html"])
    page.evaluate("document.getElementById('view').getContext('webgl')"
                  ".getExtension('WEBGL_lose_context').loseContext()")
    wait_until(page, "pystippleFigure.restShown === true")
    assert "context was lost" in page.locator("#note").text_content()
    assert agreement(shown(page), grey(files["sphere_png"].read_bytes())) >= 0.999


def test_the_download_control_saves_the_view_as_png(files, browser):
    page, _, _ = open_figure(browser, files["scene_html"])
    page.evaluate("pystippleFigure.turn(20)")
    with page.expect_download() as caught:
        page.locator("#download").click()
    saved = grey(open(caught.value.path(), "rb").read())
    np.testing.assert_array_equal(saved, shown(page))
    assert agreement(saved, grey(files["scene_png"].read_bytes())) < 0.97  # the turned view


def test_labels_follow_their_structure_as_text(files, browser, tmp_path):
    out = render(files["scene"], tmp_path / "labelled.html", "--labels")
    page, _, _ = open_figure(browser, out)
    spans = page.locator("#labels span")
    assert "ball" in spans.all_text_contents()
    before = spans.filter(has_text="ball").bounding_box()
    page.evaluate("pystippleFigure.turn(40)")
    after = spans.filter(has_text="ball").bounding_box()
    assert abs(after["x"] - before["x"]) + abs(after["y"] - before["y"]) > 1  # it moved along
    page.locator("#structures tbody tr", has_text="ball").locator("input.visible").uncheck()
    page.evaluate("pystippleFigure.draw()")
    assert "ball" not in page.locator("#labels span").all_text_contents()


def test_nested_translucent_structures_composite_as_natively(tmp_path, browser):
    for name, radius in (("outer", 1.0), ("middle", 0.6), ("inner", 0.3)):
        trimesh.creation.icosphere(3, radius=radius).export(tmp_path / f"{name}.ply")
    (tmp_path / "nested.toml").write_text(
        '[[structure]]\nname = "outer"\nmesh = "outer.ply"\nstyle = "color-stipple"\n'
        'color = [0.3, 0.5, 0.8]\nopacity = 0.4\n\n'
        '[[structure]]\nname = "middle"\nmesh = "middle.ply"\nstyle = "shade"\n'
        'color = [0.9, 0.6, 0.2]\nopacity = 0.5\n\n'
        '[[structure]]\nname = "inner"\nmesh = "inner.ply"\nstyle = "stipple"\n')
    scene = tmp_path / "nested.toml"
    page, _, _ = open_figure(browser, render(scene, tmp_path / "nested.html"))
    native = np.asarray(Image.open(render(scene, tmp_path / "nested.png")).convert("RGB"),
                        dtype=np.int16)
    data = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    drawn = np.asarray(Image.open(io.BytesIO(base64.b64decode(data.split(",")[1])))
                       .convert("RGB"), dtype=np.int16)
    # colour by colour: the blend order of the three layers shows in the hue
    assert float((np.abs(drawn - native).max(axis=2) <= 8).mean()) >= AGREE


def test_a_segmentation_renders_to_a_figure_that_agrees(tmp_path, browser):
    nibabel = pytest.importorskip("nibabel", reason="label maps need pystipple[volumes]")
    labels = np.zeros((36, 36, 36), np.int16)
    g = np.indices(labels.shape)
    labels[((g - 18) ** 2).sum(0) < 11 ** 2] = 1
    labels[((g - np.array([18, 18, 25])[:, None, None, None]) ** 2).sum(0) < 4 ** 2] = 2
    seg = tmp_path / "seg.nii.gz"
    nibabel.save(nibabel.Nifti1Image(labels, np.diag([1.5, 1.5, 2.0, 1.0])), seg)
    page, _, messages = open_figure(browser, render(seg, tmp_path / "seg.html"))
    assert page.evaluate("pystippleFigure.mode") == "webgl"
    assert len(page.evaluate("pystippleFigure.state().structures")) == 2
    assert agreement(shown(page), grey(render(seg, tmp_path / "seg.png").read_bytes())) >= AGREE


def test_the_budget_estimates_a_figure_by_its_faces():
    from pystipple.output import budget

    small = budget.estimate(512, 512, ".html", faces=100_000)
    big = budget.estimate(512, 512, ".html", faces=2_700_000)
    assert small.seconds < budget.LIMIT_S < big.seconds  # a body phantom asks for --yes
    assert big.bytes <= budget.PAGE_BYTES + 4 * 2_700_000
    assert big.seconds > 20 * budget.estimate(512, 512, ".png", faces=2_700_000).seconds


def test_structures_with_their_own_tone_textures(tmp_path, browser):
    import pystipple as ps
    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.output.html import write_figure
    from pystipple.render.gl.window import OffscreenWindow
    from pystipple.texture.tone_texture import bayer_texture

    def scene():
        renderer = ps.Renderer()
        left = trimesh.creation.icosphere(3, radius=0.5)
        left.apply_translation([-0.6, 0, 0])
        renderer.add_actor(ps.Actor(from_trimesh(left, name="own texture"),
                                    ps.Property(texture=bayer_texture(8))))
        renderer.add_actor(ps.Actor(from_trimesh(trimesh.creation.icosphere(3, radius=0.5)
                                                 .apply_translation([0.6, 0, 0]), name="shared")))
        renderer.reset_camera()
        return renderer

    path = tmp_path / "two.html"
    write_figure(path, scene(), W, H)
    assert [t["size"] for t in page_parts(path)[0]["textures"]] == [8, 16]  # own, shipped
    with OffscreenWindow(W, H) as window:
        native = np.asarray(Image.fromarray(window.render(scene())[..., :3]).convert("L"),
                            dtype=np.int16)
    page, _, _ = open_figure(browser, path)
    assert agreement(shown(page), native) >= AGREE
