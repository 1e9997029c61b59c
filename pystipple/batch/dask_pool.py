"""The same tasks on a Dask distributed cluster (the ``cluster`` extra).

Inputs reach workers through a shared file system: a task carries the
input's absolute path (and its options), not its content, because a scene
names further files (volumes, meshes) relative to itself.  Results come
back to the client as bytes (PNG) or arrays (frames) and the client writes
them, so workers need no write access to the output folder.

Security is Dask's own: ``Client`` reads TLS certificates from Dask's
configuration (``distributed.comm.tls.*``, e.g. ``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``)
when the address is ``tls://``.  The only cluster pystipple starts itself
(``local_cluster``, used by tests and the bench) listens on 127.0.0.1 and
has no dashboard.  A task whose worker dies is rescheduled by the
scheduler (``distributed.scheduler.allowed-failures``, default 3).
"""

from ..extras import require


def local_cluster(workers=2):
    """A LocalCluster of ``workers`` one-thread processes, listening on loopback only."""
    from .local_pool import rasteriser_threads

    distributed = require("distributed", "a local Dask cluster")
    threads = rasteriser_threads(workers)  # the cores shared out, as the local pool does
    env = {} if threads is None else {"LP_NUM_THREADS": str(threads)}
    return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                    host="127.0.0.1", dashboard_address=None, env=env)


class DaskPool:
    """``run(function, arg_tuples)`` yields (index, result) as tasks finish on the cluster."""

    def __init__(self, address, timeout="20s"):
        distributed = require("distributed", "--scheduler")
        from ..errors import InputError

        try:
            self.client = distributed.Client(address, timeout=timeout)
        except (OSError, TimeoutError, ValueError) as exc:
            raise InputError(f"cannot reach the Dask scheduler ({exc})", address,
                             "--scheduler") from None
        self.address = address

    def describe(self):
        workers = self.client.scheduler_info().get("workers", {})
        return f"Dask cluster {self.address} ({len(workers)} workers)"

    def run(self, function, arg_tuples):
        distributed = require("distributed", "--scheduler")
        from .tasks import one_line

        futures = {}
        for k, args in enumerate(arg_tuples):
            futures[self.client.submit(function, *args, pure=False)] = k
        try:
            for future in distributed.as_completed(futures):
                k = futures[future]
                try:
                    result = future.result()
                except Exception as exc:  # lost more often than the scheduler allows
                    result = {"status": "failed", "seconds": 0.0, "worker": "dask",
                              "message": one_line(f"{type(exc).__name__}: {exc}")}
                future.release()
                yield k, result
        except BaseException:
            self.client.cancel(list(futures))
            raise

    def close(self, force=False):
        self.client.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
