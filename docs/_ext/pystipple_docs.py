"""The documentation's generated pages, and the check that the docs name everything.

The CLI reference comes from the argument parsers, the scene file reference from the
loader's key lists and the model's defaults, the API reference from ``pystipple.__all__``
and the data sets from ``PROVENANCES``.  Sphinx writes them into ``reference/generated/``
when a build starts (``setup`` below); ``missing`` lists what a text does not name, and
``python docs/_ext/pystipple_docs.py BUILT_HTML_FOLDER`` checks a built site with it.
"""

from __future__ import annotations

import argparse
import dataclasses
import html
import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parents[1]
GENERATED = DOCS / "reference" / "generated"


# -- what must be named -------------------------------------------------------------------
def commands(parser=None, prefix=("pystipple",)):
    """(words, parser) for the program and every sub-command, nested ones included."""
    if parser is None:
        from pystipple.cli import build_parser

        parser = build_parser()
    found = [(prefix, parser)]
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, child in action.choices.items():
                found += commands(child, prefix + (name,))
    return found


def options(parser):
    """The option strings of one parser (``--size``, ``-o``), help left out."""
    return [s for a in parser._actions for s in a.option_strings if s not in ("-h", "--help")]


def scene_tables():
    """(table, keys, defaults) for every table of a scene file, from the loader's key lists
    (every ``*_KEYS`` tuple), the line fields and the tone's fields; defaults from the
    model's values."""
    from pystipple.render.lighting import Material
    from pystipple.render.lines import line_fields
    from pystipple.render.property import Property
    from pystipple.render.tone import Tone
    from pystipple.scene import loader, model

    def defaults_of(cls):
        if not dataclasses.is_dataclass(cls):
            return {}
        return {f.name: f.default for f in dataclasses.fields(cls)
                if f.default is not dataclasses.MISSING}

    titles = {"TOP_KEYS": ("top level", {"background": (1.0, 1.0, 1.0)}),
              "CAMERA_KEYS": ("[camera]", defaults_of(model.CameraSettings)),
              "LIGHT_KEYS": ("[light]", defaults_of(model.LightSettings)),
              "VOLUME_KEYS": ("[volumes.NAME]", {}),
              "LABEL_KEYS": ("a label table's entries (labels = { ID = { ... } })", {}),
              "STRUCTURE_KEYS": ("[[structure]]", {
                  **defaults_of(Property), **defaults_of(model.StructureSpec),
                  "color": model.DEFAULT_COLOR, "dots": Property.dot_shape,
                  "style": Raw(" or ".join(f'"{s}" ({r})' for r, s in model.DEFAULT_STYLE.items()))}),
              "MATERIAL_KEYS": ("material = { ... } (in a structure)", defaults_of(Material)),
              "FILTER_KEYS": ("filters = { ... } (in a structure)", model.DEFAULT_FILTERS)}
    tables = []
    for name, value in vars(loader).items():
        if name.endswith("_KEYS") and isinstance(value, tuple):
            title, defaults = titles.get(name, (name.removesuffix("_KEYS").lower(), {}))
            tables.append((title, value, defaults))
    lines = line_fields()  # the registered line kinds' fields and the shared settings
    tables.append(("lines = { ... } (in a structure)", tuple(f.name for f in lines),
                   {f.name: f.default for f in lines}))
    tone = [f.name for f in dataclasses.fields(Tone)]
    tables.append(("tone = { ... } (in a structure)", tuple(tone), defaults_of(Tone)))
    return tables


def api_names():
    import pystipple

    return list(pystipple.__all__)


def missing(text):
    """What ``text`` does not name: {"commands": [...], "options": [...], "scene": [...],
    "api": [...]}, each list empty when the docs are complete."""
    gaps = {"commands": [], "options": [], "scene": [], "api": []}
    for words, parser in commands():
        if " ".join(words) not in text:
            gaps["commands"].append(" ".join(words))
        for option in options(parser):
            if not re.search(rf"(?<![\w-]){re.escape(option)}(?![\w-])", text):
                gaps["options"].append(f"{' '.join(words)} {option}")
    for title, keys, _ in scene_tables():
        for key in keys:
            if f"`{key}`" not in text and f"<code>{key}</code>" not in text and (
                    f'<span class="pre">{key}</span>' not in text):
                gaps["scene"].append(f"{title}: {key}")
    for name in api_names():
        if f"pystipple.{name}" not in text:
            gaps["api"].append(name)
    return gaps


# -- the generated pages ------------------------------------------------------------------
def _escape(text):
    return re.sub(r"([\\*_\[\]<>|#`])", r"\\\1", text)


class Raw(str):
    """A default written as it stands."""


def _value(value):
    if isinstance(value, Raw):
        return str(value)
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, tuple):
        return "[" + ", ".join(_value(v) for v in value) + "]"
    if value is None:
        return "(none)"
    return repr(value)


def cli_page():
    lines = ["# Command line reference", "",
             "Generated from the argument parsers when the docs are built: every command and",
             "every option, with its help text. `pystipple COMMAND --help` prints the same.", ""]
    for words, parser in commands():
        depth = min(len(words), 3)
        name = " ".join(words)
        lines += [f"{'#' * (depth + 1)} `{name}`", ""]
        if parser.description:
            lines += [_escape(" ".join(parser.description.split())), ""]
        usage = parser.format_usage().strip().removeprefix("usage: ")
        lines += ["```text", usage, "```", ""]
        formatter = parser._get_formatter()
        for action in parser._actions:
            if isinstance(action, argparse._SubParsersAction):
                subs = ", ".join(f"`{' '.join(words + (c,))}`" for c in action.choices)
                lines += [f"- sub-commands: {subs}"]
                continue
            if "--help" in action.option_strings:
                continue
            label = ", ".join(action.option_strings) or (action.metavar or action.dest)
            metavar = ""
            if action.option_strings and action.nargs != 0:
                metavar = " " + formatter._format_args(action, action.dest.upper())
            help_text = formatter._expand_help(action) if action.help else ""
            lines += [f"- `{label}{metavar}`: {_escape(' '.join(help_text.split()))}"]
        lines += [""]
    return "\n".join(lines)


def scene_page():
    lines = ["# Scene file keys", "",
             "Generated from the scene loader's key lists and the model's defaults when the docs",
             "are built: every key a scene file may hold, table by table. What each means is in",
             "[the scene guide](../../guide/scenes.md); a key not listed here is refused with a",
             "one-line error naming the file and the key.", ""]
    for title, keys, defaults in scene_tables():
        lines += [f"## {_escape(title)}", "", "| key | default |", "|---|---|"]
        for key in keys:
            default = _value(defaults[key]) if key in defaults else ""
            lines.append(f"| `{key}` | {_escape(default)} |")
        lines.append("")
    return "\n".join(lines)


def api_page():
    import inspect

    import pystipple

    lines = ["# API reference", "",
             "Every name of `pystipple.__all__`, from its docstring (generated when the docs are",
             "built). `import pystipple as ps` loads each name on first use, so importing the",
             "package neither imports OpenGL nor picks a GL platform.", ""]
    for name in api_names():
        obj = getattr(pystipple, name)
        kind = "autoclass" if inspect.isclass(obj) else "autofunction"
        lines += [f"## `pystipple.{name}`", "", "```{eval-rst}",
                  f".. {kind}:: pystipple.{name}", "   :no-index-entry:", "```", ""]
    lines += ["## Plug-in modules", "",
              "The modules for other programs' pipelines (the `vtk` and `notebook` extras).", ""]
    for module in PLUGIN_MODULES:
        lines += [f"### `{module}`", "", "```{eval-rst}", f".. automodule:: {module}",
                  "   :members:", "```", ""]
    return "\n".join(lines)


# documented beside __all__: what a VTK, pyvista or Jupyter user imports
PLUGIN_MODULES = ("pystipple.vtk", "pystipple.pyvista", "pystipple.notebook")


def data_sets_page():
    from pystipple.volumes.data_sets import PROVENANCES

    lines = ["# Data sets and their licences", "",
             "Generated from `pystipple.volumes.data_sets.PROVENANCES` (what `pystipple examples`",
             "prints). Nothing downloads at run time: each data set is a package you install, or",
             "pystipple generates it.", "",
             "| data set | what | from | licence | scene names |", "|---|---|---|---|---|"]
    for d in PROVENANCES:
        origin = {"pip": f"pip: `{d.install}`", "debian": f"Debian: `{d.install}`",
                  "generated": f"generated by `{d.package}`"}[d.provider]
        names = ", ".join(f"`{s}`" for s in d.sources) or "(a file you write)"
        lines.append(f"| {d.name} | {_escape(d.what)} | {origin} | {_escape(d.licence)} | "
                     f"{names} |")
    return "\n".join(lines) + "\n"


PAGES = {"cli.md": cli_page, "scene.md": scene_page, "api.md": api_page,
         "data-sets.md": data_sets_page}


def write_pages(folder=GENERATED):
    """Write the generated pages (only those whose text changed, so Sphinx rereads no
    more than it must); returns their paths."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, make in PAGES.items():
        path = folder / name
        text = make()
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
        paths.append(path)
    return paths


# -- the gallery -------------------------------------------------------------------------
def png_scraper(block, block_vars, gallery_conf):
    """A gallery example's pictures: the PNG files it wrote into its folder, moved out of
    the source tree into the gallery's image names, in the order written."""
    import os

    from sphinx_gallery.scrapers import figure_rst

    folder = Path(block_vars["src_file"]).parent
    written = sorted(folder.glob("*.png"), key=lambda p: p.stat().st_mtime_ns)
    paths = []
    for png, target in zip(written, block_vars["image_path_iterator"]):
        os.replace(png, target)
        paths.append(target)
    return figure_rst(paths, gallery_conf["src_dir"])


def _get_sg_image_scraper():
    """sphinx-gallery's hook: ``image_scrapers = ("pystipple_docs",)`` finds the scraper."""
    return png_scraper


def clean_gallery(gallery_conf, fname, when):
    """After each example: the files it wrote beside itself (data, tables) go; the
    pictures were moved out already."""
    if when == "after":
        for path in (DOCS / "gallery").iterdir():
            if path.is_file() and path.suffix != ".py" and path.name != "README.rst":
                path.unlink()


def setup(app):
    app.connect("builder-inited", lambda app: write_pages())
    return {"parallel_read_safe": True, "parallel_write_safe": True}


def check_built(folder):
    """Every command, option, scene key and API name in the built HTML; returns the gaps."""
    text = "\n".join(html.unescape(p.read_text(errors="replace"))
                     for p in Path(folder).rglob("*.html"))
    return {k: v for k, v in missing(text).items() if v}


if __name__ == "__main__":
    sys.path.insert(0, str(DOCS.parent))  # the checkout's pystipple, as the build used
    gaps = check_built(sys.argv[1])
    for kind, names in gaps.items():
        print(f"docs: {len(names)} {kind} not in the built docs: {', '.join(names)}",
              file=sys.stderr)
    if not gaps:
        print("docs: every command, option, scene key and API name is in the built docs")
    sys.exit(1 if gaps else 0)
