"""SVG and PDF stipples: one dot per visible texel, hidden dots absent, files as a user opens them."""

import json
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from PIL import Image

from bench.raster_compare import agreement, rasterise_pdf, rasterise_svg
from conftest import plane_mesh
from pystipple.cli import main
from pystipple.output.metadata import describe
from pystipple.output.pdf import write_pdf
from pystipple.output.svg import svg_text, write_svg
from pystipple.render import cube_mapping as cm
from pystipple.render.renderer import Renderer
from pystipple.output.vector import render_stipples
from pystipple.render.lighting import Light, Material

SVG = "{http://www.w3.org/2000/svg}"
TEXEL = 1.0 / 16.0
needs_poppler = pytest.mark.skipif(shutil.which("pdftoppm") is None,
                                   reason="pdftoppm missing: apt-get install poppler-utils")


def axis_plane_renderer(window, diffuse=0.5):
    """Orthographic view of the z = 0 plane, cube edge 1 = 16 pixels, cube corners on pixel
    edges: the window shows exactly (W / 16) x (H / 16) texture tiles."""
    r = Renderer()
    r.add_actor(plane_mesh((0, 0, 1), half=20.0), style="stipple", cube_size=1.0,
                material=Material(diffuse=diffuse), name="plane")
    r.light = Light((0.0, 0.0, 1.0))
    cam = r.camera
    cam.orthographic = True
    cam.position, cam.focal_point = np.array([0.0, 0.0, 5.0]), np.zeros(3)
    cam.parallel_scale = window.height / 2 * TEXEL
    return r


def dark_texels_per_tile(renderer, diffuse):
    return int(np.count_nonzero(renderer.texture.grey / 255.0 >= diffuse - cm.TONE_TOLERANCE))


def circles(root, group):
    g = root.find(f".//{SVG}g[@id='{group}']")
    return [(float(c.get("cx")), float(c.get("cy")), float(c.get("r"))) for c in g.iter(f"{SVG}circle")]


@pytest.mark.parametrize("tile", [2048, 48])
def test_svg_holds_one_circle_per_dark_texel_in_view(window, tile):
    diffuse = 0.5
    r = axis_plane_renderer(window, diffuse)
    stipples = render_stipples(window, r, window.width, window.height, tile=tile)
    root = ET.fromstring(svg_text(stipples))
    dots = circles(root, "plane")
    tiles_in_view = (window.width // 16) * (window.height // 16)
    per_tile = dark_texels_per_tile(r, diffuse)
    assert 0 < per_tile < 256
    assert len(dots) == per_tile * tiles_in_view
    # one texel per pixel: each dot is a one-pixel disc at a dark pixel's centre
    image = window.render(r)
    rows, cols = np.nonzero(image[..., 0] < 128)
    assert sorted((x, y) for x, y, _ in dots) == sorted(zip(cols + 0.5, rows + 0.5))
    assert {rad for *_, rad in dots} == {round(np.sqrt(1 / np.pi), 2)}


def test_a_dot_behind_an_opaque_structure_is_absent(window):
    r = axis_plane_renderer(window)
    # opaque shaded square over x in [-6, 0], y in [-3, 3]: hides 5 x 6 of the 10 x 8 tiles
    r.add_actor(plane_mesh((0, 0, 1), half=3.0, center=(-3.0, 0.0, 1.0)), style="shade",
                color=(0.2, 0.6, 0.3), name="cover")
    stipples = render_stipples(window, r, window.width, window.height)
    (plane,) = stipples.structures  # a shaded structure has no dots
    assert len(plane) == dark_texels_per_tile(r, 0.5) * (80 - 30)
    left, top = window.width / 2 - 6 * 16, window.height / 2 - 3 * 16
    hidden = (plane.x > left) & (plane.x < window.width / 2) & (plane.y > top) \
        & (plane.y < window.height - top)
    assert not hidden.any()
    assert stipples.underlay is not None  # the shaded square is in the raster underlay
    # a translucent cover hides nothing: its own back and front faces add dots
    r.actors[1].property = r.actors[1].property.replace(style="stipple", opacity=0.5,
                                                        material=Material(diffuse=0.3))
    plane, cover = render_stipples(window, r, window.width, window.height).structures
    assert len(plane) == dark_texels_per_tile(r, 0.5) * 80
    behind = (plane.x > left) & (plane.x < window.width / 2) & (plane.y > top) \
        & (plane.y < window.height - top)
    assert behind.sum() == dark_texels_per_tile(r, 0.5) * 30
    # seen through half-opaque paper, as the raster blends them
    assert set(plane.opacity[behind]) == {0.5} and set(plane.opacity[~behind]) == {1.0}
    assert len(cover) == dark_texels_per_tile(r, 0.3) * 30


def test_svg_and_pdf_rasterise_like_the_png(window, sphere, torus, tmp_path):
    pytest.importorskip("cairosvg")
    r = Renderer()
    r.add_actor(sphere, style="stipple", material=Material(specular=0.4, shininess=10),
                name="ball")
    r.add_actor(torus, style="color-stipple", color=(0.8, 0.3, 0.2), opacity=0.5, name="ring")
    r.reset_camera()
    r.camera.elevation(30).azimuth(20).zoom(1.3)
    png = window.render(r)[..., :3]
    stipples = render_stipples(window, r, window.width, window.height,
                               metadata=describe("Ball & ring", "pystipple render x.toml"))
    svg, pdf = tmp_path / "a.svg", tmp_path / "a.pdf"
    write_svg(svg, stipples)
    assert svg.stat().st_size <= 80 * stipples.dot_count
    root = ET.parse(svg).getroot()
    assert [g.get("id") for g in root.findall(f"{SVG}g")] == ["ball", "ring"]
    assert root.find(f"{SVG}title").text == "Ball & ring"
    rdf = "{http://www.w3.org/1999/02/22-rdf-syntax-ns#}"
    dc = "{http://purl.org/dc/elements/1.1/}"
    about = root.find(f"{SVG}metadata/{rdf}RDF/{rdf}Description")
    assert about.get(f"{dc}source") == "pystipple render x.toml"
    assert about.get(f"{dc}creator").startswith("pystipple ")
    assert agreement(png, rasterise_svg(svg, window.width, window.height)) >= 0.95
    if shutil.which("pdftoppm"):
        write_pdf(pdf, stipples)
        assert pdf.read_bytes().startswith(b"%PDF-1.4")
        assert agreement(png, rasterise_pdf(pdf, window.width, window.height)) >= 0.95


@needs_poppler
def test_pdf_metadata_reads_back(tmp_path, window):
    r = axis_plane_renderer(window)
    meta = describe("Leber – Übersicht (x)", "pystipple render 'a b.toml' -o a.pdf")
    out = write_pdf(tmp_path / "m.pdf", render_stipples(window, r, 64, 48, metadata=meta,
                                                        physical_size_mm=(40.0, 30.0)))
    info = subprocess.run(["pdfinfo", str(out)], capture_output=True, text=True, check=True).stdout
    fields = dict(line.split(":", 1) for line in info.splitlines() if ":" in line)
    assert fields["Title"].strip() == "Leber – Übersicht (x)"
    assert fields["Creator"].strip() == "pystipple render 'a b.toml' -o a.pdf"
    assert fields["Producer"].strip() == meta["Software"]
    width, height = (float(v) for v in fields["Page size"].split("pts")[0].split("x"))
    assert (width, height) == pytest.approx((40 / 25.4 * 72, 30 / 25.4 * 72), abs=0.01)


@pytest.fixture
def mesh_file(tmp_path, sphere):
    import trimesh

    path = tmp_path / "ball.stl"
    trimesh.Trimesh(sphere.vertices, sphere.faces).export(path)
    return path


def test_cli_print_size_and_dot_size(tmp_path, mesh_file, capsys):
    out = tmp_path / "p.svg"
    assert main(["render", str(mesh_file), "-o", str(out), "--print-size", "40x30mm", "--dpi",
                 "100", "--dot-size", "0.5mm", "--json", "--no-progress"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert (report["width"], report["height"]) == (157, 118)  # 40 mm at 100 dpi = 157.48 px
    assert report["dot_pixels"] == pytest.approx(0.5 / 25.4 * 100)
    root = ET.parse(out).getroot()
    assert (root.get("width"), root.get("height"), root.get("viewBox")) == \
        ("40mm", "30mm", "0 0 157 118")
    assert report["metadata"]["Command"].startswith("pystipple render")
    # the cube edge scales with the dot: same pixels, one texel per pixel
    assert main(["render", str(mesh_file), "-o", str(tmp_path / "q.png"), "--size", "157", "118",
                 "--json", "--no-progress"]) == 0
    plain = json.loads(capsys.readouterr().out)
    assert report["cube_size"] == pytest.approx(plain["cube_size"] * report["dot_pixels"])
    with Image.open(tmp_path / "q.png") as png:
        assert png.text["Software"] == report["metadata"]["Software"]
        assert png.text["Title"] == "ball"


@pytest.mark.parametrize("args, message", [
    (["--print-size", "40x30", ], "--print-size"),
    (["--dot-size", "3px"], "--dot-size"),
    (["--print-size", "40x30mm", "--size", "64"], "not both"),
    (["--dot-size", "0.3mm", "--cube-size", "2"], "--dot-size"),
])
def test_cli_print_options_refuse_bad_values(tmp_path, mesh_file, capsys, args, message):
    out = tmp_path / "x.svg"
    assert main(["render", str(mesh_file), "-o", str(out), *args]) != 0
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_animate_writes_svg_frames(tmp_path, mesh_file, capsys):
    out = tmp_path / "frames"
    assert main(["animate", str(mesh_file), "-o", str(out), "--format", "svg", "--frames", "2",
                 "--size", "48", "--no-progress"]) == 0
    frames = sorted(out.iterdir())
    assert [f.name for f in frames] == ["frame_0000.svg", "frame_0001.svg"]
    for f in frames:
        assert len(circles(ET.parse(f).getroot(), "ball")) > 10


def test_group_rows_matches_numpy_unique():
    from pystipple.output.dots import group_rows

    rng = np.random.default_rng(3)
    key = rng.integers(-3, 3, (5000, 6))
    key[:, 2] += 2 ** 40  # cube cells far from the origin
    unique, inverse, count = group_rows(key)
    u, i, c = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    assert np.array_equal(unique, u) and np.array_equal(count, c)
    assert np.array_equal(inverse, i.reshape(-1))
    assert np.array_equal(unique[inverse], key)


def test_cli_print_size_for_another_raster_format(tmp_path, mesh_file, capsys):
    out = tmp_path / "p.tif"
    assert main(["render", str(mesh_file), "-o", str(out), "--print-size", "20x10mm", "--dpi",
                 "100", "--tile", "32", "--no-progress"]) == 0
    with Image.open(out) as tif:
        assert tif.format == "TIFF" and tif.size == (79, 39)  # 20 mm, 10 mm at 100 dpi
        assert np.count_nonzero(np.asarray(tif.convert("L")) < 128) > 20


def _dot_set(dots):
    return {(round(x, 3), round(y, 3), round(a, 3), round(o, 3))
            for x, y, a, o in zip(dots.x, dots.y, dots.area, dots.opacity)}


@pytest.mark.parametrize("zoom", [1.0, 1.35])  # 1.35: two cube levels blended
def test_gl_dot_decision_gives_the_twins_dots(window, sphere, zoom):
    # An opaque stippled sphere inside a translucent colour-stippled one, far from the
    # origin: the pass's float32 decision against the float64 twin on its attributes.
    r = Renderer()
    far = np.array([3.0e3, -2.0e3, 1.0e3])
    inner = type(sphere)(sphere.vertices * 0.5 + far, sphere.faces, sphere.normals, "inner")
    outer = type(sphere)(sphere.vertices + far, sphere.faces, sphere.normals, "outer")
    r.add_actor(inner, style="stipple", name="inner")
    r.add_actor(outer, style="color-stipple", color=(0.8, 0.4, 0.3), opacity=0.5, name="outer")
    r.reset_camera()
    window.render(r)
    r.camera.zoom(zoom)
    window.render(r)
    blended = [a.last_state.blend_weight for a in r.actors]
    assert (zoom > 1.0) == any(0.0 < w < 1.0 for w in blended)
    out = {}
    for decide in ("gl", "twin"):  # the same cube states: the camera stays
        out[decide] = render_stipples(window, r, window.width, window.height, decide=decide)
        assert [a.last_state.blend_weight for a in r.actors] == blended
    for gl, twin in zip(out["gl"].structures, out["twin"].structures):
        assert gl.name == twin.name and len(twin) > 100
        same = _dot_set(gl) & _dot_set(twin)
        # the two decide alike but on float32 ties at texel edges
        assert len(same) >= 0.99 * len(twin) and abs(len(gl) - len(twin)) <= 0.01 * len(twin)
    with pytest.raises(ValueError, match="decide"):
        render_stipples(window, r, 8, 8, decide="cpu")
