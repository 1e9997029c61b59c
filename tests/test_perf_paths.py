"""The per-frame fast paths give the same numbers, and images, as the plain ones."""

import numpy as np

from pystipple.render import camera


def test_cross_and_corners_match_numpy_bit_for_bit():
    rng = np.random.default_rng(3)
    for _ in range(2000):
        scale = 10.0 ** rng.integers(-12, 12, size=2)
        a, b = rng.normal(size=3) * scale[0], rng.normal(size=3) * scale[1]
        assert np.array_equal(camera._cross(a, b), np.cross(a, b))
    # far from the origin and flat (zero extent along z)
    b = np.array([[1e7, -3e6, 5.0], [1e7 + 0.25, -3e6 + 1.0, 5.0]])
    expected = np.array([[x, y, z] for x in b[:, 0] for y in b[:, 1] for z in b[:, 2]])
    assert np.array_equal(camera.box_corners(b), expected)
