"""Progress bars on stderr, one kind for every long step.

Work shorter than about a second shows no bar at all.  On a terminal the bar is redrawn
in place; anywhere else (a log file, a pipe, CI) it prints a plain line now and then,
never a carriage return.
"""

from __future__ import annotations

import functools
import sys
from collections.abc import Iterable
from typing import IO, TYPE_CHECKING, Any

if TYPE_CHECKING:
    from tqdm import tqdm

DELAY_S = 1.0  # a step shorter than this shows nothing
LOG_INTERVAL_S = 15.0  # off a terminal: at most one line per this many seconds


class _Lines:
    """A stream for a bar off a terminal: each redraw becomes one line, blanks dropped."""

    def __init__(self, stream: IO[str]) -> None:
        self.stream = stream
        self.encoding = "ascii"  # plain characters in logs

    def write(self, text: str) -> None:
        line = text.replace("\r", "").strip()
        if line:
            self.stream.write(line + "\n")

    def flush(self) -> None:
        self.stream.flush()


@functools.cache
def _bar_class() -> type[tqdm]:
    from tqdm import tqdm  # start-up: tqdm only when used

    class Bar(tqdm):
        # no monitor thread: the process stays one thread, so workers fork safely
        monitor_interval = 0

        def __init__(self, *args: Any, log: bool = False, **kwargs: Any) -> None:
            self.log = log  # off a terminal: lines now and then
            super().__init__(*args, **kwargs)

        def refresh(self, nolock: bool = False, lock_args: Any = None) -> bool:
            # a new description or postfix draws too: not before the delay, and off a
            # terminal not more often than the interval
            if self.disable:
                return False
            now = self._time()
            if now < getattr(self, "start_t", now) + self.delay:
                return False
            if self.log and now - getattr(self, "last_print_t", -1e9) < self.mininterval:
                return False
            super().refresh(nolock, lock_args)
            self.last_print_t = now
            return True

    return Bar


def progress_bar(iterable: Iterable[Any] | None = None, *, desc: str, unit: str,
                 total: float | None = None, leave: bool = False, disable: bool | None = False,
                 file: IO[str] | None = None, **options: Any) -> tqdm:
    """A tqdm bar that waits ``DELAY_S`` before it shows and writes lines off a terminal.

    Parameters
    ----------
    iterable : iterable, optional
        What to iterate over, as for ``tqdm``.
    desc, unit : str
        The bar's label and the name of one step.
    total : float, optional
        The number of steps (taken from ``iterable`` when it has a length).
    leave : bool
        Whether the finished bar stays on screen.
    disable : bool or None
        True: no bar at all; None: a bar on a terminal only.
    file : text stream, optional
        Where the bar goes (default ``sys.stderr``).
    **options
        Other ``tqdm`` arguments (``initial``, ``bar_format``).

    Returns
    -------
    tqdm
        The bar; use it as tqdm's (``update``, ``set_postfix_str``, ``close``).

    Examples
    --------
    >>> from pystipple.files.progress import progress_bar
    >>> with progress_bar(range(3), desc="cases", unit="case") as bar:
    ...     done = [k for k in bar]
    >>> done
    [0, 1, 2]
    """
    stream = sys.stderr if file is None else file
    terminal = stream is not None and hasattr(stream, "isatty") and stream.isatty()
    Bar = _bar_class()
    off = disable is True or stream is None or (disable is None and not terminal)
    kwargs: dict[str, Any] = {"delay": DELAY_S, "leave": leave, "disable": off}
    if not terminal and stream is not None:
        kwargs.update(file=_Lines(stream), mininterval=LOG_INTERVAL_S, ascii=True, ncols=80)
    else:
        kwargs.update(file=stream)
    return Bar(iterable, desc=desc, unit=unit, total=total, log=not terminal, **kwargs, **options)


__all__ = ["DELAY_S", "LOG_INTERVAL_S", "progress_bar"]
