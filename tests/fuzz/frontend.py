"""The front end as the fuzzers drive it: read, parse, check, lower and render one spec's
text, never compile C. A spec may be wrong (that is a diagnostic); anything else that
escapes — an exception, a RecursionError, a diagnostic outside the file, an "internal
error" — is a bug, raised as FrontEndBug or as itself."""

from __future__ import annotations

from pathlib import Path

from reactc.checks import check
from reactc.diagnostics import Diagnostics, render_all
from reactc.emit import render
from reactc.lower import lower
from reactc.parser import parse
from reactc.source import Source

ROOT = Path(__file__).resolve().parent.parent.parent
CORPUS = Path(__file__).resolve().parent / "corpus"


class FrontEndBug(AssertionError):
    """The front end broke one of its own promises on some input."""


def seed_specs() -> list[Path]:
    """The specs the fuzzers start from: examples, diagnostics cases, golden specs."""
    return sorted(ROOT.glob("examples/*/*.react")) + sorted(ROOT.glob("examples/*/*/*.react")) \
        + sorted(ROOT.glob("tests/diagnostics/*.react")) \
        + sorted(ROOT.glob("tests/golden/*/spec.react"))


def _check_located(source: Source, diags: Diagnostics) -> None:
    lines = source.text.split("\n")
    for d in diags.items:
        if "internal error" in d.message:
            raise FrontEndBug(f"internal error reported as a diagnostic: {d.message}")
        for sp in [d.span] + [n.span for n in d.notes if n.span is not None]:
            if not (1 <= sp.line <= len(lines) and 1 <= sp.col <= len(lines[sp.line - 1]) + 1
                    and sp.end_line >= sp.line):
                raise FrontEndBug(f"{d.message!r} at {sp} lies outside the file")


def run_front_end(text: str, path: str = "fuzz.react") -> bool:
    """Run the whole front end on text; True when it reached C text (the spec is valid)."""
    source = Source(path, text)
    diags = Diagnostics()
    spec = parse(source, diags)
    model = check(spec, diags) if spec is not None else None
    render_all(source, diags)
    _check_located(source, diags)
    if (model is None) != diags.has_errors:
        raise FrontEndBug("a model came back with errors, or none without")
    if model is None:
        return False
    files = render(lower(model, path, text), "/nonexistent/runtime/build")
    if not all(isinstance(t, str) and t for t in files.values()):
        raise FrontEndBug("render gave an empty file")
    return True
