"""The GL platforms a window can draw with; ``render.gl.context`` makes their contexts.

OSMesa (Mesa's software rasteriser, package ``libosmesa6``) is the default; EGL is the
option for machines with a GPU.  Named here, GL-free, so options can be checked without
loading the drawer.
"""

PLATFORMS = ("osmesa", "egl")
