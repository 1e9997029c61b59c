"""``pystipple view`` in a real browser: Debian's chromium driven by Playwright.

One server for the module (a two-structure mesh scene, so it starts in
seconds), drawing every frame itself (``--server-render``, the stream a page
without WebGL gets); the last test stops it with SIGTERM.
"""

import base64
import http.client
import io
import os
import shutil
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from urllib.parse import urlsplit

import numpy as np
import pytest
from PIL import Image

from conftest import REPO, subprocess_env
from test_view_engine import two_part_scene

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
W, H = 160, 128


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    folder = tmp_path_factory.mktemp("view")
    scene = two_part_scene(folder)
    log = open(folder / "stderr.txt", "w")
    proc = subprocess.Popen(
        [sys.executable, "-m", "pystipple", "view", str(scene), "--size", str(W), str(H),
         "--port", "0", "--no-browser", "--no-progress", "--save", str(folder / "saved.toml"),
         "--server-render"],  # the frame stream (test_view_webgl.py: the page drawing)
        stdout=subprocess.PIPE, stderr=log, text=True, cwd=REPO,
        env=subprocess_env(PYSTIPPLE_CACHE=str(folder / "cache")))
    url = proc.stdout.readline().strip()
    yield {"proc": proc, "url": url, "folder": folder, "stderr": folder / "stderr.txt"}
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    log.close()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    assert os.path.exists(CHROMIUM), "the browser tests need Debian's chromium (.ci/setup)"
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"])
        yield browser
        browser.close()


def open_page(browser, url):
    page = browser.new_page()
    page.goto(url)
    page.wait_for_function("window.pystippleView && pystippleView.stills >= 1", timeout=20000)
    return page


def shown(page):
    """The pixels the canvas shows, read back losslessly."""
    data = page.evaluate("document.getElementById('view').toDataURL('image/png')")
    return np.array(Image.open(io.BytesIO(base64.b64decode(data.split(",")[1]))).convert("RGB"))


def drag(page, steps=12, dx=6, dy=2, shift=False):
    box = page.locator("#view").bounding_box()
    x, y = box["x"] + 40, box["y"] + 40
    page.mouse.move(x, y)
    if shift:
        page.keyboard.down("Shift")
    page.mouse.down()
    for k in range(1, steps + 1):
        page.mouse.move(x + k * dx, y + k * dy)
        page.wait_for_timeout(10)
    page.mouse.up()
    if shift:
        page.keyboard.up("Shift")


def wait_still(page, after):
    page.wait_for_function(f"pystippleView.stills > {after} && pystippleView.lastHeader.still",
                           timeout=20000)


def stat(page, name):
    return page.evaluate(f"pystippleView.{name}")


def test_the_url_with_its_token_is_the_first_line(server):
    parts = urlsplit(server["url"])
    assert parts.scheme == "http" and parts.hostname == "127.0.0.1" and parts.port > 0
    assert parts.query.startswith("token=") and len(parts.query) > 30


@pytest.mark.parametrize("path", ["/", "/ws", "/static/view.js", "/export/png", "/nothing"])
def test_requests_without_the_token_are_refused(server, path):
    base = server["url"].split("?")[0].rstrip("/")
    for query, code in (("", 401), ("?token=wrong", 403)):
        with pytest.raises(urllib.error.HTTPError) as caught:
            urllib.request.urlopen(base + path + query, timeout=10)
        assert caught.value.code == code
    # The frame stream's handshake too.
    parts = urlsplit(server["url"])
    conn = http.client.HTTPConnection(parts.hostname, parts.port, timeout=10)
    conn.request("GET", "/ws", headers={"Upgrade": "websocket", "Connection": "Upgrade",
                                        "Sec-WebSocket-Key": "dGhlIHNhbXBsZSBub25jZQ==",
                                        "Sec-WebSocket-Version": "13"})
    assert conn.getresponse().status == 401


def test_the_page_loads(server, browser):
    page = open_page(browser, server["url"])
    size = page.evaluate("[view.width, view.height, view.clientWidth, view.clientHeight]")
    assert size == [W, H, W, H]  # CSS pixels = image pixels
    assert page.locator("#structures tbody tr").count() == 2
    assert page.locator("tr[data-name=ball] .visible").is_checked() is False
    assert stat(page, "lastHeader.mime") == "image/png"
    picture = shown(page)
    assert len(np.unique(picture.reshape(-1, 3), axis=0)) > 10  # a stippled picture
    page.close()


def test_a_drag_changes_the_picture(server, browser):
    page = open_page(browser, server["url"])
    before, stills = shown(page), stat(page, "stills")
    drag(page)
    wait_still(page, stills)
    assert stat(page, "moving") >= 1  # JPEG while dragging
    assert stat(page, "lastHeader.mime") == "image/png"
    after = shown(page)
    assert (before != after).any(axis=2).mean() > 0.05
    stills = stat(page, "stills")
    drag(page, shift=True)  # pan
    wait_still(page, stills)
    assert (shown(page) != after).any(axis=2).mean() > 0.02
    page.close()


def test_save_then_render_equals_the_view(server, browser):
    page = open_page(browser, server["url"])
    stills = stat(page, "stills")
    page.locator("tr[data-name=ball] .visible").check()
    wait_still(page, stills)
    stills = stat(page, "stills")
    page.locator("#view").focus()
    page.keyboard.press("s")  # the superior view
    wait_still(page, stills)
    stills = stat(page, "stills")
    drag(page, steps=6)
    page.mouse.wheel(0, -120)
    page.wait_for_function(f"pystippleView.stills > {stills} && pystippleView.lastHeader.still "
                           f"&& pystippleView.lastHeader.input >= pystippleView.lastMoveSeq",
                           timeout=20000)
    page.click("#save")
    page.wait_for_function("pystippleView.saved.length >= 1", timeout=20000)
    assert stat(page, "saved[0]") == "saved.toml"
    view = shown(page)
    out = server["folder"] / "again.png"
    subprocess.run([sys.executable, "-m", "pystipple", "render", str(server["folder"] /
                    "saved.toml"), "--size", str(W), str(H), "-o", str(out), "--no-progress"],
                   check=True, cwd=REPO, env=subprocess_env(), capture_output=True)
    assert np.array_equal(np.array(Image.open(out).convert("RGB")), view)
    page.close()


def test_a_second_client_sees_the_same_view(server, browser):
    first, second = open_page(browser, server["url"]), open_page(browser, server["url"])
    stills = stat(second, "stills")
    drag(first)
    wait_still(second, stills)
    wait_still(first, stat(first, "stills") - 1)
    last = stat(first, "lastHeader.frame")
    second.wait_for_function(f"pystippleView.lastHeader.frame >= {last}", timeout=20000)
    assert np.array_equal(shown(first), shown(second))
    first.close()
    second.close()


def test_a_client_that_vanishes_mid_frame(server, browser):
    page = open_page(browser, server["url"])
    box = page.locator("#view").bounding_box()
    page.mouse.move(box["x"] + 20, box["y"] + 20)
    page.mouse.down()
    for k in range(30):
        page.mouse.move(box["x"] + 20 + 3 * k, box["y"] + 20)
    page.close()  # gone with frames in flight, its button still down
    other = open_page(browser, server["url"])
    stills = stat(other, "stills")
    drag(other)
    wait_still(other, stills)
    assert server["proc"].poll() is None
    other.close()


def test_a_malformed_message_is_dropped(server, browser):
    page = open_page(browser, server["url"])
    page.evaluate("""() => new Promise((done) => {
        const ws = new WebSocket(`ws://${location.host}/ws?token=${PYSTIPPLE_VIEW.token}`);
        ws.onopen = () => {
            for (const junk of ['not json', '{"type": "orbit", "dx": "x", "dy": 1}',
                                '{"type": "save", "path": "/tmp/elsewhere.toml"}',
                                '{"type": "structure", "name": "nope", "visible": true}'])
                ws.send(junk);
            ws.send(new Uint8Array([1, 2, 3]));
            setTimeout(() => { ws.close(); done(); }, 300);
        };
    })""")
    stills = stat(page, "stills")
    drag(page)
    wait_still(page, stills)  # still served
    text = server["stderr"].read_text()
    assert text.count("dropped a message") >= 5
    assert not (server["folder"] / "elsewhere.toml").exists()
    page.close()


def test_it_opens_the_browser_warns_off_loopback_and_stops_on_ctrl_c(tmp_path):
    scene = two_part_scene(tmp_path)
    opened = tmp_path / "opened.txt"
    script = tmp_path / "browser.sh"
    script.write_text(f'#!/bin/sh\necho "$1" > {opened}\n')
    script.chmod(0o755)
    proc = subprocess.Popen(
        [sys.executable, "-m", "pystipple", "view", str(scene), "--size", "32", "--host",
         "0.0.0.0", "--no-progress"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        cwd=REPO, env=subprocess_env(BROWSER=f"{script} %s",
                                     PYSTIPPLE_CACHE=str(tmp_path / "cache")))
    try:
        url = proc.stdout.readline().strip()
        for _ in range(400):  # the browser is started on a thread after the first line
            if opened.exists() and opened.read_text().strip() or proc.poll() is not None:
                break
            time.sleep(0.05)
        assert opened.read_text().strip() == url
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == 0
        err = proc.stderr.read()
        assert "listening on 0.0.0.0, not only this machine" in err and "Traceback" not in err
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_sigterm_exits_cleanly(server):
    proc = server["proc"]
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=30) == 0
    assert proc.stdout.read() == ""  # the URL was the only line
    text = server["stderr"].read_text()
    assert "stopped" in text and "Traceback" not in text
