import math

import numpy as np
import pytest
from PIL import Image

from pystipple.analysis import animation
from pystipple.render.actor import Actor
from pystipple.render.camera import Camera
from pystipple.errors import InputError
from pystipple.render.renderer import Renderer
from pystipple.texture.tone_texture import bayer_texture


def test_camera_path_rotates_and_zooms_geometrically():
    base = Camera(position=(0.0, 0.0, 5.0))
    cams = list(animation.camera_path(base, 5, rotate=40.0, zoom=(1.0, 16.0)))
    assert len(cams) == 5
    assert np.allclose(cams[0].position, base.position)
    assert cams[0].view_angle == pytest.approx(base.view_angle)
    angles = [math.degrees(math.atan2(c.position[0], c.position[2])) for c in cams]
    assert np.allclose(np.diff(angles), 10.0)
    tans = [math.tan(math.radians(c.view_angle) / 2) for c in cams]
    assert np.allclose(np.array(tans[:-1]) / tans[1:], 2.0)  # 16x in four equal steps
    assert np.allclose(base.position, (0.0, 0.0, 5.0))  # the base camera is not touched
    assert len(list(animation.camera_path(base, 1, rotate=90.0))) == 1


@pytest.mark.parametrize("frames, zoom", [(0, (1, 2)), (3, (0.0, 2.0)), (3, (1.0, math.inf))])
def test_camera_path_rejects_bad_values(frames, zoom):
    with pytest.raises(InputError):
        list(animation.camera_path(Camera(), frames, zoom=zoom))


def test_zoom_sequence_splits_cubes_and_restores_the_camera(window, sphere):
    r = Renderer(texture=bayer_texture(16, 8))
    r.add_actor(Actor(sphere, texture_screen_size=32.0))
    r.reset_camera()
    base = r.camera
    records = [rec for _, rec in animation.render_sequence(r, window, 9, zoom=(1.0, 16.0),
                                                            attributes=True)]
    levels = [rec["states"][0].level for rec in records]
    assert levels[0] == 0 and levels[-1] == 4  # 16x = four halvings of the cube edge
    assert all(b >= a for a, b in zip(levels, levels[1:]))
    assert all(0.5 < rec["states"][0].ratio <= 1.5 for rec in records)
    assert records[0]["attributes"]["mask"].any()
    assert r.camera is base
    # the level state carries on: zooming back out merges the cubes again
    back = [rec["states"][0].level for _, rec in
            animation.render_sequence(r, window, 9, zoom=(16.0, 1.0))]
    assert back[0] == 4 and back[-1] == 0


def frames(n=3, size=(24, 32)):
    rng = np.random.default_rng(0)
    return [rng.integers(0, 256, (*size, 4), dtype=np.uint8) for _ in range(n)]


def test_gif_has_every_frame(tmp_path):
    out = animation.write_animation(tmp_path / "a.gif", frames(4), fps=10)
    with Image.open(out) as im:
        assert im.n_frames == 4 and im.size == (32, 24)
        assert im.info["loop"] == 0 and im.info["duration"] == 100
    assert [p.name for p in tmp_path.iterdir()] == ["a.gif"]  # no temporary left behind


def test_frames_folder(tmp_path):
    imgs = frames(3)
    out = animation.write_animation(tmp_path / "frames", imgs)
    names = sorted(p.name for p in out.iterdir())
    assert names == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    assert np.array_equal(np.asarray(Image.open(out / names[1])), imgs[1][..., :3])
    (tmp_path / "empty").mkdir()
    animation.write_animation(tmp_path / "empty", imgs)  # an empty folder may be reused
    with pytest.raises(InputError, match="not an empty folder"):
        animation.write_animation(tmp_path / "frames", imgs)


def test_bad_outputs_write_nothing(tmp_path, monkeypatch):
    with pytest.raises(InputError, match="unsupported animation format"):
        animation.check_animation_output(tmp_path / "a.avi")
    with pytest.raises(InputError, match="does not exist"):
        animation.check_animation_output(tmp_path / "missing" / "a.gif")
    with pytest.raises(InputError, match="no frames"):
        animation.write_animation(tmp_path / "a.gif", [])
    monkeypatch.setattr(animation.shutil, "which", lambda name: None)
    with pytest.raises(InputError, match="ffmpeg"):
        animation.write_animation(tmp_path / "a.mp4", frames(2))
    assert list(tmp_path.iterdir()) == []


def test_mp4_pipes_every_frame_to_the_encoder(tmp_path, monkeypatch):
    """A stand-in ffmpeg on PATH records what pystipple hands the real one."""
    import json
    import os
    import sys

    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    log = tmp_path / "ffmpeg.json"
    fake = bin_dir / "ffmpeg"
    fake.write_text(f"""#!{sys.executable}
import json, sys
data = sys.stdin.buffer.read()
open(sys.argv[-1], "wb").write(b"mp4")
json.dump({{"argv": sys.argv[1:], "bytes": len(data)}}, open({str(log)!r}, "w"))
""")
    fake.chmod(0o755)
    monkeypatch.setenv("PATH", f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    out_dir = tmp_path / "out"
    out_dir.mkdir()
    out = animation.write_animation(out_dir / "a.mp4", frames(5, (31, 33)), fps=12)
    record = json.loads(log.read_text())
    assert out.read_bytes() == b"mp4" and os.listdir(out_dir) == ["a.mp4"]
    assert record["bytes"] == 5 * 31 * 33 * 3  # RGB frames, alpha dropped
    argv = record["argv"]
    assert argv[argv.index("-s") + 1] == "33x31" and argv[argv.index("-r") + 1] == "12"


def test_sequence_defaults_fill_only_what_the_caller_left_unset():
    from pystipple.render.property import Property

    texture = bayer_texture(8, 4)
    default = animation.sequence_property(Property(), 16, zooms=True)
    assert animation.SEQUENCE_TEXEL_PX == 2.0
    assert default.texture_screen_size == 32.0 and default.blend == "octave"
    turn = animation.sequence_property(Property(), 16, zooms=False)
    assert turn.texture_screen_size == 32.0 and turn.blend is None  # a turn keeps the split blend
    own = animation.sequence_property(Property(texture=texture), 16, zooms=True)
    assert own.texture_screen_size == 16.0  # 2 px per texel of the actor's own texture
    given = Property(texture_screen_size=20.0, blend=True)
    assert animation.sequence_property(given, 16, zooms=True) == given
    fixed = Property(cube_size=0.5)
    assert animation.sequence_property(fixed, 16, zooms=True) == fixed


def test_sequence_draws_with_its_defaults_and_restores_the_property(window, sphere):
    r = Renderer(texture=bayer_texture(16, 8))
    a = r.add_actor(Actor(sphere))
    r.reset_camera()
    before = a.property
    records = [rec for _, rec in animation.render_sequence(r, window, 5, zoom=(1.0, 2.0))]
    assert a.property is before
    # Octave blend: a finer level is always fading in, by the weight that keeps the
    # ink-weighted dot count at 4 / 1.5**2 (cube_size); T_s = 32 px on the first frame.
    for rec in records:
        s = rec["states"][0]
        coarse = s.ratio if s.blend_cube_size < s.cube_size else 2.0 * s.ratio
        w = s.blend_weight if s.blend_cube_size < s.cube_size else 1.0 - s.blend_weight
        assert (1.0 + 3.0 * w) / coarse ** 2 == pytest.approx(4.0 / 1.5 ** 2)
    wpp = r.camera.world_per_pixel(a.center, window.height)
    assert records[0]["states"][0].cube_size == pytest.approx(32.0 * wpp)
    plain = [rec for _, rec in animation.render_sequence(r, window, 2, zoom=(1.0, 2.0),
                                                          defaults=False)]
    assert plain[0]["states"][0].cube_size == pytest.approx(16.0 * wpp)
