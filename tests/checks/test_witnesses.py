"""Witnesses are true of the program that runs: every gap witness that the checker prints
for a spec of tests/diagnostics, written into a one-row replay input as it is printed, is
a fault reading for `reactc interp` (the period's subspace is `fault`), and every overlap
witness is classified into the first-listed of its two subspaces (the interpreter tests
the predicates in order, as the C's chain does). Double and float cases alike (a case
with `// real: float` is checked, compiled and run in float)."""

from __future__ import annotations

import csv
import functools
import io
import re
from pathlib import Path

import pytest

from reactc import interp
from reactc.checks.witness import bits_parts, number
from reactc.driver import front_end
from reactc.expr.literals import to_real
from reactc.lower import lower

ROOT = Path(__file__).resolve().parents[2]
CASES = sorted((ROOT / "tests" / "diagnostics").glob("*.react"))


def _real(text: str) -> str:
    return "float" if re.search(r"//\s*real:\s*float", text) else "double"


@functools.cache
def _checked(path: Path, real: str):
    return front_end(str(path), real)


def _replay(model, tp, values: dict, real: str) -> tuple[list[dict[str, str]], dict[str, float]] | None:
    """The witness as replay rows (two where a previous reading differs from the current
    one: the first sets it) and --set params, each number as the checker prints it; None
    where it names a virtual of memory, which no replay sets."""
    now: dict[str, str] = {}
    before: dict[str, str] = {}
    params: dict[str, float] = {}
    for key, r in tp.readings.items():
        v = values[key]
        text = number(v, real)
        if r.ty.kind == "real":
            assert to_real(float(text), real) == v, f"{text} does not read back as {v!r}"
        if r.previous:
            before[r.name] = text
        elif r.kind == "receptor":
            now[key] = text
        elif r.kind == "param":
            params[key] = float(text)
        elif r.kind == "virtual" and bits_parts(model, key) is not None:
            names = bits_parts(model, key)
            for n, bit in zip(names, format(int(v), f"0{len(names)}b")):
                if model.symbols[n].kind != "receptor":
                    return None
                now[n] = bit
        else:
            return None
    channel = {n: model.symbols[n].decl.channel or n for n in now}  # type: ignore[attr-defined]
    rows = [{channel[n]: t for n, t in now.items()}]
    if any(now.get(n) != t for n, t in before.items()):
        rows.insert(0, {channel.get(n, n): before.get(n, t) for n, t in now.items()})
    return rows, params


def _last_row(model, path: Path, real: str, rows: list[dict[str, str]], params: dict[str, float],
              tmp_path: Path) -> dict[str, str] | None:
    """The trace row of the last period of the interpreter fed `rows` (other receptors 0);
    None when it halted before."""
    c = lower(model, str(path), path.read_text(), real=real)
    names = [r.channel for r in c.receptors]
    data = tmp_path / "in.csv"
    data.write_text(",".join(["t", *names]) + "\n" + "".join(
        ",".join([str(k * c.period), *(row.get(n, "0") for n in names)]) + "\n" for k, row in enumerate(rows)))
    out = io.StringIO()
    interp.run(c, data, out, params)
    traced = list(csv.DictReader(io.StringIO(out.getvalue())))
    return traced[-1] if len(traced) == len(rows) else None


def _witnesses():
    for path in CASES:
        text = path.read_text()
        real = _real(text)
        fe = _checked(path, real)
        if fe.proof is None:
            continue
        for task, tp in fe.proof.tasks.items():
            if tp.method == "none" or fe.checked.spec.tasks[0].name != task:
                continue
            for (i, j), w in tp.overlaps.items():
                yield pytest.param(path, real, task, w.values, tp.subspaces[i].ident.name,
                                   id=f"{path.stem}-overlap")
            if tp.gap is not None and not any(s.is_otherwise for s in tp.subspaces):
                yield pytest.param(path, real, task, tp.gap.values, "fault", id=f"{path.stem}-gap")


WITNESSES = list(_witnesses())


def test_the_cases_have_witnesses_of_every_method() -> None:
    assert len(WITNESSES) >= 15, len(WITNESSES)


@pytest.mark.parametrize("path, real, task, values, expected", WITNESSES)
def test_a_witness_is_where_the_checker_says_in_the_interpreter(path: Path, real: str, task: str, values: dict,
                                                                expected: str, tmp_path: Path) -> None:
    fe = _checked(path, real)
    replay = _replay(fe.checked, fe.proof.tasks[task], values, real)
    if replay is None:
        pytest.skip("the witness names a virtual of memory, which a replay cannot set")
    traced = _last_row(fe.checked, path, real, *replay, tmp_path)
    assert traced is not None, f"the run halted before the witness's period: {replay}"
    assert traced["subspace"] == expected, (replay, traced)
