"""Property-based tests: random input never escapes as anything but pystipple's errors."""

import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from pystipple.render import cube_mapping as cm
from pystipple.errors import PystippleError
from pystipple.geometry.mesh import Mesh
from pystipple.texture.tone_texture import bayer_texture

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=200, deadline=None)
@given(vertices=arrays(np.float64, st.tuples(st.integers(0, 12), st.integers(1, 4)), elements=floats),
       faces=arrays(np.int64, st.tuples(st.integers(0, 12), st.integers(1, 4)),
                    elements=st.integers(-3, 15)))
def test_random_meshes_raise_only_our_errors(vertices, faces):
    try:
        m = Mesh(vertices, faces)
    except PystippleError:
        return
    assert np.all(np.isfinite(m.normals))
    assert np.allclose(np.linalg.norm(m.normals, axis=1), 1.0)
    assert np.isfinite(m.volume()) and np.isfinite(m.area())


TEXTURE = bayer_texture()


@settings(max_examples=200, deadline=None)
@given(p=arrays(np.float64, (32, 3), elements=st.floats(-1e7, 1e7)),
       n=arrays(np.float64, (32, 3), elements=floats),
       i=arrays(np.float64, 32, elements=st.floats(-10, 10)),
       size=st.floats(1e-6, 1e6), offset=st.floats(-1e3, 1e3))
def test_twin_is_total_and_bounded(p, n, i, size, offset):
    dark = cm.stipple_darkness(p, n, i, size, TEXTURE.grey, offset)
    assert dark.shape == (32,) and np.all((dark == 0.0) | (dark == 1.0))
    uv, side = cm.side_coordinates(cm.reference_position(p, size, offset), n, size)
    assert np.all(np.isfinite(uv)) and np.all((uv >= 0) & (uv <= 1))
    assert set(np.unique(side)) <= {0, 1, 2}


# -- random scene documents ---------------------------------------------------

def toml_value(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if np.isfinite(value) else ("nan" if value != value else
                                                        ("inf" if value > 0 else "-inf"))
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f'"{k}" = {toml_value(v)}' for k, v in value.items()) + " }"
    raise TypeError(value)


scalars = st.one_of(st.booleans(), st.integers(-5, 5), st.floats(-3, 3), st.floats(allow_nan=True),
                    st.text(st.characters(codec="ascii", exclude_categories=("Cc",)), max_size=8),
                    st.sampled_from(["liver", "tumour", "stipple", "shade", "color-stipple",
                                     "phantom:neck", "anterior", "taubin", "missing.stl"]))
values = st.one_of(scalars, st.lists(scalars, max_size=4),
                   st.dictionaries(st.sampled_from(["smooth", "decimate", "step", "x"]), scalars,
                                   max_size=3))
structure_keys = st.sampled_from(["name", "volume", "label", "threshold", "mesh", "role", "style",
                                  "color", "opacity", "dot_opacity", "visible", "filters",
                                  "largest_component", "unknown"])
section_keys = {"camera": ["view", "azimuth", "elevation", "zoom", "view_angle", "orthographic",
                           "direction", "view_up", "typo"],
                "light": ["direction", "colour"]}


@settings(max_examples=150, deadline=None)
@given(structures=st.lists(st.dictionaries(structure_keys, values, max_size=8), max_size=3),
       camera=st.dictionaries(st.sampled_from(section_keys["camera"]), values, max_size=4),
       light=st.dictionaries(st.sampled_from(section_keys["light"]), values, max_size=2),
       volume=st.dictionaries(st.sampled_from(["source", "spacing", "labels", "bad"]), values,
                              max_size=3),
       top=st.dictionaries(st.sampled_from(["title", "background", "extra"]), values, max_size=2))
def test_random_scene_documents_raise_only_our_errors(tmp_path_factory, structures, camera, light,
                                                      volume, top):
    from pystipple.scene import load_scene

    lines = [f"{k} = {toml_value(v)}" for k, v in top.items()]
    for name, table in (("camera", camera), ("light", light), ("volumes.v", volume)):
        if not table:
            continue
        lines.append(f"[{name}]")
        lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
    for table in structures:
        lines.append("[[structure]]")
        lines += [f"{k} = {toml_value(v)}" for k, v in table.items()]
    path = tmp_path_factory.mktemp("scene") / "random.toml"
    path.write_text("\n".join(lines) + "\n")
    try:
        scene = load_scene(path)
    except PystippleError as exc:
        assert str(path) in str(exc)
        return
    assert scene.structures and all(0 <= s.property.opacity <= 1 for s in scene.structures)
