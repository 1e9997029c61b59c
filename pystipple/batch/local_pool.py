"""A pool of worker processes on this machine, one task per worker at a time.

Workers are forked from a fork server that has imported what they need
(``preload``: NumPy, Pillow, pystipple; not trimesh or OpenGL), so a worker
is ready in milliseconds instead of importing for most of a second.  The server's own
import is then the one start-up cost, and ``pystipple batch`` starts it before
it even builds its parser, so that it overlaps the command's own start: on
small cases start-up is what separates 2 workers from twice 1.  Without a
fork server (``start_method="spawn"``) each worker imports everything itself.

Each worker has its own pipe to the client: no lock is shared between
workers, so one killed mid-message cannot stall the others, and the pool
knows which case a dead worker held.  That case is retried once on a fresh
worker, then reported failed.  Workers ignore Ctrl-C; the client stops them
(SIGTERM, then SIGKILL) and joins every one, and a worker whose client is
gone sees its pipe close and exits, so none is left behind.  Nothing here
opens a network socket.
"""

import multiprocessing
import os
import signal
from collections import deque
from multiprocessing import forkserver
from multiprocessing.connection import wait

from ..machine import usable_cores

RETRIES = 1  # a case whose worker died is tried this many more times
STOP_GRACE_S = 5.0
PRELOAD = "pystipple.batch.preload"


def default_start_method():
    return "forkserver" if "forkserver" in multiprocessing.get_all_start_methods() else "spawn"


def start_fork_server():
    """Start the fork server now, with its preload, so that it imports while the caller goes
    on (``pystipple batch`` building its parser and reading its cases); a LocalPool made
    later forks its workers from it.  A server already running is kept as it is."""
    if default_start_method() != "forkserver":
        return
    multiprocessing.get_context("forkserver").set_forkserver_preload([PRELOAD])
    forkserver.ensure_running()


def _worker_main(conn, rasteriser_threads=None, environ=None):
    # The client decides when to stop: Ctrl-C and a closed terminal reach the whole
    # process group, and the client then stops its workers itself.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGHUP, signal.SIG_IGN)
    if environ is not None:  # the client's now, not the fork server's from its start
        os.environ.clear()
        os.environ.update(environ)
    if rasteriser_threads is not None:  # before any context: llvmpipe reads it once
        os.environ["LP_NUM_THREADS"] = str(rasteriser_threads)

    def stop(signum, frame):
        raise SystemExit(128 + signum)  # unwinds atomic writes (cache entries) cleanly

    signal.signal(signal.SIGTERM, stop)
    from .tasks import quiet_worker

    quiet_worker()
    while True:
        try:
            item = conn.recv()
        except (EOFError, OSError):  # the client is gone
            return
        if item is None:
            return
        task_id, function, args = item
        conn.send((task_id, function(*args)))


def rasteriser_threads(workers):
    """llvmpipe threads per worker: the cores shared out, unless LP_NUM_THREADS says.

    Each llvmpipe context starts one rasteriser thread per core; with several
    workers on one machine those threads only contend for the same cores.
    """
    if workers <= 1 or os.environ.get("LP_NUM_THREADS"):
        return None
    return max(1, usable_cores() // workers)


class _Worker:
    def __init__(self, ctx, threads=None):
        self.conn, child = ctx.Pipe()
        self.process = ctx.Process(target=_worker_main, args=(child, threads, dict(os.environ)),
                                   daemon=True)
        self.process.start()
        child.close()  # only the worker holds that end: its death closes the pipe
        self.task = None  # (task_id, args, attempts) while it works


class LocalPool:
    """``workers`` processes; ``run(function, arg_tuples)`` yields (index, result).

    ``start_method``: "forkserver" (the default where there is one) or "spawn".
    """

    def __init__(self, workers, start_method=None):
        self.workers = int(workers)
        self.start_method = start_method or default_start_method()
        self._ctx = multiprocessing.get_context(self.start_method)
        self._procs = []
        if self.start_method == "forkserver":
            start_fork_server()  # it imports while this process goes on

    def describe(self):
        return f"{self.workers} local worker process{'es' if self.workers != 1 else ''}"

    def run(self, function, arg_tuples):
        pending = deque((k, args, 0) for k, args in enumerate(arg_tuples))
        total, finished = len(pending), 0
        try:
            while finished < total:
                while len(self._procs) < min(self.workers, total - finished):
                    self._procs.append(_Worker(self._ctx, rasteriser_threads(self.workers)))
                for worker in self._procs:
                    if worker.task is None and pending:
                        worker.task = pending.popleft()
                        task_id, args, _ = worker.task
                        worker.conn.send((task_id, function, args))
                ready = set(wait([w.conn for w in self._procs] +
                                 [w.process.sentinel for w in self._procs], timeout=1.0))
                for worker in list(self._procs):
                    answer = None
                    if worker.conn in ready:
                        try:
                            answer = worker.conn.recv()
                        except (EOFError, OSError):  # died, perhaps mid-message
                            answer = None
                    if answer is not None:
                        worker.task = None
                        finished += 1
                        yield answer
                    elif worker.conn in ready or worker.process.sentinel in ready:
                        lost = self._lost(worker, pending)
                        if lost is not None:
                            finished += 1
                            yield lost
        except BaseException:
            self.close(force=True)
            raise

    def _lost(self, worker, pending):
        """A worker died: put its task back once; the second time, report it failed."""
        self._procs.remove(worker)
        worker.process.join()
        worker.conn.close()
        if worker.task is None:
            return None
        task_id, args, attempts = worker.task
        if attempts < RETRIES:
            pending.appendleft((task_id, args, attempts + 1))
            return None
        return task_id, {"status": "failed", "seconds": 0.0, "worker": f"pid {worker.process.pid}",
                         "message": f"worker process died ({_exit_text(worker.process.exitcode)}) "
                                    f"{attempts + 1} times on this case"}

    def close(self, force=False):
        """Stop every worker and wait for it; ``force`` does not wait for current tasks."""
        procs, self._procs = self._procs, []
        for worker in procs:
            if force:
                worker.process.terminate()
            else:
                try:
                    worker.conn.send(None)
                except OSError:
                    worker.process.terminate()
        for worker in procs:
            worker.process.join(STOP_GRACE_S if force else None)
            if worker.process.is_alive():
                worker.process.kill()
                worker.process.join()
            worker.conn.close()

    def __enter__(self):
        return self

    def __exit__(self, kind, exc, tb):
        self.close(force=kind is not None)


def _exit_text(code):
    if code is not None and code < 0:
        try:
            return f"signal {signal.Signals(-code).name}"
        except ValueError:
            return f"signal {-code}"
    return f"exit status {code}"
