"""A pool of spawned worker processes on this machine, one task per worker at a time.

Handing each worker its own task (rather than a shared queue) means the
pool knows which case a worker held when it died: that case is retried
once on a fresh worker, then reported failed.  Workers ignore Ctrl-C; the
client stops them (SIGTERM, then SIGKILL) and joins every one, so none is
left behind.  Nothing here opens a network socket.
"""

import multiprocessing
import queue
import signal
from collections import deque

RETRIES = 1  # a case whose worker died is tried this many more times
STOP_GRACE_S = 5.0


def _worker_main(inbox, outbox):
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the client decides when to stop

    def stop(signum, frame):
        raise SystemExit(128 + signum)  # unwinds atomic writes (cache entries) cleanly

    signal.signal(signal.SIGTERM, stop)
    from .tasks import quiet_worker

    quiet_worker()
    while True:
        item = inbox.get()
        if item is None:
            return
        task_id, function, args = item
        outbox.put((task_id, function(*args)))


class LocalPool:
    """``workers`` spawned processes; ``run(function, arg_tuples)`` yields (index, result)."""

    def __init__(self, workers):
        self.workers = int(workers)
        self._ctx = multiprocessing.get_context("spawn")
        self._outbox = self._ctx.Queue()
        self._procs = []  # [process, inbox, task or None]

    def describe(self):
        return f"{self.workers} local worker process{'es' if self.workers != 1 else ''}"

    def _start_worker(self):
        inbox = self._ctx.Queue()
        proc = self._ctx.Process(target=_worker_main, args=(inbox, self._outbox), daemon=True)
        proc.start()
        slot = [proc, inbox, None]
        self._procs.append(slot)
        return slot

    def run(self, function, arg_tuples):
        pending = deque((k, args, 0) for k, args in enumerate(arg_tuples))
        total, finished, done = len(pending), 0, set()
        try:
            while finished < total:
                while len(self._procs) < min(self.workers, total - finished):
                    self._start_worker()
                for slot in self._procs:
                    if slot[2] is None and pending:
                        slot[2] = pending.popleft()
                        task_id, args, _ = slot[2]
                        slot[1].put((task_id, function, args))
                try:
                    task_id, result = self._outbox.get(timeout=0.2)
                except queue.Empty:
                    for dead in [s for s in self._procs if not s[0].is_alive()]:
                        lost = self._lost(dead, pending)
                        if lost is not None:
                            finished += 1
                            done.add(lost[0])
                            yield lost
                    continue
                for slot in self._procs:
                    if slot[2] is not None and slot[2][0] == task_id:
                        slot[2] = None
                if task_id in done:  # a late answer from a worker already given up on
                    continue
                finished += 1
                done.add(task_id)
                yield task_id, result
        except BaseException:
            self.close(force=True)
            raise

    def _lost(self, slot, pending):
        """A worker died: put its task back once; the second time, report it failed."""
        proc, _, task = slot
        self._procs.remove(slot)
        proc.join()
        if task is None:
            return None
        task_id, args, attempts = task
        if attempts < RETRIES:
            pending.appendleft((task_id, args, attempts + 1))
            return None
        return task_id, {"status": "failed", "seconds": 0.0, "worker": f"pid {proc.pid}",
                         "message": f"worker process died ({_exit_text(proc.exitcode)}) "
                                    f"{attempts + 1} times on this case"}

    def close(self, force=False):
        """Stop every worker and wait for it; ``force`` does not wait for current tasks."""
        procs, self._procs = self._procs, []
        for proc, inbox, _ in procs:
            if force:
                proc.terminate()
            else:
                try:
                    inbox.put(None)
                except (OSError, ValueError):
                    proc.terminate()
        for proc, inbox, _ in procs:
            proc.join(STOP_GRACE_S if force else None)
            if proc.is_alive():
                proc.kill()
                proc.join()
            inbox.close()
            inbox.join_thread()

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
