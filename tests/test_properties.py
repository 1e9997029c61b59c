"""Property-based tests: random input never escapes as anything but pystipple's errors."""

import numpy as np
from hypothesis import given, settings, strategies as st
from hypothesis.extra.numpy import arrays

from pystipple import cube_mapping as cm
from pystipple.errors import PystippleError
from pystipple.mesh import Mesh
from pystipple.tone_texture import bayer_texture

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
