"""One road from options to the model: load -> override -> build -> to_renderer.

Options come in typed groups, applied to the structure specs before anything is
built; a bare mesh is a one-structure scene; ``build_renderer`` returns
``(Renderer, BuildStages)`` and patches nothing afterwards."""

import warnings

import numpy as np
import pytest
import trimesh

from pystipple.errors import InputError
from pystipple.render.renderer import Renderer
from pystipple.scene import pipeline
from pystipple.scene.model import BuildStages, Scene
from pystipple.scene.options import CameraOptions, LineOptions, OptionGroups, RenderOptions


@pytest.fixture()
def ball(tmp_path):
    path = tmp_path / "ball.stl"
    trimesh.creation.icosphere(2).export(path)
    return path


def test_a_bare_mesh_is_a_one_structure_scene(ball):
    groups = RenderOptions(color=(0.2, 0.4, 0.6), opacity=0.5).groups
    scene = pipeline.load_input(ball, groups)
    assert isinstance(scene, Scene) and scene.built == [] and scene.stages is None
    (spec,) = scene.structures
    assert spec.name == "ball" and spec.mesh == ball and spec.frame == "LPS"
    assert spec.property.color == (0.2, 0.4, 0.6) and spec.property.opacity == 0.5
    assert spec.property.style == "stipple"


def test_the_groups_reach_the_specs_before_the_build(ball, monkeypatch):
    options = RenderOptions(style="shade", lines=("silhouette",), line_width=2.0, lod="off",
                            dots="square", hit="clamp", progress=False)
    seen = []
    real = pipeline.build

    def build(scene, groups):
        seen.append([s.property for s in scene.structures])
        return real(scene, groups)

    monkeypatch.setattr(pipeline, "build", build)
    renderer, stages = pipeline.build_renderer(ball, options)
    (prop,) = seen[0]
    assert (prop.style, prop.lod, prop.dot_shape, prop.hit) == ("shade", "off", "square", "clamp")
    assert prop.lines.kinds == ("silhouette",) and prop.lines.width == 2.0
    # the renderer is the specs' renderer: each actor draws its spec's Property
    assert isinstance(renderer, Renderer) and isinstance(stages, BuildStages)
    assert renderer.actors[0].property == prop
    assert stages.built == 1 and stages.lines_and_tone >= 0.0
    assert "lines_and_tone" in stages.as_dict()


def test_a_scene_keeps_its_own_look_where_no_option_is_given(tmp_path, ball):
    scene = tmp_path / "two.toml"
    scene.write_text(f'[[structure]]\nname = "a"\nmesh = "{ball}"\nstyle = "shade"\n'
                     f'lines = {{ silhouette = false, crease_angle = 60 }}\n'
                     f'[[structure]]\nname = "b"\nmesh = "{ball}"\n')
    renderer, _ = pipeline.build_renderer(scene, RenderOptions(progress=False, tone=False))
    a, b = renderer.actors
    assert a.property.style == "shade" and a.property.lines.kinds == ("crease",)
    assert b.property.lines is None and a.property.tone is None
    with pytest.raises(InputError, match="--color and --opacity apply to a mesh"):
        pipeline.build_renderer(scene, RenderOptions(color=(1, 0, 0)))


def test_the_camera_group_turns_the_placed_camera(ball):
    plain, _ = pipeline.build_renderer(ball, RenderOptions(progress=False))
    turned, _ = pipeline.build_renderer(ball, RenderOptions(azimuth=90, zoom=2.0, ortho=True,
                                                            progress=False))
    assert turned.camera.orthographic and not plain.camera.orthographic
    a = plain.camera.position - plain.camera.focal_point
    b = turned.camera.position - turned.camera.focal_point
    assert abs(float(a @ b)) < 1e-9 * float(a @ a)  # a quarter turn about the view up


def test_an_in_memory_mesh_takes_the_same_road():
    from pystipple.geometry.mesh_files import from_trimesh

    mesh = from_trimesh(trimesh.creation.icosphere(1), name="ball")
    renderer, stages = pipeline.build_renderer(mesh, RenderOptions(style="shade",
                                                                   progress=False))
    assert [a.name for a in renderer.actors] == ["ball"] and stages.built == 0
    assert renderer.actors[0].mesh is mesh and renderer.title == "ball"


def test_groups_are_checked_as_the_options_are():
    with pytest.raises(InputError, match="zoom"):
        CameraOptions(zoom=0)
    with pytest.raises(InputError, match="lines"):
        LineOptions(kinds=("wiggle",))
    with pytest.raises(InputError, match="needs --lines"):
        OptionGroups(lines=LineOptions(width=2.0)).lines.apply(None)
    assert RenderOptions(size=64).groups.output.size == (64, 64)


def test_the_old_single_renderer_answer_warns_with_the_replacement(ball):
    result = pipeline.build_renderer(ball, RenderOptions(progress=False))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert len(result.actors) == 1  # read through to the Renderer, once more
    assert caught[0].category is DeprecationWarning
    assert "renderer, stages = build_renderer" in str(caught[0].message)
    renderer, stages = result
    assert np.all(np.isfinite(renderer.camera.position))


@pytest.mark.parametrize("content, reason", [(None, "no such file"), (b"", "file is empty")])
def test_a_bad_mesh_file_is_one_line_at_the_load_step(tmp_path, content, reason):
    path = tmp_path / "ball.stl"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(InputError) as caught:
        pipeline.load_input(path, OptionGroups())
    assert str(caught.value) == f"{path}: {reason}"


def test_every_front_end_takes_the_road(ball, tmp_path, monkeypatch):
    # the command line, a batch case, the viewer, the notebook and the VTK plugin all make
    # their renderers by the pipeline's to_renderer step (after load, override and build)
    from pystipple.batch.tasks import render_case
    from pystipple.cli import main
    from pystipple.notebook import _source
    from pystipple.view.source import open_source

    made = []
    real = pipeline.to_renderer

    def counted(scene, groups, *args, **kwargs):
        made.append([s.name for s in scene.structures])
        return real(scene, groups, *args, **kwargs)

    monkeypatch.setattr(pipeline, "to_renderer", counted)
    assert main(["render", str(ball), "-o", str(tmp_path / "a.png"), "--size", "24",
                 "--no-progress"]) == 0
    assert render_case(str(ball), RenderOptions(size=(24, 24)))["status"] == "done"
    open_source(ball)
    _source(trimesh.creation.icosphere(1))
    assert made == [["ball"], ["ball"], ["ball"], ["mesh"]]
    pytest.importorskip("vtk")
    import pyvista

    from pystipple.vtk import StippleImageFilter

    stipple = StippleImageFilter(24, 24)
    assert stipple.render([pyvista.Sphere().triangulate()]).shape == (24, 24, 4)
    assert made[-1] == ["input 0"]


def test_the_groups_themselves_are_options(ball):
    from pystipple.scene.options import ToneOptions
    from pystipple.render.tone import Tone

    groups = OptionGroups(lines=LineOptions(kinds=("silhouette",), width=3.0),
                          tone=ToneOptions(Tone(ao=0.5)), camera=CameraOptions(azimuth=30))
    grouped, _ = pipeline.build_renderer(ball, groups)
    flat, _ = pipeline.build_renderer(ball, RenderOptions(lines=("silhouette",), line_width=3.0,
                                                          tone=Tone(ao=0.5), azimuth=30))
    assert grouped.actors[0].property == flat.actors[0].property
    assert np.array_equal(grouped.camera.position, flat.camera.position)
