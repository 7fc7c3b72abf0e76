"""The reference interpreter: executes the IR in Python, period by period, with the
semantics of docs/semantics.md ("one period"). It is the executable definition the
generated C must agree with, trace row for trace row.

It shares with the C only the lowered IR (structure and expression texts printed from the
same typed AST) and the language's arithmetic (reactc.expr); the period loop, reaction
bookkeeping and classification are written here again from the language reference, so
a differential test compares two implementations."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from . import facts, ir
from .expr.arith import runtime
from .expr.literals import int_to_float32, to_float32, trace_real, trace_value
from .monitors.reference import Reference, holds, requirements_report
from .replay import InputError, read_replay  # noqa: F401  (interp.InputError: the old name)

FLT_MAX = 3.4028234663852886e38

RUNNING, HALT_OK, HALT_ERROR, FAULT = "running", "ok", "error", "fault"
CYCLE_MAX = 2**63 - 1  # the period counter stops here: time then reads CYCLE_MAX * dt
# How a run ends (reactc.facts), by the status the controller halted with.
ENDING = {HALT_OK: facts.ENDING["HALT_OK"], HALT_ERROR: facts.ENDING["HALT_ERROR"],
          FAULT: facts.ENDING["FAULT"]}
EXIT = {status: e.exit for status, e in ENDING.items()}
EXIT_END = facts.EXIT["END"]
_FAULT_SUB = "fault"


@dataclass
class Position:
    item: int = 0
    k: int = 0
    n: int = 0


class ParamError(Exception):
    """A --set the controller refuses: an unknown name or a value it cannot take."""


class Interpreter:
    """One controller instance. step() runs one period and returns the status."""

    def __init__(self, c: ir.Controller, initial: dict[str, float] | None = None):
        self.c = c
        self.code: dict[str, object] = {}
        self.reactions = {r.id: r for r in c.reactions}
        self.causes = {(f.kind, f.index): f for f in c.fault_causes}
        self.fault_cause: ir.FaultCause | None = None
        self.fault_value = 0.0
        self.ns: dict[str, object] = runtime(on_fault=self._fault)
        # --real float: every real is an IEEE single, as in the C the option gives; the
        # expressions round each result with f32 (pyexpr), and so does the state here.
        self.single = c.real == "float"
        self.real = to_float32 if self.single else float
        self.ns["f32"], self.ns["f32i"] = to_float32, int_to_float32
        self.ns["DT"] = self.real(c.period)
        self.reset(initial or {})

    # ---- set-up ----------------------------------------------------------------------
    def reset(self, initial: dict[str, float]) -> None:
        c = self.c
        self.P = {v.name: self.real(v.init_value) if v.ty == "real" else v.init_value for v in c.params}
        self.M = {v.name: self.real(v.init_value) if v.ty == "real" else v.init_value for v in c.memories}
        self.E = {col: self.real(float(initial.get(col, 0.0))) for col in c.effector_columns}
        self.V: dict[str, object] = {v.name: (False if v.ty == "bool" else 0) for v in c.virtuals}
        self.R: dict[str, object] = {}
        self.PREV: dict[str, object] = {}
        self.ns.update(P=self.P, M=self.M, E=self.E, V=self.V, R=self.R, PREV=self.PREV, T=0.0, L=0)
        self.monitor = Reference(c.monitors, dict(P=self.P, M=self.M, E=self.E, V=self.V, R=self.R,
                                                  PREV=self.PREV, DT=self.ns["DT"]), self.real)
        self.req_trigger: int | None = None  # the reaction a requirement violated last period starts
        self.trace_sub_id: int | None = None
        self.cycle = 0
        self.first = True
        self.status = RUNNING
        self.message: str | None = None
        self.arith_fault = False
        self.enter(0)
        self.trace_task, self.trace_sub, self.trace_reaction, self.trace_step = 0, None, None, 0

    def set_param(self, name: str, value: float | str) -> None:
        v = next((p for p in self.c.params if p.name == name), None)
        if v is None:
            raise ParamError(f"'{name}' is not a param of {self.c.name}")
        if isinstance(value, str):  # the text of a --set, read as the binary reads it
            parsed = facts.parse_value(v.ty, value)
            if parsed is None:
                raise ParamError(f"param {name} is {v.ty}, '{value}' is not {facts.KIND_TAKES[v.ty]}")
            value = parsed
        if v.lo_value is not None and not (v.lo_value <= value <= v.hi_value):  # type: ignore[operator]
            raise ParamError(f"param {name} is declared in [{v.lo_value} .. {v.hi_value}]")
        if v.ty == "bool":
            if value not in (0.0, 1.0):
                raise ParamError(f"param {name} is bool: 0 or 1")
            self.P[name] = value == 1.0
        elif v.ty == "int":
            if not (-facts.INT_VALUE_MAX <= value <= facts.INT_VALUE_MAX) or value != math.floor(value):
                raise ParamError(f"param {name} is int")
            self.P[name] = int(value)
        elif self.single and math.isfinite(value) and abs(value) > FLT_MAX:
            raise ParamError(f"param {name} is a float (--real float), which cannot hold {value!r}")
        else:
            self.P[name] = self.real(float(value))

    # ---- helpers ---------------------------------------------------------------------
    def _fault(self, reason: str) -> None:
        """An int operation faulted: it gave 0, the step goes on, the period ends in a fault."""
        self.runtime_fault("division" if "by zero" in reason else "overflow")

    def runtime_fault(self, kind: str, index: int = 0) -> None:
        """The period ends with status fault; the first run-time fault says why (it outranks
        a fault reading that a fault rule took care of)."""
        if not self.arith_fault:
            self.fault_cause = self.causes[(kind, index)]
        self.arith_fault = True

    def reading_fault(self, kind: str, index: int) -> None:
        if self.fault_cause is None:
            self.fault_cause = self.causes[(kind, index)]

    @property
    def fault_text(self) -> str | None:
        """What faulted, as the binary says it (with the reading, for a fault reading);
        None unless halted with status fault."""
        if self.status != FAULT or self.fault_cause is None:
            return None
        if self.fault_cause.kind == "reading":
            return f"{self.fault_cause.text} (it read {trace_real(self.fault_value)})"
        return self.fault_cause.text

    def summary(self, ran_out: bool) -> str:
        """How the run ended, in the binary's words (its stderr)."""
        name, n = self.c.name, self.cycle
        lines = []
        if not ran_out and self.status == HALT_ERROR:
            lines.append(f"{name}: halt error: {self.message or '(no message)'}")
        elif not ran_out and self.status == FAULT and self.fault_text is not None:
            lines.append(f"{name}: fault: {self.fault_text}")
        end = facts.ENDING["END"]
        what = (end if ran_out else ENDING.get(self.status, end)).says
        lines.append(f"{name}: {what} after {n} period{'' if n == 1 else 's'} ({n * self.c.period:g} s)")
        return "\n".join(lines) + "\n"

    def eval(self, e: ir.Expr):
        code = self.code.get(e.py)
        if code is None:
            code = self.code[e.py] = compile(e.py, "<spec expression>", "eval")
        return eval(code, self.ns)  # noqa: S307 - text printed from the checked AST

    def assign(self, a: ir.Assign) -> None:
        space = {"memory": self.M, "effector": self.E, "param": self.P}[a.place.kind]
        value = self.eval(a.expr)
        if a.op != "=" and a.place.ty == "int":  # the increment can overflow, as in C
            value = self.ns["i_add" if a.op == "+=" else "i_sub"](space[a.place.name], value)  # type: ignore[operator]
        elif a.op == "+=":
            value = space[a.place.name] + value
        elif a.op == "-=":
            value = space[a.place.name] - value
        if a.place.ty == "real":
            value = self.real(float(value))
        space[a.place.name] = value

    # ---- the structure ------------------------------------------------------------------
    @property
    def task(self) -> ir.Task:
        return self.c.tasks[self.task_id]

    def enter(self, task: int) -> None:
        self.task_id = task
        self.current: int | None = None
        self.main_pos = Position()
        self.corr_pos = Position()

    def halt(self, status: str, message: str | None = None) -> None:
        self.status, self.message = status, message

    def follow(self, outcome: ir.Outcome) -> None:
        if outcome.kind == "task":
            self.enter(outcome.task)
        elif outcome.kind == "halt_ok":
            self.halt(HALT_OK)
        elif outcome.kind == "halt_fault":
            self.halt(FAULT)
        else:
            self.halt(HALT_ERROR, outcome.message)

    def trigger(self, reaction: int) -> None:
        """Start reaction (suspending the main / aborting a corrective), unless it runs."""
        if self.current == reaction:
            return
        self.current = reaction
        self.corr_pos = Position()

    def next_is_atomic(self) -> bool:
        r = self.reactions[self.current]  # type: ignore[index]
        pos = self.main_pos if r.is_main else self.corr_pos
        return pos.item < len(r.steps) and r.steps[pos.item].atomic

    def execute(self, r: ir.Reaction, pos: Position) -> bool:
        """One step of r at pos; True when r has executed its last step."""
        st = r.steps[pos.item]
        if st.kind == "steps":
            count = st.count_const if st.count_const is not None else self.eval(st.count)  # type: ignore[arg-type]
            if count < 1:
                self.runtime_fault("steps")
                return False
            self.ns["L"] = pos.k + 1
        for a in st.body:
            self.assign(a)
        if st.kind == "steps":
            pos.k += 1
            if pos.k >= count:
                pos.item, pos.k = pos.item + 1, 0
        elif st.kind == "repeat":
            pos.k += 1
        else:
            pos.item += 1
        pos.n += 1
        return pos.item >= len(r.steps)

    def run_reaction(self) -> None:
        if self.current is None:
            self.current = self.task.main
        r = self.reactions[self.current]
        pos = self.main_pos if r.is_main else self.corr_pos
        ended = self.execute(r, pos)
        self.trace_reaction, self.trace_step = r.id, pos.n
        if not ended or self.arith_fault:
            return
        if r.is_main:
            self.follow(self.task.next)
        elif r.then is None:
            self.current = None
        else:
            self.follow(r.then)

    def classify(self, p: ir.Partition) -> int:
        """The one subspace whose predicate holds (otherwise: the one no other claims)."""
        for s in p.subspaces:
            if s.pred is not None and self.eval(s.pred):
                return s.id
        return next((s.id for s in p.subspaces if s.pred is None), -2)

    def task_period(self, fault: bool) -> None:
        p = self.task.partition
        if p is None:
            if fault:
                self.trace_sub = _FAULT_SUB
                self.halt(FAULT)
                return
            self.run_reaction()
            return
        for chk in p.checks:
            if self.eval(chk.test):
                self.reading_fault("virtual", chk.virtual)
                fault = True
        j = -2 if fault else self.classify(p)
        self.trace_sub = _FAULT_SUB if j == -2 else p.subspaces[j].name
        self.trace_sub_id = j
        pending = self.req_trigger if self.req_trigger in self.c.monitors.triggers.get(self.task_id, ()) else None
        if j == -2:
            rule = p.fault
            if rule.target == "reaction":
                self.trigger(rule.reaction)
            else:
                self.follow(rule.halt)  # type: ignore[arg-type]
                return
        elif self.current is None or not self.next_is_atomic():
            sub = p.subspaces[j]
            if pending is not None and sub.target != "halt":  # as a subspace naming it would
                self.trigger(pending)
            elif sub.target == "reaction":
                self.trigger(sub.reaction)
            elif sub.target == "halt":
                self.follow(sub.halt)  # type: ignore[arg-type]
                return
        self.run_reaction()

    # ---- one period -------------------------------------------------------------------
    def read(self, raw: dict[str, float]) -> bool:
        """Step 1: the readings, typed; True if any is a fault."""
        fault = False
        for i, r in enumerate(self.c.receptors):
            x = raw[r.channel]
            if self.single:  # the binding hands the controller (float)x
                x = to_float32(x)
            if r.ty == "bool":
                value: object = x == 1.0
                bad = x not in (0.0, 1.0)
            elif r.ty == "int":
                lo = r.lo_value if r.lo_value is not None else -facts.INT_VALUE_MAX
                hi = r.hi_value if r.hi_value is not None else facts.INT_VALUE_MAX
                bad = not (lo <= x <= hi and x == math.floor(x))
                value = 0 if bad else int(x)
            else:
                lo = r.lo_value if r.lo_value is not None else -math.inf
                hi = r.hi_value if r.hi_value is not None else math.inf
                bad = not (lo <= x <= hi)
                value = x
            if bad and self.fault_cause is None:
                self.reading_fault("reading", i)
                self.fault_value = raw[r.channel]  # as read, before any conversion
            fault |= bad
            self.R[r.name] = value
        return fault

    def step(self, raw: dict[str, float]) -> str:
        if self.status != RUNNING:
            return self.status
        cycle = int_to_float32(self.cycle) if self.single else float(self.cycle)
        self.ns["T"] = self.real(cycle * self.ns["DT"])  # type: ignore[operator]
        before = dict(self.E)
        self.fault_cause = None
        self.trace_task, self.trace_sub, self.trace_reaction, self.trace_step = self.task_id, None, None, 0
        self.trace_sub_id = None
        fault = self.read(raw)
        if self.first:
            for r in self.c.edge_receptors:
                self.PREV[r.name] = self.R[r.name]
        self.first = False
        for h in self.c.handlers:
            if self.eval(h.event):
                for a in h.body:
                    self.assign(a)
        for v in self.c.virtuals:
            value = self.eval(v.expr)  # type: ignore[arg-type]
            self.V[v.name] = self.real(float(value)) if v.ty == "real" else value
        if self.task.until is not None and self.eval(self.task.until):
            self.follow(self.task.next)
            self.trace_task = self.task_id
        if self.status == RUNNING:
            self.task_period(fault)
        for i, (col, value) in enumerate(self.E.items()):  # an infinite or NaN effector keeps its last value
            if not math.isfinite(value):
                self.E[col] = before[col]
                self.runtime_fault("effector", i)
        if self.arith_fault:
            self.halt(FAULT)
        if self.c.monitors:
            self.requirements()
        for r in self.c.edge_receptors:
            self.PREV[r.name] = self.R[r.name]
        self.cycle = min(self.cycle + 1, CYCLE_MAX)  # saturates, as the C's int64_t counter
        return self.status

    def requirements(self) -> None:
        """After step 6: the requirements judged, and what a violation does (docs/semantics.md)."""
        mon = self.c.monitors
        self.monitor.period(self.cycle, self.trace_task, T=self.ns["T"], TT=self.trace_task, TS=self.trace_sub_id,
                            TR=self.trace_reaction)
        self.req_trigger = None
        for r, j in zip(mon.requirements, self.monitor.judgements):
            if not j.judged or holds(j.value):
                continue
            if r.halt_code and self.status in (RUNNING, HALT_OK):
                self.halt(HALT_ERROR, r.halt_message)
            if r.trigger >= 0 and self.req_trigger is None:
                self.req_trigger = r.trigger
        if self.status != RUNNING:
            self.monitor.finish()

    # ---- traces -----------------------------------------------------------------------
    def header(self) -> list[str]:
        c = self.c
        return (list(facts.TRACE_FIXED_COLUMNS) + [r.channel for r in c.receptors]
                + [v.name for v in c.virtual_columns] + c.effector_columns
                + [facts.ROBUSTNESS_PREFIX + r.name for r in c.monitors.requirements])

    def row(self, t: float, raw: dict[str, float]) -> list[str]:
        c = self.c
        reaction = self.reactions[self.trace_reaction].name if self.trace_reaction is not None else ""
        out = [trace_real(t), c.tasks[self.trace_task].name, self.trace_sub or "", reaction,
               str(self.trace_step)]
        out += [trace_real(raw[r.channel]) for r in c.receptors]
        out += [trace_value(self.V[v.name], v.ty) for v in c.virtual_columns]
        out += [trace_real(self.E[col]) for col in c.effector_columns]
        out += [trace_real(j.value) if j.judged else "" for j in self.monitor.judgements]
        return out


def run(c: ir.Controller, input_path: str | Path, trace: IO[str] | None,
        params: dict[str, float] | None = None, summary: IO[str] | None = None,
        report: dict | None = None) -> int:
    """Run against a replay input, writing the trace; returns the binary's exit code.
    `params` holds --set values: params by name, and init.COLUMN for an effector's value
    before the first period (as the replay backend takes them). `summary` gets the lines
    the binary writes to stderr when the run ends (how it ended, the message); `report`
    gets what the binary's generic report says (outcome, halt, cycles, message)."""
    interp = Interpreter(c)
    code = _run(interp, c, input_path, trace, params)
    if summary is not None:
        summary.write(interp.summary(code == EXIT_END))
    if report is not None:
        ended = code != EXIT_END
        ending = ENDING[interp.status] if ended else facts.ENDING["END"]
        report["outcome"], report["halt"] = ending.outcome, ending.halt
        report["cycles"] = interp.cycle
        report["message"] = (interp.message if interp.status == HALT_ERROR else interp.fault_text) if ended else None
        if c.monitors:
            report["requirements"] = requirements_report(c.monitors, interp.monitor.judgements, c.period)
    return code


def _run(interp: "Interpreter", c: ir.Controller, input_path: str | Path, trace: IO[str] | None,
         params: dict[str, float] | None) -> int:
    params = dict(params or {})
    initial = {k[5:]: params.pop(k) for k in list(params) if k.startswith("init.")}
    unknown = [k for k in initial if k not in c.effector_columns]
    if unknown:
        raise ParamError(f"init.{unknown[0]} names no effector output")
    interp.reset(initial)
    for name, value in params.items():
        interp.set_param(name, value)
    if trace is not None:
        trace.write(",".join(interp.header()) + "\n")
    for raw in read_replay(input_path, [r.channel for r in c.receptors], c.period):
        t = interp.cycle * c.period
        status = interp.step(raw)
        if trace is not None:
            trace.write(",".join(interp.row(t, raw)) + "\n")
        if status != RUNNING:
            return EXIT[status]
    interp.monitor.finish()
    return EXIT_END
