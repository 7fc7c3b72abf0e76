"""The language server's knowledge of a document, in process (no pygls needed): the same
diagnostics as `reactc check`, no exception on any text, every use of a name resolved to
its declaration, hover text, completion."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from reactc.driver import front_end
from reactc.lsp.analysis import analyse, completions, definition, hover, keywords
from reactc.grammar import FORMULA_WORDS, lark_parser

from lsp_texts import KINDS, at

ROOT = Path(__file__).resolve().parents[2]

def specs() -> list[Path]:
    return sorted((ROOT / "tests" / "diagnostics").glob("*.react")) + sorted(ROOT.glob("examples/*/*.react"))


def test_the_diagnostics_are_those_of_reactc_check() -> None:
    """Every example and every diagnostics case: the same errors and warnings, spans and
    notes as `reactc check` finds in the file."""
    files = specs()
    assert len(files) > 50
    for path in files:
        fe = front_end(str(path))
        an = analyse(path.read_text(encoding="utf-8", errors="replace"), str(path))
        key = lambda d: (d.span.line, d.span.col, d.severity, d.message)  # noqa: E731
        assert sorted(an.diagnostics, key=key) == sorted(fe.diags.items, key=key), path


def test_a_partition_gap_is_reported_with_its_witness() -> None:
    text = (ROOT / "examples/distance/distance.react").read_text()
    broken = re.sub(r"\n *no_wall:.*", "", text)
    an = analyse(broken, "d.react")
    (d,) = an.diagnostics
    assert d.message == "the partition of task 'keep' does not cover every reading"
    assert (d.span.line, d.span.col) == at(broken, "partition {")
    assert d.notes[0].message == "witness: dist = 4 lies in no subspace"
    assert [n.span.line for n in d.notes if n.span] == [at(broken, "too_far:")[0], at(broken, "in_band:")[0]]


@pytest.mark.parametrize("text", [
    "", "\x00", "controller", "controller x\nperiod", "controller x\n\ud800 period 1 ms",
    "controller x\nperiod 1 ms\ntask t { partition { a: 1 / 0 > 1 -> continue } }",
    "controller x\nperiod 1 ms\nvirtual v = " + "(" * 3000 + "1" + ")" * 3000,
    "/*", "controller x\n" + "task t { " * 500,
])
def test_no_text_makes_it_raise(text: str) -> None:
    an = analyse(text, "odd.react")
    assert an.diagnostics  # each of these is wrong somewhere, and says so
    assert all(d.is_error or d.severity == "warning" for d in an.diagnostics)


def test_every_prefix_of_a_spec_is_analysed() -> None:
    """Typing a spec from the top: each prefix (cut mid-line too) gives diagnostics, never
    an exception; a syntax error leaves the declarations before it indexed."""
    text = (ROOT / "examples/conveyor/conveyor.react").read_text()
    names = {e.name for e in analyse(text, "c.react").entities}
    for cut in range(0, len(text), 101):
        an = analyse(text[:cut], "c.react")
        assert an.parsed or any(d.is_error for d in an.diagnostics), cut
        assert {e.name for e in an.entities} <= names
    an = analyse(text[: text.index("task grasp")] + "task grasp {\n  partition {\n    V00: v ==", "c.react")
    assert not an.parsed and an.diagnostics[0].message.startswith("unexpected")
    assert {"x_t", "robot", "measure"} <= {e.name for e in an.entities}


def test_the_fuzz_corpus_is_analysed() -> None:
    corpus = sorted((ROOT / "tests/fuzz/corpus").iterdir())
    assert corpus
    for f in corpus:
        analyse(f.read_bytes().decode("utf-8", errors="replace"), f.name)


# (use, occurrence, declaration, occurrence, kind of the declared name)
USES = [
    ("dist < near", 0, "receptor dist", 0, "receptor"),
    ("near\n", 0, "const near", 0, "const"),
    ("close -> continue", 0, "virtual close", 0, "virtual"),
    ("seen >= 3", 0, "memory seen", 0, "memory"),
    ("seen = 0", 0, "memory seen", 0, "memory"),
    ("gain * dt", 0, "param gain", 0, "param"),
    ("robot.x", 0, "robot {", 0, "effector"),
    ("x +=", 0, "x y }", 0, "component"),
    ("y -=", 0, "y }", 0, "component"),
    ("belt = i", 0, "effector belt", 0, "effector"),
    ("i }", 0, "as i", 0, "step variable"),
    ("slow\n", 0, "reaction slow", 0, "reaction"),
    ("hold\n", 0, "task hold", 0, "task"),
]


@pytest.mark.parametrize("use, n, decl, m, kind", USES, ids=[u[0].strip() for u in USES])
def test_definition_of_every_kind_of_use(use: str, n: int, decl: str, m: int, kind: str) -> None:
    an = analyse(KINDS, "kinds.react")
    assert not an.diagnostics
    name = re.match(r"\w+", use).group()
    where = at(KINDS, decl, m, decl.index(name) if decl.split()[0] != name else 0)
    for into in (0, len(name) - 1, len(name)):  # on its first and last character, and just after
        span = definition(an, *at(KINDS, use, n, into))
        assert span is not None and (span.line, span.col) == where and span.end_col == where[1] + len(name)
    assert an.at(*at(KINDS, use, n)).entity.kind == kind


def test_a_builtin_has_no_definition_and_an_unknown_name_says_so() -> None:
    an = analyse(KINDS, "kinds.react")
    assert definition(an, *at(KINDS, "dt;")) is None
    assert hover(an, *at(KINDS, "dt;"))[0] == "**built-in value** `dt` : `real`"
    broken = analyse(KINDS.replace("gain * dt", "gian * dt"), "kinds.react")
    assert hover(broken, *at(broken.source.text, "gian"))[0] == "`gian`: nothing of this name is declared"


def test_hover_of_a_receptor_gives_kind_type_range_and_declaration() -> None:
    an = analyse(KINDS, "kinds.react")
    text, span = hover(an, *at(KINDS, "dist < near"))
    assert (span.line, span.col, span.end_col) == (*at(KINDS, "dist < near"), at(KINDS, "dist < near")[1] + 4)
    assert text.startswith("**receptor** `dist` : `real [0 .. 4]`")
    assert "trace column and channel: `range`" in text
    line = at(KINDS, "receptor dist")[0]
    assert f"declared at line {line}, column 10:\n```react\nreceptor dist : real [0 .. 4] from \"range\"\n```" in text


def test_hover_of_a_subspace_gives_its_predicate_and_target() -> None:
    an = analyse(KINDS, "kinds.react")
    far = hover(an, *at(KINDS, "far_off"))[0]
    assert far.startswith("**subspace** `far_off`")
    assert "- predicate: `not close`" in far and "- target: `continue`" in far
    near = hover(an, *at(KINDS, "near_by"))[0]
    assert "predicate: `otherwise`" in near and "target: reaction `slow`" in near
    assert "in the partition of task `approach`" in near
    assert "chosen by subspace `near_by`" in hover(an, *at(KINDS, "slow {"))[0]


TENTH = """controller tenth
period 2 ms
effector m
receptor x : real
task t {
  partition {
    A: x < 0.1 -> continue
    B: x > 0.1 -> C
  }
  main reaction R { step { m = 1 } }
  reaction C { step { m = 2 } }
}
"""


def test_hover_of_a_subspace_says_what_its_proof_found_in_the_arithmetic_asked_for() -> None:
    """The hover reads the checker's Proof: x < 0.1 beside x > 0.1 leaves the double 0.1 in
    neither, but no single lies between the two cuts."""
    double = hover(analyse(TENTH, "tenth.react"), *at(TENTH, "A: x"))[0]
    assert "- partition not proven (see its errors) in IEEE double, by an interval sweep" in double
    assert "- holds for `x` in [-inf, 0.09999999999999999]" in double
    single = hover(analyse(TENTH, "tenth.react", "float"), *at(TENTH, "B: x"))[0]
    assert "- partition proven disjoint and complete in IEEE single (`--real float`), by an interval sweep" in single
    assert "- holds for `x` in [0.1, inf]" in single
    overlap = TENTH.replace("x > 0.1", "x >= 0.05")
    assert "- overlaps `B`: x = 0.05" in hover(analyse(overlap, "o.react"), *at(overlap, "A: x"))[0]


def test_hover_of_other_kinds() -> None:
    an = analyse(KINDS, "kinds.react")
    facts = {
        "near =": ["**const** `near` : `real`", "value: `0.4`"],
        "gain :": ["**param** `gain` : `real [0 .. 10]`", "default: `2.0`", "--set gain=VALUE"],
        "seen :": ["**memory** `seen` : `int [0 .. 100]`", "initial value: `0`"],
        "close =": ["**virtual** `close` : `bool`", "definition: `dist < near`"],
        "robot {": ["**effector** `robot` : `real`", "components: `robot.x`, `robot.y`"],
        "x +=": ["**component** `robot.x` : `real`", "a component of the effector `robot`"],
        "i }": ["**step variable** `i` : `int`", "the steps of `steps 10 as i` in reaction `go`: 1 to 10"],
        "approach until": ["**task** `approach`", "until `seen >= 3`", "subspaces: `far_off`, `near_by`",
                           "reactions: `go` (main), `slow`"],
        "go {": ["**reaction** `go`", "the main reaction of task `approach`", "then task `hold`"],
        "stay": ["then `halt ok`"],
        "every_kind": ["**controller** `every_kind`", "period: `period 10 ms`"],
        "dt;": ["**built-in value** `dt` : `real`"],
    }
    for needle, parts in facts.items():
        text = hover(an, *at(KINDS, needle))[0]
        for p in parts:
            assert p in text, (needle, p, text)


def test_hover_with_errors_still_knows_declared_types() -> None:
    """A spec whose partition is broken, or that does not parse past a declaration: the
    names still hover with their declared types."""
    gap = analyse(KINDS.replace("    near_by: otherwise -> slow\n", ""), "k.react")
    assert gap.diagnostics and gap.diagnostics[0].message.startswith("the partition of task 'approach'")
    assert hover(gap, *at(gap.source.text, "dist < near"))[0].startswith("**receptor** `dist` : `real [0 .. 4]`")
    broken = KINDS.replace("steps 10 as i {", "steps 10 as {")
    an = analyse(broken, "k.react")
    assert not an.parsed
    assert hover(an, *at(broken, "dist < near"))[0].startswith("**receptor** `dist` : `real [0 .. 4]`")
    assert hover(an, *at(broken, "stay"))[0].startswith("**reaction** `stay`")


def test_keywords_are_the_grammars_words() -> None:
    """Every quoted word of grammar/react.lark is offered, and each is a keyword to the
    lexer (not a NAME); so are the words of a requirement's formula, which the post-lexer
    makes keywords there only."""
    grammar = (ROOT / "grammar/react.lark").read_text()
    quoted = set(re.findall(r'"([A-Za-z_]+)"', grammar))
    assert quoted | set(FORMULA_WORDS) | {"inf"} == set(keywords())
    for k in quoted:
        (tok,) = [t for t in lark_parser().lex(k) if t.type != "_SEP"]
        assert tok.type != "NAME", k
    assert "ok" not in keywords()  # `halt ok`: a name the parser reads, not a keyword


def test_completion_offers_keywords_and_declared_names_with_their_kind() -> None:
    an = analyse(KINDS, "kinds.react")
    items = {c.label: c for c in completions(an, "    ")}
    for k in keywords():
        assert items[k].kind == "keyword"
    assert items["dist"].detail == "receptor : real [0 .. 4]"
    assert items["gain"].detail == "param : real [0 .. 10]"
    assert items["slow"].detail == "reaction of approach"
    assert items["robot.x"].detail == "component of robot"
    assert items["hold"].kind == "task"
    assert items["clamp"].kind == "built-in function"
    assert "every_kind" not in items


def test_completion_after_an_effector_and_a_dot_offers_its_components() -> None:
    an = analyse(KINDS, "kinds.react")
    assert [(c.label, c.detail) for c in completions(an, "  step { robot.")] == [
        ("x", "component of robot"), ("y", "component of robot")]
    assert [c.label for c in completions(an, "  step { robot . y")] == ["x", "y"]


def test_completion_while_a_task_does_not_parse_uses_the_last_parsed_names() -> None:
    good = analyse(KINDS, "kinds.react")
    typing = analyse(KINDS.replace("reaction slow {", "reaction slow { step { robot."
                                   "\n  reaction slower {"), "kinds.react")
    assert not typing.parsed
    assert "slow" not in {e.name for e in typing.entities}
    labels = {c.label for c in completions(typing, "   ", good.entities)}
    assert {"slow", "go", "dist", "approach"} <= labels
