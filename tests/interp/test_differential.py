"""Differential tests: random well-formed specs, each built once as a C controller and run,
with the reference interpreter, on several random replay inputs; the two traces must be
identical byte for byte and the exit codes equal.

A spec is drawn by hypothesis as text from a small random model, so it always checks
(a rejection by the front end is a bug of this generator): 1-3 tasks, some with `until`
on a memory or on time, some with `then`; partitions over the bits of 2-3 bool receptors
(one `v == 0b..` per pattern, some merged with `or`, some spelled as receptor literals,
sometimes an `otherwise`), over a real receptor or a ranged real virtual split into
intervals, or over an int receptor; some with a `fault` rule; reactions of `step`,
`atomic step`, `steps N as i`, `repeat`; correctives with `then halt ...`; memories
updated by `on rise/fall` handlers and in steps; real and int expressions. The inputs
are bools (rarely not 0/1), reals mostly inside the declared range, sometimes outside,
sometimes NaN. Default: 50 specs x 5 inputs; `--many`: 200 specs x 5 inputs.
"""

from __future__ import annotations

import io
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from reactc import interp
from reactc.driver import front_end
from reactc.diagnostics import render_all
from reactc.emit import render, write_atomically
from reactc.cnames import prefix_of
from reactc.lower import lower
from reactc.facts import strict_cflags

TRACES_PER_SPEC = 5
SPECS_DEFAULT, SPECS_MANY = 50, 200
SPECS_FLOAT = 20  # --real float, in the core run (--many: 200 as for double)
# The generated Makefile's flags at -O0 (quicker to compile; the strict-C tests prove -O2
# warning-free), linked by gold where binutils has it, in two thirds of ld.bfd's time: the
# link is not what these tests are about, and every other build links with the default.
CFLAGS = " ".join([*strict_cflags(), "-O0"] + (["-fuse-ld=gold"] if shutil.which("ld.gold") else []))

REAL_LITERALS = ["1", "0.5", "2", "0", "0.25", "3", "1.5", "0.1", "10", "7"]
INT_LITERALS = ["1", "2", "0", "3", "5", "7"]
# Large enough that sums, products and negations of them leave int64 now and then: an
# overflow is a fault the C and the interpreter must take at the same period.
BIG_INT_LITERALS = ["3037000500", "4611686018427387904", "9223372036854775807"]


# ---- the random spec ------------------------------------------------------------------

@dataclass
class Env:
    """What the spec declares, so every expression drawn names something that exists."""

    bools: list[str]
    real_rec: tuple[str, float, float] | None  # name, lo, hi
    int_rec: tuple[str, int, int] | None
    real_mems: list[str]
    int_mems: list[str]
    effectors: list[str]  # columns: e0, arm.x
    params: list[str]  # real params
    count_param: str | None  # an int param usable as a steps count
    loop_vars: list[str] = field(default_factory=list)


class Gen:
    """Draws the pieces of one spec; `d` is hypothesis' draw."""

    def __init__(self, draw, env: Env):
        self.d, self.env = draw, env

    def pick(self, options):
        return self.d(st.sampled_from(options))

    def chance(self, p_percent: int) -> bool:
        return self.d(st.integers(0, 99)) < p_percent

    # expressions, typed
    def real(self, depth: int = 2) -> str:
        env = self.env
        if depth <= 0 or self.chance(35):
            atoms = [lambda: self.pick(REAL_LITERALS), lambda: self.pick(env.real_mems),
                     lambda: self.pick(env.effectors), lambda: "time", lambda: "dt"]
            if env.params:
                atoms.append(lambda: self.pick(env.params))
            if env.real_rec:
                atoms.append(lambda: env.real_rec[0])
            atoms.append(lambda: self.int(0))
            return self.pick(atoms)()
        form = self.d(st.integers(0, 10))
        a = lambda: self.real(depth - 1)  # noqa: E731
        if form <= 3:
            op, right = self.pick(['+', '-', '*', '/']), a()
            if op == "/" and not any(ch.isalpha() for ch in right):
                right = "0.25"  # int / constant int 0 is a compile-time error
            return f"({a()} {op} {right})"
        if form == 4:
            return f"(if {self.cond(depth - 1)} then {a()} else {a()})"
        if form == 5:
            return f"{self.pick(['min', 'max'])}({a()}, {a()})"
        if form == 6:
            return f"clamp({a()}, -{self.pick(REAL_LITERALS)}, {self.pick(REAL_LITERALS)})"
        if form == 7:
            return f"abs({a()})"
        if form == 8:
            return f"-{a()}"
        return f"{self.pick(['floor', 'sqrt', 'sin', 'cos', 'ceil'])}({a()})"

    def int(self, depth: int = 2) -> str:
        """An int expression; now and then one that overflows int64 (a fault)."""
        env = self.env
        if depth <= 0 or self.chance(40):
            atoms = [lambda: self.pick(INT_LITERALS), lambda: self.pick(INT_LITERALS),
                     lambda: self.pick(BIG_INT_LITERALS) if self.chance(30) else "4"]
            if env.int_mems:
                atoms.append(lambda: self.pick(env.int_mems))
            if env.loop_vars:
                atoms.append(lambda: self.pick(env.loop_vars))
            if env.int_rec:
                atoms.append(lambda: env.int_rec[0])
            atoms.append(lambda: f"bits({', '.join(env.bools[:2])})")
            return self.pick(atoms)()
        form = self.d(st.integers(0, 7))
        a = lambda: self.int(depth - 1)  # noqa: E731
        if form <= 2:
            return f"({a()} {self.pick(['+', '-', '*'])} {a()})"
        if form <= 4:  # the divisor may be a run-time zero (a fault), never a constant one
            divisor = self.pick(["2", "3", "5", "4"] + env.int_mems + env.loop_vars + ["7"])
            return f"({a()} {self.pick(['/', '%'])} {divisor})"
        if form == 5:
            return f"{self.pick(['min', 'max'])}({a()}, {a()})"
        if form == 6:
            return f"abs({a()})"
        return f"(if {self.cond(depth - 1)} then {a()} else {a()})"

    def cond(self, depth: int = 1) -> str:
        env = self.env
        form = self.d(st.integers(0, 8))
        if form <= 1 or depth <= 0:
            b = self.pick(env.bools)
            return b if form == 0 else f"not {b}"
        if form == 2:
            return f"{self.pick(['rise', 'fall'])}({self.pick(env.bools)})"
        # `x == x` is left out: gcc -Wall rejects it (see test_self_comparison_compiles)
        if form <= 4:
            a, b = self.real(depth - 1), self.real(depth - 1)
            return f"{a} {self.pick(['<', '>=', '>', '<='])} {b if b != a else '0.5'}"
        if form == 5:
            a, b = self.int(depth - 1), self.int(depth - 1)
            return f"{a} {self.pick(['==', '!=', '<'])} {b if b != a else '4'}"
        return f"({self.cond(depth - 1)} {self.pick(['and', 'or'])} {self.cond(depth - 1)})"

    # statements
    def stmt(self, memory_only: bool = False) -> str:
        env = self.env
        targets = ([] if memory_only else ["eff"] * 3) + ["real"] * 2 + (["int"] * 2 if env.int_mems else [])
        kind = self.pick(targets)
        if kind == "int":
            n = self.pick(env.int_mems)
            form = self.d(st.integers(0, 4))
            if form == 0:
                return f"{n} {self.pick(['+=', '-='])} {self.pick(INT_LITERALS)}"
            if form == 4:
                return f"{n} {self.pick(['+=', '-=', '='])} {self.int()}"
            if form == 1:
                return f"{n} = ({self.int()}) % {self.pick(['7', '50', '1000'])}"
            return f"{n} = clamp({self.int()}, -1000, 1000)"
        target = self.pick(env.effectors if kind == "eff" else env.real_mems)
        return f"{target} {self.pick(['=', '+=', '-='])} {self.real()}"

    def block(self, memory_only: bool = False) -> str:
        n = self.d(st.integers(1, 3))
        return "{ " + "; ".join(self.stmt(memory_only) for _ in range(n)) + " }"

    def item(self, allow_repeat: bool) -> tuple[str, bool]:
        """One step item; True if it is a `repeat` (which must come last)."""
        env = self.env
        form = self.d(st.integers(0, 5 if allow_repeat else 4))
        atomic = "atomic " if self.chance(25) else ""
        if form <= 1:
            return f"{atomic}step {self.block()}", False
        if form <= 3:
            count = self.pick(["3", "2", "1", "5", "K + 1", "8"] + ([env.count_param] if env.count_param else []))
            var = f"i{len(env.loop_vars)}"
            env.loop_vars.append(var)
            try:
                body = self.block()
            finally:
                env.loop_vars.pop()
            return f"{atomic}steps {count} as {var} {body}", False
        if form == 4:
            return f"{atomic}steps {self.pick(['2', '4', '6'])} {self.block()}", False
        return f"{atomic}repeat {self.block()}", True

    def reaction(self, allow_repeat: bool, max_items: int = 3, end_with_repeat: bool = False) -> str:
        items = []
        for _ in range(self.d(st.integers(1, max_items))):
            text, is_repeat = self.item(allow_repeat)
            items.append(text)
            if is_repeat:
                return "\n    ".join(items)
        if end_with_repeat:
            items.append(f"{'atomic ' if self.chance(20) else ''}repeat {self.block()}")
        return "\n    ".join(items)


def halt_text(g: Gen) -> str:
    return g.pick(["halt ok", 'halt error "stop \\"now\\""', "halt error \"done\""])


def partition_bits(g: Gen, names: list[str], neutral_first: bool) -> tuple[list[str], list[str]]:
    """Subspace predicates over the patterns of v = bits(...): (predicates, names)."""
    bools = g.env.bools
    n = len(bools)
    patterns = list(range(2 ** n))
    k = g.d(st.integers(2, min(4, 2 ** n)))
    owner = [g.d(st.integers(0, k - 1)) for _ in patterns]
    for j in range(k):  # every subspace gets at least one pattern
        if j not in owner:
            owner[g.d(st.integers(0, len(patterns) - 1))] = j
    if len(set(owner)) < k:  # a pattern was taken from a subspace that had only it
        owner = [p % k for p in patterns]
    literal = g.chance(30)

    def pattern_text(p: int) -> str:
        if not literal:
            return f"v == 0b{p:0{n}b}"
        bits_ = [(p >> (n - 1 - i)) & 1 for i in range(n)]
        return "(" + " and ".join(b if bit else f"not {b}" for b, bit in zip(bools, bits_)) + ")"

    otherwise = g.chance(30)
    preds = []
    for j in range(k):
        if otherwise and j == k - 1:
            preds.append("otherwise")
        else:
            preds.append(" or ".join(pattern_text(p) for p in patterns if owner[p] == j))
    return preds, names


def partition_intervals(g: Gen, reading: str, lo: float, hi: float, ints: bool) -> list[str]:
    """Predicates splitting [lo, hi] at a few cut points."""
    if ints:
        cuts = sorted(set(g.d(st.lists(st.integers(int(lo) + 1, int(hi)), min_size=1, max_size=3))))
    else:
        steps_ = g.d(st.lists(st.integers(1, 7), min_size=1, max_size=3, unique=True))
        cuts = sorted(lo + (hi - lo) * s / 8 for s in steps_)
    preds = [f"{reading} < {cuts[0]:g}"]
    for a, b in zip(cuts, cuts[1:]):
        preds.append(f"{reading} >= {a:g} and {reading} < {b:g}")
    preds.append(f"{reading} >= {cuts[-1]:g}")
    return preds


@st.composite
def specs(draw) -> tuple[str, Env, list[str]]:
    """(spec text, its environment, the --set arguments to run it with)."""
    n_bools = draw(st.integers(2, 3))
    bools = [f"b{i}" for i in range(n_bools)]
    real_rec = ("r0", 0.0, draw(st.sampled_from([4.0, 1.0, 10.0]))) if draw(st.booleans()) else None
    int_rec = ("k0", 0, 9) if draw(st.integers(0, 3)) == 0 else None
    real_mems = [f"m{i}" for i in range(draw(st.integers(1, 2)))]
    int_mems = [f"n{i}" for i in range(draw(st.integers(0, 2)))]
    effectors = ["e0"] + (["arm.x", "arm.y"] if draw(st.booleans()) else []) + \
        (["e1"] if draw(st.booleans()) else [])
    params = ["p0"] if draw(st.booleans()) else []
    count_param = "nc" if draw(st.booleans()) else None
    env = Env(bools, real_rec, int_rec, real_mems, int_mems, effectors, params, count_param)
    g = Gen(draw, env)

    out = ["controller gen", f"period {draw(st.sampled_from(['1 s', '10 ms', '2 ms', '500 ms', '250 us']))}",
           "const K = 2"]
    sets = []
    if params:
        out.append(f"param p0 : real = {g.pick(REAL_LITERALS)}")
        if g.chance(30):
            sets.append(f"p0={g.pick(['0.75', '-2', '4'])}")
    if count_param:
        out.append("param nc : int = 2")
        if g.chance(30):
            sets.append(f"nc={g.pick(['1', '3', '0'])}")
    out.append("effector e0")
    if "arm.x" in effectors:
        out.append("effector arm { x y }")
    if "e1" in effectors:
        out.append('effector e1 from "chan_e1"')
    for b in bools:
        out.append(f"receptor {b} : bool")
    if real_rec:
        out.append(f"receptor r0 : real [{real_rec[1]:g} .. {real_rec[2]:g}]")
    if int_rec:
        out.append("receptor k0 : int [0 .. 9]")
    for m in real_mems:
        out.append(f"memory {m} : real = {g.pick(['0', '-1', '0.5', '2'])}")
    for n in int_mems:
        out.append(f"memory {n} : int [-100000 .. 100000] = {g.pick(['1', '3', '0', '-2'])}")
    out.append(f"virtual v = bits({', '.join(bools)})")
    ranged_virtual = real_rec is not None and g.chance(40)
    if ranged_virtual:
        out.append(f"virtual g : real [-1 .. {real_rec[2] / 2:g}] = r0 / 2 - {g.pick(['0', '0.5', '1'])}")
    if g.chance(50):
        out.append(f"virtual w = {g.real(1)}")
    for _ in range(draw(st.integers(0, 3))):
        ev = f"{g.pick(['rise', 'fall'])}({g.pick(bools)})"
        if g.chance(15):
            ev = f"{ev} and {g.cond(0)}"
        out.append(f"on {ev} {g.block(memory_only=True)}")

    n_tasks = draw(st.integers(1, 3))
    task_names = [f"T{i}" for i in range(n_tasks)]
    for t, tname in enumerate(task_names):
        until = None
        u = draw(st.integers(0, 4))
        if u == 1:
            until = f"time >= {g.pick(['0', '3', '12', '25'])} * dt"
        elif u == 2:
            until = f"{g.pick(real_mems)} >= {g.pick(['1', '5', '20'])}"
        elif u == 3 and int_mems:
            until = f"{g.pick(int_mems)} >= {g.pick(['1', '3'])}"
        elif u == 4:
            until = g.cond(1)
        has_partition = draw(st.integers(0, 3)) > 0
        lines = [f"task {tname}" + (f" until {until}" if until else "") + " {"]
        correctives: list[str] = []
        if has_partition:
            kind = draw(st.integers(0, 3))
            if kind <= 1 or (not real_rec and not int_rec):
                preds, _ = partition_bits(g, [], True)
            elif kind == 2 and real_rec:
                reading = "g" if ranged_virtual and g.chance(50) else "r0"
                lo, hi = (-1.0, real_rec[2] / 2) if reading == "g" else real_rec[1:]
                preds = partition_intervals(g, reading, lo, hi, False)
            elif int_rec:
                preds = partition_intervals(g, "k0", 0, 9, True)
            else:
                preds = partition_intervals(g, "r0", real_rec[1], real_rec[2], False)
            neutral = draw(st.integers(0, len(preds) - 1))
            n_corr = draw(st.integers(1, min(3, len(preds) - 1)))
            correctives = [f"R{t}_{i}" for i in range(n_corr)]
            used: set[str] = set()
            lines.append("  partition {")
            for j, p in enumerate(preds):
                if j == neutral:
                    target = "continue"
                elif g.chance(5):
                    target = halt_text(g)
                else:
                    target = g.pick(correctives)
                    used.add(target)
                lines.append(f"    S{j}: {p} -> {target}")
            f = draw(st.integers(0, 3))
            if f == 1:
                target = g.pick(correctives)
                used.add(target)
                lines.append(f"    fault -> {target}")
            elif f == 2 and g.chance(30):
                lines.append(f"    fault -> {halt_text(g)}")
            lines.append("  }")
        then_kind = draw(st.integers(0, 5))
        then = None
        if then_kind == 1:
            then = halt_text(g)
        elif then_kind >= 2 and n_tasks > 1:
            then = g.pick(task_names)
        then_on_main = then is not None and g.chance(50)
        main = g.reaction(allow_repeat=until is not None, max_items=5,
                          end_with_repeat=until is not None and g.chance(60))
        lines.append(f"  main reaction M{t} {{\n    {main}\n  }}" + (f" then {then}" if then_on_main else ""))
        for r in correctives:
            if r not in used:
                continue
            body = g.reaction(allow_repeat=False)
            tail = f" then {halt_text(g)}" if g.chance(8) else ""
            lines.append(f"  reaction {r} {{\n    {body}\n  }}{tail}")
        lines.append("}" + (f" then {then}" if then and not then_on_main else ""))
        out.append("\n".join(lines))
    return "\n".join(out) + "\n", env, sets


@st.composite
def replay_inputs(draw, env: Env) -> str:
    """A replay CSV: rows that mostly repeat the previous one, so reactions get to run;
    most inputs are clean, some have one or a few readings outside the domain."""
    n = draw(st.integers(1, 40)) if draw(st.integers(0, 9)) == 0 else draw(st.integers(15, 40))
    cols = ["t"] + env.bools + ([env.real_rec[0]] if env.real_rec else []) + \
        ([env.int_rec[0]] if env.int_rec else [])
    mode = draw(st.integers(0, 9))
    n_bad = 0 if mode <= 5 else 1 if mode <= 8 else 3
    bad_rows = {draw(st.integers(0, n - 1)) for _ in range(n_bad)}
    rows, prev = [], None
    for i in range(n):
        if prev is not None and i not in bad_rows and draw(st.integers(0, 9)) < 5:
            row = list(prev)
        else:
            row = [draw(st.sampled_from(["0", "1"])) for _ in env.bools]
            if env.real_rec:
                _, lo, hi = env.real_rec
                k = draw(st.integers(0, 16))
                row.append(repr(lo + (hi - lo) * k / 16))
            if env.int_rec:
                row.append(str(draw(st.integers(0, 9))))
            if i in bad_rows:
                where = draw(st.integers(0, len(row) - 1))
                if where < len(env.bools):
                    row[where] = draw(st.sampled_from(["2", "nan", "0.5", "-1"]))
                elif env.real_rec and where == len(env.bools):
                    _, lo, hi = env.real_rec
                    row[where] = repr(draw(st.sampled_from([hi + 0.5, lo - 0.25, hi * 3, float("nan")])))
                else:
                    row[where] = draw(st.sampled_from(["10", "2.5", "-1", "nan"]))
        prev = row
        rows.append(",".join([str(i)] + row))
    return ",".join(cols) + "\n" + "\n".join(rows) + "\n"


# ---- running one spec both ways ----------------------------------------------------------

def build(spec_text: str, d: Path, real: str = "double"):
    """Check (it must pass), compile and make the C controller; returns (binary, IR)."""
    d.mkdir(parents=True, exist_ok=True)
    spec = d / "gen.react"
    spec.write_text(spec_text)
    fe = front_end(str(spec))
    source, diags, model = fe.source, fe.diags, fe.model
    assert model is not None, f"generator bug: the front end rejects\n{spec_text}\n{render_all(source, diags)}"
    controller = lower(model, str(spec), source.text, real=real)
    from reactc.build import runtime_build_dir

    write_atomically(render(controller, str(runtime_build_dir())), d / "out")
    done = subprocess.run(["make", "-s", "-C", str(d / "out"), f"CFLAGS={CFLAGS}"],
                          capture_output=True, text=True)
    assert done.returncode == 0, f"the generated C does not compile:\n{spec_text}\n{done.stdout}{done.stderr}"
    return d / "out" / prefix_of(model.spec.name), controller


def run_both(binary: Path, controller, input_text: str, sets: list[str], d: Path):
    inp, trace = d / "input.csv", d / "trace.csv"
    inp.write_text(input_text)
    trace.unlink(missing_ok=True)
    args = [x for kv in sets for x in ("--set", kv)]
    done = subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), "--trace", str(trace),
                           *args], capture_output=True, text=True, timeout=30)
    params = {kv.split("=")[0]: float(kv.split("=")[1]) for kv in sets}
    out = io.StringIO()
    try:
        code = interp.run(controller, inp, out, params)
    except ValueError:  # a --set the interpreter refuses; the binary must refuse it too
        code = 2
    return (done.returncode, trace.read_text() if trace.exists() else ""), (code, out.getvalue()), done.stderr


def first_difference(a: str, b: str) -> str:
    la, lb = a.splitlines(), b.splitlines()
    for i, (x, y) in enumerate(zip(la, lb)):
        if x != y:
            return f"line {i + 1}:\n  C:      {x}\n  interp: {y}\n  header: {la[0] if la else ''}"
    return f"C has {len(la)} lines, interp {len(lb)}"


@dataclass
class Tally:
    pairs: int = 0
    exits: dict[int, int] = field(default_factory=dict)


@pytest.mark.parametrize("real", ["double", "float"])
def test_differential(real: str, many: bool, runtime_build: Path, tmp_path: Path) -> None:
    """Under --real float the interpreter computes in singles too (every real result rounded
    as the C's float arithmetic rounds it), so the traces must still be the same bytes."""
    n_specs = SPECS_MANY if many else SPECS_DEFAULT if real == "double" else SPECS_FLOAT
    tally = Tally()

    @settings(max_examples=n_specs, deadline=None, derandomize=not many, database=None,
              suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                     HealthCheck.filter_too_much])
    @given(st.data())
    def one_spec(data) -> None:
        spec_text, env, sets = data.draw(specs(), label="spec")
        d = tmp_path / f"s{tally.pairs}"
        binary, controller = build(spec_text, d, real)
        for k in range(TRACES_PER_SPEC):
            input_text = data.draw(replay_inputs(env), label=f"input {k}")
            (code_c, trace_c), (code_py, trace_py), stderr = run_both(binary, controller, input_text, sets, d)
            tally.pairs += 1
            tally.exits[code_c] = tally.exits.get(code_c, 0) + 1
            assert code_c != 2 or code_py == 2, f"the binary refused to run:\n{stderr}\n{spec_text}"
            assert (code_c, trace_c) == (code_py, trace_py), (
                f"C and interpreter differ (exit {code_c} vs {code_py}); "
                f"{first_difference(trace_c, trace_py)}\nspec:\n{spec_text}\ninput:\n{input_text}"
                f"sets: {sets}")

    one_spec()
    print(f"{tally.pairs} spec x input pairs; exit codes {sorted(tally.exits.items())}")
    assert tally.pairs >= n_specs * TRACES_PER_SPEC


def test_rounding_keeps_the_sign_of_zero(runtime_build: Path, tmp_path: Path) -> None:
    """Found by the differential run: ceil(-0.5) and ceil(0 * -1) are -0 in C, and the
    trace prints '-0'; the interpreter printed '0'."""
    spec = ("controller zero\nperiod 1 s\neffector e0\neffector e1\neffector e2\nreceptor b0 : bool\n"
            "memory m0 : real = -1\n"
            "task T0 { main reaction M0 { step { e0 = ceil(0 * m0); e1 = ceil(-0.5); e2 = floor(0.5) } } }\n")
    binary, controller = build(spec, tmp_path)
    (code_c, trace_c), (code_py, trace_py), _ = run_both(binary, controller, "t,b0\n0,0\n", [], tmp_path)
    assert trace_c.splitlines()[1].endswith(",-0,-0,0")
    assert (code_c, trace_c) == (code_py, trace_py) and code_c == 0


def test_self_comparison_compiles(runtime_build: Path, tmp_path: Path) -> None:
    """x op x compiles warning-free and means what it says, NaN included."""
    spec = ("controller selfcmp\nperiod 1 s\neffector e0\neffector e1\neffector e2\n"
            "receptor k0 : int [0 .. 9]\nreceptor x : real\nmemory z : real = 0\n"
            "task T0 { main reaction M0 { steps 3 { e0 = if k0 == k0 then 1 else 2\nz = x / x\n"
            "e1 = if z == z then 1 else 2\ne2 = if z < z or z != z then 3 else 4 } } }\n")
    binary, controller = build(spec, tmp_path)
    (c_code, c_trace), (i_code, i_trace), _ = run_both(
        binary, controller, "t,k0,x\n0,3,1.5\n1,4,0\n2,5,-inf\n", [], tmp_path)
    assert c_code == i_code == 0 and c_trace == i_trace
    rows = [line.split(",")[-3:] for line in c_trace.splitlines()[1:]]
    assert rows == [["1", "1", "4"], ["1", "2", "3"], ["1", "2", "3"]]  # z = nan from 0/0, inf/inf
