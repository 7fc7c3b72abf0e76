"""The `require` form: how a formula parses (the temporal words are the formula's own, a
name elsewhere), what the checker makes of it (the formula tree, bounds in periods, when it
is judged, what its else does), the formatter's layout of it, and the language server's
view of it. The errors are in tests/diagnostics/require_*.react."""

from __future__ import annotations

import textwrap

import pytest

from reactc import ast as A
from reactc.checks import check
from reactc.diagnostics import Diagnostics, render_all
from reactc.fmt import format_source
from reactc.lsp.analysis import analyse, completions, definition, hover
from reactc.parser import parse
from reactc.source import Source

HEAD = """\
controller c
period 2 ms
param w = 0.5
effector belt
effector robot { x y }
receptor dist : real [0 .. 4]
receptor g : bool
memory once : real = 0
virtual near : bool = dist < 0.3
"""

TASK = """\
task go until time > 1 {
  partition {
    A: dist < 2 -> continue
    C: otherwise -> B
  }
  main reaction M { repeat { belt += w * dt } }
  reaction B { step { belt -= w * dt } }
}
"""


def spec_of(requirements: str, task: str = TASK) -> str:
    return HEAD + textwrap.dedent(requirements) + task


def parsed(text: str) -> A.Spec:
    d = Diagnostics()
    spec = parse(Source("t.react", text), d)
    assert spec is not None and not d.items, render_all(Source("t.react", text), d)
    return spec


def checked(text: str):
    d = Diagnostics()
    src = Source("t.react", text)
    spec = parse(src, d)
    model = check(spec, d) if spec is not None else None
    assert model is not None and not d.errors, render_all(src, d)
    return model


def test_the_temporal_words_are_operators_in_a_formula_and_names_elsewhere() -> None:
    # `memory once` is declared in HEAD and assigned in a step; in the formula, once is the operator
    model = checked(spec_of("""\
        require r: once[0 s, 10 ms] dist > 1
        """).replace("repeat { belt += w * dt }", "repeat { belt += w * dt; once = 2 }"))
    (r,) = model.requirements
    assert (r.formula.op, r.formula.lo, r.formula.hi) == ("once", 0, 5)
    assert model.symbols["once"].kind == "memory"
    d = Diagnostics()
    parse(Source("t.react", spec_of("require r: once > 1\n")), d)
    assert d.has_errors  # inside a formula it is always the operator


def test_the_forms_of_a_formula() -> None:
    spec = parsed(spec_of("""\
        require a: always (dist < 3 -> eventually[0 s, 10 ms] near) else halt error "far"
        require b: (dist > 0) since[2 periods, inf) g
                   and historically[0, 4 ms] not g
        require c: abs(belt - prev belt) <= 0.01
        require d: prev (dist < 1) or subspace == fault or task != go
        """))
    a, b, c, d = spec.requirements
    assert isinstance(a.formula, A.Temporal) and a.formula.op == "always" and a.formula.interval is None
    implies = a.formula.operand
    assert isinstance(implies, A.Binary) and implies.op == "->"
    ev = implies.right
    assert isinstance(ev, A.Temporal) and ev.interval is not None and ev.interval.closed
    assert a.halt is not None and a.halt.kind == "error" and a.halt.message == "far"
    assert isinstance(b.formula, A.Binary) and b.formula.op == "and"  # over two lines
    since = b.formula.left
    assert isinstance(since, A.Since) and since.interval is not None
    assert since.interval.hi.value is None and not since.interval.closed
    prev = c.formula.left.args[0].right  # type: ignore[attr-defined]
    assert isinstance(prev, A.Prev) and isinstance(prev.operand, A.Name)
    assert isinstance(d.formula, A.Binary) and isinstance(d.formula.left.left, A.Prev)  # type: ignore[attr-defined]


def test_a_task_holds_its_own_requirements() -> None:
    spec = parsed(spec_of("", TASK.replace("  main reaction", "  require r: dist < 3 else B\n  main reaction")))
    assert not spec.requirements
    (r,) = spec.tasks[0].requirements
    assert r.reaction is not None and r.reaction.name == "B"


def test_what_the_checker_makes_of_a_formula() -> None:
    model = checked(spec_of("""\
        require a: always (dist < 3 -> eventually[0 s, 10 ms] near)
        require b: eventually dist < 0.1
        require c: not historically[0 s, 20 ms] reaction == B
        require d: (dist > 0) since[1 periods, inf) g
        """))
    a, b, c, d = model.requirements
    assert a.judged == "each" and a.formula.op == "implies"  # the top `always` is the default
    ev = a.formula.args[1]
    assert (ev.op, ev.lo, ev.hi) == ("eventually", 0, 5)  # 10 ms at 2 ms
    assert ev.args[0].op == "bool"
    assert a.formula.args[0].op == "cmp" and a.formula.args[0].cmp == "<"
    assert b.judged == "run" and b.formula.op == "cmp"
    h = c.formula.args[0]
    assert (h.op, h.lo, h.hi) == ("historically", 0, 10)
    state = h.args[0]
    assert state.op == "state" and state.word == "reaction" and state.states == ((0, 1),)
    assert (d.formula.op, d.formula.lo, d.formula.hi) == ("since", 1, None)


def test_the_formatter_keeps_a_formula_as_written_but_its_spacing() -> None:
    text = spec_of("""\
        require  smooth :abs( belt-prev belt )<=0.01 else halt error "jump"
        require r: (dist > 0) since [2 periods , inf) g
                   and historically [0, 4 ms] not g
        """)
    out = format_source(text)
    assert 'require smooth: abs(belt - prev belt) <= 0.01 else halt error "jump"\n' in out
    assert "require r: (dist > 0) since[2 periods, inf) g\n           and historically[0, 4 ms] not g\n" in out
    assert format_source(out) == out


def test_the_language_server_knows_requirements() -> None:
    text = spec_of("", TASK.replace("  main reaction", "  require stays: not historically[0 s, 20 ms] "
                                    "reaction == B else B\n  main reaction"))
    an = analyse(text, "t.react")
    assert not an.diagnostics
    lines = text.split("\n")
    row = next(i for i, ln in enumerate(lines) if "require stays" in ln)
    line = lines[row]
    shown, _ = hover(an, row + 1, line.index("stays") + 1)
    assert "**requirement** `stays`" in shown and "applies while task `go` is current" in shown
    assert "reaction `B` starts in the next period" in shown
    # `reaction == B` and `else B` name the reaction B of task go
    b_decl = next(i for i, ln in enumerate(lines) if "reaction B {" in ln)
    for col in (line.index("== B") + 4, line.rindex("B") + 1):
        where = definition(an, row + 1, col)
        assert where is not None and where.line == b_decl + 1
    words = {c.label for c in completions(an, "  require r: ")}
    assert {"once", "historically", "always", "eventually", "since", "prev", "require"} <= words


@pytest.mark.parametrize("line", [
    "require r: once x > 1",
    "require r: x < 1 -> y > 2",
])
def test_formula_words_elsewhere_are_no_formula(line: str) -> None:
    # In a virtual, `once` is a name and `->` would be a partition's arrow: a syntax error.
    d = Diagnostics()
    text = HEAD + line.replace("require r:", "virtual v =") + "\n" + TASK
    parse(Source("t.react", text), d)
    assert d.has_errors
