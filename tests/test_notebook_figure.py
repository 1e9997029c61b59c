"""``pystipple.notebook.figure(x)``: the self-contained figure as a notebook output.

The output is an iframe whose ``srcdoc`` is the whole page, so the saved notebook
carries script, shaders, geometry and rest picture; opened without a kernel (the
output's HTML from file://, every request blocked) the figure draws and turns.
"""

import base64
import html
import io
import json
import re
import zlib

import numpy as np
import pytest
import trimesh
from PIL import Image

from test_html_figure import page_parts

W, H = 96, 80


def displayed(obj):
    """The MIME bundle IPython's display machinery makes of ``obj`` (what a notebook keeps)."""
    from IPython.core.formatters import DisplayFormatter

    data, _ = DisplayFormatter().format(obj)
    return data


def saved_and_read_back(bundle, folder):
    """The output's bundle after a round trip through a notebook file: with nbformat, a
    real .ipynb written and read; without it, the bundle as JSON (what .ipynb holds)."""
    try:
        import nbformat
    except ImportError:
        return json.loads(json.dumps(bundle)), "json"
    nb = nbformat.v4.new_notebook()
    cell = nbformat.v4.new_code_cell("from pystipple.notebook import figure\nfigure(mesh)")
    cell.outputs = [nbformat.v4.new_output("display_data", data=bundle)]
    nb.cells.append(cell)
    path = folder / "figure.ipynb"
    nbformat.write(nb, str(path))
    back = nbformat.read(str(path), as_version=4)
    nbformat.validate(back)
    return dict(back.cells[0].outputs[0]["data"]), "nbformat"


def part_of(data, section):
    return data[section["offset"]:section["offset"] + section["length"]]


def srcdoc(text):
    found = re.search(r'<iframe srcdoc="([^"]*)"', text)
    assert found, text[:200]
    return html.unescape(found.group(1))


@pytest.fixture(scope="module")
def output(tmp_path_factory):
    from pystipple import notebook

    folder = tmp_path_factory.mktemp("notebook")
    mesh = trimesh.creation.icosphere(3, radius=2.0)
    mesh.apply_translation([3e4, -2e4, 1e4])  # far from the origin
    bundle = displayed(notebook.figure(mesh, size=(W, H)))
    back, how = saved_and_read_back(bundle, folder)
    return {"bundle": bundle, "back": back, "how": how, "folder": folder, "faces": 1280}


def test_the_saved_output_holds_the_whole_figure(output):
    from pystipple.web.page import asset

    assert output["back"]["text/html"] == output["bundle"]["text/html"]  # nothing lost
    page = srcdoc(output["back"]["text/html"])
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert asset("figure.js") in page and asset("figure.css") in page
    assert "http://" not in page and "https://" not in page  # nothing to fetch
    path = output["folder"] / "srcdoc.html"
    path.write_bytes(page.encode("latin-1"))  # the page's characters are its bytes
    data, raw = page_parts(path)
    payload = zlib.decompress(part_of(raw, data["bytes"]["payload"]), -15)  # geometry and shaders
    sections = [s for a in data["actors"] for s in a["geometry"].values()
                if isinstance(s, dict) and "length" in s] + [data["shaders"]]
    assert max(s["offset"] + s["length"] for s in sections) <= len(payload)
    assert json.loads(part_of(payload, data["shaders"]))["programs"]
    assert sum(a["geometry"]["faces"] for a in data["actors"]) == output["faces"]
    rest = Image.open(io.BytesIO(part_of(raw, data["bytes"]["rest"])))
    assert rest.size == (W, H)
    dark = (np.array(rest.convert("L")) < 128).mean()
    assert 0.01 < dark < 0.5  # the stippled rest picture: dots on paper


def test_without_a_kernel_the_figure_turns(output, webgl_browser):
    shown = output["folder"] / "output.html"  # the output as a kernel-less viewer shows it
    shown.write_text('<!DOCTYPE html><html><head><meta charset="utf-8"></head><body>' +
                     output["back"]["text/html"] + "</body></html>", encoding="utf-8")
    requests = []
    context = webgl_browser.new_context()
    try:
        context.route("**/*", lambda route: (requests.append(route.request.url),
                                             route.continue_() if route.request.url ==
                                             shown.as_uri() else route.abort()))
        page = context.new_page()
        errors = []
        page.on("console", lambda m: m.type == "error" and errors.append(m.text))
        page.goto(shown.as_uri())
        frame = page.frames[1]  # the figure, inside the iframe
        frame.wait_for_function("window.pystippleFigure && pystippleFigure.frames >= 1",
                                timeout=30000)
        assert frame.evaluate("pystippleFigure.mode") == "webgl"

        def picture():
            url = frame.evaluate("document.getElementById('view').toDataURL('image/png')")
            png = base64.b64decode(url.split(",")[1])
            return np.array(Image.open(io.BytesIO(png)).convert("RGB"))

        before = picture()
        box = frame.locator("#view").bounding_box()
        x, y = box["x"] + 30, box["y"] + 30
        page.mouse.move(x, y)
        page.mouse.down()
        for k in range(1, 9):
            page.mouse.move(x + 5 * k, y + 2 * k)
            page.wait_for_timeout(15)
        page.mouse.up()
        frame.wait_for_function("pystippleFigure.frames >= 2", timeout=30000)
        page.wait_for_timeout(200)
        after = picture()
        dark = before.min(axis=2) < 128
        assert dark.mean() > 0.01
        assert (after[dark].min(axis=1) >= 128).mean() > 0.2  # dots moved with the turn
        assert errors == [] and frame.evaluate("pystippleFigure.errors") == []
    finally:
        context.close()
    assert requests == [shown.as_uri()]  # the notebook's output asked for nothing else
