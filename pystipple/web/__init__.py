"""The interactive HTML figure: the stippling shaders in the reader's browser.

One place for what the self-contained page (``render -o figure.html``), the
viewer's browser drawing and the notebook share: the GLSL 1.20 to GLSL ES
1.00 translation of ``glsl120/`` (``shaders``), the compact geometry
(``geometry``), the page's data (``scene_data``) and the page itself
(``page``, with ``static/``).
"""
