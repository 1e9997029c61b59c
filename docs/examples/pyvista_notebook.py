# %% [markdown]
# # Stippled pyvista meshes in a notebook
#
# Cells in the "percent" format: open this file as a notebook (Jupytext,
# VS Code, Spyder) or run it as a script, `python pyvista_notebook.py
# [out.png]`.  Needs `pip install 'pystipple[vtk]'`.  In a notebook the last
# expression of a cell shows as a picture: pystipple's result is a NumPy
# array that Jupyter displays as a PNG.

# %%
import sys

import numpy as np
import pyvista as pv

from pystipple.pyvista import render

# %% [markdown]
# One mesh, one call.

# %%
render(pv.ParametricTorus(ringradius=1.0, crosssectionradius=0.4), width=320, height=240,
       style="stipple")

# %% [markdown]
# A MultiBlock is a scene: one structure per named block, styled by name.
# Here an organ with a tumour and a vessel, seen from pyvista's
# `camera_position` ([position, focal point, view-up]).

# %%
organ = pv.ParametricEllipsoid(60.0, 42.0, 34.0)
tumour = pv.Sphere(radius=14.0, center=(18.0, -12.0, 8.0), theta_resolution=48, phi_resolution=24)
path = np.column_stack([np.full(40, -20.0), np.linspace(-10.0, 15.0, 40), np.linspace(-50.0, 50.0, 40)])
vessel = pv.Spline(path, 80).tube(radius=6.0, n_sides=24, capping=True)
scene = pv.MultiBlock({"organ": organ, "tumour": tumour, "vessel": vessel})
looks = {
    "organ": {"style": "stipple", "opacity": 0.25, "dot_opacity": 0.8},
    "tumour": {"style": "shade", "color": (0.9, 0.2, 0.25)},
    "vessel": {"style": "color-stipple", "color": (0.2, 0.35, 0.85)},
}
camera_position = [(110.0, -230.0, 80.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)]
image = render(scene, width=480, height=360, camera=camera_position, properties=looks)
image

# %% [markdown]
# The result is an ordinary (H, W, 4) uint8 array: slice it, measure it,
# save it.

# %%
print(image.shape, image.dtype, f"{(image[..., 0] < 128).mean():.1%} dark pixels")
if __name__ == "__main__":
    image.save(sys.argv[1] if len(sys.argv) > 1 else "pyvista_notebook.png")
