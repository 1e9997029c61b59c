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

from pathlib import Path

from ..extras import require

PROTOCOLS = ("tcp", "tls")
# What a tls:// client needs from Dask's configuration (the key may sit in the cert file).
TLS_SETTINGS = ("distributed.comm.tls.ca-file", "distributed.comm.tls.client.cert")
TLS_KEY = "distributed.comm.tls.client.key"
_TLS_HOW = ("in Dask's configuration (a YAML file in ~/.config/dask/) or as "
            "DASK_DISTRIBUTED__COMM__TLS__CA_FILE, DASK_DISTRIBUTED__COMM__TLS__CLIENT__CERT "
            "and DASK_DISTRIBUTED__COMM__TLS__CLIENT__KEY")


def check_address(address, config=None):
    """The scheduler address as Dask takes it, or a one-line InputError naming what to set.

    ``tcp://HOST:PORT`` or ``tls://HOST:PORT`` (``HOST:PORT`` is tcp); ``tls``
    needs Dask's TLS settings (``config``: ``dask.config``, read by default).
    """
    from ..errors import InputError

    text = str(address).strip()
    protocol, sep, location = text.partition("://")
    if not sep:
        protocol, location = "tcp", text
    if protocol.lower() not in PROTOCOLS:
        raise InputError(f"unknown protocol {protocol + '://'!r}: give tcp://HOST:PORT or "
                         f"tls://HOST:PORT (TLS settings from Dask's configuration)", address,
                         "--scheduler")
    host, colon, port = location.rpartition(":")
    if not colon or not host or not port.isdigit() or not 0 < int(port) < 65536:
        raise InputError(f"no port: give {protocol}://HOST:PORT (a Dask scheduler listens on "
                         f"8786 unless told otherwise)", address, "--scheduler")
    if protocol.lower() == "tls":
        if config is None:
            import dask  # the cluster extra

            config = dask.config
        missing = [k for k in TLS_SETTINGS if not config.get(k, None)]
        if missing and not config.get("distributed.client.security-loader", None):
            raise InputError(f"tls:// needs Dask's TLS settings {TLS_SETTINGS[0]} (the CA "
                             f"certificate) and {TLS_SETTINGS[1]} (this client's certificate; "
                             f"{TLS_KEY} for its key unless the certificate file holds it), "
                             f"{_TLS_HOW}; not set: {', '.join(missing)}", address, "--scheduler")
        for key in TLS_SETTINGS + (TLS_KEY,):
            value = config.get(key, None)
            if value and not Path(value).is_file():
                raise InputError(f"{key} names {value!r}, which is not a file", address,
                                 "--scheduler")
    return text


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

        address = check_address(address)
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
