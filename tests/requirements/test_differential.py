"""Differential tests of the requirements' monitors: random formulas (depth <= 4, every
operator, bounds of 0 to 50 periods) over random and recorded traces, judged three times,
by the generated C (online, in the state struct), by the interpreter (the definitions
over the run's history, reactc/monitors/reference.py) and by rtamt (a library nobody here
wrote: its discrete-time offline robustness). The C and the interpreter agree byte for
byte, trace and report; both agree with rtamt at every period, value for value (a zero
compares as a zero: the sign of ours is the verdict at a tie, which rtamt does not
keep). Also NaN (C and interpreter: rtamt has no rule for it) and --real float.

About 300 formulas in a plain run; --many runs ten times as many batches."""

from __future__ import annotations

import io
import json
import math
import random
import shutil
import subprocess
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import pytest

from reactc import interp
from reactc.build import make
from reactc.compilation import Compilation, Options
from reactc.driver import front_end
from reactc.lower import lower

from . import formulas as FM

ROOT = Path(__file__).resolve().parents[2]
pytestmark = pytest.mark.xdist_group("requirements_differential")
CFLAGS = "-std=c99 -O0 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror" + \
    (" -fuse-ld=gold" if shutil.which("ld.gold") else "")
BATCHES, MANY = 6, 60  # batches of FORMULAS requirements, one spec each
FORMULAS = 50
PERIODS = 90


@dataclass
class Batch:
    seed: int
    kind: str  # plain, nan, float
    formulas: list[FM.F]
    binary: Path
    inputs: list[tuple[Path, list[dict[str, float]]]]
    controller: object


def recorded() -> list[dict[str, float]]:
    """A recorded run: the mobile robot's IR ranges (examples/mobile/arena_run.csv), the
    front one as x and, a second into the run, as y; whether each side one is under 0.5 as
    g and h."""
    lines = (ROOT / "examples" / "mobile" / "arena_run.csv").read_text().splitlines()[1:]
    cells = [line.split(",") for line in lines]
    rows = []
    for i in range(min(len(cells) - 50, 300)):
        rows.append({"x": float(cells[i][2]), "y": 3 * float(cells[i + 50][2]) - 1,
                     "g": float(float(cells[i][1]) < 0.5), "h": float(float(cells[i][3]) < 0.5)})
    return rows


def write_input(path: Path, rows: list[dict[str, float]]) -> None:
    with path.open("w") as f:
        f.write("t,x,y,g,h\n")
        for i, r in enumerate(rows):
            f.write(f"{i},{r['x']!r},{r['y']!r},{int(r['g'])},{int(r['h'])}\n")


def _build(root: Path, seed: int, kind: str) -> Batch:
    rng = random.Random(f"{kind}-{seed}")
    nan = kind == "nan"
    fs = [FM.formula(rng, 4, nan=nan) for _ in range(FORMULAS)]
    d = root / f"{kind}{seed}"
    d.mkdir()
    spec = d / "d.react"
    spec.write_text(FM.spec("d", fs))
    fe = front_end(str(spec))
    assert fe.model is not None, f"batch {kind}{seed} does not check: {[str(x) for x in fe.diags.items]}"
    real = "float" if kind == "float" else "double"
    Compilation(fe, Options(real=real)).write(d / "out")
    binary = make(d / "out", "d", (f"CFLAGS={CFLAGS}",))
    inputs = []
    traces = [FM.trace(rng, PERIODS, nan=nan), FM.trace(rng, PERIODS // 3, nan=nan)]
    if seed % 3 == 0 and not nan:
        traces.append(recorded())
    for k, rows in enumerate(traces):
        path = d / f"in{k}.csv"
        write_input(path, rows)
        inputs.append((path, rows))
    return Batch(seed, kind, fs, binary, inputs, lower(fe.model, spec, fe.source.text, real=real))


@pytest.fixture(scope="module")
def batches(tmp_path_factory, runtime_build, many) -> list[Batch]:
    root = tmp_path_factory.mktemp("reqdiff")
    n = MANY if many else BATCHES
    jobs = [(s, "plain") for s in range(n)] + [(s, "nan") for s in range(max(1, n // 5))] + \
        [(s, "float") for s in range(max(1, n // 5))]
    with ThreadPoolExecutor(2) as pool:
        return list(pool.map(lambda j: _build(root, *j), jobs))


_RUNS: dict[Path, tuple[str, dict]] = {}


def run_c(b: Batch, inp: Path) -> tuple[str, dict]:
    if inp in _RUNS:
        return _RUNS[inp]
    done = subprocess.run([str(b.binary), "--backend", "replay", "--input", str(inp), "--trace", "-",
                           "--report", str(inp.with_suffix(".json"))], capture_output=True, text=True, timeout=60)
    assert done.returncode in (0, 1, 3, 4), done.stderr
    _RUNS[inp] = done.stdout, json.loads(inp.with_suffix(".json").read_text())
    return _RUNS[inp]


def run_interp(b: Batch, inp: Path) -> tuple[str, dict]:
    out, report = io.StringIO(), {}
    interp.run(b.controller, inp, out, report=report)
    return out.getvalue(), report


def same_number(a, b) -> bool:
    """Equal, NaN as NaN; the report writes a non-finite number as a string, and -0 as JSON
    reads back 0 (its verdict says which a tie was)."""
    fa = float(a) if isinstance(a, str) else a
    fb = float(b) if isinstance(b, str) else b
    return (math.isnan(fa) and math.isnan(fb)) or fa == fb


def test_c_and_the_interpreter_agree(batches: list[Batch]) -> None:
    """Every batch, every input: the same trace (rob.NAME columns included) and the same
    judgement of every requirement at the end of the run (pending periods included)."""
    checked = 0
    for b in batches:
        for inp, _ in b.inputs:
            c_trace, c_report = run_c(b, inp)
            i_trace, i_report = run_interp(b, inp)
            if c_trace != i_trace:
                for n, (x, y) in enumerate(zip(c_trace.splitlines(), i_trace.splitlines())):
                    assert x == y, f"{b.kind}{b.seed} {inp.name} row {n}:\n  C:           {x}\n  interpreter: {y}"
                assert c_trace == i_trace, f"{b.kind}{b.seed} {inp.name}: traces differ in length"
            for name, want in i_report["requirements"].items():
                got = c_report["requirements"][name]
                for key, v in want.items():
                    ok = same_number(got[key], v) if key == "robustness" else got[key] == v or (
                        isinstance(v, float) and math.isclose(got[key], v, rel_tol=1e-15))
                    assert ok, f"{b.kind}{b.seed} {inp.name} {name}.{key}: C {got[key]!r}, interpreter {v!r}"
            checked += len(b.formulas)
    assert checked >= 300


def _rtamt_series(f: FM.F, rows: list[dict[str, float]]) -> list[float]:
    import rtamt

    sp = rtamt.StlDiscreteTimeSpecification()
    for v in (*FM.REALS, *FM.BOOLS):
        sp.declare_var(v, "float")
    sp.spec = f.rtamt()
    sp.parse()
    data = {"time": list(range(len(rows)))}
    data.update({x: [r[x] for r in rows] for x in FM.REALS})
    data.update({g: [math.inf if r[g] else -math.inf for r in rows] for g in FM.BOOLS})
    return [v for _, v in sp.evaluate(data)]


def test_the_monitors_agree_with_rtamt(batches: list[Batch]) -> None:
    """Each formula's robustness in the trace (the row of period n judges period n - the
    horizon) equals rtamt's offline robustness at that period; the run's (the least over
    every period, the pending ones judged at the end on what was seen) equals rtamt's least."""
    pytest.importorskip("rtamt", reason="rtamt is not installed (pip install rtamt==0.4.10, a dev "
                                        "dependency): the comparison with a library nobody here wrote is skipped")
    compared = 0
    for b in (b for b in batches if b.kind == "plain"):
        for inp, rows in b.inputs:
            c_trace, c_report = run_c(b, inp)
            lines = c_trace.splitlines()
            head = lines[0].split(",")
            cells = [line.split(",") for line in lines[1:]]
            for i, f in enumerate(b.formulas):
                ref = _rtamt_series(f, rows)
                col, h = head.index(f"rob.r{i}"), f.horizon()
                for n, row in enumerate(cells):
                    if n < h:
                        assert row[col] == "", f"{b.seed} r{i}: judged at {n} before its horizon {h}"
                        continue
                    got, want = float(row[col]), ref[n - h]
                    assert got == want, (f"batch {b.seed} {inp.name} r{i} period {n - h}: ours {got!r}, "
                                         f"rtamt {want!r}\n  {f.react()}\n  {f.rtamt()}")
                    compared += 1
                least = min(ref)
                run = float(c_report["requirements"][f"r{i}"]["robustness"])
                assert run == least, f"batch {b.seed} {inp.name} r{i}: the run's {run!r}, rtamt's least {least!r}"
    assert compared > 10000
