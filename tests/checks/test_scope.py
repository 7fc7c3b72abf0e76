"""The one name resolver (scope.py): what a name stands for, the same for the checker and the
language server. Unit cases of the order of resolution, and every example and diagnostics
spec read both ways: each name the language server points at a declaration is the symbol
the checker resolved it to."""

from __future__ import annotations

from pathlib import Path

import pytest

from reactc import ast as A
from reactc.checks.walk import subexprs
from reactc.checks import run_passes
from reactc.lsp.analysis import analyse
from reactc.scope import BUILT_IN_FUNCTION, BUILT_IN_VALUE, LOCAL, TASK, Scope
from reactc.diagnostics import Diagnostics
from reactc.parser import parse
from reactc.source import Source

ROOT = Path(__file__).resolve().parents[2]
ALL_SPECS = sorted((ROOT / "examples").glob("**/*.react")) + sorted((ROOT / "tests" / "diagnostics").glob("*.react"))
# a spec with a syntax error has no names to resolve: only those that parse are compared
SPECS = [p for p in ALL_SPECS if parse(Source.read(str(p)), Diagnostics()) is not None]

SPEC = """controller s
period 1 ms
const k = 2
param k = 3
const time = 1
effector e { x y }
receptor r : real
task t {
  partition {
    A: r > k -> C
    B: r <= k -> continue
  }
  main reaction m { steps 3 as i { e.x = i } }
  reaction C { step { e.y = r } }
}
task t { main reaction m { step { e.x = 0 } } }
"""


def _scope() -> Scope:
    spec = parse(Source("s.react", SPEC), Diagnostics())
    assert spec is not None
    return Scope(spec)


def test_the_first_declaration_is_what_a_name_stands_for() -> None:
    scope = _scope()
    m = scope.resolve("k")
    assert m is not None and m.kind == "const" and isinstance(m.node, A.Const)
    assert scope.resolve("t").kind == TASK and scope.resolve("t").node is scope.spec.tasks[0]


def test_the_order_is_local_built_in_value_task() -> None:
    scope = _scope()
    assert scope.resolve("i", {"i": None}).kind == LOCAL
    assert scope.resolve("k", {"k": None}).kind == LOCAL  # a step variable is nearest
    assert scope.resolve("time").kind == BUILT_IN_VALUE  # `const time` is refused; the name stays the built-in
    assert scope.resolve("abs").kind == BUILT_IN_FUNCTION
    assert scope.resolve("nothing") is None


def test_components_reactions_and_states() -> None:
    scope = _scope()
    assert scope.component("e", "y") is not None and scope.component("e", "z") is None
    assert scope.reaction("t", "C").name == "C" and scope.reaction("t", "D") is None
    assert [(s.task, s.id) for s in scope.states("reaction", "m")] == [(0, 0), (1, 2)]
    assert [(s.task, s.id) for s in scope.states("subspace", "B")] == [(0, 1)]
    assert [(s.task, s.id) for s in scope.states("subspace", "fault")] == [(0, -2), (1, -2)]
    assert [(s.task, s.id) for s in scope.states("task", "t")] == [(0, 0), (1, 1)]


@pytest.mark.parametrize("spec", SPECS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_language_server_resolves_as_the_checker(spec: Path) -> None:
    source = Source.read(str(spec))
    parsed = parse(source, Diagnostics())
    assert parsed is not None
    model = run_passes(parsed, Diagnostics())  # what the name pass resolved, errors or not
    an = analyse(source.text, str(spec))
    by_span = {o.span: o for o in an.occurrences if not o.is_declaration}
    checked = 0
    names = [n for e in _expressions(model.spec) for n in subexprs(e) if isinstance(n, A.Name)]
    names += [A.Name(st.target.span, st.target.name) for st in _assignments(model.spec)]
    for x in names:
        if x.name in model.symbols and x.span in by_span:
            entity = by_span[x.span].entity
            if entity is not None and entity.kind == "step variable":
                continue  # a step variable hides the declared name inside its steps
            # the language server parses the text again: the same declaration is at the same place
            assert entity is not None and entity.span == model.symbols[x.name].decl.ident.span, (x.name, x.span)
            checked += 1
    assert checked or not names


def _assignments(spec: A.Spec):
    for h in spec.handlers:
        yield from h.body
    for t in spec.tasks:
        for r in t.reactions:
            for item in r.items:
                yield from item.body


def _expressions(spec: A.Spec):
    for d in spec.decls:
        for e in (getattr(d, "expr", None), getattr(d, "init", None), getattr(d, "event", None)):
            if isinstance(e, A.Expr):
                yield e
    for t in spec.tasks:
        if t.until is not None:
            yield t.until
        for part in t.partitions:
            yield from (r.pred for r in part.rules if r.pred is not None)
        for r in t.reactions:
            for item in r.items:
                yield from (s.expr for s in item.body)


def test_every_example_is_compared() -> None:
    """Only diagnostics cases may be left out (for their syntax errors), never an example."""
    examples = [p for p in ALL_SPECS if "examples" in p.relative_to(ROOT).parts[:1]]
    assert examples and all(p in SPECS for p in examples)
