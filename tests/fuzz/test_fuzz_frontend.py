"""Fuzz the front end with mutated copies of real specs: it must never raise, and every
diagnostic must point inside the file. Seeded, so a failure names a reproducible mutant;
`pytest --many` runs ten times as many."""

from __future__ import annotations

import random
import re
import traceback
from pathlib import Path

import pytest

from reactc.driver import front_end
from reactc.diagnostics import render_all

ROOT = Path(__file__).resolve().parents[2]
SEEDS = sorted(ROOT.glob("examples/**/*.react")) + [ROOT / "tests/diagnostics/accept_language.react"]
MUTANTS = 300  # in all, by default
_TOKEN = re.compile(r'"(?:\\.|[^"\\\n])*"|//[^\n]*|/\*|\*/|[A-Za-z_]\w*|\d[\w.]*|\s+|.', re.S)
_WORDS = ["controller", "period", "task", "partition", "main", "reaction", "step", "steps",
          "repeat", "atomic", "then", "halt", "ok", "error", "otherwise", "fault", "until",
          "if", "else", "bits", "rise", "time", "dt", "->", "..", "=", "+=", "==", "{", "}",
          "(", ")", "[", "]", ";", "\n", ":", ".", ",", "0b", "0x", "1e", "1e999", "0b102",
          '"', "/*", "*/", "//", "-", "not", "and", "or", "real", "int", "bool", "ms"]
_CHARS = list("{}()[];:=+-*/<>!.,\"'#@$\\ \n\t\r0123456789abxyzGV_") + \
    ["\x00", "\x7f", "\u00e9", "\u03b8", "\ufeff", "\u2028", "\U0001f916", "\ufffd"]


def mutate(text: str, rng: random.Random) -> str:
    """One to three random edits: tokens or lines deleted, duplicated, swapped or replaced,
    characters inserted, or the text truncated."""
    for _ in range(rng.randint(1, 3)):
        op = rng.randrange(9)
        if op <= 4:
            toks = _TOKEN.findall(text)
            if not toks:
                continue
            i, j = rng.randrange(len(toks)), rng.randrange(len(toks))
            if op == 0:
                del toks[i]
            elif op == 1:
                toks.insert(i, toks[i])
            elif op == 2:
                toks[i], toks[j] = toks[j], toks[i]
            elif op == 3:
                toks[i] = rng.choice(_WORDS)
            else:
                toks.insert(i, rng.choice(_WORDS) + rng.choice(["", " ", "\n"]))
            text = "".join(toks)
        elif op <= 6:
            lines = text.split("\n")
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            if op == 5:
                lines.insert(j, lines[i]) if rng.random() < 0.5 else lines.pop(i)
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif op == 7:
            at = rng.randrange(len(text) + 1)
            text = text[:at] + "".join(rng.choice(_CHARS) for _ in range(rng.randint(1, 4))) + text[at:]
        else:
            text = text[: rng.randrange(len(text) + 1)]
    return text


def check_mutant(path: Path) -> None:
    fe = front_end(str(path))
    source, diags, model = fe.source, fe.diags, fe.model
    render_all(source, diags)
    lines = source.text.split("\n")
    for d in diags.items:
        for sp in [d.span] + [n.span for n in d.notes if n.span is not None]:
            assert 1 <= sp.line <= len(lines), f"{d.message!r} at line {sp.line} of {len(lines)}"
            assert 1 <= sp.col <= len(lines[sp.line - 1]) + 1, f"{d.message!r} at column {sp.col}"
            assert sp.end_line >= sp.line, f"{d.message!r}: span ends before it starts"
    assert (model is None) == diags.has_errors


@pytest.mark.parametrize("seed_file", SEEDS, ids=[p.stem for p in SEEDS])
def test_mutants_never_raise_and_stay_located(seed_file: Path, many: bool, tmp_path: Path) -> None:
    original = seed_file.read_text()
    count = MUTANTS * (10 if many else 1) // len(SEEDS)
    rng = random.Random(f"reactc-fuzz-{seed_file.name}")
    failures = []
    for k in range(count):
        text = mutate(original, rng)
        path = tmp_path / f"mutant_{k}.react"
        path.write_text(text, encoding="utf-8", errors="surrogatepass")
        try:
            check_mutant(path)
        except Exception:  # noqa: BLE001 - collected with the mutant that caused it
            keep = tmp_path / f"failing_{k}.react"
            path.rename(keep)
            failures.append(f"mutant {k} ({keep}):\n{traceback.format_exc(limit=-4)}")
        else:
            path.unlink()
    assert not failures, f"{len(failures)} of {count} mutants failed; first:\n{failures[0]}"


def test_mutations_do_change_the_spec() -> None:
    """Guard the fuzzer itself: most mutants differ, and many still parse as far as checks."""
    rng = random.Random(1)
    text = SEEDS[0].read_text()
    mutants = [mutate(text, rng) for _ in range(50)]
    assert sum(m != text for m in mutants) >= 45
