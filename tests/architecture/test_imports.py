"""The package's shape (docs/architecture.md): no import cycle anywhere in reactc/, none
hidden by an import inside a function either, and no private name (`_x`) taken from
another module. The import graph is read from the source (imports.py); the checks are
also run on small made-up packages, to show that each can fail."""

from __future__ import annotations

from pathlib import Path

from . import imports as I

# Modules that import by a computed name, and what they can import so: the command line runs
# the module of the command given (reactc/commands/<name>.py).
DYNAMIC = {"reactc.cli": "reactc.commands."}

# Private names still reached across a module boundary, each with why and who removes it. The
# list may only shrink: an entry that no longer occurs fails too, so it is taken out.
KNOWN_PRIVATE: dict[tuple[str, str], str] = {}


def _graph(root: Path) -> tuple[dict[str, set[str]], list[I.Import]]:
    found = I.imports(root)
    edges: dict[str, set[str]] = {m: set() for m in I.modules(root)}
    for imp in found:
        edges[imp.source].add(imp.target)
    for module, prefix in DYNAMIC.items():
        if module in edges:
            edges[module] |= {m for m in edges if m.startswith(prefix)}
    return edges, found


def cycle_report(root: Path) -> list[str]:
    """One paragraph per cycle: its modules and the imports that close it, those inside a
    function marked as hiding it."""
    edges, found = _graph(root)
    out = []
    for component in I.cycles(edges):
        inside = set(component)
        lines = [f"  {i.where()}: imports {i.target}" + (" (inside a function: a hidden cycle)" if i.local else "")
                 for i in found if i.source in inside and i.target in inside]
        out.append(f"import cycle among {', '.join(component)}:\n" + "\n".join(lines))
    return out


def private_report(root: Path) -> set[tuple[str, str]]:
    """(importing module, the private name it reaches) for every private name taken across a
    module boundary: `from m import _x`, or `m._x` of an imported module m."""
    found = {(i.source, f"{i.target}.{n}") for i in I.imports(root)
             for n in i.names if n.startswith("_") and not n.startswith("__")}
    found |= {(source, name) for source, _, name in I.private_attributes(root)}
    found |= {(i.source, i.target) for i in I.imports(root)
              if any(p.startswith("_") and not p.startswith("__") for p in i.target.split("."))}
    return found


def test_no_import_cycle() -> None:
    assert cycle_report(I.PACKAGE) == []


def test_only_the_command_line_imports_by_name() -> None:
    """A computed import hides an edge from the graph: only the ones DYNAMIC accounts for."""
    assert {module for module, _ in I.dynamic_imports()} == set(DYNAMIC)


def test_no_private_name_crosses_a_module() -> None:
    found = private_report(I.PACKAGE)
    new = sorted(found - KNOWN_PRIVATE.keys())
    assert new == [], "private names taken from another module (make them public, or pass a result object)"
    gone = sorted(KNOWN_PRIVATE.keys() - found)
    assert gone == [], "no longer reached: take these out of KNOWN_PRIVATE"


# ---- the checks can fail ----------------------------------------------------------------------

def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "reactc"
    for name, text in {"__init__.py": "", **files}.items():
        (root / name).parent.mkdir(parents=True, exist_ok=True)
        (root / name).write_text(text)
    return root


def test_a_cycle_is_found(tmp_path: Path) -> None:
    root = _package(tmp_path, {"a.py": "from .b import f\n", "b.py": "from . import c\n", "c.py": "import reactc.a\n"})
    (report,) = cycle_report(root)
    assert report.startswith("import cycle among reactc.a, reactc.b, reactc.c:")


def test_a_cycle_hidden_in_a_function_is_found(tmp_path: Path) -> None:
    root = _package(tmp_path, {"a.py": "from .b import f\n",
                               "b.py": "def f():\n    from .a import g\n    return g\n"})
    (report,) = cycle_report(root)
    assert "reactc/b.py:2: imports reactc.a (inside a function: a hidden cycle)" in report


def test_a_package_and_its_modules_are_told_apart(tmp_path: Path) -> None:
    """`from . import m` in a package's __init__ imports its module m, not itself."""
    root = _package(tmp_path, {"p/__init__.py": "from . import m\nfrom .m import x\n", "p/m.py": "x = 1\n"})
    assert cycle_report(root) == []


def test_a_private_import_is_found(tmp_path: Path) -> None:
    root = _package(tmp_path, {"a.py": "_x = 1\n", "b.py": "from .a import _x\n",
                               "c.py": "from . import a\n\ndef f():\n    return a._x\n",
                               "d.py": "from .a import __doc__\n"})
    assert private_report(root) == {("reactc.b", "reactc.a._x"), ("reactc.c", "reactc.a._x")}


def test_a_computed_import_is_found(tmp_path: Path) -> None:
    root = _package(tmp_path, {"a.py": "import importlib\nm = importlib.import_module('reactc.b')\n", "b.py": ""})
    assert I.dynamic_imports(root) == [("reactc.a", 2)]


def test_a_module_importing_itself_is_a_cycle() -> None:
    assert I.cycles({"reactc.a": {"reactc.a"}, "reactc.b": set()}) == [["reactc.a"]]
    assert I.cycles({"reactc.a": {"reactc.b"}, "reactc.b": {"reactc.a"}}) == [["reactc.a", "reactc.b"]]
