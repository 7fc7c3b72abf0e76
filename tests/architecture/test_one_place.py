"""One fact, one place, for what starts a controller binary and reads back what it wrote
(docs/architecture.md, "Commands"): the binary's command line is built in reactc/run.py
only (Invocation.argv), and its report is parsed there only (run.load_report). Read from
the source with `ast`; both checks are also run on a made-up module, to show they fail."""

from __future__ import annotations

import ast
from pathlib import Path

from .imports import PACKAGE, modules

# The flags of a controller binary (docs/exit-codes.md): a string constant of one of these
# outside run.py is a second builder of its command line. argparse's own definitions of
# reactc's flags (add_argument) are not built command lines.
BINARY_FLAGS = {"--backend", "--model", "--scenario", "--input", "--trace", "--report", "--world", "--set",
                "--batch", "--results", "--settings"}
FLAGS_ELSEWHERE = {
    ("reactc.pictures.report", "--set"): "a row label of the page's table of the run, not a command line",
}

# json.load/json.loads by (module, function). A report is read in run.load_report only.
JSON_READERS = {
    ("reactc.run", "load_report"): "the one reader of a run's report",
    ("reactc.run", "settings"): "the binary's --settings listing (not a report)",
    ("reactc.falsify", "_prepare"): "a falsification's own search.json, read to resume it",
    ("reactc.sweep", "_prepare_work"): "a sweep's own plan.json, read to resume it",
    ("reactc.sweep", "run"): "a sweep's own plan.json, its batch size",
}


def _add_argument_nodes(tree: ast.AST) -> set[int]:
    inside: set[int] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute) and node.func.attr == "add_argument":
            inside |= {id(n) for n in ast.walk(node)}
    return inside


def binary_flags(source: str, module: str) -> set[tuple[str, str]]:
    """(module, flag) for each binary flag written as a string in `source`, argparse's aside."""
    tree = ast.parse(source)
    skip = _add_argument_nodes(tree)
    return {(module, n.value) for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and n.value in BINARY_FLAGS and id(n) not in skip}


def json_readers(source: str, module: str) -> set[tuple[str, str]]:
    """(module, function) for each call of json.load or json.loads in `source`."""
    found = set()

    def visit(node: ast.AST, function: str) -> None:
        for child in ast.iter_child_nodes(node):
            name = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else function
            if (isinstance(child, ast.Call) and isinstance(child.func, ast.Attribute)
                    and child.func.attr in ("load", "loads") and isinstance(child.func.value, ast.Name)
                    and child.func.value.id == "json"):
                found.add((module, function))
            visit(child, name)

    visit(ast.parse(source), "<module>")
    return found


def _package_scan(scan) -> set[tuple[str, str]]:
    return {hit for module, path in modules(PACKAGE).items() for hit in scan(path.read_text(), module)}


def test_the_binarys_command_line_is_built_in_run_py_only() -> None:
    found = {hit for hit in _package_scan(binary_flags) if hit[0] != "reactc.run"}
    assert found - set(FLAGS_ELSEWHERE) == set(), "build the binary's command line with run.Invocation.argv"
    assert set(FLAGS_ELSEWHERE) - found == set(), "no longer so: take it out of FLAGS_ELSEWHERE"


def test_a_report_is_read_by_run_load_report_only() -> None:
    found = _package_scan(json_readers)
    assert found - set(JSON_READERS) == set(), "read a report with run.load_report (or say here what else it is)"
    assert set(JSON_READERS) - found == set(), "no longer so: take it out of JSON_READERS"


def test_the_scans_see_a_second_builder_and_a_second_reader() -> None:
    made_up = ('import json, subprocess\n'
               'def go(p):\n'
               '    subprocess.run([p, "--backend", "sim", "--trace", "t.csv"])\n'
               '    return json.loads(open("r.json").read())\n'
               'def flags(a):\n'
               '    a.add_argument("--trace")\n')
    assert binary_flags(made_up, "m") == {("m", "--backend"), ("m", "--trace")}
    assert json_readers(made_up, "m") == {("m", "go")}


def test_the_package_is_where_the_scans_look() -> None:
    assert (Path(PACKAGE) / "run.py").is_file() and "reactc.run" in modules(PACKAGE)
