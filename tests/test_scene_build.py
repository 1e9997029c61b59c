"""Building a scene: boxes, worker processes, kept preparations, hidden structures, stages."""

import numpy as np
import pytest

from pystipple.errors import InputError
from pystipple.render.mapper import StippleMapper
from pystipple.scene import build_scene, load_scene
from pystipple.surfaces.cache import SurfaceCache
from pystipple.volumes import body_phantom as bp

STRUCTURES = """
[[structure]]
name = "liver"
volume = "seg"
label = "liver"
filters = { smooth = "taubin", smooth_iterations = 10 }

[[structure]]
name = "ribs"
volume = "seg"
label = "rib_*"
filters = { decimate = 2000 }

[[structure]]
name = "kidneys"
volume = "seg"
label = ["kidney_left", "kidney_right"]
largest_component = true

[[structure]]
name = "bone by threshold"
volume = "seg"
threshold = 100.5

[[structure]]
name = "everything else"
volume = "seg"
label = "<rest>"
visible = false
"""


@pytest.fixture(scope="module")
def phantom_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("seg") / "body.nii.gz"
    bp.write_body_phantom(path, spacing=bp.SMALL_SPACING_MM)
    return path


def scene_file(folder, segmentation, extra=""):
    path = folder / "scene.toml"
    path.write_text(f'[volumes.seg]\nsource = "{segmentation}"\n' + STRUCTURES + extra)
    return path


def arrays(built):
    mesh, prepared = built.mesh, built.prepared
    return [mesh.vertices, mesh.faces, prepared.vertex_order, prepared.index_data]


def test_workers_build_what_one_process_builds(tmp_path, phantom_file):
    path = scene_file(tmp_path, phantom_file)
    one = build_scene(load_scene(path), progress=False, use_cache=False, workers=1)
    two = build_scene(load_scene(path), progress=False, use_cache=False, workers=2)
    assert (one.stages.workers, two.stages.workers) == (1, 2)
    for a, b in zip(one.built, two.built, strict=True):
        assert a.name == b.name
        if not a.visible:
            assert a.mesh is None and b.mesh is None  # hidden: not built
            continue
        for x, y in zip(arrays(a), arrays(b)):
            assert x.dtype == y.dtype and np.array_equal(x, y)
    ribs = next(b for b in two.built if b.name == "ribs")
    assert ribs.mesh.face_count <= 2100  # smoothed and decimated on the worker
    for stages in (one.stages, two.stages):
        assert stages.built == 4 and stages.from_cache == 0
        assert stages.extract > 0 and stages.smooth > 0 and stages.decimate > 0
        assert stages.prepare > 0 and stages.read > 0 and stages.cache == 0.0


def test_warm_build_reads_surfaces_and_preparations(tmp_path, phantom_file):
    path = scene_file(tmp_path, phantom_file)
    cache = SurfaceCache(tmp_path / "cache")
    cold = build_scene(load_scene(path), cache=cache, progress=False, workers=2)
    assert cache.misses == 4 and cache.hits == 0
    warm = build_scene(load_scene(path), cache=cache, progress=False)
    assert cache.hits == 4
    assert warm.stages.from_cache == 4 and warm.stages.built == 0
    assert warm.stages.read == 0.0 and warm.stages.extract == 0.0 and warm.stages.prepare == 0.0
    for a, b in zip(cold.built, warm.built):
        if a.visible:
            assert b.from_cache and b.prepared is not None
            for x, y in zip(arrays(a), arrays(b)):
                assert np.array_equal(x, y)
            kept, fresh = StippleMapper(b.mesh, prepared=b.prepared), StippleMapper(b.mesh)
            for name in ("vertex_order", "vertex_data", "index_data"):
                assert getattr(kept, name).tobytes() == getattr(fresh, name).tobytes()
    from pystipple.scene import scene_to_renderer

    renderer = scene_to_renderer(warm)  # draws with the kept preparations, not new ones
    shown = [b for b in warm.built if b.visible]
    assert [a.mapper.prepared for a in renderer.actors] == [b.prepared for b in shown]


def test_hidden_structures_are_built_only_when_asked(tmp_path, phantom_file):
    path = scene_file(tmp_path, phantom_file)
    scene = build_scene(load_scene(path), progress=False, use_cache=False, build_hidden=True)
    rest = next(b for b in scene.built if b.name == "everything else")
    assert rest.mesh is not None and rest.mesh.face_count > 1000
    # not drawn, and not in the scene's bounds or face count
    assert scene.face_count() == sum(b.mesh.face_count for b in scene.built if b.visible)


def count_hashing(monkeypatch, target):
    """How often ``files.cache.file_fingerprint`` reads ``target``'s bytes to hash them."""
    import builtins

    from pystipple.files import cache as files_cache

    reads = []

    def counting_open(path, *args, **kwargs):
        if str(path) == str(target):
            reads.append(path)
        return builtins.open(path, *args, **kwargs)

    monkeypatch.setattr(files_cache, "open", counting_open, raising=False)
    return reads


def test_a_volume_is_hashed_once_and_a_changed_file_misses(tmp_path, phantom_file, monkeypatch):
    import shutil

    seg = tmp_path / "body.nii.gz"
    shutil.copy(phantom_file, seg)
    path = scene_file(tmp_path, seg)
    cache = SurfaceCache(tmp_path / "cache")
    reads = count_hashing(monkeypatch, seg.resolve())
    first = build_scene(load_scene(path), cache=cache, progress=False)
    assert len(reads) == 1            # four structures, one read of the file to hash it
    build_scene(load_scene(path), cache=cache, progress=False)
    assert len(reads) == 1 and cache.hits == 4   # unchanged: its kept digest, no read
    # the same size, a new voxel: the stat changes, the file is hashed again and misses
    volume = bp.body_phantom(bp.SMALL_SPACING_MM)
    volume.data[30:34, 30:34, 60:64] = bp.IDS["liver"]
    from pystipple.volumes.readers import write_nifti

    write_nifti(volume, seg, extensions=[(0, bp.label_table_xml())])
    changed = build_scene(load_scene(path), cache=cache, progress=False)
    assert len(reads) == 2 and cache.misses == 8
    liver = [next(b for b in s.built if b.name == "liver") for s in (first, changed)]
    assert liver[1].mesh.face_count != liver[0].mesh.face_count  # the new surface


def test_errors_on_workers_name_the_structure(tmp_path, phantom_file):
    path = scene_file(tmp_path, phantom_file, extra="""
[[structure]]
name = "adrenals, coarse"
volume = "seg"
label = "adrenal_gland_*"
filters = { step = 16 }
""")
    with pytest.raises(InputError) as err:
        build_scene(load_scene(path), progress=False, use_cache=False, workers=2)
    assert str(err.value).startswith(f"{path}: structure 'adrenals, coarse': label: marching "
                                     "cubes found no surface")


def test_one_bar_counts_structures_and_says_the_stage(tmp_path, phantom_file, capsys,
                                                     monkeypatch):
    from pystipple.files import progress

    # every redraw, at once, as lines (stderr is no terminal here)
    monkeypatch.setattr(progress, "DELAY_S", 0.0)
    monkeypatch.setattr(progress, "LOG_INTERVAL_S", 0.0)
    path = scene_file(tmp_path, phantom_file)
    build_scene(load_scene(path), use_cache=False, progress=True)
    err = capsys.readouterr().err
    assert "building surfaces" in err and "4/4" in err
    assert "reading seg" in err and "built ribs" in err


def test_stages_are_validated():
    from pystipple.scene.model import BuildStages

    assert BuildStages(read=0.25, wall=1.0).as_dict()["read"] == 0.25
    with pytest.raises(InputError, match="extract"):
        BuildStages(extract=-1.0)
    with pytest.raises(InputError, match="workers"):
        BuildStages(workers=0)


def test_json_reports_the_stages(tmp_path, phantom_file):
    import json
    import subprocess
    import sys

    from conftest import subprocess_env

    path = scene_file(tmp_path, phantom_file)
    env = subprocess_env(PYSTIPPLE_CACHE=str(tmp_path / "cache"))
    runs = []
    for name in ("cold", "warm"):
        out = subprocess.run([sys.executable, "-m", "pystipple", "render", str(path), "-o",
                              str(tmp_path / f"{name}.png"), "--size", "64", "--json",
                              "--no-progress"], env=env, capture_output=True, text=True,
                             check=True)
        runs.append(json.loads(out.stdout)["stages"])
    cold, warm = runs
    assert set(cold) >= {"read", "extract", "smooth", "decimate", "prepare", "cache", "wall",
                         "lines_and_tone", "draw"}
    assert cold["built"] == 4 and cold["extract"] > 0 and cold["prepare"] > 0
    assert warm["from_cache"] == 4 and warm["extract"] == 0 and warm["draw"] > 0


def _build_in_daemon(path, queue):
    scene = build_scene(load_scene(path), progress=False, use_cache=False, workers=2)
    queue.put((scene.stages.workers, scene.face_count()))


def test_a_batch_worker_builds_in_its_own_process(tmp_path, phantom_file):
    # batch workers are daemonic, and a daemonic process may not start processes
    import multiprocessing

    path = scene_file(tmp_path, phantom_file)
    ctx = multiprocessing.get_context("fork")
    queue = ctx.Queue()
    worker = ctx.Process(target=_build_in_daemon, args=(path, queue), daemon=True)
    worker.start()
    workers, faces = queue.get(timeout=300)
    worker.join(60)
    assert worker.exitcode == 0 and workers == 1
    assert faces == build_scene(load_scene(path), progress=False, use_cache=False).face_count()


def test_the_command_lines_stop_watchdog_does_not_keep_the_build_on_one_core():
    # the CLI runs every command inside stop_on_signals, whose watchdog thread waits in
    # select(): the build may still fork its workers beside it, but not beside other threads
    import subprocess
    import sys

    from conftest import subprocess_env

    code = """
import threading
from pystipple.files.signals import stop_on_signals
from pystipple.surfaces.jobs import fork_is_safe
print(fork_is_safe())
with stop_on_signals("test"):
    print(fork_is_safe())
    other = threading.Event()
    thread = threading.Thread(target=other.wait)
    thread.start()
    print(fork_is_safe())
    other.set()
    thread.join()
    import time
    for _ in range(200):  # the OS thread ends a moment after join() returns
        if fork_is_safe():
            break
        time.sleep(0.01)
    print(fork_is_safe())
    # a worker's signals must not reach the parent's watchdog through its wake-up pipe
    import signal
    from pystipple.surfaces.jobs import JobPool
    with JobPool(2) as pool:
        print(pool._pool.submit(signal.set_wakeup_fd, -1).result())
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         env=subprocess_env(OPENBLAS_NUM_THREADS="1"), check=True)
    assert out.stdout.split() == ["True", "True", "False", "True", "-1"]


LOOKS = """
[[structure]]
name = "liver"
volume = "seg"
label = "liver"
lines = { silhouette = true, width = 2 }
tone = { ao = 0.5, depth = 0.3 }
filters = { smooth = "taubin", smooth_iterations = 10 }

[[structure]]
name = "kidneys"
volume = "seg"
label = ["kidney_left", "kidney_right"]
lines = { silhouette = true, suggestive = true }
"""


def test_lines_and_tone_terms_are_made_with_the_surface_and_kept(tmp_path, phantom_file,
                                                                  window):
    from pystipple.render.tone import precompute
    from pystipple.scene import scene_to_renderer

    path = tmp_path / "looks.toml"
    path.write_text(f'[volumes.seg]\nsource = "{phantom_file}"\n' + LOOKS)
    cache = SurfaceCache(tmp_path / "cache")
    cold = build_scene(load_scene(path), cache=cache, progress=False, workers=2)
    liver, kidneys = cold.built
    assert cold.stages.terms > 0
    assert liver.terms.lines is not None and liver.terms.occlusion is not None
    assert liver.terms.curvature is None and "tensors" not in liver.terms.lines
    assert "tensors" in kidneys.terms.lines and kidneys.terms.occlusion is None
    warm = build_scene(load_scene(path), cache=cache, progress=False)
    assert warm.stages.terms == 0.0 and warm.stages.from_cache == 2
    for a, b in zip(cold.built, warm.built):
        assert sorted(a.terms.lines) == sorted(b.terms.lines)
        assert all(np.array_equal(a.terms.lines[k], b.terms.lines[k]) for k in a.terms.lines)

    def picture(scene):
        renderer = scene_to_renderer(scene)
        precompute(renderer.actors)
        renderer.camera.azimuth(30.0)
        return window.render(renderer)

    kept = picture(warm)
    assert np.count_nonzero(kept[..., :3].max(axis=-1) < 60) > 50  # the outlines are drawn
    for b in warm.built:
        b.terms = None  # the mapper makes them itself, as before
    assert np.array_equal(picture(warm), kept)
    # a new look needs curvature: made for the kept surface, and kept from then on
    path.write_text(path.read_text().replace("ao = 0.5,", "ao = 0.5, curvature = 0.4,"))
    again = build_scene(load_scene(path), cache=cache, progress=False)
    assert again.stages.terms > 0 and again.stages.built == 0
    assert again.built[0].terms.curvature is not None
    assert again.built[0].terms.occlusion.tobytes() == liver.terms.occlusion.tobytes()
    last = build_scene(load_scene(path), cache=cache, progress=False)
    assert last.stages.terms == 0.0 and last.built[0].terms.curvature is not None


def test_workers_leave_their_arrays_in_the_cache_and_a_vanished_entry_is_made_here(
        tmp_path, phantom_file):
    path = scene_file(tmp_path, phantom_file)
    fresh = build_scene(load_scene(path), progress=False, use_cache=False, workers=1)

    class Forgetful(SurfaceCache):
        def read_surface(self, key, name="mesh", source=None):
            self.asked = getattr(self, "asked", 0) + 1
            return None  # as if the cache had been cleared since the worker stored it

    for cache in (SurfaceCache(tmp_path / "a"), Forgetful(tmp_path / "b")):
        scene = build_scene(load_scene(path), cache=cache, progress=False, workers=2)
        # (the one made here finds the entry the worker stored, which read_surface denied)
        assert scene.stages.workers == 2 and scene.stages.built + scene.stages.from_cache == 4
        for a, b in zip(fresh.built, scene.built):
            if a.visible:
                assert all(np.array_equal(x, y) for x, y in zip(arrays(a), arrays(b)))
    assert cache.asked == 4
