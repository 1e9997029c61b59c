"""Planar polygons filled on a pixel grid, as structure-set contours are read: even-odd
nesting, traced boundaries read back exactly, and stiff cases (vertices on pixel rows,
tiny and degenerate polygons)."""

import numpy as np

from pystipple.volumes.polygon_fill import fill_polygons


def square(c0, r0, c1, r1):
    return np.array([(c0, r0), (c1, r0), (c1, r1), (c0, r1)], dtype=float)


def test_even_odd_nesting_holes_and_islands():
    outer, hole, island = square(2, 2, 27, 27), square(7, 7, 22, 22), square(12, 12, 17, 17)
    mask = fill_polygons([outer, hole, island], (30, 30))
    expected = np.zeros((30, 30), bool)
    expected[2:28, 2:28] = True
    expected[8:22, 8:22] = False   # the hole's inside; its traced edge stays in the outer ring
    expected[12:18, 12:18] = True  # the island in the hole
    assert np.array_equal(mask, expected)


def test_a_traced_boundary_reads_back_exactly_whatever_its_winding():
    yy, xx = np.meshgrid(np.arange(40), np.arange(40), indexing="ij")
    disc = (xx - 19.3) ** 2 + (yy - 20.1) ** 2 < 11 ** 2
    import cv2

    contours, _ = cv2.findContours(disc.astype(np.uint8), cv2.RETR_TREE, cv2.CHAIN_APPROX_SIMPLE)
    points = contours[0][:, 0, :].astype(float)   # (column, row) of boundary pixel centres
    for polygon in (points, points[::-1]):
        assert np.array_equal(fill_polygons([polygon], (40, 40)).T, disc)
    # positions rounded as a float32 writer rounds them far from the origin still read back
    jitter = np.random.default_rng(1).uniform(-2e-4, 2e-4, points.shape)
    assert np.array_equal(fill_polygons([points + jitter], (40, 40)).T, disc)


def test_vertices_on_rows_far_from_zero_and_degenerate_polygons():
    diamond = np.array([(10, 0), (20, 10), (10, 20), (0, 10)], dtype=float) + 0.0
    mask = fill_polygons([diamond], (21, 21))
    c, r = np.meshgrid(np.arange(21), np.arange(21), indexing="ij")
    assert np.array_equal(mask, np.abs(c - 10) + np.abs(r - 10) <= 10)
    # a polygon wholly outside the grid fills nothing; a sliver fills only the centres it passes
    assert not fill_polygons([square(1e6, 1e6, 1e6 + 5, 1e6 + 5)], (8, 8)).any()
    line = np.array([(1, 1), (5, 1), (1, 1.0000001)])
    assert np.count_nonzero(fill_polygons([line], (8, 8))) == 5
    assert np.count_nonzero(fill_polygons([np.array([(3.0, 4.0)])], (8, 8))) == 1  # one point
