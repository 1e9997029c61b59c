"""The self-contained figure page: ``static/figure.html`` with its script, style, data and
rest picture inlined (no request leaves the file).

Names reach the page only inside ``<script type="application/json">`` (with
``<``, ``>`` and ``&`` as JSON escapes, so no ``</script>`` or ``<!--`` can
close it) and are shown with ``textContent``; the title in ``<title>`` is
HTML-escaped.  The page evaluates none of its data.

Binary data (the deflated payload, the rest PNG) is byte text: the page is
windows-1252, one byte a character, so a byte costs one byte of file, not the
4/3 of base64.  The bytes the HTML parser would change or that could end the
script (NUL, CR, ``<``) and the escape itself are written as the escape and the
byte plus 64 (yEnc's idea): about 1.6 % more on deflated data.  Everything else
on the page is ASCII.
"""

from __future__ import annotations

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
# DecompressionStream inflates the payload; figure.js decodes the rest, our code).
DECODERS: tuple[tuple[str, str], ...] = ()
ENCODING = "windows-1252"  # the page's declared charset; written as latin-1 (same bytes)
ESCAPE = 0x3D  # "="
ESCAPED = (0x00, 0x0D, 0x3C, ESCAPE)  # NUL and CR (the parser changes them), "<", "="
SHIFT = 64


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
    """JSON safe inside ``<script type="application/json">``: ASCII, no ``<``, ``>`` or
    ``&``."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False, ensure_ascii=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def byte_text(data: bytes) -> str:
    """``data`` as page text, one character (code point < 256) a byte, with ``ESCAPED``
    bytes written as ``=`` and the byte plus 64 (``figure.js``'s ``unescapeBytes``)."""
    raw = np.frombuffer(data, dtype=np.uint8)
    special = np.isin(raw, ESCAPED)
    out = np.empty(len(raw) + int(special.sum()), dtype=np.uint8)
    at = np.arange(len(raw)) + np.concatenate([[0], np.cumsum(special)[:-1]])
    out[at] = np.where(special, ESCAPE, raw)
    out[at[special] + 1] = (raw[special].astype(np.int16) + SHIFT).astype(np.uint8)
    return out.tobytes().decode("latin-1")


def png_bytes(image: np.ndarray) -> bytes:
    """The rest picture as PNG: with 256 colours at most (median cut, no dither; a
    stippled picture has few, and the palette halves the file), else as it is."""
    from PIL import Image  # start-up: PIL only when used

    picture = Image.fromarray(np.ascontiguousarray(image[..., :3]))
    if picture.getcolors(256) is None:
        picture = picture.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    out = io.BytesIO()
    picture.save(out, format="PNG", optimize=True)
    return out.getvalue()


def figure_html(data: dict[str, Any], payload: bytes, rest_png: bytes,
                live: dict[str, Any] | None = None) -> str:
    """The page for ``figure_data``'s ``(data, payload)`` with ``rest_png`` as its fallback.

    The text has only code points below 256: write or send it as latin-1 (the page
    declares windows-1252, whose bytes these are; ``ENCODING``).  ``live``: ``pystipple
    view``'s page instead (``view_page``): ``live.js`` joins the script, and the page may
    connect to the server that sent it, nowhere else.
    """
    # input.js first (both pages read input through it), then live.js (figure.js calls it)
    scripts = ("input.js", "figure.js") if live is None else ("input.js", "live.js", "figure.js")
    script = "\n".join(asset(name) for name in scripts)
    if live is not None:
        data = {**data, "live": live}
    for name in ("</script", "<!--"):  # the script is ours, but keep the rule checked
        if name in script.lower():
            raise ValueError(f"the page's script holds {name!r}, which would end its <script>")
    data = dict(data, bytes={"payload": {"offset": 0, "length": len(payload)},
                             "rest": {"offset": len(payload), "length": len(rest_png)}})
    page = asset("figure.html")
    title = html.escape(str(data.get("title") or "pystipple figure"))
    parts = {
        "{{CSP}}": FIGURE_POLICY if live is None else VIEW_POLICY,
        "{{TITLE}}": title.encode("ascii", "xmlcharrefreplace").decode("ascii"),
        "{{STYLE}}": asset("figure.css"),
        "{{DATA}}": json_for_script(data),
        "{{SCRIPT}}": script,
        "{{BYTES}}": byte_text(payload + rest_png),
    }
    for key, value in parts.items():
        if key != "{{BYTES}}" and not value.isascii():
            raise ValueError(f"the page's {key} is not ASCII")
        head, sep, tail = page.partition(key)
        if not sep:
            raise ValueError(f"figure.html has no {key}")
        page = head + value + tail  # each once; a value is never searched again
    return page


def figure_page(renderer: Renderer, width: int, height: int, rest: np.ndarray,
                labels: list[dict[str, Any]] | None = None) -> tuple[str, dict[str, Any]]:
    """(page, facts) for ``renderer`` at its camera as it is, with ``rest`` (the native
    picture of that camera, ``(height, width, 3 or 4)`` uint8) as the fallback.

    ``facts``: ``faces`` (drawn), ``payload_bytes`` (the deflated geometry and shaders),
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

    data, payload = figure_data(renderer, width, height, labels)
    page = figure_html(data, payload, png_bytes(rest))
    faces = sum(a["geometry"]["faces"] for a in data["actors"])
    size = len(page)  # one byte a character
    return page, {"faces": faces, "payload_bytes": len(payload), "bytes": size,
                  "bytes_per_triangle": round(size / max(faces, 1), 3)}


def view_page(data: dict[str, Any] | None, live: dict[str, Any]) -> str:
    """``pystipple view``'s page: the figure page drawing ``data`` (``figure_data``'s data;
    its payload the page fetches once from the server) with WebGL, or, where ``data`` is
    None or WebGL is missing, showing the frames the server streams.  Send it as latin-1.

    ``live`` holds the server's session: ``token``, ``width``, ``height`` and ``title``.

    Examples
    --------
    >>> page = view_page(None, {"token": "t", "width": 64, "height": 48, "title": "a <b>"})
    >>> "a &lt;b&gt;" in page and "connect-src 'self'" in page
    True
    """
    if data is None:  # frames only: the page learns its size and title from ``live``
        data = {"format": 2, "title": live.get("title", ""), "width": int(live["width"]),
                "height": int(live["height"])}
    return figure_html(data, b"", b"", live=dict(live))
