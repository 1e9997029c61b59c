"""Building a loaded scene's surfaces, from the on-disk cache when it can.

scikit-image, pymeshlab, nibabel or mrcfile are imported only for the
structures that need them.
"""

import numpy as np

from ..errors import InputError
from ..suggestions import listed
from .model import BuiltStructure


def structure_cache_parts(spec, scene):
    """Everything a structure's surface depends on (for the cache key)."""
    from ..volumes.data_sets import _module_file
    from ..files.cache import file_fingerprint

    code = [file_fingerprint(_module_file(m)) for m in
            ("pystipple.surfaces.extraction", "pystipple.surfaces.smoothing", "pystipple.surfaces.decimation",
             "pystipple.geometry.components", "pystipple.volumes.orientation")]
    if spec.mesh is not None:
        source = {"mesh": file_fingerprint(spec.mesh), "frame": spec.frame}
    else:
        source = scene.volumes[spec.volume].fingerprint()
    return {"source": source, "label": spec.label, "threshold": spec.threshold,
            "largest_component": spec.largest_component, "filters": spec.filters, "code": code}


def build_structure(spec, volume_loader, where):
    """Extract and filter one structure's surface (no cache)."""
    from ..geometry.components import largest_component

    f = spec.filters
    if spec.mesh is not None:
        from ..geometry.mesh_files import read_mesh

        mesh = read_mesh(spec.mesh)
        if spec.frame != "LPS":
            from ..geometry.mesh import Mesh
            from ..volumes.orientation import points_to_frame

            # RAS -> LPS is a half turn about z: winding and outward normals stay valid.
            mesh = Mesh(points_to_frame(mesh.vertices, spec.frame),
                        mesh.faces, points_to_frame(mesh.normals, spec.frame),
                        source=mesh.source)
        mesh.name = spec.name
    else:
        from ..surfaces.extraction import extract_surface

        volume = volume_loader(spec.volume)
        try:
            mesh = extract_surface(volume, labels=spec.label, threshold=spec.threshold,
                                   step=f["step"], name=spec.name,
                                   allow_missing=spec.label_partial)
        except InputError as exc:
            field_name = exc.field if exc.field in ("label", "threshold", "step") else (
                "label" if spec.label is not None else "threshold")
            raise InputError(f"{exc.reason} (in {exc.source})", where, field_name) from None
    if spec.largest_component:
        mesh = largest_component(mesh)
    if f["smooth"] != "none":
        from ..surfaces.smoothing import smooth

        try:
            mesh = smooth(mesh, f["smooth"], f["smooth_iterations"], f["taubin_lambda"],
                          f["taubin_mu"], where=where)
        except InputError as exc:
            raise InputError(exc.reason, where, f"filters.{exc.field}") from None
    if f["decimate"]:
        from ..surfaces.decimation import decimate

        mesh = decimate(mesh, f["decimate"], where=where)
    mesh.name = spec.name
    return mesh


def present_labels(volume, where):
    """The non-zero label ids that occur in ``volume`` (an integer label volume or layers)."""
    if hasattr(volume, "present_ids"):  # overlapping segments in layers
        return {int(v) for v in volume.present_ids()}
    data = volume.data
    if not (np.issubdtype(data.dtype, np.integer) or data.dtype == bool):
        if not np.all(np.isfinite(data)) or np.any(data != np.round(data)):
            raise InputError("labels need an integer label volume, this one holds fractional "
                             "values (use a threshold instead)", where, "label")
    return {int(v) for v in np.unique(data) if v != 0}


def check_labels(scene, specs, volume_loader):
    """Every label each structure asks for occurs in its volume; checked before any building."""
    present = {}
    for spec in specs:
        if spec.label is None:
            continue
        where = f"{scene.path}: structure {spec.name!r}"
        if spec.volume not in present:
            present[spec.volume] = present_labels(volume_loader(spec.volume), where)
        found = present[spec.volume]
        missing = [i for i in spec.label if i not in found]
        if spec.label_partial and len(missing) < len(spec.label):
            continue  # a range or pattern: the ids that occur are enough
        if not missing:
            continue
        table = scene.volumes[spec.volume].label_table()

        def row(i):
            return f"{i} {table[i].name!r}" if i in table else str(i)

        noun, verb = ("label", "is") if len(missing) == 1 else ("labels", "are")
        tabled = " in the label table but" if all(i in table for i in missing) else ""
        present_rows = listed([row(i) for i in sorted(found)], "labels present",
                              one="label present")
        raise InputError(f"{noun} {', '.join(row(i) for i in missing)} {verb}{tabled} absent "
                         f"from volume {spec.volume!r} ({present_rows})", where, "label")


def build_scene(scene, cache=None, progress=True, use_cache=True):
    """Build the surfaces of every structure (cached on disk); returns ``scene`` with ``built``."""
    import time

    from ..files.cache import cache_key
    from ..surfaces.cache import SurfaceCache

    if use_cache and cache is None:
        cache = SurfaceCache()
    loaded = {}

    def volume_loader(name):
        if name not in loaded:
            try:
                loaded[name] = scene.volumes[name].load()
            except InputError as exc:
                raise InputError(str(exc), f"{scene.path}: volume {name!r}", "source") from None
        return loaded[name]

    specs = list(scene.structures)
    # Cached surfaces first, so a missing label is reported before any surface is built.
    keys, cached = {}, {}
    for spec in specs:
        if use_cache:
            start = time.perf_counter()
            where = f"{scene.path}: structure {spec.name!r}"
            keys[spec.name] = cache_key(structure_cache_parts(spec, scene))
            mesh = cache.peek(keys[spec.name], name=spec.name, source=where)
            if mesh is not None:
                cached[spec.name] = (mesh, time.perf_counter() - start)
    check_labels(scene, [s for s in specs if s.name not in cached], volume_loader)
    bar = None
    if progress and len(specs) > 1:
        from tqdm import tqdm

        bar = tqdm(total=len(specs), desc="building surfaces", unit="structure", leave=False)
    built = []
    try:
        for spec in specs:
            where = f"{scene.path}: structure {spec.name!r}"
            if bar is not None:
                bar.set_postfix_str(spec.name)
            start = time.perf_counter()
            if spec.name in cached:
                (mesh, seconds), hit = cached[spec.name], True
            elif use_cache:  # one builder per entry, whichever process gets there first
                mesh, hit = cache.get_or_build(
                    keys[spec.name], lambda: build_structure(spec, volume_loader, where),
                    name=spec.name, source=where)
                seconds = time.perf_counter() - start
            else:
                mesh, hit = build_structure(spec, volume_loader, where), False
                seconds = time.perf_counter() - start
            built.append(BuiltStructure(spec, mesh, seconds, hit))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    scene.built = built
    return scene
