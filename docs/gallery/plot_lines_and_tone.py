"""
Outlines and tone from shape
============================

The same stippled kidney three times: plain, with silhouettes and creases
(:class:`pystipple.render.lines.Lines`), and with tone from its shape as well (ambient
occlusion and curvature, :class:`pystipple.render.tone.Tone`).
"""

import numpy as np

import pystipple as ps
from pystipple.render.lines import Lines
from pystipple.render.tone import Tone

mesh = ps.read_mesh(ps.example_mesh("kidney"))
outlined = Lines(silhouette=True, crease_angle=60.0)
pictures = []
with ps.OffscreenWindow(240, 240) as window:
    for prop in (ps.Property(style="stipple"),
                 ps.Property(style="stipple", lines=outlined),
                 ps.Property(style="stipple", lines=outlined, tone=Tone(ao=0.6, curvature=0.4))):
        renderer = ps.Renderer()
        renderer.add_actor(ps.Actor(mesh, prop))
        renderer.reset_camera()
        renderer.camera.elevation(20)
        pictures.append(window.render(renderer))
ps.write_image("lines_and_tone.png", np.hstack(pictures))
