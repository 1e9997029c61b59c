"""The self-contained figure page: ``static/figure.html`` with its script, style, data and
rest picture inlined (no request leaves the file).

Names reach the page only inside ``<script type="application/json">`` (with
``<``, ``>`` and ``&`` as JSON escapes, so no ``</script>`` or ``<!--`` can
close it) and are shown with ``textContent``; the title in ``<title>`` is
HTML-escaped.  The page evaluates none of its data.
"""

from __future__ import annotations

import base64
import html
import io
import json
from functools import lru_cache
from importlib import resources
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from ..render.renderer import Renderer

STATIC = "static"
# Inline decoders the page carries, with their licences: none (the browser's own
# DecompressionStream inflates the geometry; figure.js decodes the rest).
DECODERS: tuple[tuple[str, str], ...] = ()


# The figure file reaches nothing outside itself.  pystipple view's page may also talk to
# the server that sent it, and allows eval for the browser drivers its tests and benchmark
# use (Playwright's predicates); neither page evaluates anything of its data.
FIGURE_POLICY = ("default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; "
                 "img-src data: blob:; connect-src data:")
VIEW_POLICY = ("default-src 'none'; script-src 'unsafe-inline' 'unsafe-eval'; "
               "style-src 'unsafe-inline'; img-src data: blob:; connect-src 'self'")


@lru_cache(maxsize=None)
def asset(name: str) -> str:
    """A file of ``pystipple/web/static`` (package data)."""
    return resources.files(__package__).joinpath(STATIC, name).read_text(encoding="utf-8")


def json_for_script(data: Any) -> str:
    """JSON safe inside ``<script type="application/json">``: no ``<``, ``>`` or ``&``."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026") \
        .replace("\u2028", "\\u2028").replace("\u2029", "\\u2029")


def png_base64(image: np.ndarray) -> str:
    from PIL import Image

    out = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image)).save(out, format="PNG", optimize=True)
    return base64.b64encode(out.getvalue()).decode("ascii")


def figure_html(data: dict[str, Any], rest_png: str, live: dict[str, Any] | None = None
                ) -> str:
    """The page for ``figure_data`` ``data`` with ``rest_png`` (base64) as its fallback.

    ``live``: ``pystipple view``'s page instead (see ``view_page``): ``live.js`` joins the
    script and the page may connect to the server that sent it, nowhere else."""
    script = asset("figure.js")
    if live is not None:
        script = asset("live.js") + "\n" + script  # live.js first: figure.js calls it
        data = {**data, "live": live}
    for name in ("</script", "<!--"):  # the script is ours, but keep the rule checked
        if name in script.lower():
            raise ValueError(f"the page's script holds {name!r}, which would end its <script>")
    page = asset("figure.html")
    parts = {
        "{{CSP}}": FIGURE_POLICY if live is None else VIEW_POLICY,
        "{{TITLE}}": html.escape(str(data.get("title") or "pystipple figure")),
        "{{STYLE}}": asset("figure.css"),
        "{{DATA}}": json_for_script(data),
        "{{REST}}": json_for_script({"png": rest_png}),
        "{{SCRIPT}}": script,
    }
    for key, value in parts.items():
        head, sep, tail = page.partition(key)
        if not sep:
            raise ValueError(f"figure.html has no {key}")
        page = head + value + tail  # each once; a value is never searched again
    return page


def figure_page(renderer: Renderer, width: int, height: int, rest: np.ndarray,
                labels: list[dict[str, Any]] | None = None) -> tuple[str, dict[str, Any]]:
    """(page, facts) for ``renderer`` at its camera as it is, with ``rest`` (the native
    picture of that camera, ``(height, width, 3 or 4)`` uint8) as the fallback.

    ``facts``: ``faces`` (drawn), ``geometry_bytes`` (base64 of the packed buffer),
    ``bytes`` and ``bytes_per_triangle`` (the whole page).

    Examples
    --------
    >>> import numpy as np, pystipple as ps
    >>> from pystipple.geometry.mesh_files import from_trimesh
    >>> import trimesh
    >>> r = ps.Renderer(); r.add_actor(ps.Actor(from_trimesh(trimesh.creation.box())))
    >>> r.reset_camera()
    >>> page, facts = figure_page(r, 64, 64, np.full((64, 64, 3), 255, np.uint8))
    >>> facts["faces"], page.startswith("<!DOCTYPE html>")
    (12, True)
    """
    from .scene_data import figure_data

    data = figure_data(renderer, width, height, labels)
    page = figure_html(data, png_base64(rest))
    faces = sum(a["geometry"]["faces"] for a in data["actors"])
    size = len(page.encode("utf-8"))
    return page, {"faces": faces, "geometry_bytes": len(data["geometry"]), "bytes": size,
                  "bytes_per_triangle": round(size / max(faces, 1), 3)}


def view_page(data: dict[str, Any] | None, live: dict[str, Any]) -> str:
    """``pystipple view``'s page: the figure page, drawing ``data`` (``figure_data`` less its
    geometry, which the page fetches once from the server) with WebGL, or, where ``data``
    is None or WebGL is missing, showing the frames the server streams.

    ``live`` holds the server's session: ``token``, ``width``, ``height`` and ``title``.

    Examples
    --------
    >>> page = view_page(None, {"token": "t", "width": 64, "height": 48, "title": "a <b>"})
    >>> "a &lt;b&gt;" in page and "connect-src 'self'" in page
    True
    """
    if data is None:  # frames only: the page learns its size and title from ``live``
        data = {"format": 1, "title": live.get("title", ""), "width": int(live["width"]),
                "height": int(live["height"])}
    return figure_html(data, "", live=dict(live))
