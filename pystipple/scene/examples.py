"""The example scenes that ship with the package, and the data sets they read.

The scenes are the files of the repository's ``scenes/`` folder, which reaches the
package as ``pystipple/examples`` (a link in the source tree, a folder in a wheel), so
``pystipple render --example liver`` works without a checkout.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from ..errors import InputError
from ..suggestions import did_you_mean
from ..volumes.data_sets import PROVENANCES, Provenance, provenance_of

EXAMPLES_DIR = Path(__file__).resolve().parent.parent / "examples"


@dataclass(frozen=True)
class ExampleScene:
    """One shipped scene file: its name (``liver``), path, title and data sets."""

    name: str
    path: Path
    title: str
    data_sets: tuple[Provenance, ...]
    template: bool  # a scene to copy and point at your own files (not rendered as is)


def example_scenes() -> tuple[ExampleScene, ...]:
    """Every shipped scene, renderable ones first, by name."""
    found = []
    for path in sorted(EXAMPLES_DIR.rglob("*.toml")):
        with open(path, "rb") as f:
            doc = tomllib.load(f)
        if "structure" not in doc:  # a label table beside a template, not a scene
            continue
        sources = [v.get("source", "") for v in doc.get("volumes", {}).values()]
        sets = tuple(dict.fromkeys(d for d in map(provenance_of, sources) if d is not None))
        builtin = all(provenance_of(s) is not None for s in sources)
        name = path.relative_to(EXAMPLES_DIR).with_suffix("").as_posix()
        found.append(ExampleScene(name, path, doc.get("title", name), sets, not builtin))
    return tuple(sorted(found, key=lambda e: (e.template, e.name)))


def example_path(name: str) -> Path:
    """The shipped scene file called ``name`` (``liver``), or an InputError listing them."""
    scenes = {e.name: e for e in example_scenes()}
    if name not in scenes:
        hint = did_you_mean(name, scenes)
        raise InputError(f"no example scene {name!r}{hint}; 'pystipple examples' lists "
                         f"{', '.join(scenes)}", "--example")
    return scenes[name].path


def example_meshes() -> dict[str, Path]:
    """The mesh files that ship with the package, by name (``kidney``)."""
    return {p.stem: p for p in sorted((EXAMPLES_DIR / "meshes").glob("*.ply"))}


def example_mesh(name: str = "kidney") -> Path:
    """The path of a mesh file that ships with pystipple, to try the library on.

    Parameters
    ----------
    name : str
        The mesh's name; ``kidney`` (6,000 triangles, millimetres, patient LPS, centred on
        the origin) is a kidney surface from the liver CT of ``pystipple examples``.

    Returns
    -------
    pathlib.Path
        The PLY file, inside the installed package.

    Raises
    ------
    InputError
        For a name that is not shipped; the message lists those that are.

    Examples
    --------
    >>> import pystipple as ps
    >>> mesh = ps.read_mesh(ps.example_mesh("kidney"))
    >>> len(mesh.faces)
    6000
    """
    meshes = example_meshes()
    if name not in meshes:
        raise InputError(f"no example mesh {name!r}{did_you_mean(name, meshes)}; shipped: "
                         f"{', '.join(meshes)}", "example_mesh")
    return meshes[name]


__all__ = ["EXAMPLES_DIR", "PROVENANCES", "ExampleScene", "example_mesh", "example_meshes",
           "example_path", "example_scenes"]
