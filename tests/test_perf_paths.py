"""The per-frame fast paths give the same numbers, and images, as the plain ones."""

import numpy as np
import pytest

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



def _knot(offset=(0.0, 0.0, 0.0), sections=160, sides=12, radius=0.45):
    """A closed trefoil tube: it hides parts of itself from every side (depth complexity > 1)."""
    from pystipple.geometry.mesh import Mesh

    t = np.linspace(0.0, 2.0 * np.pi, sections, endpoint=False)
    path = np.stack([np.sin(t) + 2 * np.sin(2 * t), np.cos(t) - 2 * np.cos(2 * t), -np.sin(3 * t)],
                    axis=1)
    tangent = np.roll(path, -1, axis=0) - np.roll(path, 1, axis=0)
    tangent /= np.linalg.norm(tangent, axis=1)[:, None]
    side = np.cross(tangent, [0.3, 0.5, 0.8])
    side /= np.linalg.norm(side, axis=1)[:, None]
    up = np.cross(tangent, side)
    a = np.linspace(0.0, 2.0 * np.pi, sides, endpoint=False)
    ring = np.cos(a)[None, :, None] * side[:, None] + np.sin(a)[None, :, None] * up[:, None]
    vertices = (path[:, None] + radius * ring).reshape(-1, 3) + np.asarray(offset)
    i, j = np.meshgrid(np.arange(sections), np.arange(sides), indexing="ij")
    v00, v01 = i * sides + j, i * sides + (j + 1) % sides
    v10, v11 = ((i + 1) % sections) * sides + j, ((i + 1) % sections) * sides + (j + 1) % sides
    faces = np.concatenate([np.stack([v00, v10, v11], -1).reshape(-1, 3),
                            np.stack([v00, v11, v01], -1).reshape(-1, 3)])
    return Mesh(vertices, faces, name="knot")


def _coverage(ranges, faces):
    covered = np.zeros(faces, int)
    for f, c in zip(*ranges):
        covered[f:f + c] += 1
    return covered


@pytest.mark.parametrize("group", [1, 4, 7])
def test_nearest_first_ranges_cover_the_kept_clusters_nearest_first(group):
    from pystipple.render.mapper import StippleMapper

    mapper = StippleMapper(_knot())
    clusters = mapper.clusters
    k = len(clusters.centre)
    assert k > 8 and k % 4 and k % 7  # runs that do not divide the clusters evenly
    for eye, direction in ((np.array([9.0, -4.0, 3.0]), None), (None, np.array([0.6, 0.0, -0.8]))):
        culled = clusters.back_facing(eye, direction)
        plain = clusters.visible_ranges(culled)
        ranges = clusters.nearest_first_ranges(culled, eye, direction, group=group)
        # every kept triangle once, nothing else
        assert np.array_equal(_coverage(ranges, clusters.faces), _coverage(plain, clusters.faces))
        # the first range starts in the run whose mean centre is nearest
        runs = [np.arange(g, min(g + group, k)) for g in range(0, k, group)]
        centre = np.array([clusters.centre[np.minimum(np.arange(g, g + group), k - 1)].mean(axis=0)
                           for g in range(0, k, group)])
        key = np.linalg.norm(centre - eye, axis=1) if direction is None else centre @ direction
        nearest = next(runs[i] for i in np.argsort(key) if (~culled[runs[i]]).any())
        assert ranges[0][0] // clusters.size in nearest[~culled[nearest]]
        assert len(ranges[0]) > len(plain[0])  # not the stored order on these views
    none = clusters.nearest_first_ranges(np.ones(k, bool), np.zeros(3), group=group)
    assert len(none[0]) == 0 and len(none[1]) == 0


@pytest.mark.parametrize("orthographic, offset, style", [
    (False, (0.0, 0.0, 0.0), "stipple"),
    (True, (0.0, 0.0, 0.0), "color-stipple"),
    (False, (4.0e5, -2.5e5, 1.0e5), "shade"),   # far from the origin
])
def test_front_to_back_order_leaves_the_image_unchanged(window_96, orthographic, offset, style):
    from pystipple.render.renderer import Renderer

    r = Renderer()
    r.add_actor(_knot(offset), style=style, color=(0.8, 0.6, 0.3))
    r.camera.orthographic = orthographic
    r.reset_camera()
    drawn = []
    for step in range(5):
        r.camera.azimuth(31.0).elevation(13.0)
        states = r.advance_levels(window_96.height)
        images = []
        for near in (False, True):
            r.front_to_back = near
            window_96.context.make_current()
            window_96._framebuffer.bind()
            window_96.draw(r, states=states)
            images.append(window_96.read_pixels())
            drawn.append(r.last_frame[0]["drawn_faces"])
        assert np.array_equal(images[0], images[1]), f"view {step}"
        assert (images[0][..., :3] < 128).all(axis=-1).sum() > 100  # dots or shading drawn
    assert drawn[0::2] == drawn[1::2]  # the same triangles, only reordered


@pytest.fixture(scope="module")
def window_96():
    from pystipple.render.gl.window import OffscreenWindow

    with OffscreenWindow(96) as w:
        yield w


def test_split_pays_only_for_big_opaque_scenes_with_a_free_core():
    from pystipple.render.renderer import Renderer
    from pystipple.render.gl.split_window import split_pays

    knot = _knot()
    r = Renderer()
    assert not split_pays(r, cores=2, load=0.5, min_faces=1)  # nothing to draw
    r.add_actor(knot)
    faces = knot.face_count
    assert split_pays(r, cores=2, load=0.5, min_faces=faces)  # at the threshold
    assert not split_pays(r, cores=2, load=0.5, min_faces=faces + 1)
    assert not split_pays(r, cores=1, load=0.0, min_faces=1)
    assert not split_pays(r, cores=2, load=1.2, min_faces=faces)  # no core free
    assert split_pays(r, cores=4, load=2.5, min_faces=faces)
    second = r.add_actor(_knot((9.0, 0.0, 0.0)))
    assert split_pays(r, cores=2, load=0.5, min_faces=2 * faces)  # faces of every visible actor count
    second.visible = False
    assert not split_pays(r, cores=2, load=0.5, min_faces=2 * faces)
    second.visible = True
    second.property = second.property.replace(opacity=0.5)  # blending needs one context
    assert not split_pays(r, cores=2, load=0.5, min_faces=1)


def test_animate_split_on_writes_the_frames_split_off_writes(tmp_path, capsys, monkeypatch):
    from PIL import Image

    from pystipple.cli import main
    from pystipple.render.gl.split_window import SplitWindow

    split_frames = []
    real = SplitWindow.render
    monkeypatch.setattr(SplitWindow, "render",
                        lambda self, r: split_frames.append(self.splits(r)) or real(self, r))

    path = tmp_path / "knot.stl"
    import trimesh

    knot = _knot()
    trimesh.Trimesh(knot.vertices, knot.faces, process=False).export(path)
    frames = {}
    for split in ("off", "on"):
        out = tmp_path / split
        assert main(["animate", str(path), "-o", str(out), "--frames", "3", "--size", "64",
                     "--no-progress", "--split", split]) == 0
        frames[split] = [np.asarray(Image.open(p)) for p in sorted(out.iterdir())]
    capsys.readouterr()
    assert len(frames["on"]) == 3 and split_frames == [True] * 3  # drawn in two parts
    assert all(np.array_equal(a, b) for a, b in zip(frames["off"], frames["on"]))
    assert not np.array_equal(frames["on"][0], frames["on"][1])  # a turn, not one frame thrice


def test_overdraw_bench_counts_fragments_on_a_tiny_mesh(tmp_path):
    import json

    from bench import overdraw

    args = overdraw.build_parser().parse_args(
        ["--out", str(tmp_path), "--synthetic", "--polygons-scale", "0.01", "--rows", "Thorax",
         "--size", "64", "--views", "3"])
    overdraw.run(args)
    row = json.loads((tmp_path / "overdraw.json").read_text())["rows"][0]
    stored = row["stored_order"]["fragments_per_covered_pixel"]
    near = row["nearest_first"]["fragments_per_covered_pixel"]
    # every covered pixel is shaded at least once; the order changes only the hidden ones
    assert 1.0 <= near < 3.0 and 1.0 <= stored < 3.0
    assert row["stored_order"]["covered_fraction"] == row["nearest_first"]["covered_fraction"] > 0.05


def test_nearest_first_shades_fewer_hidden_fragments(window_96):
    from bench.overdraw import depth_complexity

    knot = _knot()
    stored = depth_complexity(knot, window_96, views=4, front_to_back=False)
    near = depth_complexity(knot, window_96, views=4, front_to_back=True)
    assert stored["covered_fraction"] == near["covered_fraction"]
    assert 1.0 <= near["fragments_per_covered_pixel"] < stored["fragments_per_covered_pixel"] - 0.02
