"""
The three styles
================

The kidney mesh that ships with pystipple, drawn shaded, stippled and colour-stippled
(translucent). Each actor is a mesh with a :class:`pystipple.Property`; the renderer
fits its camera to the actors and the offscreen window draws with Mesa's software GL.
"""

import numpy as np

import pystipple as ps

mesh = ps.read_mesh(ps.example_mesh("kidney"))
pictures = []
with ps.OffscreenWindow(240, 240) as window:
    for prop in (ps.Property(style="shade", color=(0.85, 0.45, 0.35)),
                 ps.Property(style="stipple"),
                 ps.Property(style="color-stipple", color=(0.85, 0.45, 0.35), opacity=0.6)):
        renderer = ps.Renderer()
        renderer.add_actor(ps.Actor(mesh, prop))
        renderer.reset_camera()
        renderer.camera.azimuth(30)
        pictures.append(window.render(renderer))
ps.write_image("styles.png", np.hstack(pictures))
