"""The requirements as the language defines them, for the interpreter: each formula's
robustness at a period k computed from its definition (docs/semantics.md,
"Requirements") over the values its atoms took, not by the C's online algorithm: a window
is the least or greatest of the values in it, `since` the best of its candidates, each
term of a window that lies before the run a padding value (-inf for once and since, +inf
for historically), each one past the end of the run +inf for always and -inf for
eventually. A NaN anywhere in a window makes it NaN; -0 is below +0, and the sign of a
zero is the verdict at a tie. The generated C must agree with this period for period."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

from ..expr.arith import runtime
from ..expr.literals import int_to_float32, to_float32
from ..facts import VERDICTS
from .ir import Monitors, Requirement, Term

INF = math.inf
NAN = math.nan


def lo(a: float, b: float) -> float:
    """The least of a and b: NaN if either is; -0 below +0."""
    if a != a or b != b:
        return NAN
    if a < b:
        return a
    if b < a:
        return b
    return a if math.copysign(1.0, a) < 0 else b


def hi(a: float, b: float) -> float:
    """The greatest of a and b: NaN if either is; +0 above -0."""
    if a != a or b != b:
        return NAN
    if a > b:
        return a
    if b > a:
        return b
    return a if math.copysign(1.0, a) > 0 else b


def holds(v: float) -> bool:
    """The verdict of a robustness: >= +0 (a NaN is no verdict: a fault)."""
    return v == v and (v > 0 or (v == 0 and math.copysign(1.0, v) > 0))


def tie(d: float, rule: str) -> float:
    """An atom's robustness from its difference d: strict (x < c, a tie violated: -0),
    weak (x <= c, a tie holds: +0), eq (-|d|, 0 holds) or ne (|d|, 0 violated)."""
    if rule == "eq":
        d = -abs(d)
        rule = "weak"
    elif rule == "ne":
        d = abs(d)
        rule = "strict"
    if d == 0:
        return -0.0 if rule == "strict" else 0.0
    return d


def fold(f: Callable[[float, float], float], start: float, values) -> float:
    out = start
    for v in values:
        out = f(out, v)
    return out


@dataclass
class Judgement:
    """How one requirement has gone (the C's rq[i]): this period's, and the run's."""

    judged: bool = False
    value: float = NAN
    robustness: float = INF
    first_violation: int = -1
    first_fault: int = -1
    periods: int = 0

    @property
    def verdict(self) -> str:
        """satisfied, violated or fault (facts.VERDICTS): a fault outranks a violation."""
        satisfied, violated, fault = VERDICTS
        if self.first_fault >= 0:
            return fault
        return violated if self.first_violation >= 0 else satisfied


@dataclass
class _Req:
    ir: Requirement
    judge: Judgement
    atoms: dict[int, dict[int, float]] = field(default_factory=dict)  # id(term) -> k -> value
    memo: dict[tuple[int, int], float] = field(default_factory=dict)
    active: dict[int, bool] = field(default_factory=dict)
    reach: int = 0


def _atoms(t: Term):
    if t.op in ("cmp", "bool", "state", "const"):
        yield t
    for a in t.args:
        yield from _atoms(a)


def _reach(t: Term) -> int:
    """How far back (in periods) a value of t at k may look, through its operands."""
    below = max((_reach(a) for a in t.args), default=0)
    if t.op in ("once", "historically", "since"):
        return (t.hi if t.hi is not None else t.lo + 1) + below
    if t.op == "prev":
        return 1 + below
    return below


class Reference:
    """The requirements of one run, judged period by period from their definitions. The
    atoms read `state` (the interpreter's namespaces P M E V R PREV, and DT) in a namespace
    of their own, whose int faults are the requirement's (NaN), never the controller's;
    `round_real` rounds a real as the controller's arithmetic does."""

    def __init__(self, monitors: Monitors, state: dict[str, object], round_real: Callable[[float], float]):
        self.mon = monitors
        self.round = round_real
        self.ns: dict[str, object] = runtime(on_fault=self._fault)
        self.ns.update(state, f32=to_float32, f32i=int_to_float32, L=0)
        self.pv: list[object] = [None] * len(monitors.prevs)
        self.ns["PV"] = self.pv
        self.faulted = False
        self.code: dict[str, object] = {}
        self.reqs = [_Req(r, Judgement(robustness=INF if r.judged == "each" else -INF), reach=_reach(r.term))
                     for r in monitors.requirements]
        self.last = -1
        self.finished = False

    @property
    def judgements(self) -> list[Judgement]:
        return [q.judge for q in self.reqs]

    def _fault(self, reason: str) -> None:
        self.faulted = True

    def evaluate(self, text: str):
        code = self.code.get(text)
        if code is None:
            code = self.code[text] = compile(text, "<requirement atom>", "eval")
        return eval(code, self.ns)  # noqa: S307 - text printed from the checked AST

    def atom_fault(self) -> bool:
        """Whether an int fault was met since the last ask."""
        faulted, self.faulted = self.faulted, False
        return faulted

    # ---- one period ---------------------------------------------------------------------
    def period(self, n: int, task: int, **now: object) -> None:
        """After step 6 of period n (the interpreter's state is that period's; `now` its
        time T and trace ids TT TS TR): every atom's value, then each requirement judged at
        n - its horizon; then each `prev x` keeps x for the next period."""
        self.ns.update(now)
        if n == 0:  # prev, in the first period: the period's own value
            for p in self.mon.prevs:
                self.pv[p.index] = self.evaluate(p.py)
        self.faulted = False
        self.last = n
        for q in self.reqs:
            q.active[n] = q.ir.task < 0 or q.ir.task == task
            for t in _atoms(q.ir.term):
                q.atoms.setdefault(id(t), {})[n] = self.atom(t, self.atom_fault)
            self.judge(q, n - q.ir.horizon, n, live=True)
            self.prune(q, n)
        for p in reversed(self.mon.prevs):
            self.pv[p.index] = self.evaluate(p.py)

    def atom(self, t: Term, atom_fault: Callable[[], bool]) -> float:
        if t.op == "const":
            return INF if t.value else -INF
        if t.op == "state":
            return INF if self.evaluate(t.py) else -INF
        if t.op == "bool":
            value = self.evaluate(t.py)
            return NAN if atom_fault() else (INF if value else -INF)
        d = self.round(float(self.evaluate(t.py)) - float(self.evaluate(t.sub)))
        return NAN if atom_fault() else tie(d, t.tie)

    def judge(self, q: _Req, k: int, end: int, live: bool) -> None:
        j = q.judge
        judged = k >= 0 and q.active.get(k, False)
        if live:
            j.judged = judged
        if not judged:
            return
        v = self.value(q, q.ir.term, k, end)
        if live:
            j.value = v
        j.periods += 1
        j.robustness = lo(j.robustness, v) if q.ir.judged == "each" else hi(j.robustness, v)
        if v != v:
            if j.first_fault < 0:
                j.first_fault = k
        elif q.ir.judged == "each" and not holds(v) and j.first_violation < 0:
            j.first_violation = k

    def finish(self) -> None:
        """The end of the run: the pending periods judged on what was seen."""
        if self.finished:
            return
        self.finished = True
        end = self.last
        for q in self.reqs:
            for k in range(max(0, end - q.ir.horizon + 1), end + 1):
                self.judge(q, k, end, live=False)
            j = q.judge
            if q.ir.judged == "run" and j.periods > 0 and j.robustness == j.robustness and not holds(j.robustness):
                j.first_violation = end

    def prune(self, q: _Req, n: int) -> None:
        """Forget what no later judgement can look at (only the formula's reach back)."""
        oldest = n - q.ir.horizon - q.reach - 2
        if oldest > 0 and oldest % 64 == 0:
            q.memo = {key: v for key, v in q.memo.items() if key[1] >= oldest}
            for hist in q.atoms.values():
                for k in [k for k in hist if k < oldest]:
                    del hist[k]
            for k in [k for k in q.active if k < oldest]:
                del q.active[k]

    # ---- the definitions -------------------------------------------------------------------
    def value(self, q: _Req, t: Term, k: int, end: int) -> float:
        key = (id(t), k)
        v = q.memo.get(key)
        if v is None:
            v = self._value(q, t, k, end)
            q.memo[key] = v
        return v

    def _value(self, q: _Req, t: Term, k: int, end: int) -> float:
        op, a, b = t.op, t.lo, t.hi
        val = lambda u, j: self.value(q, u, j, end)  # noqa: E731
        if op in ("cmp", "bool", "state", "const"):
            return q.atoms[id(t)][k]
        if op == "not":
            return -val(t.args[0], k)
        if op == "and":
            return lo(val(t.args[0], k), val(t.args[1], k))
        if op == "or":
            return hi(val(t.args[0], k), val(t.args[1], k))
        if op == "implies":
            return hi(-val(t.args[0], k), val(t.args[1], k))
        if op == "prev":
            return INF if k == 0 else val(t.args[0], k - 1)
        if op in ("once", "historically"):
            f, pad = (hi, -INF) if op == "once" else (lo, INF)
            if b is None:  # the whole run before k - a: the last value and one more term
                if k - a < 0:
                    return pad
                return f(self.value(q, t, k - 1, end) if k > 0 else pad, val(t.args[0], k - a))
            terms = [val(t.args[0], j) for j in range(max(0, k - b), k - a + 1)]
            return fold(f, pad, terms)  # a window that starts before the run has padding
        if op in ("always", "eventually"):
            f, pad = (lo, INF) if op == "always" else (hi, -INF)
            assert b is not None
            return fold(f, pad, [val(t.args[0], j) for j in range(k + a, min(k + b, end) + 1)])
        if op == "since":
            return self.since(q, t, k, end)
        raise AssertionError(f"no definition for {op}")

    def since(self, q: _Req, t: Term, k: int, end: int) -> float:
        """phi since[a, b] psi at k: the best over j in [k - b, k - a] of psi at j, and phi at
        every period after j up to k. A j before the run is a term too: psi -inf there."""
        phi, psi = t.args
        a, b = t.lo, t.hi
        val = lambda u, j: self.value(q, u, j, end)  # noqa: E731
        if b is None:  # the whole run: the value at k - 1 clamped by phi at k, and the new term
            prev = self.value(q, t, k - 1, end) if k > 0 else -INF
            out = lo(prev, val(phi, k))
            if k - a >= 0:
                held = fold(lo, INF, [val(phi, i) for i in range(k - a + 1, k + 1)])
                out = hi(out, lo(val(psi, k - a), held))
            return out
        out = -INF
        held = fold(lo, INF, [val(phi, i) for i in range(max(0, k - a + 1), k + 1)])
        for j in range(k - a, k - b - 1, -1):
            if j < 0:  # the padding terms: psi -inf, phi +inf before the run
                out = hi(out, lo(-INF, held))
                break
            out = hi(out, lo(val(psi, j), held))
            held = lo(held, val(phi, j))
        return out


def requirements_report(monitors: Monitors, judgements: list[Judgement], period: float) -> dict:
    """The report's "requirements" member, as the runtime writes it (rt_report_requirements)."""
    out = {}
    for r, j in zip(monitors.requirements, judgements):
        bad = j.first_violation
        out[r.name] = {"verdict": j.verdict, "robustness": j.robustness,
                       "first_violation_period": bad if bad >= 0 else None,
                       "first_violation_time": bad * period if bad >= 0 else None,
                       "first_fault_period": j.first_fault if j.first_fault >= 0 else None,
                       "periods": j.periods, "horizon": r.horizon, "formula": r.text}
    return out
