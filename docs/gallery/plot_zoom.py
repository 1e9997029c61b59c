"""
Zooming splits the cubes
========================

One actor rendered while the camera zooms in, frame after frame. The actor keeps its cube
levels between frames: when a texture tile grows past 1.5 times its screen size the cubes
are halved, so the dots keep their size on screen while the surface grows.
"""

import numpy as np

import pystipple as ps

actor = ps.Actor(ps.read_mesh(ps.example_mesh("kidney")), ps.Property(style="stipple"))
renderer = ps.Renderer()
renderer.add_actor(actor)
renderer.reset_camera()
frames = []
with ps.OffscreenWindow(180, 180) as window:
    for step in range(12):
        image = window.render(renderer)
        if step % 4 == 0 or step == 11:
            frames.append(image)
        renderer.camera.zoom(1.12)
ps.write_image("zoom.png", np.hstack(frames))
