"""Sphinx configuration: Markdown pages (MyST), the API from numpydoc docstrings, a gallery
whose pictures its examples make at build time, and pages generated from the code
(_ext/pystipple_docs.py).  Built by .ci/docs with warnings as errors and no network."""

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path[:0] = [str(DOCS.parent), str(DOCS / "_ext")]
os.environ.setdefault("PYSTIPPLE_GL", "osmesa")

from pystipple import __version__  # noqa: E402

project = "pystipple"
author = "the pystipple authors"
copyright = "the pystipple authors, MIT licence"
release = version = __version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
    "pystipple_docs",
]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
# docs/examples holds scripts the VTK guide runs; figures.py and the like make the pictures
exclude_patterns = ["_build", "examples", "gallery/*.py", "gallery/README.rst", "auto_gallery/*.py",
                    "auto_gallery/*.ipynb", "auto_gallery/*.zip"]
nitpicky = False
myst_heading_anchors = 3
myst_enable_extensions = ["colon_fence"]

autodoc_default_options = {"members": True, "undoc-members": False}
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc's Parameters sections say the types
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False

html_theme = "alabaster"
html_title = f"pystipple {release}"
html_static_path = []
html_theme_options = {"description": "frame-coherent stippling of medical surfaces, offscreen",
                      "fixed_sidebar": True, "page_width": "1240px", "body_max_width": "none"}


sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_gallery",
    "filename_pattern": r"/plot_",
    "image_scrapers": ("pystipple_docs",),  # the PNG files each example writes
    "abort_on_example_error": True,
    "download_all_examples": False,
    "write_computation_times": False,
    "show_memory": False,
    "plot_gallery": "True",
    "within_subsection_order": "FileNameSortKey",
    "reset_modules": ("pystipple_docs.clean_gallery",),
    "reset_modules_order": "after",
}
