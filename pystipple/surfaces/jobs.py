"""Building many surfaces: one job per structure, here or on worker processes.

A job holds what a structure's surface is made from (its ``SurfaceField``,
the region of the volume it needs) and does the rest: marching cubes, the
largest component, smoothing, decimation and the mapper's preparation, then
stores the result in the surface cache under the entry's lock.  Neither
scikit-image's marching cubes nor pymeshlab's filters let two threads run at
once (pymeshlab crashes), so the cores are used by processes.  Workers are
forked: only the job's region travels to them, the volume stays in the parent,
and at most ``2 x workers`` regions exist at once, so memory stays bounded.
Seconds are counted per stage in the process that spends them.
"""

from __future__ import annotations

import os
import time
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from ..errors import InputError
from .extraction import SurfaceField, march

if TYPE_CHECKING:
    from ..geometry.draw_preparation import DrawPreparation
    from ..geometry.mesh import Mesh

STAGES = ("read", "extract", "smooth", "decimate", "prepare", "cache")


@dataclass(frozen=True, eq=False)
class SurfaceJob:
    """One structure's surface: ``surface`` over a volume mapped by ``index_to_world``;
    ``where`` names the structure in errors, ``source`` the volume; ``key``/``cache_folder``:
    the surface-cache entry (None: not cached)."""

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

    def __post_init__(self):
        m = np.asarray(self.index_to_world)
        if m.shape != (4, 4) or not np.all(np.isfinite(m)):
            raise InputError("expected a finite 4x4 matrix", self.where, "index_to_world")


@dataclass
class JobResult:
    mesh: Mesh
    prepared: DrawPreparation | None
    seconds: dict = field(default_factory=dict)
    from_cache: bool = False


def filtered(mesh, filters, largest, where, seconds):
    """``mesh`` through the largest component, smoothing and decimation of ``filters``,
    the seconds of each added to ``seconds``."""
    if largest:
        from ..geometry.components import largest_component

        start = time.perf_counter()
        mesh = largest_component(mesh)
        seconds["extract"] = seconds.get("extract", 0.0) + time.perf_counter() - start
    if filters["smooth"] != "none":
        from .smoothing import smooth

        start = time.perf_counter()
        try:
            mesh = smooth(mesh, filters["smooth"], filters["smooth_iterations"],
                          filters["taubin_lambda"], filters["taubin_mu"], where=where)
        except InputError as exc:
            raise InputError(exc.reason, where, f"filters.{exc.field}") from None
        seconds["smooth"] = seconds.get("smooth", 0.0) + time.perf_counter() - start
    if filters["decimate"]:
        from .decimation import decimate

        start = time.perf_counter()
        mesh = decimate(mesh, filters["decimate"], where=where)
        seconds["decimate"] = seconds.get("decimate", 0.0) + time.perf_counter() - start
    return mesh


def prepared_for_drawing(mesh, seconds):
    from ..geometry.draw_preparation import prepare_for_drawing

    start = time.perf_counter()
    prepared = prepare_for_drawing(mesh)
    seconds["prepare"] = seconds.get("prepare", 0.0) + time.perf_counter() - start
    return prepared


def run_job(job: SurfaceJob) -> JobResult:
    """Make the job's surface (or read it, if another process stored it meanwhile)."""
    seconds = {}

    def build():
        start = time.perf_counter()
        try:
            mesh = march(job.surface, job.index_to_world, job.mirrored, job.name, job.source)
        except InputError as exc:
            raise InputError(f"{exc.reason} (in {exc.source})", job.where, "label") from None
        seconds["extract"] = seconds.get("extract", 0.0) + time.perf_counter() - start
        mesh = filtered(mesh, job.filters, job.largest_component, job.where, seconds)
        mesh.name = job.name
        return mesh, prepared_for_drawing(mesh, seconds) if job.prepare else None

    if job.key is None:
        mesh, prepared = build()
        return JobResult(mesh, prepared, seconds, False)
    from .cache import SurfaceCache

    start = time.perf_counter()
    mesh, prepared, hit = SurfaceCache(job.cache_folder).get_or_build_surface(
        job.key, build, name=job.name, source=job.where)
    building = sum(seconds.values())
    seconds["cache"] = seconds.get("cache", 0.0) + time.perf_counter() - start - building
    return JobResult(mesh, prepared, seconds, hit)


def _worker_setup():
    # each worker has one core: libraries with thread pools must not spread out
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"


def fork_is_safe() -> bool:
    """True when this process runs one thread (Linux tells): forking it copies no lock that
    another thread holds.  A GL context's rasteriser threads, for one, make it False."""
    try:
        return len(os.listdir("/proc/self/task")) == 1
    except OSError:
        return False


class JobPool:
    """Runs jobs here (``workers`` <= 1) or on that many forked worker processes.

    The workers are forked when the pool is made, before the caller starts
    threads of its own (a progress bar's monitor): forking copies only the
    calling thread, and no lock another thread might hold.
    """

    def __init__(self, workers: int = 1):
        import multiprocessing

        # a daemonic process (a batch worker) may not have children: it builds here
        self.workers = 1 if multiprocessing.current_process().daemon else max(1, int(workers))
        self._pool = None
        if self.workers > 1:
            from concurrent.futures import ProcessPoolExecutor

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

    def run(self, jobs: Iterable[SurfaceJob]) -> Iterator[tuple[int, JobResult]]:
        """``(index, result)`` of each job as it finishes; ``jobs`` is taken lazily, at most
        two per worker in flight.  An error in a job stops the rest and is raised here."""
        numbered = enumerate(jobs)
        if self._pool is None:
            for index, job in numbered:
                yield index, run_job(job)
            return
        from concurrent.futures import FIRST_COMPLETED, wait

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
