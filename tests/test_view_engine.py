"""The viewer's engine without a browser: a still frame, saved, renders back pixel for pixel;
saving never overwrites; the panel restyles without rebuilding; the notebook widget."""

import io
from dataclasses import replace

import numpy as np
import pytest
import trimesh
from PIL import Image

from pystipple.cli import main
from pystipple.errors import InputError
from pystipple.view.app import resolve_save_path
from pystipple.view.engine import ViewEngine, initial_state
from pystipple.view.source import open_source

W, H = 96, 80


def two_part_scene(tmp_path):
    """A torus and a ball far from the origin (1e5), the ball hidden."""
    torus = trimesh.creation.torus(1.0, 0.35) if hasattr(trimesh.creation, "torus") else \
        trimesh.creation.annulus(0.6, 1.0, 0.5)
    torus.apply_translation([1e5, 1e5, -1e5])
    torus.export(tmp_path / "torus.stl")
    ball = trimesh.creation.icosphere(3, radius=0.4)
    ball.apply_translation([1e5 + 0.2, 1e5 - 0.1, -1e5 + 0.3])
    ball.export(tmp_path / "ball.stl")
    (tmp_path / "parts.toml").write_text(
        '[camera]\nview = "left"\nazimuth = 10\n\n'
        '[[structure]]\nname = "torus"\nmesh = "torus.stl"\nstyle = "color-stipple"\n'
        'color = [0.8, 0.5, 0.4]\nopacity = 0.6\nlines = true\n\n'
        '[[structure]]\nname = "ball"\nmesh = "ball.stl"\nrole = "focus"\nvisible = false\n')
    return tmp_path / "parts.toml"


def png_pixels(data):
    return np.array(Image.open(io.BytesIO(data)).convert("RGB"))


def rendered(path, tmp_path):
    out = tmp_path / "again.png"
    assert main(["render", str(path), "--size", str(W), str(H), "-o", str(out),
                 "--no-progress"]) == 0
    return np.array(Image.open(out).convert("RGB"))


@pytest.fixture
def engine(tmp_path):
    source = open_source(two_part_scene(tmp_path))
    engine = ViewEngine(source, W, H)
    engine.executor.submit(engine.open).result()
    yield engine
    engine.shutdown()


def on_gl(engine, fn, *args):
    return engine.executor.submit(fn, *args).result()


def test_a_saved_still_frame_renders_back_pixel_for_pixel(engine, tmp_path):
    state = initial_state(engine.source)
    assert [s.name for s in state.structures] == ["torus", "ball"]
    assert [s.visible for s in state.structures] == [True, False]
    assert state.texture_screen_size == 32.0  # 2 px per texel, as animate
    meshes = [a.mapper for a in engine.renderer.actors]
    first = on_gl(engine, engine.frame, state, True)
    moving = []
    for k in range(8):  # a drag with a zoom: cubes split on the way
        state = replace(state, camera=state.camera.orbited(9, -4).wheeled(-90))
        moving.append(on_gl(engine, engine.frame, state, False))
    assert all(f.mime == "image/jpeg" and not f.still for f in moving)
    levels = {a.last_state.level for a in engine.renderer.actors if a.visible}
    assert max(levels) >= 1, "the zoom should have split cubes"
    state = replace(state, camera=state.camera.panned(7, -3, H))
    state = state.with_structure("ball", visible=True, style="stipple", tone=True)
    state = state.with_structure("torus", opacity=0.35, lines=False)
    still = on_gl(engine, engine.frame, state, True)
    assert still.mime == "image/png" and still.still
    assert [a.mapper for a in engine.renderer.actors] == meshes  # nothing rebuilt
    shown = png_pixels(still.data)
    assert not np.array_equal(shown, png_pixels(first.data))
    written, frame = on_gl(engine, engine.save, state, tmp_path / "saved.toml")
    assert frame is None and written == tmp_path / "saved.toml"  # the still was on screen
    assert np.array_equal(rendered(written, tmp_path), shown)


def test_saving_never_overwrites(engine, tmp_path):
    state = initial_state(engine.source)
    target = tmp_path / "keep.toml"
    names = [on_gl(engine, engine.save, state, target)[0] for _ in range(3)]
    assert names == [target, tmp_path / "keep-2.toml", tmp_path / "keep-3.toml"]
    target.write_text("# mine\n")
    on_gl(engine, engine.save, state, target)
    assert target.read_text() == "# mine\n"
    assert (tmp_path / "keep-4.toml").is_file()
    with pytest.raises(InputError) as caught:
        resolve_save_path(tmp_path / "parts.toml", target)  # --save naming a file that exists
    assert caught.value.field == "--save"
    assert resolve_save_path(tmp_path / "parts.toml").name == "parts-view.toml"


def test_a_mesh_input_saves_a_new_scene_that_renders_back(tmp_path):
    path = tmp_path / "ring.stl"
    trimesh.creation.icosphere(3).apply_scale(1e-3).export(path)  # tiny: 1 mm
    source = open_source(path)
    engine = ViewEngine(source, W, H)
    try:
        engine.executor.submit(engine.open).result()
        state = initial_state(source)
        state = replace(state, camera=state.camera.orbited(-40, 25).wheeled(-300))
        state = state.with_structure("ring", style="color-stipple", opacity=0.5)
        written, frame = on_gl(engine, engine.save, state, tmp_path / "ring-scene.toml")
        assert frame is not None and frame.still
        assert np.array_equal(rendered(written, tmp_path), png_pixels(frame.data))
    finally:
        engine.shutdown()


def test_exports_use_renders_code(engine, tmp_path):
    state = initial_state(engine.source)
    data, name = on_gl(engine, engine.export, state, "png", None, None, "parts")
    assert name == "parts.png"
    image = np.array(Image.open(io.BytesIO(data)).convert("RGB"))
    written, _ = on_gl(engine, engine.save, state, tmp_path / "e.toml")
    assert np.array_equal(image, rendered(written, tmp_path))
    svg, _ = on_gl(engine, engine.export, state, "svg", "30x25mm", "150", "parts")
    assert b'<g id="torus"' in svg and b'width="30' in svg
    pdf, _ = on_gl(engine, engine.export, state, "pdf", None, None, "parts")
    assert pdf.startswith(b"%PDF")
    with pytest.raises(InputError):
        on_gl(engine, engine.export, state, "png", "9000x9000mm", "300", "parts")


def test_the_notebook_widget_draws_off_the_kernel_loop_and_keeps_a_snapshot():
    import asyncio
    import base64

    from pystipple import notebook

    widget = notebook.view(trimesh.creation.icosphere(3), size=(64, 48))
    try:
        assert widget.engine.lines_moving is False  # drags without lines, as the command
        bundle = widget._repr_mimebundle_()
        data = bundle[0] if isinstance(bundle, tuple) else bundle
        assert "application/vnd.jupyter.widget-view+json" in data
        encoded = data["text/html"].split("base64,")[1].split("'")[0]
        snapshot = np.array(Image.open(io.BytesIO(base64.b64decode(encoded))).convert("RGB"))
        assert np.array_equal(snapshot, widget.still_image)  # lossless
        sent = []
        widget.send_frame = lambda a: sent.append(a.copy())

        async def drag():
            widget.handle_event({"event_type": "pointer_down", "x": 5, "y": 5, "button": 1,
                                 "modifiers": ()})
            for k in range(1, 4):
                widget.handle_event({"event_type": "pointer_move", "x": 5 + 10 * k, "y": 5,
                                     "button": 1, "modifiers": ()})
                assert widget.get_frame() is None  # drawn on the GL thread, sent when done
                await asyncio.sleep(0.3)
            widget.handle_event({"event_type": "pointer_up", "x": 35, "y": 5, "button": 1,
                                 "modifiers": ()})
            widget.get_frame()
            await asyncio.sleep(0.5)

        asyncio.run(drag())
        assert widget.state.camera.azimuth == pytest.approx(-12.0)
        assert len(sent) >= 2 and not np.array_equal(sent[-1], snapshot)
        assert np.array_equal(sent[-1], widget.still_image)  # the last one is the still
    finally:
        widget.close()


def test_fast_drag_skips_lines_only_while_moving(tmp_path):
    source = open_source(two_part_scene(tmp_path))
    engine = ViewEngine(source, W, H, lines_moving=False)
    try:
        engine.executor.submit(engine.open).result()
        state = initial_state(source)
        torus = engine.renderer.actors[0]
        state = replace(state, camera=state.camera.orbited(30, 10))
        on_gl(engine, engine.frame, state, False)
        assert torus.property.lines is None and engine.renderer.last_frame[0].get("lines") is None
        still = on_gl(engine, engine.frame, state, True)
        assert torus.property.lines is not None
        written, frame = on_gl(engine, engine.save, state, tmp_path / "fast.toml")
        assert frame is None
        assert np.array_equal(rendered(written, tmp_path), png_pixels(still.data))
    finally:
        engine.shutdown()


def test_a_segmentation_input_saves_a_new_scene_elsewhere_that_renders_back(tmp_path):
    import nibabel

    from conftest import ball

    data = ball((24, 20, 22), (12, 10, 11), 8) + ball((24, 20, 22), (14, 9, 12), 3)
    (tmp_path / "data").mkdir()
    seg = tmp_path / "data" / "seg.nii.gz"
    nibabel.save(nibabel.Nifti1Image(data.astype(np.int16), np.diag([1.5, 1.2, 1.0, 1.0])),
                 str(seg))
    source = open_source(seg)
    assert source.kind == "segmentation" and len(source.renderer.actors) == 2
    engine = ViewEngine(source, W, H)
    try:
        engine.executor.submit(engine.open).result()
        state = initial_state(source)
        state = replace(state, camera=state.camera.viewed("inferior").orbited(20, -15))
        (tmp_path / "elsewhere").mkdir()
        written, frame = on_gl(engine, engine.save, state, tmp_path / "elsewhere" / "seg.toml")
        assert '"../data/seg.nii.gz"' in written.read_text()  # the path holds from there
        assert np.array_equal(rendered(written, tmp_path), png_pixels(frame.data))
    finally:
        engine.shutdown()


def test_the_command_drags_without_lines_unless_told():
    from pystipple.cli import build_parser

    parser = build_parser()
    assert parser.parse_args(["view", "mesh.stl"]).fast_drag is True
    assert parser.parse_args(["view", "mesh.stl", "--no-fast-drag"]).fast_drag is False
    assert parser.parse_args(["view", "mesh.stl", "--fast-drag"]).fast_drag is True
