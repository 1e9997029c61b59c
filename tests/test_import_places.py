"""bench.import_places counts the imports at the top and inside functions, and the reasons."""

from bench.import_places import census

PROBE = '''"""A probe."""
from __future__ import annotations

import json
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .other import Thing


def f():
    import os
    # the volumes extra
    from scipy import ndimage
    return os, ndimage


class C:
    def g(self):
        from .other import helper  # start-up: other loads the GL stack
        return helper

    def h(self):
        # OpenGL only once the platform is chosen: both lines
        from OpenGL import GL
        from OpenGL.GL import shaders
        import json

        return GL, shaders, json
'''


def test_the_census_counts_places_and_reasons(tmp_path):
    package = tmp_path / "pystipple"
    package.mkdir()
    (package / "probe.py").write_text(PROBE)
    counts = census(package)
    # json, typing at the top; os, scipy, .other, OpenGL twice and json inside functions;
    # TYPE_CHECKING and __future__ not counted
    assert (counts["imports"], counts["in_functions"]) == (8, 6)
    assert counts["share_in_functions"] == 0.75
    # scipy's comment above, .other's on its line, the comment over the run of three
    assert counts["in_functions_with_a_reason"] == 5
    assert {r["module"] for r in counts["rows"] if r["in_function"]} == {
        "os", "scipy", ".other", "OpenGL", "OpenGL.GL", "json"}
