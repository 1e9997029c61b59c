"""The code part of every cache key, derived from what a computation really reaches.

A cached result depends on the source of the module that computes it and of
every pystipple module that module imports, transitively (imports inside
functions included, ``if TYPE_CHECKING:`` blocks left out: they never run),
on pystipple's version and on the versions of the libraries those modules
import (NumPy, scikit-image, fast-simplification, SciPy, trimesh, ...).
``code_version`` hashes all of that, so an edited module, an upgrade of
pystipple or of a library gives a new key, and no file list is kept by hand.

The walk reads the sources with ``ast`` (nothing is imported).  Each file's
imports are kept per process by the hash of its content, and each answer of
``code_version`` per process, so a build pays for the walk once.
"""

from __future__ import annotations

import ast
import collections
import hashlib
import json
import sys
from collections.abc import Callable, Iterator
from functools import lru_cache
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

# Calls that import the module their first (literal) argument names.
_IMPORTING_CALLS = ("require", "import_module")


def _type_checking_only(test: ast.expr) -> bool:
    """``if TYPE_CHECKING:`` or ``if typing.TYPE_CHECKING:``."""
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _run_time_nodes(tree: ast.AST, type_checking: bool = False) -> Iterator[ast.AST]:
    """The statements of ``tree`` (breadth first, nested bodies included) less the bodies
    of ``if TYPE_CHECKING:`` unless ``type_checking``; expressions are not entered (an
    import is a statement)."""
    pending: collections.deque[ast.AST] = collections.deque([tree])
    while pending:
        node = pending.popleft()
        yield node
        if isinstance(node, ast.If) and _type_checking_only(node.test) and not type_checking:
            pending.extend(node.orelse)
            continue
        for name in ("body", "orelse", "finalbody", "handlers", "cases"):
            children = getattr(node, name, None)
            if isinstance(children, list):
                pending.extend(c for c in children if isinstance(c, ast.AST))


def _importing_calls(tree: ast.AST) -> Iterator[str]:
    """The literal module names of ``require("mod", ...)`` and ``import_module("mod")``."""
    for node in _run_time_nodes(tree):
        for inner in ast.iter_child_nodes(node):
            if isinstance(inner, ast.stmt):
                continue  # a nested statement: met on its own
            for call in ast.walk(inner):
                if not (isinstance(call, ast.Call) and call.args):
                    continue
                func = call.func
                called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", "")
                first = call.args[0]
                if called in _IMPORTING_CALLS and isinstance(first, ast.Constant) \
                        and isinstance(first.value, str) and not first.value.startswith("."):
                    yield first.value


class CodeGraph:
    """The import graph of the package in ``package_dir`` (a folder named ``pystipple``),
    read from its sources; with ``type_checking`` the imports only type checkers see
    count too (the architecture test's circles; never a cache key's)."""

    def __init__(self, package_dir: str | Path,
                 store: str | Path | Callable[[], Path] | None = None,
                 type_checking: bool = False) -> None:
        self.package_dir = Path(package_dir)
        self.type_checking = type_checking
        self.root = self.package_dir.name
        # content hash -> names imported; parsing is most of a walk's time, so the answers
        # may be kept in ``store`` (a JSON file, or a function giving it) for the next process
        self._store = store
        self._imports: dict[str, list[str]] = {}
        self._loaded = False
        self._added = False
        self._paths: dict[str, Path | None] = {}

    @property
    def store(self) -> Path | None:
        if self._store is None:
            return None
        return Path(self._store() if callable(self._store) else self._store)

    def _load(self) -> None:
        self._loaded = True
        store = self.store
        if store is None:
            return
        try:
            kept = json.loads(store.read_text(encoding="utf-8"))
            if isinstance(kept, dict):
                self._imports.update({k: list(v) for k, v in kept.items()
                                      if isinstance(v, list)})
        except (OSError, ValueError):
            pass

    def _save(self, used: set[str]) -> None:
        store = self.store
        if store is None or not self._added:
            return
        kept = self._imports if len(self._imports) < 4000 else \
            {k: v for k, v in self._imports.items() if k in used}
        try:
            from .atomic import atomic_output  # start-up: on the path of every command

            store.parent.mkdir(parents=True, exist_ok=True)
            with atomic_output(store) as tmp:
                tmp.write_text(json.dumps(kept), encoding="utf-8")
            self._added = False
        except Exception:  # a read-only cache: parse again next time
            pass

    # -- files and names ---------------------------------------------------------
    def path_of(self, module: str) -> Path | None:
        """The source file of ``module`` (a module or a package), or None."""
        if module not in self._paths:
            self._paths[module] = None
            parts = module.split(".")
            if parts[0] == self.root:
                base = self.package_dir.joinpath(*parts[1:])
                for candidate in (base.with_suffix(".py"), base / "__init__.py"):
                    if candidate.is_file():
                        self._paths[module] = candidate
                        break
        return self._paths[module]

    def module_of(self, path: Path) -> str:
        try:
            rel = Path(path).relative_to(self.package_dir.parent)
        except ValueError:
            rel = Path(path).resolve().relative_to(self.package_dir.resolve().parent)
        rel = rel.with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        return ".".join(parts)

    def imports_in(self, path: str | Path, source: str | None = None) -> list[str]:
        """Every module an import in ``path`` (or in ``source``, read as if it were ``path``)
        names, in the order met: absolute, relative and function-level imports, and calls
        ``require("mod", ...)`` / ``import_module("mod")``; those only type checkers see
        left out.  ``from package import name`` names the submodule when ``name`` is one;
        other modules are given as written."""
        path = Path(path)
        text = path.read_text(encoding="utf-8") if source is None else source
        return list(self._imports_of(path, text)[1])

    def _imports_of(self, path: Path, text: str) -> tuple[str, list[str]]:
        if not self._loaded:
            self._load()
        module = self.module_of(path) + (" (types)" if self.type_checking else "")
        digest = hashlib.sha256(f"{module}\0{text}".encode(
            "utf-8", "surrogateescape")).hexdigest()
        if digest not in self._imports:
            self._imports[digest] = self._parse(path, text)
            self._added = True
        return digest, self._imports[digest]

    def _parse(self, path: Path, text: str) -> list[str]:
        tree = ast.parse(text, filename=str(path))
        own = self.module_of(path)
        package = own.split(".") if path.name == "__init__.py" else own.split(".")[:-1]
        names: list[str] = []
        for node in _run_time_nodes(tree, self.type_checking):
            if isinstance(node, ast.Import):
                names += [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package[:len(package) - node.level + 1]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                for alias in node.names:
                    candidate = f"{target}.{alias.name}"
                    own_module = target.split(".")[0] == self.root
                    names.append(candidate if own_module and self.path_of(candidate)
                                 else target)
        if any(f"{name}(" in text for name in _IMPORTING_CALLS):
            names += _importing_calls(tree)
        return names

    # -- the walk ----------------------------------------------------------------
    def _own_parents(self, module: str) -> list[str]:
        """The packages importing ``module`` runs first, the root's front left out (it
        holds the version, counted on its own, and names loaded by string)."""
        parts = module.split(".")
        return [".".join(parts[:k]) for k in range(2, len(parts))]

    def reached(self, *modules: str) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """``(own, other)``: the pystipple modules ``modules`` reach through imports, and
        the top-level names of the other modules those import, each sorted."""
        sources, other = self._walk(modules)
        return tuple(sorted(sources)), other

    def _walk(self, modules: tuple[str, ...]) -> tuple[dict[str, str], tuple[str, ...]]:
        """``({module: hash of its source}, other top-level names)`` of what ``modules``
        reach."""
        sources: dict[str, str] = {}
        used: set[str] = set()
        other: set[str] = set()
        pending = list(modules)
        while pending:
            module = pending.pop()
            if module in sources:
                continue
            path = self.path_of(module)
            if path is None:
                raise ValueError(f"{module}: no such module in {self.package_dir}")
            data = path.read_bytes()
            sources[module] = hashlib.sha256(data).hexdigest()
            pending += [m for m in self._own_parents(module) if m not in sources]
            digest, names = self._imports_of(path, data.decode("utf-8", "surrogateescape"))
            used.add(digest)
            for name in names:
                if name.split(".")[0] == self.root:
                    if name != self.root and self.path_of(name) is not None:
                        pending.append(name)
                elif name:
                    other.add(name.split(".")[0])
        self._save(used)
        return sources, tuple(sorted(other - set(sys.stdlib_module_names)))

    def version(self) -> str:
        """The package's ``__version__``, read from its ``__init__.py``."""
        tree = ast.parse((self.package_dir / "__init__.py").read_text(encoding="utf-8"))
        for node in tree.body:
            if isinstance(node, ast.Assign) and any(
                    isinstance(t, ast.Name) and t.id == "__version__" for t in node.targets):
                return str(ast.literal_eval(node.value))
        return "unknown"

    def code_version(self, *modules: str) -> str:
        """Hex digest of the sources ``modules`` reach, the package's version and the
        versions of the libraries they import (see the module's docstring)."""
        sources, other = self._walk(modules)
        parts = {"package": self.version(), "sources": sources,
                 "libraries": {name: library_version(name) for name in other}}
        text = json.dumps(parts, sort_keys=True)
        return hashlib.sha256(text.encode("utf-8")).hexdigest()[:32]


@lru_cache(maxsize=None)
def _distributions() -> dict[str, tuple[str, ...]]:
    from importlib.metadata import packages_distributions  # scans every installed package

    return {name: tuple(sorted(set(dists))) for name, dists in packages_distributions().items()}


@lru_cache(maxsize=None)
def library_version(top_level: str) -> str | None:
    """``"dist==version"`` of the distribution that installs module ``top_level``, or None
    when none is installed.  The distribution is the module's own name, else the one
    ``extras.MODULES`` names, else found by scanning what is installed (a second)."""
    from ..extras import MODULES  # start-up: on the path of every command

    candidates = [top_level] + ([MODULES[top_level][0]] if top_level in MODULES else [])
    for dist in candidates:
        try:
            return f"{dist}=={version(dist)}"
        except PackageNotFoundError:
            continue
    found = []
    for dist in _distributions().get(top_level, ()):
        try:
            found.append(f"{dist}=={version(dist)}")
        except PackageNotFoundError:
            continue
    return ",".join(found) or None


def _imports_store() -> Path:
    from .cache import default_cache_dir  # start-up: on the path of every command

    return default_cache_dir() / "code-imports.json"


_graph = CodeGraph(Path(__file__).resolve().parents[1], _imports_store)


@lru_cache(maxsize=None)
def _code_version(graph: CodeGraph, modules: tuple[str, ...]) -> str:
    return graph.code_version(*modules)


def code_version(*modules: str) -> str:
    """The code part of a cache key for a computation done in ``modules`` (dotted names,
    usually the computing function's ``__name__``): a hex digest of their source and
    every pystipple module they reach, pystipple's version and the versions of the
    libraries they import.  Kept per process."""
    return _code_version(_graph, tuple(sorted(set(modules))))
