"""SIGTERM and SIGHUP stop a command as Ctrl-C does: no partial output, workers stopped.

``timeout``, systemd and batch schedulers stop work with SIGTERM; a closed
terminal sends SIGHUP.  Inside ``stop_on_signals`` both raise ``Stopped``
(a KeyboardInterrupt) in the main thread, so every ``atomic_output`` removes
its temporary file and every pool stops its workers on the way out, exactly
as on Ctrl-C; the exit status is 128 + the signal (130, 143, 129).

Python runs a signal handler only between two bytecodes of the main thread,
so a long C call (a GL draw of a big tile, a NumPy pass over a large image,
zlib) would hold the stop back until it returns.  A watchdog thread, woken by
the signal itself (``signal.set_wakeup_fd``), therefore stops the process on
its own when the main thread has not begun to unwind within ``grace_s``
(or has not finished within ``unwind_s``, or at a second signal): it removes
the temporary outputs still being written, stops the child processes
(SIGTERM, then SIGKILL) and exits with the same status and message.

A signal the parent set to be ignored (``nohup``; SIGINT of a background job)
stays ignored.
"""

from __future__ import annotations

import os
import select
import signal
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager

from .atomic import remove_unfinished_outputs

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)
GRACE_S = 2.0  # for the main thread to begin unwinding
UNWIND_S = 10.0  # for it to finish (pools wait up to 5 s for their workers)
CHILD_GRACE_S = 1.0  # for child processes to go after SIGTERM in a hard stop
_CLOSE = b"\0"  # no signal has number 0: tells the watchdog to end


class Stopped(KeyboardInterrupt):
    """SIGTERM or SIGHUP arrived: unwinds like Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def exit_status(exc: BaseException) -> int:
    """128 + the signal that stopped the command (130 for Ctrl-C)."""
    return 128 + int(getattr(exc, "signum", signal.SIGINT))


def describe(signum: int) -> str:
    """``interrupted`` for Ctrl-C, else ``stopped by SIGTERM`` and the like."""
    if signum == signal.SIGINT:
        return "interrupted"
    return f"stopped by {signal.Signals(signum).name}"


def stop_message(exc: BaseException) -> str:
    return describe(int(getattr(exc, "signum", signal.SIGINT)))


@contextmanager
def stop_on_signals(prog: str, grace_s: float = GRACE_S,
                    unwind_s: float = UNWIND_S) -> Iterator[None]:
    """SIGINT, SIGTERM and SIGHUP stop the work inside, with cleanup (see the module text).

    ``prog`` begins the message of a stop the watchdog makes itself
    (``pystipple render: stopped by SIGTERM``).  Outside the main thread this
    does nothing: only the main thread can take signals in Python.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    watch = _Watch(prog, grace_s, unwind_s)
    previous = {}
    for signum in STOP_SIGNALS:
        current = signal.getsignal(signum)
        if current is not signal.SIG_IGN:
            previous[signum] = current
    if not previous:
        yield
        return
    watch.signals = tuple(previous)
    old_fd = signal.set_wakeup_fd(watch.write_fd, warn_on_full_buffer=False)
    try:
        for signum in previous:
            signal.signal(signum, watch.handler)
        watch.start()
        yield
    finally:
        watch.closing = True  # a signal from here on finds the work done
        for signum, handler in previous.items():
            signal.signal(signum, handler if handler is not None else signal.SIG_DFL)
        signal.set_wakeup_fd(old_fd)
        watch.close()


class _Watch:
    def __init__(self, prog, grace_s, unwind_s):
        self.prog, self.grace_s, self.unwind_s = prog, float(grace_s), float(unwind_s)
        self.read_fd, self.write_fd = os.pipe()
        os.set_blocking(self.write_fd, False)  # set_wakeup_fd needs it
        self.signals = ()
        self.handled = threading.Event()  # the main thread took the first signal
        self.closing = False
        self.thread = None

    def handler(self, signum, frame):
        if self.closing or self.handled.is_set():
            return  # done, or unwinding already: a second signal is the watchdog's
        self.handled.set()
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Stopped(signum)

    def start(self):
        self.thread = threading.Thread(target=self._run, name="pystipple-stop-watch",
                                       daemon=True)
        # it waits in select() on its own pipe and holds no lock, so forking beside it
        # copies nothing half-held (``surfaces.jobs.fork_is_safe`` reads this mark)
        self.thread.fork_safe = True
        self.thread.start()

    def close(self):
        try:
            os.write(self.write_fd, _CLOSE)
        except OSError:
            pass
        if self.thread is not None:
            self.thread.join(5.0)
        os.close(self.read_fd)
        os.close(self.write_fd)

    def _run(self):
        first, since, count = None, None, 0
        while True:
            timeout = None
            if first is not None:
                limit = self.unwind_s if self.handled.is_set() else self.grace_s
                timeout = since + limit - time.monotonic()
                if timeout <= 0:
                    return self._hard_stop(first)
            ready, _, _ = select.select([self.read_fd], [], [], timeout)
            if not ready:
                continue  # time is up, or the main thread began unwinding meanwhile
            data = os.read(self.read_fd, 256)
            if self.closing or _CLOSE[0] in data:
                return
            for signum in data:
                if signum in self.signals:
                    count += 1
                    if first is None:
                        first, since = signum, time.monotonic()
            if count >= 2:
                return self._hard_stop(first)

    def _hard_stop(self, signum):
        if self.closing:
            return
        remove_unfinished_outputs()
        stop_children()
        remove_unfinished_outputs()  # one may have begun meanwhile
        try:
            os.write(sys.stderr.fileno(), f"{self.prog}: {describe(signum)}\n".encode())
        except (OSError, ValueError):
            pass
        os._exit(128 + signum)


def descendants(pid: int | None = None) -> list[int]:
    """Process ids of every descendant of ``pid`` (this process), from /proc."""
    pid = os.getpid() if pid is None else int(pid)
    parents: dict[int, list[int]] = {}
    try:
        entries = os.listdir("/proc")
    except OSError:
        return []
    for name in entries:
        if not name.isdigit():
            continue
        try:
            with open(f"/proc/{name}/stat", "rb") as fh:
                fields = fh.read().rsplit(b")", 1)[1].split()
        except (OSError, IndexError):
            continue
        parents.setdefault(int(fields[1]), []).append(int(name))
    found, todo = [], [pid]
    while todo:
        for child in parents.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def stop_children(grace_s: float = CHILD_GRACE_S) -> None:
    """SIGTERM every descendant process (workers, fork servers, encoders), then SIGKILL."""
    pids = descendants()
    for pid in pids:
        _kill(pid, signal.SIGTERM)
    deadline = time.monotonic() + grace_s
    while time.monotonic() < deadline and any(_running(pid) for pid in pids):
        time.sleep(0.05)
    for pid in pids:
        if _running(pid):
            _kill(pid, signal.SIGKILL)


def _kill(pid, signum):
    try:
        os.kill(pid, signum)
    except OSError:
        pass


def _running(pid):
    """Alive and not a zombie (a zombie child has exited; its parent has not reaped it)."""
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[0] != b"Z"
    except (OSError, IndexError):
        return False
