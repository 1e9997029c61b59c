"""Where the package's imports are: at the top of their module, or inside a function.

    python -m bench.import_places [--json] [--list] [--package DIR]

An import inside a function is kept for an extra (a dependency the core does not install),
for start-up time (``import pystipple`` and a mesh render load nothing heavy), or to break
a circle; each says why in a comment on its line or above the run of imports it opens.  This counts them: all
imports, those inside functions, and of those the ones with a reason beside them.  Imports
under ``if TYPE_CHECKING:`` never run and are not counted.
"""

from __future__ import annotations

import argparse
import ast
import json
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "pystipple"


def _type_checking(node: ast.AST) -> bool:
    test = getattr(node, "test", None)
    return isinstance(node, ast.If) and (
        (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING")
        or (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"))


def imports_of(path: Path) -> list[dict[str, object]]:
    """Each import statement of ``path``: its line, whether it sits inside a function, its
    module and whether a comment on its line or above its run of imports says why."""
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    found: list[dict[str, object]] = []

    def walk(node: ast.AST, in_function: bool) -> None:
        for child in ast.iter_child_nodes(node):
            if _type_checking(child):
                continue
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                module = (child.module or "") if isinstance(child, ast.ImportFrom) else \
                    child.names[0].name
                if isinstance(child, ast.ImportFrom) and child.level:
                    module = "." * child.level + module
                if module == "__future__":
                    continue
                # a comment on its line, or above the run of imports it opens
                k = child.lineno - 1
                reason = "#" in lines[k]
                while not reason and k > 0 and lines[k - 1].lstrip().startswith(
                        ("#", "import ", "from ")):
                    k -= 1
                    reason = lines[k].lstrip().startswith("#")
                found.append({"line": child.lineno, "in_function": in_function,
                              "module": module, "reason": reason})
            walk(child, in_function or isinstance(
                child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)))

    walk(ast.parse(text, filename=str(path)), False)
    return found


def census(package: Path = PACKAGE) -> dict[str, object]:
    rows = []
    for path in sorted(package.rglob("*.py")):
        for item in imports_of(path):
            rows.append({"file": path.relative_to(package.parent).as_posix(), **item})
    inside = [r for r in rows if r["in_function"]]
    return {"imports": len(rows), "in_functions": len(inside),
            "share_in_functions": round(len(inside) / max(len(rows), 1), 4),
            "in_functions_with_a_reason": sum(1 for r in inside if r["reason"]),
            "files": len({r["file"] for r in rows}), "rows": rows}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print the counts as JSON")
    p.add_argument("--package", type=Path, default=PACKAGE,
                   help="the pystipple folder to count (default: this checkout's)")
    p.add_argument("--list", action="store_true",
                   help="list the imports inside functions that give no reason")
    args = p.parse_args(argv)
    counts = census(args.package)
    rows = counts.pop("rows")
    if args.json:
        print(json.dumps(counts))
    else:
        print(f"{counts['imports']} imports in {counts['files']} files; "
              f"{counts['in_functions']} inside functions "
              f"({100 * counts['share_in_functions']:.1f} %), "
              f"{counts['in_functions_with_a_reason']} of them with a reason beside them")
    if args.list:
        for r in rows:
            if r["in_function"] and not r["reason"]:
                print(f"{r['file']}:{r['line']}: {r['module']}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
