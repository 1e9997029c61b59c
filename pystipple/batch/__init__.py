"""Many cases and many frames: batch rendering over worker processes or a Dask cluster.

Everything here is GL-free orchestration: ``cases`` turns inputs and
manifests into cases, ``run`` hands them to a pool (``local_pool`` of
spawned processes, or ``dask_pool``) and writes outputs and the summary;
the GL work happens inside workers, in ``tasks``, through ``pystipple.render.gl``.
``frames`` replays an animation's cube levels so its frames can be split.
"""
