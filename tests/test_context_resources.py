import subprocess
import sys

import numpy as np
import pytest

from conftest import subprocess_env
from pystipple.errors import ContextError
from pystipple.render.gl.context import PLATFORMS, create_context, gl_platform
from pystipple.render.renderer import Renderer
from pystipple.render.gl.window import OffscreenWindow


def resident_kib():
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS"))


def test_many_windows_leak_nothing(sphere):
    r = Renderer()
    r.add_actor(sphere)
    r.reset_camera()

    def cycle(n):
        for _ in range(n):
            with OffscreenWindow(64) as w:
                w.render(r)

    cycle(10)  # warm-up: driver caches, first compiles
    before = resident_kib()
    cycle(60)
    grown = resident_kib() - before
    assert grown < 8 * 1024, f"resident memory grew by {grown} KiB over 60 windows"


def test_many_frames_keep_gl_object_names_flat(sphere):
    from OpenGL import GL

    r = Renderer()
    r.add_actor(sphere)
    r.reset_camera()
    def live_objects():
        checks = (GL.glIsBuffer, GL.glIsTexture, GL.glIsProgram, GL.glIsShader,
                  GL.glIsFramebuffer, GL.glIsRenderbuffer)
        return [sum(bool(check(name)) for name in range(1, 300)) for check in checks]

    with OffscreenWindow(64) as w:
        w.render(r)
        before = live_objects()
        for k in range(300):
            r.camera.azimuth(1.0)
            w.render(r)
        after = live_objects()
    assert before == after
    assert before[0] == 2 and before[2] == 1  # one mesh's two buffers, one program


def test_programs_compile_once_across_frames_and_actors(sphere, torus):
    r = Renderer()
    a = r.add_actor(sphere, style="stipple")
    r.add_actor(torus, style="stipple")
    r.add_actor(a.mapper, style="stipple")  # the same mesh again: shares the upload
    r.reset_camera()
    with OffscreenWindow(48) as w:
        for _ in range(5):
            r.camera.azimuth(7.0)
            w.render(r)
        counts = w.resources.counts()
        assert w.resources.compiles == 1
        assert counts == {"programs": 1, "textures": 1, "meshes": 2, "framebuffers": 1}
        r.actors[1].property = r.actors[1].property.replace(style="shade")
        w.render(r)
        assert w.resources.compiles == 2 and w.resources.counts()["textures"] == 1
    assert w.resources.released


def test_closed_context_refuses_use():
    ctx = create_context()
    ctx.close()
    ctx.close()  # idempotent
    with pytest.raises(ContextError, match="closed"):
        ctx.make_current()


def test_platform_is_fixed_for_the_process():
    current = gl_platform()
    other = next(p for p in PLATFORMS if p != current)
    with pytest.raises(ContextError, match=f"already renders with {current}"):
        gl_platform(other)


def test_bad_platform_name_is_reported():
    code = "from pystipple.render.gl.context import create_context; create_context()"
    env = subprocess_env(PYSTIPPLE_GL="vulkan")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode != 0 and "PYSTIPPLE_GL='vulkan'" in out.stderr


def test_egl_renders_the_same_picture(tmp_path, torus):
    torus_path = tmp_path / "torus.ply"
    import trimesh

    trimesh.Trimesh(torus.vertices, torus.faces).export(torus_path)
    images = {}
    for platform in ("osmesa", "egl"):
        out = tmp_path / f"{platform}.png"
        env = subprocess_env()
        run = subprocess.run([sys.executable, "-m", "pystipple", "render", str(torus_path), "-o", str(out),
                              "--size", "96", "--platform", platform], env=env,
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        from PIL import Image

        images[platform] = np.asarray(Image.open(out))
    assert (images["osmesa"] == images["egl"]).mean() > 0.99


def test_missing_osmesa_names_the_debian_package():
    code = ("import ctypes.util; ctypes.util.find_library = lambda name: None\n"
            "from pystipple.render.gl.window import OffscreenWindow\n"
            "from pystipple.errors import ContextError\n"
            "try:\n    OffscreenWindow(8)\nexcept ContextError as exc:\n    print(exc)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=subprocess_env())
    assert "libOSMesa.so was not found" in out.stdout and "apt-get install -y libosmesa6" in out.stdout


def test_the_line_worker_is_the_contexts_not_the_gl_resources(sphere):
    # GL resources hold GL objects only; the CPU thread beside the drawing is a service
    # of the context, started on the first lined frame and stopped when it closes
    import threading
    from concurrent.futures import Executor

    from pystipple.render.lines import Lines

    r = Renderer()
    r.add_actor(sphere, style="stipple", lines=Lines.from_kinds(("silhouette",)))
    r.reset_camera()
    window = OffscreenWindow(32, 32)
    try:
        assert not window.line_worker.running
        window.render(r)
        assert window.line_worker.running
        assert not any(isinstance(v, Executor) for v in vars(window.resources).values())
        assert any(t.name.startswith("pystipple-lines") for t in threading.enumerate())
    finally:
        window.close()
    assert not window.line_worker.running
