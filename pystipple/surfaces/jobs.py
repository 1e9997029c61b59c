"""Building many surfaces: one job per structure, here or on worker processes.

A job holds what a structure's surface is made from (its ``SurfaceField``,
the region of the volume it needs) and does the rest: marching cubes, the
largest component, smoothing, decimation, the mapper's preparation and the
view-independent terms its lines and tone need, then stores the result in the
surface cache under the entry's lock.  A job may instead hold a kept surface
whose entry lacks terms its look now needs: it makes those and stores the
entry again.  Neither
scikit-image's marching cubes nor pymeshlab's filters let two threads run at
once (pymeshlab crashes), so the cores are used by processes.  Workers are
forked: only the job's region travels to them, the volume stays in the parent,
and at most ``2 x workers`` regions exist at once, so memory stays bounded.
Seconds are counted per stage in the process that spends them.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..errors import InputError
from ..geometry.surface_terms import SurfaceTerms, WantedTerms
from .extraction import SurfaceField, march
if TYPE_CHECKING:
    from pathlib import Path

    from ..geometry.draw_preparation import DrawPreparation
    from ..geometry.mesh import Mesh

STAGES = ("read", "extract", "smooth", "decimate", "prepare", "terms", "cache")


@dataclass(frozen=True, eq=False)
class SurfaceJob:
    """One structure's surface: ``surface`` over a volume mapped by ``index_to_world``;
    ``where`` names the structure in errors, ``source`` the volume; ``key``/``cache_folder``:
    the surface-cache entry (None: not cached); ``terms``: what the structure's lines
    and tone need made with it (``prepare`` must be on)."""

    name: str
    where: str
    source: str
    surface: SurfaceField
    index_to_world: np.ndarray
    mirrored: bool
    filters: dict
    largest_component: bool = False
    key: str | None = None
    cache_folder: str | None = None
    prepare: bool = True
    terms: WantedTerms = WantedTerms()
    send_back: bool = True

    def __post_init__(self):
        m = np.asarray(self.index_to_world)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise InputError("expected a finite 4x4 matrix", self.where, "index_to_world")
        if self.terms and not self.prepare:
            raise InputError("terms are made with the preparation", self.where, "terms")


@dataclass(frozen=True, eq=False)
class TermsJob:
    """The missing ``terms`` of a kept surface (``mesh``, ``prepared``, ``have``), stored
    in its entry ``key`` under ``cache_folder`` with them (None: not stored); a
    ``prepared`` of None (kept by older code) is made again first."""

    name: str
    mesh: Mesh | None
    prepared: DrawPreparation | None
    have: SurfaceTerms | None
    terms: WantedTerms
    key: str | None = None
    cache_folder: str | None = None
    send_back: bool = True


@dataclass
class JobResult:
    """What a job made; with ``in_cache`` the arrays stayed in the job's cache entry (a
    worker's result travels by pickle: the caller maps the entry instead, at no cost)."""

    mesh: Mesh | None
    prepared: DrawPreparation | None
    seconds: dict = field(default_factory=dict)
    from_cache: bool = False
    terms: SurfaceTerms | None = None
    in_cache: bool = False


def filtered(mesh: Mesh, filters: dict[str, Any], largest: bool, where: str,
             seconds: dict[str, float]) -> Mesh:
    """``mesh`` through the largest component, smoothing and decimation of ``filters``,
    the seconds of each added to ``seconds``."""
    return filtered_known(mesh, filters, largest, where, seconds)[0]


def filtered_known(mesh, filters, largest, where, seconds):
    """``(mesh, what is known of it)``, as ``filtered``; what smoothing found (closedness,
    volume) is passed on so the preparation does not work it out again."""
    known = {}
    if largest:
        from ..geometry.components import largest_component

        start = time.perf_counter()
        mesh = largest_component(mesh)
        seconds["extract"] = seconds.get("extract", 0.0) + time.perf_counter() - start
    if filters["smooth"] != "none":
        from .smoothing import smooth_known

        start = time.perf_counter()
        try:
            mesh, known = smooth_known(mesh, filters["smooth"], filters["smooth_iterations"],
                                       filters["taubin_lambda"], filters["taubin_mu"],
                                       where=where)
        except InputError as exc:
            raise InputError(exc.reason, where, f"filters.{exc.field}") from None
        seconds["smooth"] = seconds.get("smooth", 0.0) + time.perf_counter() - start
    if filters["decimate"]:
        from .decimation import decimate

        start = time.perf_counter()
        mesh = decimate(mesh, filters["decimate"], where=where)
        known = {}
        seconds["decimate"] = seconds.get("decimate", 0.0) + time.perf_counter() - start
    return mesh, known


def read_mesh_surface(path: Path, frame: str, name: str) -> Mesh:
    """A mesh file's surface in the patient frame LPS (``frame``: the file's, ``"LPS"`` or
    ``"RAS"``), named ``name``."""
    from ..geometry.mesh_files import read_mesh

    mesh = read_mesh(path)
    if frame != "LPS":
        from ..geometry.mesh import Mesh
        from ..volumes.orientation import points_to_frame

        # RAS -> LPS is a half turn about z: winding and outward normals stay valid.
        mesh = Mesh(points_to_frame(mesh.vertices, frame), mesh.faces,
                    points_to_frame(mesh.normals, frame), source=mesh.source)
    mesh.name = name
    return mesh


def mesh_file_surface(path: Path, frame: str, name: str, filters: dict[str, Any],
                      largest: bool, where: str, wanted: Any, seconds: dict[str, float]
                      ) -> Any:
    """``(mesh, preparation, terms)`` of a mesh-file structure: read (``read_mesh_surface``),
    filtered, prepared and given the ``wanted`` terms; seconds counted."""
    start = time.perf_counter()
    mesh = read_mesh_surface(path, frame, name)
    seconds["read"] = seconds.get("read", 0.0) + time.perf_counter() - start
    mesh = filtered(mesh, filters, largest, where, seconds)
    mesh.name = name
    prepared = prepared_for_drawing(mesh, seconds)
    return mesh, prepared, terms_for_drawing(mesh, prepared, wanted, seconds)


def prepared_for_drawing(mesh, seconds, known=None):
    from ..geometry.draw_preparation import prepare_for_drawing

    start = time.perf_counter()
    prepared = prepare_for_drawing(mesh, **(known or {}))
    seconds["prepare"] = seconds.get("prepare", 0.0) + time.perf_counter() - start
    return prepared


def terms_for_drawing(mesh, prepared, wanted, seconds, have=None):
    """``wanted`` terms of ``mesh`` not in ``have``, merged with it; seconds counted."""
    from ..geometry.surface_terms import make_terms

    start = time.perf_counter()
    terms = make_terms(mesh, prepared, wanted, have)
    seconds["terms"] = seconds.get("terms", 0.0) + time.perf_counter() - start
    return terms


def run_job(job: SurfaceJob | TermsJob) -> JobResult:
    """Make the job's surface (or read it, if another process stored it meanwhile)."""
    if isinstance(job, TermsJob):
        return run_terms_job(job)
    seconds: dict[str, float] = {}

    def build():
        start = time.perf_counter()
        try:
            mesh = march(job.surface, job.index_to_world, job.mirrored, job.name, job.source)
        except InputError as exc:
            raise InputError(f"{exc.reason} (in {exc.source})", job.where, "label") from None
        seconds["extract"] = seconds.get("extract", 0.0) + time.perf_counter() - start
        mesh, known = filtered_known(mesh, job.filters, job.largest_component, job.where,
                                     seconds)
        mesh.name = job.name
        if not job.prepare:
            return mesh, None, None
        prepared = prepared_for_drawing(mesh, seconds, known)
        return mesh, prepared, terms_for_drawing(mesh, prepared, job.terms, seconds)

    if job.key is None:
        mesh, prepared, terms = build()
        return JobResult(mesh, prepared, seconds, False, terms)
    from .cache import SurfaceCache

    start = time.perf_counter()
    mesh, prepared, terms, hit = SurfaceCache(job.cache_folder).get_or_build_surface(
        job.key, build, name=job.name, source=job.where)
    building = sum(seconds.values())
    seconds["cache"] = seconds.get("cache", 0.0) + time.perf_counter() - start - building
    if not job.send_back:
        return JobResult(None, None, seconds, hit, None, in_cache=True)
    return JobResult(mesh, prepared, seconds, hit, terms)


def run_terms_job(job: TermsJob) -> JobResult:
    seconds: dict[str, float] = {}
    assert job.mesh is not None  # a kept surface: terms are made for a mesh that is there
    prepared = job.prepared
    if prepared is None:  # the kept one was of older code
        prepared = prepared_for_drawing(job.mesh, seconds)
    terms = terms_for_drawing(job.mesh, prepared, job.terms, seconds, job.have)
    if job.key is not None:
        from .cache import SurfaceCache

        start = time.perf_counter()
        SurfaceCache(job.cache_folder).add_terms(job.key, job.mesh, prepared, terms)
        seconds["cache"] = time.perf_counter() - start
    if job.key is not None and not job.send_back:
        return JobResult(None, None, seconds, True, None, in_cache=True)
    # the caller has the mesh (and its preparation, unless it was made here)
    return JobResult(None, None if job.prepared is not None else prepared, seconds, True,
                     terms)


def _worker_setup():
    # each worker has one core: libraries with thread pools must not spread out
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"
    # a signal to a worker must not wake the parent's stop watchdog (files.signals): its
    # wake-up pipe came with the fork
    import signal

    signal.set_wakeup_fd(-1)


def fork_is_safe() -> bool:
    """True when this process runs one thread (Linux tells), not counting Python threads
    marked ``fork_safe`` (the command line's stop watchdog, idle in ``select``): forking it
    copies no lock that another thread holds.  A GL context's rasteriser threads, or
    OpenBLAS's pool, make it False."""
    try:
        tasks = {int(t) for t in os.listdir("/proc/self/task")}
    except (OSError, ValueError):
        return False
    quiet = {t.native_id for t in threading.enumerate() if getattr(t, "fork_safe", False)}
    return len(tasks - quiet) == 1


class JobPool:
    """Runs jobs here (``workers`` <= 1) or on that many forked worker processes.

    The workers are forked when the pool is made, before the caller starts
    threads of its own (a progress bar's monitor): forking copies only the
    calling thread, and no lock another thread might hold.
    """

    def __init__(self, workers: int = 1):
        # a daemonic process (a batch worker) may not have children: it builds here
        self.workers = 1 if multiprocessing.current_process().daemon else max(1, int(workers))
        self._pool = None
        if self.workers > 1:
            self._pool = ProcessPoolExecutor(max_workers=self.workers, initializer=_worker_setup,
                                             mp_context=multiprocessing.get_context("fork"))
            self._pool.submit(int).result()  # forks the workers now

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def close(self):
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None

    def run(self, jobs: Iterable[SurfaceJob | TermsJob]) -> Iterator[tuple[int, JobResult]]:
        """``(index, result)`` of each job as it finishes; ``jobs`` is taken lazily, at most
        two per worker in flight.  An error in a job stops the rest and is raised here."""
        numbered = enumerate(jobs)
        if self._pool is None:
            for index, job in numbered:
                yield index, run_job(job)
            return
        pending = {}

        def submit():
            for index, job in numbered:
                pending[self._pool.submit(run_job, job)] = index
                return True
            return False

        try:
            while len(pending) < 2 * self.workers and submit():
                pass
            while pending:
                finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    index = pending.pop(future)
                    result = future.result()  # raises the job's error
                    submit()
                    yield index, result
        finally:
            for future in pending:
                future.cancel()
