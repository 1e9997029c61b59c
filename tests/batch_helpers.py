"""Functions that batch tests run inside spawned worker processes (importable by name)."""

import os
import signal
import time
from pathlib import Path


def die_once(marker, value):
    """SIGKILL this worker the first time, return ``value`` the second."""
    marker = Path(marker)
    if not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return {"status": "done", "value": value, "worker": str(os.getpid())}


def die_always():
    os.kill(os.getpid(), signal.SIGKILL)


def echo(value):
    return {"status": "done", "value": value, "worker": str(os.getpid())}


def render_or_die(input_path, options):
    """Render like a batch worker, but die mid-case the first time ``input_path`` is seen."""
    from pystipple.batch.tasks import render_case

    marker = Path(os.environ["BATCH_TEST_MARKERS"]) / (Path(input_path).name + ".died")
    if not marker.exists():
        marker.write_text(str(os.getpid()))
        os.kill(os.getpid(), signal.SIGKILL)
    return render_case(input_path, options)


def build_slowly(folder, key, log):
    """``get_or_build`` with a slow build that logs each time it runs."""
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.surfaces.cache import SurfaceCache

    def build():
        with open(log, "a") as fh:
            fh.write(f"{os.getpid()}\n")
        time.sleep(0.5)
        return from_trimesh(trimesh.creation.icosphere(2), name="ball")

    mesh, hit = SurfaceCache(folder).get_or_build(key, build)
    return len(mesh.faces), hit


def hang_mid_write(folder, key, ready):
    """Start storing an entry, write half of it, say so in ``ready``, then wait to be killed."""
    import trimesh

    from pystipple.geometry.mesh_files import from_trimesh
    from pystipple.files import cache as cache_module
    from pystipple.surfaces.cache import SurfaceCache

    def half_write(fh, arrays):
        fh.write(b"PYSTIPPLE-ARRAYS1\n" + arrays["vertices"].tobytes()[:64])
        fh.flush()
        Path(ready).write_text("writing")
        time.sleep(60)

    cache_module.write_arrays = half_write
    SurfaceCache(folder).get_or_build(
        key, lambda: from_trimesh(trimesh.creation.icosphere(1), name="ball"))
