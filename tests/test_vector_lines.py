"""Silhouettes and feature lines in SVG and PDF: visible runs only, as paths, like the raster."""

import math
import re
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest
import trimesh

from bench.raster_compare import agreement, rasterise_pdf, rasterise_svg
from pystipple.geometry.mesh_files import from_trimesh
from pystipple.geometry.polylines import chain
from pystipple.output.line_paths import LineSamples
from pystipple.output.pdf import pdf_bytes, write_pdf
from pystipple.output.svg import svg_text, write_svg
from pystipple.render.actor import Actor
from pystipple.render.renderer import Renderer
from pystipple.output.vector import render_stipples
from pystipple.render.lines import Lines, project
from pystipple.render.property import Property

from conftest import unit_cube_edges
from test_line_pass import FLAT, analytic_radius, cube_view, dark, sphere_scene, white

SVG = "{http://www.w3.org/2000/svg}"


def paths_of(stipples, name):
    (lines,) = [s for s in stipples.lines if s.name == name]
    return lines


def distance_to_paths(points, lines):
    """Distance of each point (image pixels) to the nearest segment of any path."""
    segs = []
    for p, closed in zip(lines.paths, lines.closed):
        q = np.vstack([p, p[:1]]) if closed else p
        segs.append(np.stack([q[:-1], q[1:]], axis=1))
    segs = np.concatenate(segs)
    a, b = segs[:, 0], segs[:, 1]
    out = []
    for x in np.atleast_2d(points):
        d = b - a
        t = np.clip(np.einsum("ij,ij->i", x - a, d) / np.maximum((d * d).sum(1), 1e-12), 0, 1)
        out.append(np.linalg.norm(a + t[:, None] * d - x, axis=1).min())
    return np.array(out)


def test_chain_joins_segments_into_loops_and_open_runs():
    t = np.linspace(0.0, 2 * np.pi, 13)[:-1]
    ring = np.c_[np.cos(t), np.sin(t)]
    loop = np.stack([ring, np.roll(ring, -1, axis=0)], axis=1)
    ((points, closed),) = chain(loop[np.random.default_rng(1).permutation(12)])
    assert closed and len(points) == 12
    assert np.allclose(np.linalg.norm(points, axis=1), 1.0)
    # an arc given with flipped and repeated segments, plus a zero-length one
    arc = np.concatenate([loop[:5], loop[2:3, ::-1], loop[:1, [0, 0]]])
    ((points, closed),) = chain(arc)
    assert not closed and len(points) == 6
    # a junction (a "T") ends chains: three open chains meet at the centre
    star = np.array([[[0, 0], [1, 0]], [[0, 0], [-1, 0]], [[0, 0], [0, 1]]], float)
    pieces = chain(star)
    assert len(pieces) == 3 and not any(c for _, c in pieces)
    assert chain(np.zeros((0, 2, 3))) == []


def test_samples_split_at_an_occluding_depth_step():
    """GL-free: a line at depth 0.5 across a tile whose left half lies nearer (0.25)."""
    eye = np.eye(4)
    projection = np.diag([1.0, 1.0, -1.0, 1.0])  # orthographic, z in [-1, 1]
    projection[2, 3] = 0.0
    seg = np.array([[[-0.9, 0.0, 0.0], [0.9, 0.0, 0.0]]])  # window depth 0.5
    s = LineSamples(seg, eye, projection, 0.0, True, 100, 40, 0.0)
    depth = np.full((40, 100), 1.0, np.float32)
    depth[:, :50] = 0.25
    s.test(depth[:, :60], 0, 0)  # two tiles: [0, 60) and [60, 100)
    s.test(depth[:, 60:], 60, 0)
    ((points, closed, opacity),) = s.runs()
    assert not closed and opacity == 1.0
    assert points[0, 0] == pytest.approx(50.0, abs=0.6)  # starts where the step ends
    assert points[-1, 0] == pytest.approx(95.0, abs=0.01)


def test_cube_visible_creases_are_paths_and_hidden_ones_are_not(window):
    r = cube_view()
    stipples = render_stipples(window, r, window.width, window.height)
    lines = paths_of(stipples, r.actors[0].name)
    cam = r.camera
    mv = cam.view_matrix() @ r.actors[0].model_matrix()
    pr = cam.projection_matrix(window.width / window.height)
    corners, hidden, edges = unit_cube_edges(cam.position)
    t = np.linspace(0.05, 0.95, 19)[:, None]

    def samples(i, j):  # image pixels, pixel edges at integers (as the SVG)
        xy, _ = project(corners[i] + t * (corners[j] - corners[i]), mv, pr, 0.0, False,
                        window.width, window.height, cam.near)
        return xy + 0.5

    visible = [e for e in edges if hidden not in e]
    for e in visible:
        assert distance_to_paths(samples(*e), lines).max() < 1.0, e
    # every path lies on a visible edge: none on the hidden ones, away from their ends
    drawn = np.concatenate([samples(*e) for e in visible])
    for e in [e for e in edges if hidden in e]:
        far = [p for p in samples(*e)[4:-4]
               if np.hypot(*(drawn - p).T).min() > 3.0]
        assert len(far) >= 3
        assert distance_to_paths(np.array(far), lines).min() > 2.0, e
    # chains end at the cube's corners (three creases meet there): at most one path an edge
    assert 9 <= len(lines) <= 12
    assert lines.width == 1.0 and lines.color == (0.0, 0.0, 0.0)
    root = ET.fromstring(svg_text(stipples))
    group = root.find(f".//{SVG}g[@id='{r.actors[0].name}-lines']")
    assert len(group.findall(f".//{SVG}path")) == len(lines)
    assert group.get("stroke-width") == "1" and group.get("fill") == "none"


def test_sphere_silhouette_is_one_closed_path_at_the_analytic_radius(window):
    r = sphere_scene()
    stipples = render_stipples(window, r, window.width, window.height)
    lines = paths_of(stipples, r.actors[0].name)
    assert len(lines) == 1 and lines.closed == [True]
    (points,) = lines.paths
    centre = np.array([window.width, window.height]) / 2
    radius = np.linalg.norm(points - centre, axis=1)
    expect = analytic_radius(r, window.height)
    assert np.abs(radius - expect).max() < 1.0
    angle = np.sort(np.arctan2(*(points - centre).T[::-1]))
    assert np.diff(np.r_[angle, angle[0] + 2 * np.pi]).max() < 0.2  # goes all the way round
    (path,) = ET.fromstring(svg_text(stipples)).iter(f"{SVG}path")
    assert path.get("d").startswith("M") and path.get("d").endswith("Z")


def test_far_from_the_origin_the_same_closed_path(window):
    near = render_stipples(window, sphere_scene(), window.width, window.height)
    far = render_stipples(window, sphere_scene(center=(4e4, -3e4, 2e4)), window.width,
                          window.height)
    (a,), (b,) = near.lines[0].paths, far.lines[0].paths
    ra = np.linalg.norm(a - np.array([window.width, window.height]) / 2, axis=1)
    rb = np.linalg.norm(b - np.array([window.width, window.height]) / 2, axis=1)
    assert far.lines[0].closed == [True]
    assert abs(ra.mean() - rb.mean()) < 0.5


def test_hidden_silhouette_behind_a_wall_is_absent(window):
    r = sphere_scene()
    wall = trimesh.creation.box(extents=(6.0, 6.0, 0.1))
    wall.apply_translation((0.0, 0.0, 1.5))
    r.camera.position = np.array([0.0, 0.0, 8.0])
    r.camera.focal_point = np.zeros(3)
    r.add_actor(Actor(from_trimesh(wall), white()))
    assert render_stipples(window, r, window.width, window.height).lines == []
    r.actors[1].visible = False
    assert len(render_stipples(window, r, window.width, window.height).lines[0]) == 1


def through_scene(through):
    inner = trimesh.creation.icosphere(4, radius=0.5)
    outer = trimesh.creation.icosphere(4, radius=1.0)
    r = Renderer()
    r.add_actor(Actor(from_trimesh(inner), white(Lines(width=1.0, through=through)),
                      name="tumour"))
    context = Property(style="color-stipple", color=(0.8, 0.5, 0.4), opacity=0.5, material=FLAT,
                       lines=Lines(width=2.0, color=(0.2, 0.1, 0.0)))
    r.add_actor(Actor(from_trimesh(outer), context, name="liver"))
    r.reset_camera()
    return r


def test_focus_outline_through_translucent_context_stays_whole(window):
    r = through_scene(through=True)
    stipples = render_stipples(window, r, window.width, window.height)
    tumour, liver = paths_of(stipples, "tumour"), paths_of(stipples, "liver")
    assert tumour.closed == [True] and tumour.opacity == [1.0]
    assert liver.closed == [True] and liver.width == 2.0  # the context's own silhouette
    # the translucent shell's hidden back silhouette is not there twice: one loop
    centre = np.array([window.width, window.height]) / 2
    r_in = np.linalg.norm(tumour.paths[0] - centre, axis=1)
    r_out = np.linalg.norm(liver.paths[0] - centre, axis=1)
    assert r_in.max() < r_out.min()
    # without ``through`` the outline lies under the shell's front face (its back face lies
    # behind the line, and fails the depth test in the raster): half of it shows
    under = render_stipples(window, through_scene(through=False), window.width, window.height)
    assert set(paths_of(under, "tumour").opacity) == {0.5}
    text = svg_text(under)
    assert re.search(r'<g id="tumour-lines"[^>]*>\n<g stroke-opacity="0.5">\n<path', text)
    assert '<g id="liver-lines" fill="none" stroke="#331a00" stroke-width="2"' in text


def line_mask_match(a, b, reach=1):
    """Share of a's dark pixels that have a dark pixel of b within ``reach`` pixels."""
    grown = b.copy()
    for dy in range(-reach, reach + 1):
        for dx in range(-reach, reach + 1):
            grown |= np.roll(np.roll(b, dy, 0), dx, 1)
    return (a & grown).sum() / max(a.sum(), 1)


def test_svg_and_pdf_lines_rasterise_like_the_png(window, sphere, torus, tmp_path):
    pytest.importorskip("cairosvg")
    from pystipple.render.lighting import Material

    # lines alone: white surfaces, the dark pixels are the lines
    r = cube_view()
    r.actors[0].property = r.actors[0].property.replace(lines=Lines(crease_angle=60.0))
    png = window.render(r)[..., :3]
    stipples = render_stipples(window, r, window.width, window.height)
    assert stipples.underlay is None and stipples.dot_count == 0
    svg, pdf = write_svg(tmp_path / "c.svg", stipples), write_pdf(tmp_path / "c.pdf", stipples)
    raster = dark(png)
    assert raster.sum() > 300
    rasters = [rasterise_svg(svg, window.width, window.height)]
    if shutil.which("pdftoppm"):
        rasters.append(rasterise_pdf(pdf, window.width, window.height))
    for vector in rasters:
        ink = vector[..., :3].astype(int).sum(axis=2) < 400
        assert line_mask_match(raster, ink) >= 0.97 and line_mask_match(ink, raster) >= 0.97
        assert agreement(png, vector) >= 0.95  # the goal of issue 14 (antialiased edges differ)
    # stipples and lines together
    r = Renderer()
    r.add_actor(sphere, style="stipple", material=Material(specular=0.4, shininess=10),
                name="ball", lines=Lines(width=1.5))
    r.add_actor(torus, style="color-stipple", color=(0.8, 0.3, 0.2), opacity=0.5, name="ring",
                lines=Lines(width=1.0, color=(0.5, 0.0, 0.0)))
    r.reset_camera()
    r.camera.elevation(30).azimuth(20).zoom(1.3)
    png = window.render(r)[..., :3]
    stipples = render_stipples(window, r, window.width, window.height)
    assert {s.name for s in stipples.lines} == {"ball", "ring"}
    svg, pdf = write_svg(tmp_path / "a.svg", stipples), write_pdf(tmp_path / "a.pdf", stipples)
    root = ET.parse(svg).getroot()
    assert [g.get("id") for g in root.findall(f"{SVG}g")] == ["ball", "ring", "ball-lines",
                                                             "ring-lines"]
    assert agreement(png, rasterise_svg(svg, window.width, window.height)) >= 0.95
    if shutil.which("pdftoppm"):
        assert agreement(png, rasterise_pdf(pdf, window.width, window.height)) >= 0.95


def test_line_width_follows_the_print_scale(window, tmp_path):
    pytest.importorskip("cairosvg")
    r = sphere_scene(lines=Lines(width=3.0))
    stipples = render_stipples(window, r, window.width, window.height,
                               physical_size_mm=(2 * 80.0, 2 * 64.0))  # 0.5 mm a pixel
    text = svg_text(stipples)
    assert 'width="160mm" height="128mm"' in text and 'stroke-width="3"' in text
    assert b" 3 w 1 J 1 j" in __import__("zlib").decompress(
        pdf_bytes(stipples).split(b"stream\n")[1].split(b"\nendstream")[0])
    # rasterised at twice the pixels, the ring is 2 x 3 = 6 px wide where it crosses the axis
    svg = write_svg(tmp_path / "w.svg", stipples)
    image = rasterise_svg(svg, 2 * window.width, 2 * window.height)
    row = image[window.height, :, :3].astype(int).sum(axis=1) < 3 * 128
    runs = np.diff(np.flatnonzero(np.diff(np.r_[0, row.astype(int), 0])))[::2]
    assert len(runs) == 2 and all(abs(w - 6) <= 1 for w in runs)
    expect = 2 * analytic_radius(r, window.height)
    assert math.isclose(np.flatnonzero(row)[-1] - window.width + 0.5, expect + 3, abs_tol=1.5)


def test_group_rows_beyond_one_packed_integer_matches_numpy_unique():
    from pystipple.output.dots import group_rows

    rng = np.random.default_rng(4)
    key = rng.integers(-2, 2, (3000, 5))
    key[:, 1] *= 2 ** 61  # spans too wide for one int64: the lexsort path
    unique, inverse, count = group_rows(key)
    u, i, c = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    assert np.array_equal(unique, u) and np.array_equal(count, c)
    assert np.array_equal(inverse, i.reshape(-1))


def test_translucent_shaded_structures_lines_hide_behind_its_own_faces(window):
    """No stippled translucent passes here: one pass of every surface gives the depth."""
    opaque = render_stipples(window, cube_view(), window.width, window.height).lines[0]
    r = cube_view()
    r.actors[0].property = r.actors[0].property.replace(opacity=0.5)
    shell = render_stipples(window, r, window.width, window.height).lines[0]
    assert len(shell) == len(opaque)
    for a, b in zip(shell.paths, opaque.paths):
        assert np.allclose(a, b, atol=0.6)


def test_cli_writes_lines_into_svg_and_pdf(tmp_path, capsys):
    import json

    from pystipple.cli import main

    mesh = tmp_path / "box.stl"
    trimesh.creation.box().export(mesh)
    for name in ("box.svg", "box.pdf"):
        out = tmp_path / name
        assert main(["render", str(mesh), "-o", str(out), "--size", "96", "80", "--lines",
                     "crease", "--azimuth", "30", "--elevation", "25", "--json",
                     "--no-progress"]) == 0
        record = json.loads(capsys.readouterr().out)
        assert 9 <= record["line_paths"] <= 12  # the creases seen, one path an edge at most
    root = ET.parse(tmp_path / "box.svg").getroot()
    groups = [g.get("id") for g in root.findall(f"{SVG}g")]
    assert groups == ["box", "box-lines"]
    assert (tmp_path / "box.pdf").read_bytes().startswith(b"%PDF")


def test_translucent_front_dots_keep_their_opacity_and_back_dots_take_the_papers(window):
    r = Renderer()
    r.add_actor(Actor(from_trimesh(trimesh.creation.icosphere(3)),
                      Property(style="color-stipple", color=(0.8, 0.5, 0.4), opacity=0.5),
                      name="shell"))
    r.reset_camera()
    (shell,) = render_stipples(window, r, window.width, window.height).structures
    values, counts = np.unique(shell.opacity, return_counts=True)
    assert values.tolist() == [0.5, 1.0] and counts.min() > 20  # back faces, front faces


def test_a_line_far_longer_than_the_image_stays_bounded():
    eye = np.eye(4)
    projection = np.diag([1.0, 1.0, -1.0, 1.0])
    projection[2, 3] = 0.0
    seg = np.array([[[-1e6, 0.0, 0.0], [1e6, 0.0, 0.0]]])  # 1e8 pixels long
    s = LineSamples(seg, eye, projection, 0.0, True, 100, 40, 0.0)
    assert len(s.z) <= (100 + 2) / 0.5 + 4  # sampled across the image only
    s.test(np.ones((40, 100), np.float32))
    ((points, closed, opacity),) = s.runs()
    assert points[0, 0] < 1.0 and points[-1, 0] > 99.0  # still crosses the whole image
