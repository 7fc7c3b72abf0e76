"""Mutants of the example specs that the checker accepts always compile to warning-free C:
a spec that checks must never reach a C compiler error (that would be a reactc bug)."""

from __future__ import annotations

import random
import subprocess
from pathlib import Path

from reactc.driver import front_end
from reactc.emit import render
from reactc.lower import lower
from reactc.facts import strict_cflags
from .test_fuzz_frontend import mutate

ROOT = Path(__file__).resolve().parents[2]
SEEDS = [ROOT / "examples/conveyor/conveyor.react", ROOT / "examples/distance/distance.react",
         ROOT / "tests/diagnostics/accept_language.react", *sorted((ROOT / "tests/golden").glob("*/spec.react"))]
STRICT = [*strict_cflags(), "-fsyntax-only"]


def test_accepted_mutants_compile(tmp_path: Path, many: bool) -> None:
    rng = random.Random(20261212)
    compiled = 0
    for i in range(4000 if many else 500):
        spec = tmp_path / "mutant.react"
        spec.write_text(mutate(rng.choice(SEEDS).read_text(), rng))
        fe = front_end(str(spec))
        source, _, model = fe.source, fe.diags, fe.model
        if model is None:
            continue
        out = tmp_path / f"m{i}"
        out.mkdir()
        for name, text in render(lower(model, str(spec), source.text)).items():
            (out / name).write_text(text)
        c_files = [str(p) for p in out.glob("*.c")]
        done = subprocess.run(["gcc", *STRICT, f"-I{ROOT / 'runtime/include'}", *c_files],
                              capture_output=True, text=True)
        assert done.returncode == 0, f"{spec.read_text()}\n---\n{done.stderr[:2000]}"
        compiled += 1
    assert compiled >= (200 if many else 25), f"only {compiled} mutants passed the checker"
