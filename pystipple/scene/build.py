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
    from ..surfaces.jobs import read_mesh_surface

    assert spec.mesh is not None  # a mesh-file structure
    return read_mesh_surface(spec.mesh, spec.frame, spec.name)


def structure_field(spec: StructureSpec, volume: Volume, where: str,
                    boxes: LabelBoxes | None = None) -> Any:
    """The region of ``volume`` a structure's marching cubes needs; errors name ``where``."""
    from ..surfaces.extraction import surface_field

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
    from ..surfaces.jobs import filtered

    seconds = {} if seconds is None else seconds
    start = time.perf_counter()
    if spec.mesh is not None:
        mesh = read_mesh_structure(spec)
        seconds["read"] = seconds.get("read", 0.0) + time.perf_counter() - start
    else:
        from ..surfaces.extraction import march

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
    from ..geometry.surface_terms import WantedTerms

    lines, tone = spec.property.lines, spec.property.tone
    return WantedTerms(lines=lines is not None,
                       tensors=lines is not None and bool(lines.suggestive),
                       occlusion=tone is not None and tone.ao > 0.0,
                       curvature=tone is not None and tone.curvature > 0.0)


def present_labels(volume: Volume, where: str) -> set[int]:
    """The non-zero label ids that occur in ``volume`` (an integer label volume or layers)."""
    from ..volumes.label_boxes import label_boxes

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
    """Build the surfaces of every visible structure (cached on disk), with their mapper's
    preparation and the terms their lines and tone need; returns ``scene`` with ``built``
    (hidden structures get ``mesh = None`` unless ``build_hidden``) and ``stages``.
    A kept surface whose entry lacks terms its look now needs gets them made and kept.

    ``workers``: processes to build on; None chooses: the usable cores when the
    regions to march hold at least ``PARALLEL_MIN_VOXELS`` and this process can
    be forked safely (it runs one thread), else 1.
    """
    from ..files.cache import cache_key
    from ..surfaces.cache import SurfaceCache
    from ..machine import usable_cores
    from ..surfaces.jobs import JobPool, SurfaceJob, TermsJob, fork_is_safe, run_job
    from .model import BUILD_STAGES

    wall = time.perf_counter()
    seconds = dict.fromkeys(BUILD_STAGES, 0.0)

    def count(part: Seconds) -> None:
        for name, value in part.items():
            seconds[name] += value

    store = (cache if cache is not None else SurfaceCache()) if use_cache else None
    loaded: dict[str, Volume] = {}
    boxes: dict[str, LabelBoxes] = {}
    bar: tqdm | None = None

    def stage(text: str) -> None:
        if bar is not None:
            bar.set_postfix_str(text, refresh=True)

    def volume_loader(name: str) -> Volume:
        if name not in loaded:
            stage(f"reading {name}")
            start = time.perf_counter()
            try:
                loaded[name] = scene.volumes[name].load()
            except InputError as exc:
                raise InputError(str(exc), f"{scene.path}: volume {name!r}", "source") from None
            seconds["read"] += time.perf_counter() - start
        return loaded[name]

    def boxes_of(name: str, where: str) -> LabelBoxes:
        if name not in boxes:
            volume = volume_loader(name)
            stage(f"finding the labels of {name}")
            start = time.perf_counter()
            from ..volumes.label_boxes import label_boxes

            try:
                boxes[name] = label_boxes(volume, volume.source or volume.name)
            except InputError as exc:
                raise InputError(exc.reason, where, "label") from None
            seconds["extract"] += time.perf_counter() - start
        return boxes[name]

    def where_of(spec: StructureSpec) -> str:
        return f"{scene.path}: structure {spec.name!r}"

    specs = list(scene.structures)
    wanted = [i for i, s in enumerate(specs) if s.visible or build_hidden]
    built = [BuiltStructure(s, None) for s in specs]
    if progress and len(wanted) > 1:
        bar = _bar(len(wanted))
    try:
        # Cached surfaces first, so a missing label is reported before any is built.
        keys: dict[int, str] = {}
        memo: dict[Any, Any] = {}
        terms = {i: wanted_terms(specs[i]) for i in wanted}
        terms_todo: list[int] = []  # kept surfaces whose entries lack terms
        if store is not None:
            stage("looking up the cache")
            for i in wanted:
                start = time.perf_counter()
                spec = specs[i]
                keys[i] = cache_key(structure_cache_parts(spec, scene, memo))
                entry = store.peek_surface(keys[i], name=spec.name, source=where_of(spec))
                took = time.perf_counter() - start
                seconds["cache"] += took
                if entry is not None:
                    built[i] = BuiltStructure(spec, entry[0], took, True, entry[1], entry[2])
                    if terms[i].missing_from(entry[2] if entry[1] is not None else None):
                        terms_todo.append(i)
                    if bar is not None:
                        bar.update(1)
        todo = [i for i in wanted if built[i].mesh is None]
        volume_todo = [i for i in todo if specs[i].mesh is None]
        label_specs = [specs[i] for i in volume_todo if specs[i].label is not None]
        check_labels(scene, label_specs, volume_loader, boxes_of)
        for i in todo:  # mesh files: read here
            mesh_file = specs[i].mesh
            if mesh_file is None:
                continue
            stage(f"reading {mesh_file.name}")
            built[i] = _build_mesh_file(specs[i], where_of(specs[i]), keys.get(i),
                                        store, count, terms[i])
            if bar is not None:
                bar.update(1)

        def cost(i: int) -> int:  # largest first: the last job to finish is a small one
            spec = specs[i]
            if spec.label is None:
                return int(np.prod(volume_loader(_volume_of(spec)).shape))
            return boxes_of(_volume_of(spec), where_of(spec)).voxels(spec.label)

        order = sorted(volume_todo, key=cost, reverse=True)
        terms_todo.sort(key=lambda i: faces_of(built[i]), reverse=True)
        if workers is None:
            workers = 1
            if len(order) + len(terms_todo) > 1 and usable_cores() > 1 and fork_is_safe() \
                    and (sum(cost(i) for i in order) >= PARALLEL_MIN_VOXELS
                         or sum(faces_of(built[i]) for i in terms_todo)
                         >= PARALLEL_MIN_FACES):
                workers = usable_cores()
        workers = max(1, min(int(workers), len(order) + len(terms_todo)))
        pool = JobPool(workers)  # forks now, while this process runs one thread
        workers = pool.workers
        # a worker's arrays stay in the cache entry it stored; this process maps them
        send_back = workers == 1 or store is None

        def i_of(n: int) -> int:
            return terms_todo[n - len(order)] if n >= len(order) else order[n]

        def make_job(n: int, send_back: bool = send_back) -> SurfaceJob | TermsJob:
            folder = str(store.folder) if store is not None else None
            if n >= len(order):
                b = built[i_of(n)]
                return TermsJob(b.name, b.mesh, b.prepared, b.terms, terms[i_of(n)],
                                keys.get(i_of(n)), folder, send_back)
            spec = specs[order[n]]
            volume = volume_loader(_volume_of(spec))
            start = time.perf_counter()
            surface = structure_field(spec, volume, where_of(spec),
                                      boxes_of(_volume_of(spec), where_of(spec))
                                      if spec.label is not None else None)
            seconds["extract"] += time.perf_counter() - start
            return SurfaceJob(spec.name, where_of(spec), volume.source or volume.name,
                              surface, volume.index_to_world(), volume.is_mirrored(),
                              spec.filters, spec.largest_component, keys.get(order[n]),
                              folder, terms=terms[order[n]], send_back=send_back)

        def received(n: int, result: JobResult) -> JobResult:
            """``result`` with its arrays, mapped from the cache when they stayed there."""
            if not result.in_cache:
                return result
            assert store is not None  # only a cached job leaves its arrays there
            i = i_of(n)
            start = time.perf_counter()
            entry = store.read_surface(keys[i], name=specs[i].name, source=where_of(specs[i]))
            seconds["cache"] += time.perf_counter() - start
            if entry is None:  # the entry went meanwhile (a cache cleared): made here again
                again = run_job(make_job(n, send_back=True))
                count(again.seconds)
                return again
            result.mesh, result.prepared, result.terms = entry
            return result

        if order:
            stage(f"extracting on {workers} worker{'s' if workers > 1 else ''}")
        elif terms_todo:
            stage("making the lines' and tone's terms")
        with pool:
            jobs = (make_job(n) for n in range(len(order) + len(terms_todo)))
            for n, result in pool.run(jobs):
                count(result.seconds)
                i = i_of(n)
                result = received(n, result)
                if n >= len(order):  # a kept surface's new terms
                    built[i].terms = result.terms
                    if result.prepared is not None:
                        built[i].prepared = result.prepared
                    continue
                if store is not None:
                    store.hits += result.from_cache
                    store.misses += not result.from_cache
                built[i] = BuiltStructure(specs[i], result.mesh, sum(result.seconds.values()),
                                          result.from_cache, result.prepared, result.terms)
                if bar is not None:
                    bar.update(1)
                    stage(f"built {specs[i].name}")
    finally:
        if bar is not None:
            bar.close()
    scene.built = built
    scene.stages = BuildStages(**seconds, wall=time.perf_counter() - wall, workers=workers,
                               built=sum(1 for i in wanted if not built[i].from_cache),
                               from_cache=sum(1 for i in wanted if built[i].from_cache))
    return scene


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
    from ..files.progress import progress_bar

    return progress_bar(total=total, desc="building surfaces", unit="structure")


def _build_mesh_file(spec: StructureSpec, where: str, key: str | None,
                     cache: SurfaceCache | None, count: Callable[[Seconds], None],
                     wanted: WantedTerms) -> BuiltStructure:
    """A mesh-file structure, through the cache when there is one."""
    from ..surfaces.jobs import mesh_file_surface

    seconds: Seconds = {}

    def build() -> tuple[Mesh, DrawPreparation, SurfaceTerms | None]:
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
