"""The interactive HTML figure: the stippling shaders in the reader's browser.

One place for what the self-contained page (``render -o figure.html``), the
viewer's browser drawing and the notebook share:

- ``shaders``: the one translation of ``glsl120/`` (GLSL 1.20) into GLSL ES 1.00
  (WebGL 1), for the native ``#define`` variants; ``every_variant()`` lists all.
- ``geometry``: the compact geometry codec (fan order, quantized positions with
  parallelogram prediction, edge/vertex-FIFO triangle codes, split codes for
  vertices that share a position, 8-bit tone), all in one raw-deflated payload.
- ``scene_data.figure_data(renderer, width, height, labels) -> (data, payload)``:
  everything the page draws.  ``data`` is JSON-ready (camera, light, tone
  textures, per-actor style, cube-level and LOD settings, where each section of
  the payload lies); ``payload`` is the deflated bytes (geometry and the
  generated shader texts).
- ``page.figure_html(data, payload, rest_png) -> str`` and
  ``page.figure_page(renderer, width, height, rest_image, labels) -> (str, facts)``:
  the page, ``static/figure.{html,css,js}`` with everything inlined.  The text
  has only code points below 256: write or serve it as latin-1 bytes; the page
  declares windows-1252 (``Content-Type: text/html; charset=windows-1252``).
  ``output.html.write_figure`` draws the rest picture and writes the file.
- ``static/input.js``: the pointer, wheel and keys, read once for both pages.
- ``page.view_page(data, live)``: ``pystipple view``'s page, the same page with
  ``static/live.js`` before ``figure.js``: the geometry fetched once from the
  server, the server's camera and drawing settings per input, or its frame stream
  where WebGL is missing (``data`` None: ``view --server-render``).

The page's contract (what ``view`` and the notebook build on):

- ``<script type="application/json" id="figure-data">`` holds ``data`` (with
  ``bytes``: the offsets of ``payload`` and of the rest PNG in the byte text) and
  ``<script type="application/octet-stream" id="figure-bytes">`` the byte text
  (``page.byte_text``).  ``figure.js`` (inlined, no modules) reads both on load
  and starts itself.  Nothing in the data is run or parsed as markup.
- The picture is the canvas ``#view``; the rest picture shows over it (canvas
  ``#rest``) until WebGL's first frame.  Without WebGL, or when the context is
  lost, ``#view`` shows the rest picture and ``#note`` one line saying why.
- ``window.pystippleFigure`` reports and steers: ``mode`` ("webgl" or
  "fallback"), ``reason``, ``frames``, ``errors``, ``timings`` (start-up, ms),
  ``states`` (cube levels and LOD per visible structure), ``lines`` (segments per
  structure and kind), ``camera()``, ``zoom(factor)``, ``turn(deg)``, ``draw()``,
  ``state()`` / ``setState({camera, structures})`` (per structure ``visible`` and
  ``opacity``, in the data's actor order), ``geometry(k)``, ``compileAll(programs)``,
  ``setLabels(list)`` and ``plain`` (true: plain shading of the same geometry, the
  benchmark's baseline).
- After each drawn frame ``window`` gets a ``pystipple:frame`` event whose
  ``detail`` is ``state()``.
"""
