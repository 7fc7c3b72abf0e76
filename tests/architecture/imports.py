"""reactc's import graph, read from the source with ast (nothing is imported): every import
of a reactc module, at the top of a module or inside a function, and every name taken
from one."""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "reactc"


@dataclass(frozen=True)
class Import:
    source: str  # the importing module, dotted
    target: str  # the reactc module imported (the module a name is taken from)
    names: tuple[str, ...]  # the names taken from it (`from M import a, b`); () for `import M`
    line: int
    local: bool  # inside a function: run only when the function is

    def where(self) -> str:
        return f"{self.source.replace('.', '/')}.py:{self.line}"


def modules(root: Path = PACKAGE) -> dict[str, Path]:
    """Every module of the package by dotted name (a package by its own name)."""
    out = {}
    for f in sorted(root.rglob("*.py")):
        parts = list(f.relative_to(root.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = f
    return out


def _resolve(module: str, is_package: bool, level: int, name: str | None) -> str:
    """The absolute name of `from <level dots><name> import ...` written in module."""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    if level > 1:
        base = base[: len(base) - (level - 1)]
    return ".".join(base + ([name] if name else []))


def imports(root: Path = PACKAGE) -> list[Import]:
    """Every import of a reactc module by a reactc module. `from P import m` where m is a
    module of package P counts as an import of m."""
    known = modules(root)
    out: list[Import] = []
    for module, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        is_package = path.name == "__init__.py"
        local_lines = {n.lineno for fn in ast.walk(tree) if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
                       for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in known:
                        out.append(Import(module, a.name, (), node.lineno, node.lineno in local_lines))
            elif isinstance(node, ast.ImportFrom):
                target = _resolve(module, is_package, node.level, node.module) if node.level else (node.module or "")
                if target not in known:
                    continue
                names = []
                for a in node.names:
                    if f"{target}.{a.name}" in known:  # a submodule
                        out.append(Import(module, f"{target}.{a.name}", (), node.lineno, node.lineno in local_lines))
                    else:
                        names.append(a.name)
                if names or not node.names:
                    out.append(Import(module, target, tuple(names), node.lineno, node.lineno in local_lines))
    return out


def dynamic_imports(root: Path = PACKAGE) -> list[tuple[str, int]]:
    """Where a module imports by a computed name (importlib.import_module, __import__)."""
    found = []
    for module, path in modules(root).items():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Call):
                f = node.func
                name = f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else ""
                if name in ("import_module", "__import__"):
                    found.append((module, node.lineno))
    return found


def private_attributes(root: Path = PACKAGE) -> list[tuple[str, int, str]]:
    """`m._name` where m is a reactc module the module imported (`from . import emit`,
    then `emit._env`): a private name reached across a module boundary."""
    known = modules(root)
    found = []
    for module, path in known.items():
        tree = ast.parse(path.read_text(), str(path))
        is_package = path.name == "__init__.py"
        bound: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(module, is_package, node.level, node.module) if node.level else (node.module or "")
                for a in node.names:
                    if f"{target}.{a.name}" in known:
                        bound[a.asname or a.name] = f"{target}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in known and a.asname:
                        bound[a.asname] = a.name
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and isinstance(node.value, ast.Name) and node.value.id in bound
                    and node.attr.startswith("_") and not node.attr.startswith("__")):
                found.append((module, node.lineno, f"{bound[node.value.id]}.{node.attr}"))
    return found


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (or a module importing
    itself), each as a list of its modules (Tarjan's algorithm, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    found: list[list[str]] = []
    counter = 0
    for start in sorted(edges):
        if start in index:
            continue
        work = [(start, iter(sorted(edges.get(start, ()))))]
        index[start] = low[start] = counter
        counter += 1
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        m = stack.pop()
                        on_stack.discard(m)
                        component.append(m)
                        if m == node:
                            break
                    if len(component) > 1 or node in edges.get(node, ()):
                        found.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = counter
                counter += 1
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(sorted(edges.get(child, ())))))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return found
