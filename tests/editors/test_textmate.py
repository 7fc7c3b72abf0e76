"""The TextMate grammar (editors/textmate/react.tmLanguage.json) against the language:
every example and test spec tokenised by it agrees with grammar/react.lark's lexer, its word
lists are the grammar's keywords and the checker's builtins, types and units, and the
checker that says so does fail when the grammar is wrong."""

from __future__ import annotations

import copy
import json
import plistlib

import pytest

from reactc.checks.model import BUILTIN_FUNCS, BUILTIN_VALUES, TYPE_NAMES
from reactc.checks.types import UNITS
from reactc.parser import HALT_KINDS

from .scopes import ROOT, load, spec_files

cs = load()


@pytest.fixture(scope="module")
def grammar():
    g = cs.TextMateGrammar()
    g.check()
    return g


def mutated(tmp_path, edit):
    """The grammar with `edit(raw)` applied, written to tmp_path, loaded."""
    raw = copy.deepcopy(json.loads(cs.GRAMMAR.read_text()))
    edit(raw)
    path = tmp_path / "react.tmLanguage.json"
    path.write_text(json.dumps(raw))
    g = cs.TextMateGrammar(path)
    g.check()
    return g


def keyword_rule(raw, scope):
    return next(p for p in raw["repository"]["keywords"]["patterns"] if p["name"] == scope)


def scopes_of(grammar, line: str, word: str) -> tuple[str, ...]:
    start = line.index(word)
    for s, e, sc in grammar.tokenize_lines([line])[0]:
        if s <= start < e:
            return sc[1:]
    return ()


def test_the_grammar_is_for_react_files(grammar):
    assert grammar.scope_name == "source.react"
    assert grammar.raw["fileTypes"] == ["react"]


@pytest.mark.parametrize("path", spec_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_spec_is_scoped_as_the_lexer_reads_it(grammar, path):
    problems = cs.check_file(grammar, path)
    assert not problems, "\n".join(map(str, problems))


def test_every_terminal_of_the_lexer_has_an_expected_scope():
    # So a new operator or bracket in grammar/react.lark fails here until the checker (and
    # with it the grammar) knows what it should look like.
    lexer = cs.lark_lexer()
    blanks = {n for n in lexer.ignore_tokens if n.startswith("__IGNORE")}  # %ignore of a bare pattern
    terminals = {t.name for t in lexer.terminals} - blanks
    assert terminals - cs.keyword_terminals() - {"NAME", "NUMBER", "_SEP"} == set(cs.TERMINAL_SCOPE)


def test_the_specs_cover_what_is_checked():
    # The run above means something only if the specs hold every kind of token and the lexer's
    # refusals (an illegal character, an open string, an open comment).
    kinds, refused = set(), set()
    for path in spec_files():
        tokens, regions = cs.lex(path.read_text(encoding="utf-8"))
        kinds.update(t.type for t in tokens)
        refused.update(r.kind for r in regions)
    assert set(cs.TERMINAL_SCOPE) | {"NAME", "NUMBER", "_SEP"} <= kinds
    assert cs.keyword_terminals() <= kinds
    assert refused == {"illegal", "string", "comment"}


def test_the_word_lists_are_the_languages(grammar):
    words = cs.language_words()
    assert words["function"] == BUILTIN_FUNCS and words["value"] == set(BUILTIN_VALUES)
    assert words["type"] == set(TYPE_NAMES) and words["unit"] == set(UNITS)
    assert words["halt"] == set(HALT_KINDS)
    assert {"controller", "partition", "otherwise", "main", "atomic", "from", "until", "as",
            "true", "false", "and", "not"} <= words["keyword"]
    got = cs.word_classes(grammar)
    for cls, want in words.items():
        assert got[cls] == want, cls


def test_a_keyword_left_out_of_the_grammar_is_caught(tmp_path):
    def drop_repeat(raw):
        rule = keyword_rule(raw, "keyword.control.react")
        rule["match"] = rule["match"].replace("|repeat", "")

    g = mutated(tmp_path, drop_repeat)
    assert cs.word_classes(g)["keyword"] == cs.language_words()["keyword"] - {"repeat"}
    text = "controller c\nperiod 1 ms\ntask t {\n  reaction r { repeat { } }\n}\n"
    problems = cs.check_text(g, text, "t.react")
    assert [str(p) for p in problems] == [
        "t.react:4:16: error: keyword 'repeat': not scoped as a keyword (has no scope)"]


def test_a_word_the_language_lacks_is_caught(tmp_path):
    def add_loop(raw):
        rule = keyword_rule(raw, "keyword.control.react")
        rule["match"] = rule["match"].replace("(?:step|", "(?:loop|step|")

    g = mutated(tmp_path, add_loop)
    assert cs.word_classes(g)["keyword"] - cs.language_words()["keyword"] == {"loop"}
    problems = cs.check_text(g, "controller c\nvirtual v = loop\n")
    assert any("name 'loop' has the scope keyword.control.react" in p.message for p in problems)


def test_a_comment_rule_that_stops_short_is_caught(tmp_path):
    def no_block_comments(raw):
        raw["repository"]["comments"]["patterns"] = [
            p for p in raw["repository"]["comments"]["patterns"] if "begin" not in p]

    g = mutated(tmp_path, no_block_comments)
    problems = cs.check_text(g, "controller c /* if\n then */\n")
    messages = [str(p) for p in problems]
    assert messages == [
        "<text>:1:14: error: block_comment '/* if\\n then */': not scoped comment.block "
        "(has keyword.operator.arithmetic.react)",
        "<text>:1:14: error: block_comment '/* if\\n then */' has a scope of code inside it: "
        "keyword.operator.arithmetic.react"]


def test_a_keyword_scoped_inside_a_comment_is_caught(tmp_path):
    def keywords_in_comments(raw):
        raw["repository"]["comments"]["patterns"][0]["patterns"] = [{"include": "#keywords"}]

    g = mutated(tmp_path, keywords_in_comments)
    problems = cs.check_text(g, "controller c\n/* the\n if */\n")
    assert [str(p) for p in problems] == [
        "<text>:3:2: error: block_comment '/* the\\n if */' has a scope of code inside it: "
        "comment.block.react keyword.control.conditional.react"]


def test_numbers_of_the_wrong_kind_are_caught(tmp_path):
    def swap(raw):
        nums = raw["repository"]["numbers"]["patterns"]
        nums[0]["name"], nums[1]["name"] = nums[1]["name"], nums[0]["name"]

    g = mutated(tmp_path, swap)
    problems = cs.check_text(g, "controller c\nconst a = 0b101\nconst b = 0x1F\nconst c = 2.5e3\n")
    assert [(p.line, p.col) for p in problems] == [(2, 11), (3, 11)]
    assert "not scoped constant.numeric.integer.binary" in problems[0].message


def test_a_unit_missing_from_the_grammar_is_caught(tmp_path):
    def no_us(raw):
        unit = raw["repository"]["unit"]
        unit["match"] = unit["match"].replace("|us", "")

    g = mutated(tmp_path, no_us)
    assert cs.word_classes(g)["unit"] == {"s", "ms"}
    problems = cs.check_text(g, "controller c\nperiod 500 us\n")
    assert [str(p) for p in problems] == [
        "<text>:2:12: error: name 'us' is a unit here but not scoped so (has meta.period.react)"]


def test_an_illegal_character_must_be_invalid(tmp_path):
    def no_invalid(raw):
        raw["repository"]["tokens"]["patterns"] = [
            p for p in raw["repository"]["tokens"]["patterns"] if p["include"] != "#invalid"]

    g = mutated(tmp_path, no_invalid)
    problems = cs.check_text(g, "controller c\nconst a = 1 @ 2\n")
    assert [str(p) for p in problems] == [
        "<text>:2:13: error: an illegal character: not scoped invalid.illegal (has no scope)"]


@pytest.mark.parametrize("line, word, scopes", [
    ("period 2 ms // tick", "ms", ("meta.period.react", "keyword.other.unit.react")),
    ("period 2ms", "ms", ("meta.period.react", "keyword.other.unit.react")),
    ("period 2 ms /* a */ /* b */", "ms", ("meta.period.react", "keyword.other.unit.react")),
    ("period 2 * s + 1 ms", "s", ("meta.period.react",)),
    ("virtual ms = 2", "ms", ("entity.name.variable.react",)),
    ("receptor G3 : bool", "G3", ("entity.name.variable.react",)),
    ("receptor G3 : bool", "bool", ("support.type.primitive.react",)),
    ("receptor int : real", "int", ("entity.name.variable.react",)),
    ("const if = 1", "if", ("entity.name.constant.react", "keyword.control.conditional.react")),
    ("controller conveyor_grasp", "conveyor_grasp", ("entity.name.type.controller.react",)),
    ("main reaction B00 {", "B00", ("entity.name.function.reaction.react",)),
    ("main reaction B00 {", "main", ("storage.modifier.react",)),
    ("steps n as i {", "i", ("entity.name.variable.local.react",)),
    ("then halt error \"jam\"", "error", ("constant.language.halt.react",)),
    ("virtual v = bits(G3, G4)", "bits", ("support.function.builtin.react",)),
    ("robot.min += 1", "min", ()),
    ("x2min = 1", "min", ()),
    ("robot.step += 1", "step", ("keyword.control.react",)),
    ("y = time * dt", "dt", ("variable.language.react",)),
    ("halt error \"a \\\"b\\\" c\"", "\\\"", ("string.quoted.double.react", "constant.character.escape.react")),
    ("x = 0b0101 + 0x1F", "0x1F", ("constant.numeric.integer.hexadecimal.react",)),
    ("x = 1.5e-3", "1.5e-3", ("constant.numeric.float.decimal.react",)),
    ("x = 1e3", "1e3", ("constant.numeric.float.decimal.react",)),
    ("int [0..3]", "..", ("keyword.operator.range.react",)),
    ("V01: v == 0b01 -> B01", "->", ("keyword.operator.arrow.react",)),
    ("a -= -1", "-=", ("keyword.operator.assignment.compound.react",)),
    ("x = a // if then", "if", ("comment.line.double-slash.react",)),
    ("s = \"if // not a comment\"", "//", ("string.quoted.double.react",)),
    ("x = a ! b", "!", ("invalid.illegal.character.react",)),
])
def test_a_line_gets_the_scopes_an_editor_should_show(grammar, line, word, scopes):
    assert scopes_of(grammar, line, word) == scopes


def test_a_partition_names_its_subspaces_and_a_block_comment_spans_lines(grammar):
    lines = ["task t {", "  partition { A: x -> continue", "    /* B: no", "    label */ B: otherwise -> halt ok",
             "  }", "  C: y", "}"]
    toks = grammar.tokenize_lines(lines)

    def at(n, word):
        line = lines[n]
        start = line.index(word)
        return next(sc[1:] for s, e, sc in toks[n] if s <= start < e)

    assert at(1, "A") == ("meta.partition.react", "entity.name.label.subspace.react")
    assert at(2, "B") == ("meta.partition.react", "comment.block.react")
    assert at(3, "label") == ("meta.partition.react", "comment.block.react")
    assert at(3, "B") == ("meta.partition.react",)  # after '*/': no '{' or ';' before it
    assert at(3, "otherwise") == ("meta.partition.react", "keyword.control.react")
    assert at(4, "}") == ("meta.partition.react", "punctuation.section.braces.end.react")
    assert at(5, "C") == ()  # the partition has ended


@pytest.mark.parametrize("regex, why", [
    (r"\h+", "an escape only one"),
    (r"(?<name>x)", "a named group"),
    (r"(?P<name>x)", "a Python-only group"),
    (r"[[:alpha:]]", "a POSIX bracket"),
    (r"(?~abc)", "an absent group"),
    (r"a{1,3}+", "'{n,m}+'"),
    (r"(?i)abc", "inline flags"),
    (r"(a)\1", "a back-reference"),
    (r"\Gx", "an escape only one"),
    (r"[a-z&&[^q]]", "a class intersection"),
])
def test_regexes_keep_to_what_oniguruma_and_python_share(regex, why):
    assert cs.lint_regex(regex).startswith(why)


@pytest.mark.parametrize("regex", [r"\\h", r"(?<=[{;])x", r"(?<!(?<!\.)\.)x", r"\[[a]\]", r"[+-]=(?!=)",
                                   r"(?>a+)b", r"a*+b", r"x{2}"])
def test_portable_regexes_pass(regex):
    assert cs.lint_regex(regex) is None


def test_an_unportable_regex_is_refused(tmp_path):
    def posix(raw):
        raw["repository"]["names"]["match"] = "[[:alpha:]_][[:alnum:]_]*"

    with pytest.raises(cs.GrammarError, match=r"#names: .* uses a POSIX bracket"):
        mutated(tmp_path, posix)


def test_the_command_line(tmp_path, capsys):
    ok = ROOT / "examples" / "conveyor" / "conveyor.react"
    assert cs.main([str(ok)]) == 0
    assert capsys.readouterr().out == "1 files checked, 0 problems\n"

    raw = json.loads(cs.GRAMMAR.read_text())
    rule = keyword_rule(raw, "keyword.declaration.react")
    rule["match"] = rule["match"].replace("|effector", "")
    raw["repository"]["declarations"]["patterns"] = [
        p for p in raw["repository"]["declarations"]["patterns"] if "(effector)" not in p["match"]]
    bad = tmp_path / "g.json"
    bad.write_text(json.dumps(raw))
    assert cs.main(["--grammar", str(bad), str(ok)]) == 1
    out = capsys.readouterr()
    assert "the keyword words differ from the language's: missing ['effector'], extra []" in out.err
    assert f"{ok}:24:1: error: keyword 'effector': not scoped as a keyword (has no scope)" in out.err
    assert out.out.startswith("1 files checked, ")

    assert cs.main(["--grammar", str(tmp_path / "none.json")]) == 1
    assert capsys.readouterr().err == f"{tmp_path / 'none.json'}: error: No such file or directory\n"


def test_the_plist_for_sublime_text_is_the_grammar(tmp_path, capsys):
    to_plist = load(ROOT / "editors" / "textmate" / "to_plist.py")
    out = tmp_path / "Packages" / "User" / "Reaction.tmLanguage"
    assert to_plist.main([str(out)]) == 0
    want = json.loads(cs.GRAMMAR.read_text())
    del want["$schema"]
    assert plistlib.loads(out.read_bytes()) == want
    assert [p.name for p in out.parent.iterdir()] == ["Reaction.tmLanguage"]  # no temp file left
    (tmp_path / "file").write_text("")
    assert to_plist.main([str(tmp_path / "file" / "x.tmLanguage")]) == 1
    assert capsys.readouterr().err.startswith(f"error: cannot write {tmp_path / 'file' / 'x.tmLanguage'}: ")
    assert to_plist.main([]) == 2
