"""Building a loaded scene's surfaces, from the on-disk cache when it can.

Each volume is read once and its labels' boxes found in one pass; every
structure's surface is then made inside its own box (``surfaces.jobs``), on
worker processes when there is enough to do.  Hidden structures are not
built.  scikit-image, pymeshlab, nibabel or mrcfile are imported only for the
structures that need them.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InputError
from ..suggestions import listed
from .model import BuildStages, BuiltStructure

if TYPE_CHECKING:
    from tqdm import tqdm

    from ..geometry.draw_preparation import DrawPreparation
    from ..geometry.mesh import Mesh
    from ..geometry.surface_terms import SurfaceTerms, WantedTerms
    from ..surfaces.cache import SurfaceCache
    from ..surfaces.jobs import JobResult, SurfaceJob, TermsJob
    from ..volumes.label_boxes import LabelBoxes
    from ..volumes.volume import Volume
    from .model import Scene, StructureSpec

# seconds per build stage ("read", "extract", ...), as the jobs report them
Seconds = dict[str, float]
VolumeLoader = Callable[[str], "Volume"]
BoxesOf = Callable[[str, str], "LabelBoxes"]

# Below this many voxels in all the regions to march, worker processes cost more than
# they save (they start in well under a second, but a small scene builds in less).
PARALLEL_MIN_VOXELS = 4_000_000
# Likewise for the faces of kept surfaces that need their lines' and tone's terms made.
PARALLEL_MIN_FACES = 500_000


def structure_cache_parts(spec: StructureSpec, scene: Scene,
                          memo: dict[Any, Any] | None = None) -> dict[str, Any]:
    """Everything a structure's surface depends on (for the cache key).

    ``memo`` (a dict kept over one build) holds each file's fingerprint, so a
    volume shared by many structures is fingerprinted once.
    """
    # start-up: on the path of every command
    from ..files.cache import file_fingerprint
    from ..files.code_key import code_version
    from ..files.formats import input_format
    from ..surfaces import jobs

    memo = {} if memo is None else memo
    if spec.mesh is not None:
        # the code: what the surface is made by, and the reader the file's format names
        fmt = input_format(spec.mesh, ("mesh",))
        readers = fmt.modules if fmt is not None else ()
        source = {"mesh": file_fingerprint(spec.mesh), "frame": spec.frame}
        code = code_version(jobs.__name__, *readers)
    else:
        assert spec.volume is not None  # a structure has a mesh or a volume
        name = ("volume", spec.volume)
        if name not in memo:
            memo[name] = scene.volumes[spec.volume].fingerprint()
        source = memo[name]  # holds the code that reads the volume
        code = code_version(jobs.__name__)
    return {"source": source, "label": spec.label, "threshold": spec.threshold,
            "largest_component": spec.largest_component, "filters": spec.filters,
            "code": code}


def read_mesh_structure(spec: StructureSpec) -> Mesh:
    """A mesh-file structure's mesh, in the patient frame LPS."""
    from ..surfaces.jobs import read_mesh_surface  # start-up: on the path of every command

    assert spec.mesh is not None  # a mesh-file structure
    return read_mesh_surface(spec.mesh, spec.frame, spec.name)


def structure_field(spec: StructureSpec, volume: Volume, where: str,
                    boxes: LabelBoxes | None = None) -> Any:
    """The region of ``volume`` a structure's marching cubes needs; errors name ``where``."""
    from ..surfaces.extraction import surface_field  # start-up: on the path of every command

    try:
        return surface_field(volume, labels=spec.label, threshold=spec.threshold,
                             step=spec.filters["step"], allow_missing=spec.label_partial,
                             boxes=boxes)
    except InputError as exc:
        field_name = exc.field if exc.field in ("label", "threshold", "step") else (
            "label" if spec.label is not None else "threshold")
        raise InputError(f"{exc.reason} (in {exc.source})", where, field_name) from None


def build_structure(spec: StructureSpec, volume_loader: VolumeLoader | None, where: str,
                    boxes: LabelBoxes | None = None, seconds: Seconds | None = None) -> Mesh:
    """Extract and filter one structure's surface (no cache)."""
    from ..surfaces.jobs import filtered  # start-up: on the path of every command

    seconds = {} if seconds is None else seconds
    start = time.perf_counter()
    if spec.mesh is not None:
        mesh = read_mesh_structure(spec)
        seconds["read"] = seconds.get("read", 0.0) + time.perf_counter() - start
    else:
        from ..surfaces.extraction import march  # start-up: on the path of every command

        assert volume_loader is not None and spec.volume is not None  # a volume's structure
        volume = volume_loader(spec.volume)
        start = time.perf_counter()
        surface = structure_field(spec, volume, where, boxes)
        try:
            mesh = march(surface, volume.index_to_world(), volume.is_mirrored(), spec.name,
                         volume.source or volume.name)
        except InputError as exc:
            raise InputError(f"{exc.reason} (in {exc.source})", where, "label") from None
        seconds["extract"] = seconds.get("extract", 0.0) + time.perf_counter() - start
    mesh = filtered(mesh, spec.filters, spec.largest_component, where, seconds)
    mesh.name = spec.name
    return mesh


def wanted_terms(spec: StructureSpec) -> WantedTerms:
    """The terms a structure's lines and tone need, made with its surface on the workers."""
    from ..geometry.surface_terms import WantedTerms  # start-up: on the path of every command

    lines, tone = spec.property.lines, spec.property.tone
    return WantedTerms(lines=lines is not None,
                       tensors=lines is not None and lines.needs_tensors,
                       occlusion=tone is not None and tone.ao > 0.0,
                       curvature=tone is not None and tone.curvature > 0.0)


def present_labels(volume: Volume, where: str) -> set[int]:
    """The non-zero label ids that occur in ``volume`` (an integer label volume or layers)."""
    from ..volumes.label_boxes import label_boxes  # start-up: on the path of every command

    return set(label_boxes(volume, where).present())


def check_labels(scene: Scene, specs: Iterable[StructureSpec], volume_loader: VolumeLoader,
                 boxes_of: BoxesOf | None = None) -> None:
    """Every label each structure asks for occurs in its volume; checked before any building.

    ``boxes_of(name, where)``: the volume's LabelBoxes (found once per volume).
    """
    present: dict[str, set[int]] = {}
    for spec in specs:
        if spec.label is None:
            continue
        assert spec.volume is not None and not isinstance(spec.label, str)  # ids, of a volume
        where = f"{scene.path}: structure {spec.name!r}"
        if spec.volume not in present:
            present[spec.volume] = (set(boxes_of(spec.volume, where).boxes) if boxes_of
                                    else present_labels(volume_loader(spec.volume), where))
        found = present[spec.volume]
        missing = [i for i in spec.label if i not in found]
        if spec.label_partial and len(missing) < len(spec.label):
            continue  # a range or pattern: the ids that occur are enough
        if not missing:
            continue
        table = scene.volumes[spec.volume].label_table()

        def row(i: int) -> str:
            return f"{i} {table[i].name!r}" if i in table else str(i)

        noun, verb = ("label", "is") if len(missing) == 1 else ("labels", "are")
        tabled = " in the label table but" if all(i in table for i in missing) else ""
        present_rows = listed([row(i) for i in sorted(found)], "labels present",
                              one="label present")
        raise InputError(f"{noun} {', '.join(row(i) for i in missing)} {verb}{tabled} absent "
                         f"from volume {spec.volume!r} ({present_rows})", where, "label")


def build_scene(scene: Scene, cache: SurfaceCache | None = None, progress: bool = True,
                use_cache: bool = True, workers: int | None = None,
                build_hidden: bool = False) -> Scene:
    """The built ``scene``: the surfaces of every visible structure (cached on disk), with
    their mapper's preparation and the terms their lines and tone need, in ``built``
    (hidden structures get ``mesh = None`` unless ``build_hidden``), and ``stages``.
    A kept surface whose entry lacks terms its look now needs gets them made and kept.
    ``scene`` itself is left as it was: the Scene returned is a new, whole one.

    ``workers``: processes to build on; None chooses: the usable cores when the
    regions to march hold at least ``PARALLEL_MIN_VOXELS`` and this process can
    be forked safely (it runs one thread), else 1.

    The steps, in order (``SceneBuild``): look up the cache, check the labels, read
    the mesh files, plan the jobs, run them.
    """
    from ..surfaces.cache import SurfaceCache  # start-up: on the path of every command

    store = (cache if cache is not None else SurfaceCache()) if use_cache else None
    run = SceneBuild(scene, store, build_hidden)
    try:
        if progress and len(run.wanted) > 1:
            run.bar = _bar(len(run.wanted))
        run.look_up_cache()
        run.check_labels()
        run.read_mesh_files()
        run.plan(workers)
        run.run_jobs()
    finally:
        if run.bar is not None:
            run.bar.close()
    return run.scene()


class SceneBuild:
    """One build of a scene's surfaces, as named steps over the state they share: the
    volumes read, their label boxes, the cache keys, each structure's result so far and
    the seconds per stage."""

    def __init__(self, scene: Scene, store: SurfaceCache | None, build_hidden: bool) -> None:
        # circle: it loads pystipple.scene, whose __init__ imports this one
        from .model import BUILD_STAGES

        self.wall = time.perf_counter()
        self.source = scene
        self.store = store
        self.seconds: Seconds = dict.fromkeys(BUILD_STAGES, 0.0)
        self.loaded: dict[str, Volume] = {}
        self.boxes: dict[str, LabelBoxes] = {}
        self.bar: tqdm | None = None
        self.specs = list(scene.structures)
        self.wanted = [i for i, s in enumerate(self.specs) if s.visible or build_hidden]
        self.built = [BuiltStructure(s, None) for s in self.specs]
        self.keys: dict[int, str] = {}
        self.terms = {i: wanted_terms(self.specs[i]) for i in self.wanted}
        self.terms_todo: list[int] = []  # kept surfaces whose entries lack terms
        self.volume_todo: list[int] = []
        self.order: list[int] = []  # volume structures to build, largest first
        self.workers = 1

    # -- what the steps share ----------------------------------------------------------
    def count(self, part: Seconds) -> None:
        for name, value in part.items():
            self.seconds[name] += value

    def stage(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(text, refresh=True)

    def where(self, spec: StructureSpec) -> str:
        return f"{self.source.path}: structure {spec.name!r}"

    def volume(self, name: str) -> Volume:
        """Volume ``name``, read once."""
        if name not in self.loaded:
            self.stage(f"reading {name}")
            start = time.perf_counter()
            try:
                self.loaded[name] = self.source.volumes[name].load()
            except InputError as exc:
                raise InputError(str(exc), f"{self.source.path}: volume {name!r}",
                                 "source") from None
            self.seconds["read"] += time.perf_counter() - start
        return self.loaded[name]

    def boxes_of(self, name: str, where: str) -> LabelBoxes:
        """The label boxes of volume ``name``, found once."""
        if name not in self.boxes:
            volume = self.volume(name)
            self.stage(f"finding the labels of {name}")
            start = time.perf_counter()
            from ..volumes.label_boxes import label_boxes  # start-up: on the path of every command

            try:
                self.boxes[name] = label_boxes(volume, volume.source or volume.name)
            except InputError as exc:
                raise InputError(exc.reason, where, "label") from None
            self.seconds["extract"] += time.perf_counter() - start
        return self.boxes[name]

    def cost(self, i: int) -> int:
        """Voxels structure ``i`` marches (its label's boxes, or its whole volume)."""
        spec = self.specs[i]
        if spec.label is None:
            return int(np.prod(self.volume(_volume_of(spec)).shape))
        return self.boxes_of(_volume_of(spec), self.where(spec)).voxels(spec.label)

    # -- the steps -----------------------------------------------------------------------
    def look_up_cache(self) -> None:
        """Kept surfaces first, so a missing label is reported before any is built."""
        from ..files.cache import cache_key  # start-up: on the path of every command

        if self.store is None:
            return
        memo: dict[Any, Any] = {}
        self.stage("looking up the cache")
        for i in self.wanted:
            start = time.perf_counter()
            spec = self.specs[i]
            self.keys[i] = cache_key(structure_cache_parts(spec, self.source, memo))
            entry = self.store.peek_surface(self.keys[i], name=spec.name,
                                            source=self.where(spec))
            took = time.perf_counter() - start
            self.seconds["cache"] += took
            if entry is not None:
                self.built[i] = BuiltStructure(spec, entry[0], took, True, entry[1], entry[2])
                if self.terms[i].missing_from(entry[2] if entry[1] is not None else None):
                    self.terms_todo.append(i)
                if self.bar is not None:
                    self.bar.update(1)

    def check_labels(self) -> None:
        """Every label the structures still to build name is in its volume."""
        todo = [i for i in self.wanted if self.built[i].mesh is None]
        self.volume_todo = [i for i in todo if self.specs[i].mesh is None]
        label_specs = [self.specs[i] for i in self.volume_todo if self.specs[i].label is not None]
        check_labels(self.source, label_specs, self.volume, self.boxes_of)

    def read_mesh_files(self) -> None:
        """Mesh-file structures: read here, through the cache."""
        for i in self.wanted:
            mesh_file = self.specs[i].mesh
            if self.built[i].mesh is not None or mesh_file is None:
                continue
            self.stage(f"reading {mesh_file.name}")
            self.built[i] = _build_mesh_file(self.specs[i], self.where(self.specs[i]),
                                             self.keys.get(i), self.store, self.count,
                                             self.terms[i])
            if self.bar is not None:
                self.bar.update(1)

    def plan(self, workers: int | None) -> None:
        """The jobs' order (largest first: the last job to finish is a small one) and the
        processes they run on."""
        # start-up: on the path of every command
        from ..machine import usable_cores
        from ..surfaces.jobs import fork_is_safe

        built = self.built
        self.order = sorted(self.volume_todo, key=self.cost, reverse=True)
        self.terms_todo.sort(key=lambda i: faces_of(built[i]), reverse=True)
        jobs = len(self.order) + len(self.terms_todo)
        if workers is None:
            workers = 1
            if jobs > 1 and usable_cores() > 1 and fork_is_safe() \
                    and (sum(self.cost(i) for i in self.order) >= PARALLEL_MIN_VOXELS
                         or sum(faces_of(built[i]) for i in self.terms_todo)
                         >= PARALLEL_MIN_FACES):
                workers = usable_cores()
        self.workers = max(1, min(int(workers), jobs))

    def run_jobs(self) -> None:
        """Make the surfaces (and the kept ones' missing terms) on the planned processes."""
        from ..surfaces.jobs import JobPool  # start-up: on the path of every command

        pool = JobPool(self.workers)  # forks now, while this process runs one thread
        self.workers = pool.workers
        if self.order:
            self.stage(f"extracting on {self.workers} worker{'s' if self.workers > 1 else ''}")
        elif self.terms_todo:
            self.stage("making the lines' and tone's terms")
        with pool:
            jobs = (self.job(n) for n in range(len(self.order) + len(self.terms_todo)))
            for n, result in pool.run(jobs):
                self.count(result.seconds)
                i = self.index(n)
                result = self.received(n, result)
                if n >= len(self.order):  # a kept surface's new terms
                    self.built[i].terms = result.terms
                    if result.prepared is not None:
                        self.built[i].prepared = result.prepared
                    continue
                if self.store is not None:
                    self.store.hits += result.from_cache
                    self.store.misses += not result.from_cache
                self.built[i] = BuiltStructure(self.specs[i], result.mesh,
                                               sum(result.seconds.values()), result.from_cache,
                                               result.prepared, result.terms)
                if self.bar is not None:
                    self.bar.update(1)
                    self.stage(f"built {self.specs[i].name}")

    def scene(self) -> Scene:
        """The built scene, whole: its structures, their results and the stages."""
        wanted, built = self.wanted, self.built
        stages = BuildStages(**self.seconds, wall=time.perf_counter() - self.wall,
                             workers=self.workers,
                             built=sum(1 for i in wanted if not built[i].from_cache),
                             from_cache=sum(1 for i in wanted if built[i].from_cache))
        return replace(self.source, built=list(built), stages=stages)

    # -- the jobs ------------------------------------------------------------------------
    def index(self, n: int) -> int:
        """The structure of job ``n``: volume structures first, then kept surfaces' terms."""
        return self.terms_todo[n - len(self.order)] if n >= len(self.order) else self.order[n]

    def job(self, n: int, send_back: bool | None = None) -> SurfaceJob | TermsJob:
        from ..surfaces.jobs import SurfaceJob, TermsJob  # start-up: on the path of every command

        if send_back is None:
            # a worker's arrays stay in the cache entry it stored; this process maps them
            send_back = self.workers == 1 or self.store is None
        folder = str(self.store.folder) if self.store is not None else None
        i = self.index(n)
        if n >= len(self.order):
            b = self.built[i]
            return TermsJob(b.name, b.mesh, b.prepared, b.terms, self.terms[i],
                            self.keys.get(i), folder, send_back)
        spec = self.specs[i]
        volume = self.volume(_volume_of(spec))
        start = time.perf_counter()
        surface = structure_field(spec, volume, self.where(spec),
                                  self.boxes_of(_volume_of(spec), self.where(spec))
                                  if spec.label is not None else None)
        self.seconds["extract"] += time.perf_counter() - start
        return SurfaceJob(spec.name, self.where(spec), volume.source or volume.name,
                          surface, volume.index_to_world(), volume.is_mirrored(),
                          spec.filters, spec.largest_component, self.keys.get(i),
                          folder, terms=self.terms[i], send_back=send_back)

    def received(self, n: int, result: JobResult) -> JobResult:
        """``result`` with its arrays, mapped from the cache when they stayed there."""
        from ..surfaces.jobs import run_job  # start-up: on the path of every command

        if not result.in_cache:
            return result
        assert self.store is not None  # only a cached job leaves its arrays there
        i = self.index(n)
        start = time.perf_counter()
        entry = self.store.read_surface(self.keys[i], name=self.specs[i].name,
                                        source=self.where(self.specs[i]))
        self.seconds["cache"] += time.perf_counter() - start
        if entry is None:  # the entry went meanwhile (a cache cleared): made here again
            again = run_job(self.job(n, send_back=True))
            self.count(again.seconds)
            return again
        result.mesh, result.prepared, result.terms = entry
        return result


def faces_of(built: BuiltStructure) -> int:
    """The face count of a built structure's surface."""
    assert built.mesh is not None
    return built.mesh.face_count


def _volume_of(spec: StructureSpec) -> str:
    """The volume of a structure that has no mesh file (the loader gives it one)."""
    assert spec.volume is not None
    return spec.volume


def _bar(total: int) -> tqdm:
    """The build's progress bar (it starts no thread, so the workers fork safely)."""
    from ..files.progress import progress_bar  # start-up: on the path of every command

    return progress_bar(total=total, desc="building surfaces", unit="structure")


def _build_mesh_file(spec: StructureSpec, where: str, key: str | None,
                     cache: SurfaceCache | None, count: Callable[[Seconds], None],
                     wanted: WantedTerms) -> BuiltStructure:
    """A mesh-file structure, through the cache when there is one."""
    from ..surfaces.jobs import mesh_file_surface  # start-up: on the path of every command

    seconds: Seconds = {}

    def build() -> tuple[Mesh, DrawPreparation, SurfaceTerms | None]:
        assert spec.mesh is not None  # a mesh-file structure
        return mesh_file_surface(spec.mesh, spec.frame, spec.name, spec.filters,
                                 spec.largest_component, where, wanted, seconds)

    start = time.perf_counter()
    prepared: DrawPreparation | None
    terms: SurfaceTerms | None
    if cache is None:
        (mesh, prepared, terms), hit = build(), False
    else:
        assert key is not None  # keyed when looked up in the cache
        mesh, prepared, terms, hit = cache.get_or_build_surface(key, build, name=spec.name,
                                                                source=where)
        seconds["cache"] = time.perf_counter() - start - sum(seconds.values())
    count(seconds)
    return BuiltStructure(spec, mesh, time.perf_counter() - start, hit, prepared, terms)
