"""Interleaved frame timing and the machine description every result records."""

import os
import platform
import statistics
import time


def interleaved(modes, frames, warmup, progress=None, block=5):
    """Time ``frames`` frames of every mode, the modes taking turns in blocks.

    ``modes`` maps a name to ``draw(frame_index)``, which must return only
    after ``glFinish``.  Each turn draws ``block`` timed frames of one mode
    after one untimed frame: the untimed frame absorbs the cost of switching
    GL contexts between peers (several ms on OSMesa), which would otherwise
    land on whichever mode happens to follow another context.  The first
    ``warmup`` frames of each mode are discarded too.  Returns name ->
    {"wall": [s], "cpu": [s]} (CPU time of the whole process, all threads:
    less sensitive to other jobs on the machine).
    """
    samples = {name: {"wall": [], "cpu": []} for name in modes}
    counters = dict.fromkeys(modes, 0)
    for name, draw in modes.items():  # warm-up: shader variants, uploads, caches
        for _ in range(warmup):
            draw(counters[name])
            counters[name] += 1
        if progress is not None:
            progress.update(warmup)
    while any(len(s["wall"]) < frames for s in samples.values()):
        for name, draw in modes.items():
            wanted = min(block, frames - len(samples[name]["wall"]))
            if wanted <= 0:
                continue
            for timed in [False] + [True] * wanted:
                c0, t0 = time.process_time(), time.perf_counter()
                draw(counters[name])
                t1, c1 = time.perf_counter(), time.process_time()
                counters[name] += 1
                if timed:
                    samples[name]["wall"].append(t1 - t0)
                    samples[name]["cpu"].append(c1 - c0)
            if progress is not None:
                progress.update(wanted)
    return samples


def summary(sample):
    """Median fps and its spread (fps at the 25th/75th and 10th/90th percentile frame time)."""
    wall = sorted(sample["wall"])
    q = statistics.quantiles(wall, n=20) if len(wall) > 1 else wall * 19
    median = statistics.median(wall)
    return {"fps": 1.0 / median, "ms": 1000.0 * median,
            "fps_iqr": [1.0 / q[14], 1.0 / q[4]], "fps_p10_p90": [1.0 / q[17], 1.0 / q[1]],
            "cpu_ms": 1000.0 * statistics.median(sample["cpu"]), "frames": len(wall)}


def cpu_model():
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def llvmpipe_threads():
    """How many rasteriser threads llvmpipe runs in this process, or None if it cannot tell.

    Mesa names them ``llvmpipe-N``; they exist once a context has drawn.
    Counting them measures what the driver does, whatever LP_NUM_THREADS says.
    """
    try:
        tasks = os.listdir("/proc/self/task")
    except OSError:
        return None
    count = 0
    for task in tasks:
        try:
            with open(f"/proc/self/task/{task}/comm") as comm:
                count += comm.read().startswith("llvmpipe-")
        except OSError:
            continue
    return count or None


def machine(gl_strings=None):
    """CPU, GL renderer and thread count, plus the versions that matter."""
    import numpy
    import OpenGL

    return {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
            "llvmpipe_threads": llvmpipe_threads(),
            "lp_num_threads_env": os.environ.get("LP_NUM_THREADS"),
            "python": platform.python_version(),
            "numpy": numpy.__version__, "pyopengl": OpenGL.__version__,
            "platform": platform.platform(), **(gl_strings or {})}


def gl_strings():
    """Renderer, vendor and version of the current GL context."""
    from OpenGL import GL

    def text(name):
        value = GL.glGetString(name)
        return value.decode() if isinstance(value, bytes) else str(value)

    return {"gl_renderer": text(GL.GL_RENDERER), "gl_vendor": text(GL.GL_VENDOR),
            "gl_version": text(GL.GL_VERSION)}


def write_json(path, result):
    """``result`` as indented JSON at ``path`` (its folder made), written atomically."""
    import json

    from pystipple.files.atomic import atomic_output

    path.parent.mkdir(parents=True, exist_ok=True)
    with atomic_output(path) as tmp:
        tmp.write_text(json.dumps(result, indent=1))
