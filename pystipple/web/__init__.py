"""The interactive HTML figure: the stippling shaders in the reader's browser.

One place for what the self-contained page (``render -o figure.html``), the
viewer's browser drawing and the notebook share:

- ``shaders``: the one translation of ``glsl120/`` (GLSL 1.20) into GLSL ES 1.00
  (WebGL 1), for the native ``#define`` variants; ``every_variant()`` lists all.
- ``geometry``: the compact geometry codec (quantized positions with
  parallelogram prediction, edge/vertex-FIFO triangle codes, 8-bit tone).
- ``scene_data.figure_data(renderer, width, height)``: everything the page draws,
  as JSON-ready data (camera, light, texture, per-actor style and cube-level
  settings, the generated programs, and all geometry as one deflated base64
  buffer under ``"geometry"``).
- ``page.figure_html(data, rest_png)`` / ``page.figure_page(renderer, width,
  height, rest)``: the page, ``static/figure.{html,css,js}`` with the data inlined.
- ``static/input.js``: the pointer, wheel and keys, read once for both pages.
- ``page.view_page(data, live)``: ``pystipple view``'s page, the same page with
  ``static/live.js`` before ``figure.js``: the geometry fetched once from the
  server, the server's camera and drawing settings per input, or its frame stream
  where WebGL is missing (``data`` None: ``view --server-render``).

The page's contract (what ``view`` and the notebook build on):

- The data sits in ``<script type="application/json" id="figure-data">`` and the
  rest picture (``{"png": BASE64}``) in ``<script type="application/json"
  id="figure-rest">``; ``figure.js`` (inlined, no modules) reads both with
  ``JSON.parse`` on load and starts itself.  Nothing in the data is run or
  parsed as markup.
- The picture is the canvas ``#view``.  Without WebGL, or when the context is
  lost, the canvas shows the rest PNG and ``#note`` one line saying why.
- ``window.pystippleFigure`` reports and steers: ``mode`` ("webgl" or
  "fallback"), ``reason``, ``frames``, ``errors``, ``states`` (cube levels per
  visible structure), ``lines`` (segments per structure and kind),
  ``camera()``, ``zoom(factor)``, ``state()`` / ``setState({camera, structures})`` (per
  structure ``visible`` and ``opacity``, in the data's actor order), ``turn(deg)``,
  ``draw()``, ``compileAll(programs)``, ``setLabels(list)``, and ``plain`` (true:
  plain shading of the same geometry, the benchmark's baseline).
- After each drawn frame ``window`` gets a ``pystipple:frame`` event whose
  ``detail`` is ``state()``.
"""
