"""What a worker process runs: render a case, or some frames of an animation.

A worker keeps one offscreen context for its life and reuses it across
cases (its compiled programs and uploaded textures with it).  Results go
back as bytes or arrays; the client writes every output, so a worker that
dies leaves no file behind.  Each task catches its own errors and reports
them, so a bad case is not mistaken for a lost worker and retried.
"""

import io
import os
import socket
import threading
import time
import traceback

_window = None
_gl_lock = threading.Lock()  # a Dask worker may run tasks in threads: one context, one user
_renderer_memo: dict[tuple[object, ...], object] = {}  # the last animation's renderer, reused by the next chunk of its frames


def worker_name():
    return f"{socket.gethostname()}:{os.getpid()}"


def quiet_worker():
    """No progress bars from inside a worker: the client draws the one bar."""
    os.environ["TQDM_DISABLE"] = "1"


def window_for(width, height, platform=None):
    """This process's one offscreen window, resized to ``width`` x ``height``."""
    global _window
    from ..render.gl.window import OffscreenWindow

    if _window is None:
        _window = OffscreenWindow(width, height, platform=platform)
    else:
        _window.resize(width, height)
    return _window


def png_bytes(image):
    """The PNG that ``output.images.write_image`` writes for ``image``, as bytes."""
    import numpy as np  # start-up: numpy only when used
    from PIL import Image  # start-up: PIL only when used

    buffer = io.BytesIO()
    Image.fromarray(np.ascontiguousarray(image[..., :3])).save(buffer, format="PNG")
    return buffer.getvalue()


def one_line(text, limit=400):
    """``text`` on one line (a summary row), cut at ``limit`` characters."""
    text = " ".join(str(text).split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _failure(exc, start):
    from ..errors import PystippleError

    if isinstance(exc, PystippleError):
        message = str(exc)
    else:  # a bug or a foreign library's error: keep where it came from
        last = traceback.extract_tb(exc.__traceback__)[-1:]
        place = f" at {os.path.basename(last[0].filename)}:{last[0].lineno}" if last else ""
        message = f"{type(exc).__name__}: {exc}{place}"
    return {"status": "failed", "message": one_line(message) or type(exc).__name__,
            "seconds": time.perf_counter() - start, "worker": worker_name()}


def render_case(input_path, options):
    """Render one case (``options``: its RenderOptions) as ``pystipple render`` would; the PNG
    comes back as bytes."""
    from ..scene.pipeline import build_renderer

    quiet_worker()
    start = time.perf_counter()
    try:
        width, height = options.size
        renderer, _ = build_renderer(input_path, options.replace(progress=False))
        with _gl_lock:
            window = window_for(width, height, options.platform)
            image = window.render(renderer)
            if renderer.labels:
                from ..output.labels import labelled_image

                image = labelled_image(image, renderer, window, options.label_style,
                                       options.label_size)
            context = {"context": window.context.key, "compiles": window.resources.compiles}
        faces = sum(f["faces"] for f in renderer.last_frame)
        return {"status": "done", "message": f"{width}x{height}, {faces} faces",
                "png": png_bytes(image), "seconds": time.perf_counter() - start,
                "worker": worker_name(), **context}
    except Exception as exc:
        return _failure(exc, start)


def render_frames(input_path, options, path, frames, states):
    """Frames ``frames`` of an animation, each drawn from its replayed cube-level ``states``.

    ``path`` is ``(count, rotate, zoom)`` of the camera path; ``states[k]``
    holds each actor's ``(base_size, level)`` before frame ``frames[k]``.
    """
    from .frames import restore_levels, sequence_cameras

    quiet_worker()
    start = time.perf_counter()
    try:
        width, height = options.size
        renderer = _animation_renderer(input_path, options, path[2])
        cameras = sequence_cameras(renderer, *path)
        images = []
        base = renderer.camera
        with _gl_lock:
            window = window_for(width, height, options.platform)
            try:
                for k, saved in zip(frames, states):
                    renderer.camera = cameras[k]
                    restore_levels(renderer, saved)
                    images.append(window.render(renderer))
            finally:
                renderer.camera = base
        return {"status": "done", "message": f"{len(images)} frames", "frames": list(frames),
                "images": images, "seconds": time.perf_counter() - start,
                "worker": worker_name()}
    except Exception as exc:
        return _failure(exc, start)


def _animation_renderer(input_path, options, zoom):
    from ..analysis.animation import apply_sequence_defaults
    from ..scene.pipeline import build_renderer

    key = (input_path, options, tuple(zoom))
    if key not in _renderer_memo:
        _renderer_memo.clear()
        renderer, _ = build_renderer(input_path, options.replace(progress=False))
        apply_sequence_defaults(renderer, tuple(zoom))  # as render_sequence draws the frames
        _renderer_memo[key] = renderer
    return _renderer_memo[key]
