import numpy as np

from pystipple.geometry.vertex_order import locality_order


def test_locality_order_keeps_every_triangle_and_its_winding(sphere):
    order, faces = locality_order(sphere.vertices, sphere.faces)
    assert sorted(order) == list(range(len(sphere.vertices)))
    old = order[faces]  # back in the original numbering

    def canonical(f):  # rotate each triangle so its smallest index leads (keeps winding)
        k = np.argmin(f, axis=1)
        rows = np.arange(len(f))[:, None]
        return f[rows, (k[:, None] + np.arange(3)) % 3]

    a = {tuple(t) for t in canonical(np.asarray(sphere.faces))}
    b = {tuple(t) for t in canonical(old)}
    assert a == b and len(faces) == len(sphere.faces)


def test_unused_vertices_go_last():
    vertices = np.array([[0, 0, 0], [9, 9, 9], [1, 0, 0], [0, 1, 0]], dtype=float)
    order, faces = locality_order(vertices, np.array([[0, 2, 3]]))
    assert order[-1] == 1 and faces.tolist() == [[0, 1, 2]]
