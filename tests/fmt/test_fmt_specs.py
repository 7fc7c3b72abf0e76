"""`reactc fmt` over every spec in the repository: the examples, the diagnostics cases, the
golden specs, the fuzz seeds and the specs of the semantics cases. Formatting twice
changes nothing; the formatted spec gets the same diagnostics as the original, and one
that checks compiles to the same C but for #line directives and comments (which quote
the spec's text and lines). A spec with syntax errors is refused with the parser's own
diagnostics, and every shipped example is already formatted."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from reactc import cli
from reactc.compilation import Compilation
from reactc.checks import check
from reactc.diagnostics import DiagnosticError, Diagnostics, render_all
from reactc.driver import FrontEnd
from reactc.fmt import format_source
from reactc.parser import parse
from reactc.source import Source

ROOT = Path(__file__).resolve().parent.parent.parent
EXAMPLES = sorted(p for p in (ROOT / "examples").rglob("*.react") if not p.is_symlink())


def _case_spec(path: Path) -> str:
    """The `== spec` section of a tests/semantics case."""
    lines, inside = [], False
    for line in path.read_text().splitlines():
        if line.startswith("== "):
            inside = line.strip() == "== spec"
        elif inside:
            lines.append(line)
    return "\n".join(lines).strip() + "\n"


def _all_specs() -> dict[str, str]:
    """Every distinct spec text, by the path it is first found at."""
    found: dict[str, str] = {}
    tests = sorted(p for p in (ROOT / "tests").rglob("*.react") if not p.is_symlink())
    corpus = ROOT / "tests" / "fuzz" / "corpus"  # mostly copies: named after their originals
    files = EXAMPLES + [p for p in tests if corpus not in p.parents] + [p for p in tests if corpus in p.parents]
    texts = [(str(p.relative_to(ROOT)), p.read_text()) for p in files]
    texts += [(str(p.relative_to(ROOT)), _case_spec(p)) for p in sorted((ROOT / "tests" / "semantics").glob("*.case"))]
    seen: set[str] = set()
    for name, text in texts:
        if text not in seen:
            seen.add(text)
            found[name] = text
    return found


SPECS = _all_specs()


def front_end_of(path: str, text: str) -> tuple[FrontEnd, bool]:
    """The front end of the text, and whether it parsed (no syntax errors)."""
    source = Source(path, text)
    diags = Diagnostics()
    spec = parse(source, diags)
    model = check(spec, diags) if spec is not None else None
    return FrontEnd(path, source, diags, model), spec is not None


def _said(fe: FrontEnd) -> list[tuple[str, str]]:
    """The diagnostics, without where they are (line numbers in messages included)."""
    return sorted((d.severity, re.sub(r"\bline \d+", "line N", d.message)) for d in fe.diags.items)


_C_COMMENT_OR_STRING = re.compile(r'"(?:\\.|[^"\\\n])*"|/\*.*?\*/', re.S)


def c_code(files: dict[str, str]) -> dict[str, str]:
    """The generated files without #line lines and without comments."""
    out = {}
    for name, text in files.items():
        text = "\n".join(line for line in text.split("\n") if not line.startswith("#line "))
        out[name] = _C_COMMENT_OR_STRING.sub(lambda m: m.group() if m.group().startswith('"') else "", text)
    return out


def test_the_specs_are_found() -> None:
    assert len(EXAMPLES) >= 7
    assert sum(name.startswith("tests/diagnostics/") for name in SPECS) >= 100
    assert sum(name.startswith("tests/semantics/") for name in SPECS) >= 30
    assert sum(name.startswith("tests/golden/") for name in SPECS) >= 8


@pytest.mark.parametrize("name", sorted(SPECS))
def test_formatting_keeps_the_spec(name: str) -> None:
    text = SPECS[name]
    before, parsed = front_end_of(name, text)
    if not parsed:  # syntax errors
        with pytest.raises(DiagnosticError) as refused:
            format_source(text, name)
        assert render_all(refused.value.source, refused.value.diags) == render_all(before.source, before.diags)
        return
    formatted = format_source(text, name)
    assert format_source(formatted, name) == formatted, "formatting twice changes the spec"
    after, _ = front_end_of(name, formatted)
    assert _said(after) == _said(before)
    if before.model is not None:
        assert after.model is not None
        assert c_code(Compilation(after).files) == c_code(Compilation(before).files)


@pytest.mark.parametrize("example", EXAMPLES, ids=lambda p: str(p.relative_to(ROOT / "examples")))
def test_every_example_is_formatted(example: Path) -> None:
    assert format_source(example.read_text(), str(example)) == example.read_text()


def test_fmt_check_passes_on_all_examples(capsys: pytest.CaptureFixture[str]) -> None:
    assert cli.main(["fmt", "--check", *map(str, EXAMPLES)]) == 0
    assert capsys.readouterr().out == ""
