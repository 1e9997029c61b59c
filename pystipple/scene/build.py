"""Building a loaded scene's surfaces, from the on-disk cache when it can.

scikit-image, pymeshlab, nibabel or mrcfile are imported only for the
structures that need them.
"""

from ..errors import InputError
from .model import BuiltStructure


def structure_cache_parts(spec, scene):
    """Everything a structure's surface depends on (for the cache key)."""
    from ..volumes.data_sets import _module_file
    from ..surfaces.cache import file_fingerprint

    code = [file_fingerprint(_module_file(m)) for m in
            ("pystipple.surfaces.extraction", "pystipple.surfaces.smoothing", "pystipple.surfaces.decimation",
             "pystipple.geometry.components")]
    if spec.mesh is not None:
        source = {"mesh": file_fingerprint(spec.mesh)}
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
        mesh.name = spec.name
    else:
        from ..surfaces.extraction import extract_surface

        volume = volume_loader(spec.volume)
        try:
            mesh = extract_surface(volume, labels=spec.label, threshold=spec.threshold,
                                   step=f["step"], name=spec.name)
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


def build_scene(scene, cache=None, progress=True, use_cache=True):
    """Build the surfaces of every structure (cached on disk); returns ``scene`` with ``built``."""
    import time

    from ..surfaces.cache import SurfaceCache, cache_key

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
            if use_cache:
                key = cache_key(structure_cache_parts(spec, scene))
                mesh, hit = cache.get_or_build(
                    key, lambda: build_structure(spec, volume_loader, where),
                    name=spec.name, source=where)
            else:
                mesh, hit = build_structure(spec, volume_loader, where), False
            built.append(BuiltStructure(spec, mesh, time.perf_counter() - start, hit))
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.close()
    scene.built = built
    return scene
