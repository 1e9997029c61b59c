"""CPU workers that run beside drawing: a service, owned and stopped by whoever draws.

A window's context owns one ``LineWorker``: the thread that works out line
segments while the GL calls of the surfaces run (llvmpipe keeps one core busy
with its vertex stage; NumPy and GL release the GIL, so a second core takes
the segments).  GL resources hold GL objects only.
"""

from __future__ import annotations

from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor
from typing import Any, TypeVar

T = TypeVar("T")


class LineWorker:
    """One worker thread, started on first use and stopped by ``shutdown`` (idempotent;
    a later ``submit`` starts it again)."""

    def __init__(self, name: str = "pystipple-lines") -> None:
        self.name = name
        self._pool: ThreadPoolExecutor | None = None

    def submit(self, function: Callable[..., T], *args: Any, **kwargs: Any) -> Future[T]:
        """Run ``function(*args, **kwargs)`` on the worker thread."""
        if self._pool is None:
            self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix=self.name)
        return self._pool.submit(function, *args, **kwargs)

    @property
    def running(self) -> bool:
        return self._pool is not None

    def shutdown(self) -> None:
        """Wait for the submitted work, then stop the thread."""
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
