"""Batch throughput: 1 against 2 local workers, and a Dask LocalCluster against the local pool.

    python -m bench.batch --out bench/results            # 8 meshes of 100,000 triangles
    python -m bench.batch --cases 2 --faces 2000 --repeats 1 --out /some/tmp   # smoke run
    python -m bench.batch --command --out bench/results  # whole commands, start-up included

``--command`` times the whole ``pystipple batch`` command as a user runs it
(interpreter, imports, worker start-up, 16 spheres of 81920 triangles at
512 px by default), 1 and 2 workers, with workers forked from the preloaded
fork server (started before the command builds its parser, as pystipple
does) and, for comparison, spawned; the modes take turns, best of
``--repeats``; writes batch_command.json.

Each mode renders the same cases into its own folder (outputs compared by
hash: they must be identical).  The pool is started before the clock runs
(its start is timed apart), so the figure is the steady throughput a long
study sees.  Modes take turns over ``--repeats`` rounds; the median is
reported.  On a shared machine the numbers are noisy: the JSON records the
CPU model and the load average before and after.
"""

import argparse
import hashlib
import json
import os
import statistics
import tempfile
import time
from pathlib import Path


def make_cases(folder, count, faces):
    """``count`` tori of about ``faces`` triangles each, differently proportioned."""
    import trimesh

    minor = max(3, int(round((faces / 2 / 1.25) ** 0.5)))
    major = max(3, int(round(faces / 2 / minor)))
    paths = []
    for k in range(count):
        mesh = trimesh.creation.torus(1.0, 0.25 + 0.05 * k, major_sections=major,
                                      minor_sections=minor)
        path = Path(folder) / f"torus{k:02d}.ply"
        mesh.export(path)
        paths.append(path)
    return paths, 2 * major * minor


def run_mode(name, make_pool, cases, out_root, round_index):
    from pystipple.batch.run import run_batch

    out = Path(out_root) / f"{name}_{round_index}"
    t0 = time.perf_counter()
    pool = make_pool()
    try:
        warm = run_batch(cases[:2], Path(out_root) / f"warm_{name}_{round_index}", pool,
                         progress=False)  # starts both workers of a local pool
        started = time.perf_counter()
        rows = run_batch(cases, out, pool, progress=False, force=True)
        seconds = time.perf_counter() - started
    finally:
        pool.close()
    failed = [r for r in rows + warm if r["status"] != "done"]
    if failed:
        raise SystemExit(f"{name}: {failed[0]['input']}: {failed[0]['message']}")
    digests = {Path(r["output"]).name: hashlib.sha256(Path(r["output"]).read_bytes()).hexdigest()
               for r in rows}
    return {"seconds": seconds, "start_seconds": started - t0,
            "case_seconds": [r["seconds"] for r in rows],
            "workers": sorted({r["worker"] for r in rows})}, digests


def build_parser(parser=None):
    parser = parser or argparse.ArgumentParser(prog="python -m bench.batch",
                                               description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=8, help="meshes to render (default 8)")
    parser.add_argument("--faces", type=int, default=100_000,
                        help="triangles per mesh (default 100000)")
    parser.add_argument("--size", type=int, default=256, help="image edge in pixels (default 256)")
    parser.add_argument("--repeats", type=int, default=3, help="rounds per mode (default 3)")
    parser.add_argument("--no-dask", action="store_true", help="skip the LocalCluster mode")
    parser.add_argument("--out", required=True, help="folder for batch.json")
    parser.add_argument("--command", action="store_true",
                        help="time whole pystipple batch commands, start-up included (16 spheres "
                             "of 81920 triangles at 512 px unless --cases/--size/--subdivisions "
                             "say)")
    parser.add_argument("--subdivisions", type=int, default=6,
                        help="--command: the spheres' icosphere subdivisions (default 6: 81920 "
                             "triangles; 7: 327680, cases of about a third of a second)")
    return parser


def main(argv=None):
    return run(build_parser().parse_args(argv))


def run(args):
    if args.command:
        return run_commands(args)
    from bench.timing import cpu_model
    from pystipple.batch.cases import cases_from_inputs
    from pystipple.batch.local_pool import LocalPool
    from pystipple.scene.options import RenderOptions

    modes = {"local_1": lambda: LocalPool(1), "local_2": lambda: LocalPool(2)}
    cluster = None
    if not args.no_dask:
        from pystipple.batch.dask_pool import DaskPool, local_cluster

        cluster = local_cluster(2)
        modes["dask_2"] = lambda: _OpenDask(DaskPool(cluster.scheduler_address))
    load_before = os.getloadavg()
    results = {name: [] for name in modes}
    digests = {}
    try:
        with tempfile.TemporaryDirectory(prefix="bench_batch_") as tmp:
            paths, faces = make_cases(tmp, args.cases, args.faces)
            cases = cases_from_inputs(paths, RenderOptions(size=(args.size, args.size)))
            for r in range(args.repeats):
                for name, make_pool in modes.items():
                    timing, digest = run_mode(name, make_pool, cases, tmp, r)
                    results[name].append(timing)
                    digests.setdefault(name, digest)
                    print(f"round {r} {name}: {timing['seconds']:.2f} s", flush=True)
    finally:
        if cluster is not None:
            cluster.close()
    median = {name: statistics.median(t["seconds"] for t in runs) for name, runs in results.items()}
    report = {
        "machine": {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
                    "load_before": load_before, "load_after": os.getloadavg()},
        "cases": args.cases, "faces_per_case": faces, "size": args.size, "repeats": args.repeats,
        "median_seconds": median,
        "per_case_seconds_1_worker": statistics.median(
            s for t in results["local_1"] for s in t["case_seconds"]),
        "speedup_2_vs_1": median["local_1"] / median["local_2"],
        "outputs_identical_across_modes": len({json.dumps(d, sort_keys=True)
                                               for d in digests.values()}) == 1,
        "runs": results,
    }
    if "dask_2" in median:
        report["dask_vs_local_2"] = median["dask_2"] / median["local_2"]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "batch.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "runs"}, indent=1))
    return 0


# A command line whose workers start as its first argument says: "forkserver" (pystipple's
# way) or "spawn" (each worker imports everything itself), the bench's switch.
_COMMAND = ("import sys; start = sys.argv.pop(1)\n"
            "from pystipple.batch import local_pool\n"
            "local_pool.default_start_method = lambda: start\n"
            "from pystipple.cli import main; sys.exit(main(sys.argv[1:]))")
START_METHODS = ("forkserver", "spawn")


def run_commands(args):
    import subprocess
    import sys

    import trimesh

    from bench.timing import cpu_model

    cases = args.cases if args.cases != 8 else 16
    size = args.size if args.size != 256 else 512
    modes = [(start, workers) for start in START_METHODS for workers in (1, 2)]
    runs = {f"{start}_{workers}": [] for start, workers in modes}
    digests = {}
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="bench_batch_cmd_") as tmp:
        sphere = trimesh.creation.icosphere(args.subdivisions)
        inputs = []
        for k in range(cases):
            path = Path(tmp) / f"sphere{k:02d}.ply"
            sphere.export(path)
            inputs.append(str(path))
        for r in range(args.repeats):
            for start, workers in modes:
                name = f"{start}_{workers}"
                out = Path(tmp) / f"{name}_{r}"
                cmd = [sys.executable, "-c", _COMMAND, start, "batch", *inputs, "--out", str(out),
                       "--workers", str(workers), "--size", str(size), "--no-progress"]
                t0 = time.perf_counter()
                done = subprocess.run(cmd, capture_output=True, text=True)
                seconds = time.perf_counter() - t0
                if done.returncode != 0:
                    raise SystemExit(f"{name}: {done.stderr[-2000:]}")
                rows = json.loads((out / "batch.json").read_text())["cases"]
                runs[name].append({"seconds": seconds,
                                   "case_seconds": [c["seconds"] for c in rows],
                                   "workers": sorted({c["worker"] for c in rows})})
                digests.setdefault(name, {p.name: hashlib.sha256(p.read_bytes()).hexdigest()
                                          for p in sorted(out.glob("*.png"))})
                print(f"round {r} {name}: {seconds:.2f} s", flush=True)
    best = {name: min(t["seconds"] for t in timings) for name, timings in runs.items()}
    report = {
        "machine": {"cpu": cpu_model(), "cpu_count": os.cpu_count(),
                    "load_before": load_before, "load_after": os.getloadavg()},
        "cases": cases, "faces_per_case": len(sphere.faces), "size": size,
        "repeats": args.repeats, "best_seconds": best,
        "per_case_seconds_1_worker": statistics.median(
            s for t in runs["forkserver_1"] for s in t["case_seconds"]),
        "speedup_2_vs_1": best["forkserver_1"] / best["forkserver_2"],
        "speedup_2_vs_1_by_start": {m: best[f"{m}_1"] / best[f"{m}_2"] for m in START_METHODS},
        "outputs_identical_across_modes": len({json.dumps(d, sort_keys=True)
                                               for d in digests.values()}) == 1,
        "runs": runs,
    }
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "batch_command.json").write_text(json.dumps(report, indent=1) + "\n")
    print(json.dumps({k: v for k, v in report.items() if k != "runs"}, indent=1))
    return 0


class _OpenDask:
    """A DaskPool that leaves the cluster running when closed (the bench reuses it)."""

    def __init__(self, pool):
        self.pool = pool

    def run(self, function, tasks):
        return self.pool.run(function, tasks)

    def close(self, force=False):
        self.pool.close()


if __name__ == "__main__":
    raise SystemExit(main())
