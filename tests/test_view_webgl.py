"""``pystipple view`` drawing in the browser: the figure page of ``pystipple.web`` with
WebGL (Debian's chromium through SwiftShader, driven by Playwright), the geometry fetched
once, the server's turntable answering each input; and the frame stream where WebGL is
missing.  A view saved or exported from the page renders to the picture it shows at rest.
"""

import base64
import io
import subprocess
import sys
import tomllib
import urllib.error
import urllib.request

import numpy as np
import pytest
from PIL import Image

from conftest import CHROMIUM, REPO, subprocess_env
from test_view_engine import two_part_scene

W, H = 160, 128
AGREE_GREY = 8  # grey levels two pictures may differ by at a pixel


def agreement(a, b):
    """Share of pixels whose channels differ by at most AGREE_GREY levels."""
    diff = np.abs(a.astype(np.int16) - b.astype(np.int16)).max(axis=2)
    return float((diff <= AGREE_GREY).mean())


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("webview")
    scene = two_part_scene(folder)
    text = scene.read_text().replace('name = "ball"', 'name = "ball <b>&amp;</b>"')
    scene.write_text(text)  # a name holding markup: shown as text
    log = open(folder / "stderr.txt", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "pystipple", "view", str(scene), "--size", str(W), str(H),
         "--port", "0", "--no-browser", "--no-progress", "--save", str(folder / "saved.toml")],
        stdout=subprocess.PIPE, stderr=log, text=True, cwd=REPO,
        env=subprocess_env(PYSTIPPLE_CACHE=str(folder / "cache")))
    url = proc.stdout.readline().strip()
    yield {"proc": proc, "url": url, "folder": folder, "stderr": folder / "stderr.txt"}
    proc.terminate()
    proc.wait(timeout=30)
    log.close()


@pytest.fixture(scope="module")
def browser(webgl_browser):
    return webgl_browser


def open_page(browser, url, requests=None, console=None):
    page = browser.new_page()
    if requests is not None:  # HTTP requests, and websockets as "ws"
        page.on("request", lambda r: requests.append(r.url))
        page.on("websocket", lambda w: requests.append(w.url.split("?")[0]))
    if console is not None:
        page.on("console", lambda m: m.type == "error" and console.append(m.text))
        page.on("pageerror", lambda e: console.append(str(e)))
    page.goto(url)
    page.wait_for_function("window.pystippleView && (pystippleView.rests >= 1 || "
                           "pystippleView.stills >= 1)", timeout=30000)
    return page


def shown(page):
    data = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    return np.array(Image.open(io.BytesIO(base64.b64decode(data.split(",")[1]))).convert("RGB"))


def drag(page, steps=8, dx=6, dy=2):
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + 40, box["y"] + 40
    page.mouse.move(x, y)
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(x + k * dx, y + k * dy)
        page.wait_for_timeout(15)
    page.mouse.up()


def wait_rest(page, after):
    page.wait_for_function(f"pystippleView.rests > {after} && pystippleView.lastRest.input "
                           f">= pystippleView.lastMoveSeq", timeout=30000)


def render(scene, out):
    subprocess.run([sys.executable, "-m", "pystipple", "render", str(scene), "--size", str(W),
                    str(H), "-o", str(out), "--no-progress"], check=True, cwd=REPO,
                   env=subprocess_env(), capture_output=True)
    return np.array(Image.open(out).convert("RGB"))


def test_the_page_draws_itself_and_fetches_the_geometry_once(server, browser):
    requests, console = [], []
    page = open_page(browser, server["url"], requests, console)
    assert page.evaluate("[pystippleView.mode, pystippleFigure.mode]") == ["webgl", "webgl"]
    assert page.evaluate("pystippleView.frames") == 0  # no frame came from the server
    paths = [r.split("?")[0].rsplit("/", 1)[-1] for r in requests]
    assert sorted(paths) == ["", "geometry", "ws"]  # the page, the geometry once, the socket
    picture = shown(page)
    assert len(np.unique(picture.reshape(-1, 3), axis=0)) > 10  # a stippled picture
    # The structure named with markup is text, in the panel's rows.
    assert page.locator("#structures tbody tr").count() == 2
    assert page.locator("#structures b").count() == 0
    assert "ball <b>&amp;</b>" in page.locator("#structures tbody").inner_text()
    drag(page)
    wait_rest(page, 0)
    assert page.evaluate("pystippleView.views") > 2  # a camera per input, then the rest
    assert (shown(page) != picture).any(axis=2).mean() > 0.05
    assert console == []
    page.close()


def test_save_from_the_webgl_page_renders_to_its_rest_picture(server, browser):
    page = open_page(browser, server["url"])
    rests = page.evaluate("pystippleView.rests")
    page.locator("#structures tbody tr").nth(1).locator(".visible").check()
    page.wait_for_function(f"pystippleView.rests > {rests}", timeout=30000)
    rests = page.evaluate("pystippleView.rests")
    page.locator("#view").focus()
    page.keyboard.press("s")
    page.wait_for_function(f"pystippleView.rests > {rests}", timeout=30000)
    rests = page.evaluate("pystippleView.rests")
    drag(page, steps=5)
    page.mouse.wheel(0, -240)  # zoom in: cubes split on the way
    wait_rest(page, rests)
    page.wait_for_timeout(300)  # the page's rest reaches the server before the save
    cubes = page.evaluate("pystippleView.lastRest.cubes")
    view = shown(page)
    page.click("#save")
    page.wait_for_function("pystippleView.saved.length >= 1", timeout=30000)
    saved = server["folder"] / page.evaluate("pystippleView.saved[0]")
    table = tomllib.loads(saved.read_text())
    starts = {s["name"]: s.get("start_cube_size") for s in table["structure"]}
    assert starts == cubes  # the edges the page's levels restarted from
    picture = render(saved, server["folder"] / "again.png")
    assert agreement(view, picture) >= 0.95, agreement(view, picture)
    # An export of the view is the same picture as render's, pixel for pixel.
    token = server["url"].split("token=")[1]
    base = server["url"].split("?")[0]
    with urllib.request.urlopen(f"{base}export/png?token={token}", timeout=60) as r:
        exported = np.array(Image.open(io.BytesIO(r.read())).convert("RGB"))
    assert np.array_equal(exported, picture)
    page.close()


def test_a_panel_change_redraws_in_the_page_as_render_draws_it(server, browser):
    page = open_page(browser, server["url"])
    torus = page.locator("#structures tbody tr").first
    before, rests = shown(page), page.evaluate("pystippleView.rests")
    torus.locator(".style").select_option("stipple")
    page.wait_for_function(f"pystippleView.rests > {rests}", timeout=30000)
    after = shown(page)
    assert (after != before).any(axis=2).mean() > 0.02
    rests = page.evaluate("pystippleView.rests")
    torus.locator(".tone").check()  # tone from shape: the attribute came with the geometry
    page.wait_for_function(f"pystippleView.rests > {rests}", timeout=30000)
    toned = shown(page)
    assert (toned != after).any(axis=2).mean() > 0.005
    page.wait_for_timeout(300)
    saves = page.evaluate("pystippleView.saved.length")
    page.click("#save")
    page.wait_for_function(f"pystippleView.saved.length > {saves}", timeout=30000)
    saved = server["folder"] / page.evaluate("pystippleView.saved.slice(-1)[0]")
    row = tomllib.loads(saved.read_text())["structure"][0]
    assert row["style"] == "stipple" and row["tone"]["ao"] > 0
    picture = render(saved, server["folder"] / "toned.png")
    assert agreement(toned, picture) >= 0.95, agreement(toned, picture)
    assert page.evaluate("pystippleView.frames") == 0
    page.close()


def test_the_geometry_needs_the_token(server):
    base = server["url"].split("?")[0]
    for query, code in (("", 401), ("?token=wrong", 403)):
        with pytest.raises(urllib.error.HTTPError) as caught:
            urllib.request.urlopen(base + "geometry" + query, timeout=10)
        assert caught.value.code == code


def test_without_webgl_the_page_shows_the_frame_stream(server, playwright):
    browser = playwright.chromium.launch(executable_path=CHROMIUM,
                                         args=["--no-sandbox", "--disable-webgl"])
    try:
        requests = []
        page = open_page(browser, server["url"], requests)
        assert page.evaluate("pystippleView.mode") == "stream"
        assert "WebGL" in page.locator("#note").inner_text()  # one line says why
        assert page.evaluate("pystippleView.lastHeader.mime") == "image/png"
        assert not any("geometry" in r for r in requests)
        stills = page.evaluate("pystippleView.stills")
        drag(page)
        page.wait_for_function(f"pystippleView.stills > {stills} && "
                               f"pystippleView.lastHeader.still", timeout=30000)
        assert page.evaluate("pystippleView.moving") >= 1
        page.close()
    finally:
        browser.close()


def test_with_labels_the_page_keeps_them_on_their_structure_as_it_turns(tmp_path, browser):
    # as the HTML figure: each label's text stays on its structure's point; 480 x 320 leaves
    # the margin a label needs (at the small size of the other tests it is left out)
    scene = two_part_scene(tmp_path)
    proc = subprocess.Popen(
        [sys.executable, "-m", "pystipple", "view", str(scene), "--size", "480", "320",
         "--no-browser", "--no-progress", "--labels"], stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, cwd=REPO,
        env=subprocess_env(PYSTIPPLE_CACHE=str(tmp_path / "cache")))
    try:
        page = open_page(browser, proc.stdout.readline().strip())
        assert page.evaluate("pystippleView.mode") == "webgl"
        spans = page.locator("#labels span")
        assert spans.all_text_contents() == ["torus"]
        before, rests = spans.first.bounding_box(), page.evaluate("pystippleView.rests")
        drag(page)
        page.wait_for_function(f"pystippleView.rests > {rests}", timeout=30000)
        after = spans.first.bounding_box()
        assert abs(after["x"] - before["x"]) + abs(after["y"] - before["y"]) > 1  # it moved along
        page.close()
    finally:
        proc.terminate()
        assert proc.wait(timeout=30) == 0
