"""Lowering of requirements: each checked formula becomes a Term (the formula as defined,
for the interpreter) and a list of Nodes (the same formula past-time, for the C): a
future operator's window is watched `b` periods late, operands of different latencies
are aligned by delays, `once` and `eventually` are `historically` and `always` of the
negation (so that one window, a minimum, serves all four, and a NaN, the least key, is
never lost in a maximum), and each node is a bool where its robustness can only be
+-inf, else an ordered key. Every C text is decided here; the templates print it."""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

from .. import ast as A
from ..checks.requirements import Formula, Requirement as Checked
from ..cnames import c_comment, c_string
from ..expr.literals import c_real
from ..facts import VERDICTS
from . import ir as M
from .atoms import AtomC, AtomPy, PrevSlot, faults, prevs_in, state_texts

_TIES = {"<": "strict", ">": "strict", "<=": "weak", ">=": "weak", "==": "eq", "!=": "ne"}


@dataclass(frozen=True)
class _Ref:
    """A built node: its id, kind, latency and the first period its output holds."""

    id: int
    kind: str
    lat: int
    valid: int


class _Builder:
    """Builds one requirement's nodes, in the order they are computed."""

    def __init__(self, lw, monitors: "_Monitors", req_index: int):
        self.lw, self.mon = lw, monitors
        self.nodes: list[M.Node] = []
        self.prefix = f"r{req_index}"

    # -- node making
    def add(self, op: str, kind: str, args: tuple[_Ref, ...], lat: int, valid: int, c: str,
            state: str = "", nbytes: int = 0, helper: str | None = None) -> _Ref:
        nid = self.mon.next_id()
        text = c.replace("@", f"v{nid}").replace("$", f"s->q.n{nid}")
        if helper:
            self.mon.helpers.add(helper)
        self.nodes.append(M.Node(nid, op, kind, tuple(a.id for a in args), lat, valid, text,
                                 state.replace("$", f"n{nid}") if state else "", nbytes))
        return _Ref(nid, kind, lat, valid)

    def key(self, r: _Ref) -> str:
        """r's value as a key (a bool is +-inf)."""
        if r.kind == "key":
            return f"v{r.id}"
        self.mon.helpers.add("rc_kbool")
        return f"rc_kbool(v{r.id})"

    def align(self, r: _Ref, lat: int) -> _Ref:
        """r seen `lat - r.lat` periods later: a delay line."""
        d = lat - r.lat
        if d == 0:
            return r
        return self.delay(r, d, lat, r.valid + d)

    def delay(self, r: _Ref, d: int, lat: int, valid: int) -> _Ref:
        ctype = "bool" if r.kind == "bool" else self.mon.key_c
        size = 1 if r.kind == "bool" else self.mon.key_bytes
        return self.add("delay", r.kind, (r,), lat, valid,
                        f"@ = rc_delay_{r.kind}($.ring, &$.head, {d}u, v{r.id});",
                        f"struct {{ {ctype} ring[{d}]; uint32_t head; }} $;", d * size + 4,
                        f"rc_delay_{r.kind}")

    def negate(self, r: _Ref) -> _Ref:
        if r.kind == "bool":
            return self.add("not", "bool", (r,), r.lat, r.valid, f"@ = !v{r.id};")
        return self.add("not", "key", (r,), r.lat, r.valid, f"@ = rc_knot(v{r.id});", helper="rc_knot")

    def push_test(self, r: _Ref) -> str:
        return "true" if r.valid == 0 else f"n >= {r.valid}"

    def hist(self, r: _Ref, width: int, lat: int, pad: bool) -> _Ref:
        """The least of r's last `width` values (periods before r holds one count as +inf);
        `pad`: a future operator's window, which past the end of the run takes +inf."""
        x = f"v{r.id}"
        if pad:
            x = f"(flush > {r.lat} ? {'true' if r.kind == 'bool' else 'RC_KEY_PINF'} : {x})"
        if r.kind == "bool":
            self.mon.init(f"s->q.n@.since", str(width))
            ref = self.add("hist", "bool", (r,), lat, lat,
                           f"@ = rc_hist_bool(&$.since, {width}u, {x}, {self.push_test(r)});",
                           "struct { uint32_t since; } $;", 4, "rc_hist_bool")
        else:
            self.mon.uses_now = True
            ref = self.add("hist", "key", (r,), lat, lat,
                           f"@ = rc_hist_key($.key, $.at, &$.head, &$.len, {width}u, {x}, now, "
                           f"{self.push_test(r)});",
                           f"struct {{ {self.mon.key_c} key[{width}]; uint32_t at[{width}]; uint32_t head, len; }} $;",
                           width * (self.mon.key_bytes + 4) + 8, "rc_hist_key")
        self.mon.fix_init(ref.id)
        return ref

    def hist_all(self, r: _Ref) -> _Ref:
        """The least of all r's values so far."""
        if r.kind == "bool":
            self.mon.init("s->q.n@", "true")
            ref = self.add("histall", "bool", (r,), r.lat, r.lat,
                           f"if ({self.push_test(r)})\n    $ = $ && v{r.id};\n@ = $;", "bool $;", 1)
        else:
            self.mon.init("s->q.n@", "RC_KEY_PINF")
            ref = self.add("histall", "key", (r,), r.lat, r.lat,
                           f"if ({self.push_test(r)})\n    $ = rc_kmin($, v{r.id});\n@ = $;",
                           f"{self.mon.key_c} $;", self.mon.key_bytes, "rc_kmin")
        self.mon.fix_init(ref.id)
        return ref

    # -- formulas
    def build(self, f: Formula) -> _Ref:
        op = f.op
        if op == "cmp":
            return self.atom_cmp(f)
        if op in ("bool", "state", "const"):
            return self.atom_bool(f)
        if op == "not":
            return self.negate(self.build(f.args[0]))
        if op in ("and", "or", "implies"):
            a, b = self.build(f.args[0]), self.build(f.args[1])
            if op == "implies":
                a = self.negate(a)
            lat = max(a.lat, b.lat)
            a, b = self.align(a, lat), self.align(b, lat)
            valid = max(a.valid, b.valid)
            if a.kind == b.kind == "bool":
                c_op = "&&" if op == "and" else "||"
                return self.add(op, "bool", (a, b), lat, valid, f"@ = v{a.id} {c_op} v{b.id};")
            fn = "rc_kmin" if op == "and" else "rc_kmax"
            return self.add(op, "key", (a, b), lat, valid, f"@ = {fn}({self.key(a)}, {self.key(b)});",
                            helper=fn)
        if op == "prev":
            r = self.build(f.args[0])
            first = "true" if r.kind == "bool" else "RC_KEY_PINF"
            ctype = "bool" if r.kind == "bool" else self.mon.key_c
            return self.add("prev", r.kind, (r,), r.lat, r.valid,
                            f"@ = n == {r.lat} ? {first} : $;\n$ = v{r.id};", f"{ctype} $;",
                            1 if r.kind == "bool" else self.mon.key_bytes)
        if op in ("once", "historically"):
            r = self.build(f.args[0])
            x = self.negate(r) if op == "once" else r
            if f.lo > 0:
                x = self.delay(x, f.lo, x.lat, x.valid + f.lo)
            out = self.hist(x, f.hi - f.lo + 1, r.lat, False) if f.hi is not None else self.hist_all(x)
            return self.negate(out) if op == "once" else out
        if op in ("always", "eventually"):
            assert f.hi is not None, "checked: a future operator is bounded below the top"
            r = self.build(f.args[0])
            x = self.negate(r) if op == "eventually" else r
            out = self.hist(x, f.hi - f.lo + 1, r.lat + f.hi, True)
            return self.negate(out) if op == "eventually" else out
        if op == "since":
            return self.since(f)
        raise AssertionError(f"no monitor for {op}")

    def since(self, f: Formula) -> _Ref:
        """`phi since[a, b] psi`: a candidate enters at each period j (psi at j, phi after it,
        through j + a) and is clamped by phi every period after; the value is the best
        candidate of the window (docs/semantics.md)."""
        phi, psi = self.build(f.args[0]), self.build(f.args[1])
        lat = max(phi.lat, psi.lat)
        phi, psi = self.align(phi, lat), self.align(psi, lat)
        a, b = f.lo, f.hi
        enter = psi
        if a > 0:
            enter = self.delay(psi, a, lat, psi.valid + a)
            held = self.hist(phi, a, lat, False)  # phi held through (j, j + a]
            if enter.kind == held.kind == "bool":
                enter = self.add("and", "bool", (enter, held), lat, enter.valid, f"@ = v{enter.id} && v{held.id};")
            else:
                enter = self.add("and", "key", (enter, held), lat, enter.valid,
                                 f"@ = rc_kmin({self.key(enter)}, {self.key(held)});", helper="rc_kmin")
        start = max(phi.valid, lat)
        entering = "true" if enter.valid <= start else f"n >= {enter.valid}"
        guard = f"if (n >= {start}) " if start > 0 else ""
        if phi.kind == enter.kind == "bool":
            if b is None:
                ref = self.add("sinceall", "bool", (phi, enter), lat, lat,
                               f"{guard}$ = ($ && v{phi.id}) || ({entering} && v{enter.id});\n@ = $;", "bool $;", 1)
            else:
                ref = self.add("since", "bool", (phi, enter), lat, lat,
                               f"{guard}$.alive = rc_since_bool(&$.alive, &$.age, {b - a + 1}u, v{phi.id}, "
                               f"{entering} && v{enter.id});\n@ = $.alive;",
                               "struct { bool alive; uint32_t age; } $;", 8, "rc_since_bool")
            return ref
        p, e = self.key(phi), self.key(enter)
        if b is None:
            self.mon.init("s->q.n@", "RC_KEY_NINF")
            ref = self.add("sinceall", "key", (phi, enter), lat, lat,
                           f"{guard}$ = rc_kmax(rc_kmin($, {p}), {entering} ? {e} : RC_KEY_NINF);\n@ = $;",
                           f"{self.mon.key_c} $;", self.mon.key_bytes)
            self.mon.helpers.update({"rc_kmin", "rc_kmax"})
        else:
            cap = b - a + 1
            self.mon.uses_now = True
            ref = self.add("since", "key", (phi, enter), lat, lat,
                           f"{guard}@ = rc_since_key($.key, $.at, &$.head, &$.len, &$.taint, {cap}u, {b}u, {p}, {e}, "
                           f"{entering}, now);",
                           f"struct {{ {self.mon.key_c} key[{cap}]; uint32_t at[{cap}]; uint32_t head, len, taint; }} $;",
                           cap * (self.mon.key_bytes + 4) + 12, "rc_since_key")
        self.mon.fix_init(ref.id)
        return ref

    # -- atoms
    def atom_cmp(self, f: Formula) -> _Ref:
        assert f.left is not None and f.right is not None and f.cmp is not None
        left, right = self.side(f.left), self.side(f.right)
        tie = _TIES[f.cmp]
        if f.cmp in ("<", "<="):  # c - x: how far below c
            diff = f"{right.c} - {left.c}"
        else:
            diff = f"{left.c} - {right.c}"
        helper = f"rc_key_{tie}"
        c = f"{helper}({diff})"
        self.mon.helpers.add(helper)
        minuend, subtrahend = (right, left) if f.cmp in ("<", "<=") else (left, right)
        self.mon.term_texts[id(f)] = (minuend.py, subtrahend.py, tie)
        return self.add("ratom", "key", (), 0, 0,
                        self.atom_statement(c, "RC_KEY_PINF", faults(c), "RC_KEY_NAN"))

    def atom_statement(self, c: str, flush_value: str, faults: bool, fault_value: str) -> str:
        if not faults:
            return f"@ = flush ? {flush_value} : {c};"
        self.mon.helpers.add("rc_atom_begin")
        return (f"if (flush)\n    @ = {flush_value};\nelse {{\n    const bool was = rc_atom_begin(s);\n"
                f"    @ = {c};\n    if (rc_atom_end(s, was))\n        @ = {fault_value}; /* an int fault: a fault of "
                f"the requirement */\n}}")

    def side(self, e: A.Expr) -> "M.PrevValue":
        real = self.mon.real
        if isinstance(e, A.Number) and self.lw.m.kind(e) == "int":  # 3 -> 3.0, not (double)3
            py = f"f32({float(e.value)!r})" if real == "float" else repr(float(e.value))
            return M.PrevValue(-1, c_real(float(e.value), real), py, real, "real")
        x = self.mon.expr(self.lw, e)
        if self.lw.m.kind(e) == "int":
            real = self.mon.real
            py = f"f32i({x.py})" if real == "float" else f"float({x.py})"
            return M.PrevValue(-1, f"({real}){x.c}", py, real, "real")
        return M.PrevValue(-1, x.c, x.py, self.mon.real, "real")

    def atom_bool(self, f: Formula) -> _Ref:
        if f.op == "const":
            return self.add("const", "bool", (), 0, 0, f"@ = {'true' if f.value else 'false'};")
        if f.op == "state":
            c, py = state_texts(self.lw, f)
            self.mon.term_texts[id(f)] = (py, "", "")
            return self.add("state", "bool", (), 0, 0, f"@ = flush || {c};")
        assert f.atom is not None
        x = self.mon.expr(self.lw, f.atom)
        self.mon.term_texts[id(f)] = (x.py, "", "")
        if faults(x.c):  # an int fault makes it NaN: it needs a key
            self.mon.helpers.add("rc_kbool")
            return self.add("batom", "key", (), 0, 0,
                            self.atom_statement(f"rc_kbool({x.c})", "RC_KEY_PINF", True, "RC_KEY_NAN"))
        return self.add("batom", "bool", (), 0, 0, f"@ = flush || {x.c};")


class _Monitors:
    """The monitors of one controller while they are lowered."""

    def __init__(self, lw):
        self.lw = lw
        self.real = lw.real
        self.key_c = "uint32_t" if self.real == "float" else "uint64_t"
        self.key_bytes = 4 if self.real == "float" else 8
        self.helpers: set[str] = set()
        self.ids = 0
        self.prevs: dict[A.Prev, PrevSlot] = {}
        self.prev_values: list[M.PrevValue] = []
        self.inits: list[tuple[str, str]] = []
        self._pending_init: list[int] = []
        self.term_texts: dict[int, tuple[str, str, str]] = {}
        self.uses_now = False  # a window's node reads `now`

    def next_id(self) -> int:
        self.ids += 1
        return self.ids - 1

    def init(self, lvalue: str, value: str) -> None:
        """reset sets lvalue (of the node about to be made: '@' is its id) to value."""
        self._pending_init.append(len(self.inits))
        self.inits.append((lvalue, value))

    def fix_init(self, nid: int) -> None:
        for k in self._pending_init:
            lv, v = self.inits[k]
            self.inits[k] = (lv.replace("@", str(nid)), v)
        self._pending_init = []

    def expr(self, lw, e: A.Expr):
        """An atom's expression as C and Python, its `prev x` read from the state."""
        for p in prevs_in(e):
            if p not in self.prevs:
                inner = lw.expr(p.operand, c_gen=partial(AtomC, prevs=self.prevs),
                                py_gen=partial(AtomPy, prevs=self.prevs))
                k = len(self.prev_values)
                ty = lw.m.kind(p.operand)
                ctype = self.real if ty == "real" else {"int": "int64_t", "bool": "bool"}[ty]
                self.prevs[p] = PrevSlot(k, f"s->q.pv{k}")
                self.prev_values.append(M.PrevValue(k, inner.c, inner.py, ctype, ty))
        return lw.expr(e, c_gen=partial(AtomC, prevs=self.prevs), py_gen=partial(AtomPy, prevs=self.prevs))


def _term(f: Formula, texts: dict[int, tuple[str, str, str]]) -> M.Term:
    args = tuple(_term(a, texts) for a in f.args)
    if f.op == "cmp":
        minuend, subtrahend, tie = texts[id(f)]
        return M.Term("cmp", py=minuend, sub=subtrahend, tie=tie)
    if f.op in ("bool", "state"):
        return M.Term(f.op, py=texts[id(f)][0])
    if f.op == "const":
        return M.Term("const", value=bool(f.value))
    return M.Term(f.op, args, f.lo, f.hi)


def lower_monitors(lw, checked: list[Checked], source_text: str) -> M.Monitors:
    """The monitors of every requirement of a checked model, on a lowerer of its controller
    (its tasks and reactions lowered): their nodes and C, and their terms."""
    mon = _Monitors(lw)
    out = M.Monitors(key_bits=8 * mon.key_bytes)
    for i, req in enumerate(checked):
        b = _Builder(lw, mon, i)
        root = b.build(req.formula)
        active = -1
        task = -1
        if req.task is not None:
            task = next(k for k, t in enumerate(lw.m.spec.tasks) if t.name == req.task)
            flag = b.add("state", "bool", (), 0, 0, f"@ = flush || s->trace_task == {lw.task_enum(task)};")
            active = b.align(flag, root.lat).id
        root_ref = root
        halt_code, halt_message = 0, None
        if req.halt is not None:
            text = req.halt.message
            halt_message = f"requirement {req.name} violated" + (f": {text}" if text else "")
            outcome = lw.halt(A.Halt(req.halt.span, "error", halt_message))
            halt_code = outcome.code
        trigger, trigger_enum = -1, ""
        if req.reaction is not None and req.task is not None:
            trigger = lw.reaction_ids[(req.task, req.reaction)]
            trigger_enum = next(r.enum for r in lw.out.reactions if r.id == trigger)
            out.triggers.setdefault(task, [])
            if trigger not in out.triggers[task]:
                out.triggers[task].append(trigger)
        text = _one_line(source_text, req.decl.formula.span)
        column = f"rob.{req.name}"
        out.requirements.append(M.Requirement(
            i, req.name, c_string(req.name), text, c_string(text), task, req.judged, root_ref.lat, root_ref.id,
            active, tuple(b.nodes), _term(req.formula, mon.term_texts), halt_code, halt_message, trigger,
            trigger_enum, req.decl.span.line, column, c_string(column), c_comment(text), b.key(root_ref),
            f"v{active}" if active >= 0 else "true", c_comment(req.reaction or "")))
    for task, reactions in out.triggers.items():
        starts = " || ".join(f"s->q.trigger == {lw.out.reactions[r].enum}" for r in reactions)
        part = lw.out.tasks[task].partition
        halts = [sub.enum for sub in part.subspaces if sub.halts] if part is not None else []
        out.trigger_c[task] = (f"({starts})" if len(reactions) > 1 else starts) + \
            "".join(f" && j != {h}" for h in halts)
    out.prevs = list(mon.prev_values)
    out.helpers = frozenset(mon.helpers)
    out.horizon = max((r.horizon for r in out.requirements), default=0)
    out.inits = list(mon.inits)
    out.judged_run = any(r.judged == "run" for r in out.requirements)
    if out.judged_run:
        mon.helpers.add("rc_kmax")
    out.helpers = frozenset(mon.helpers)
    out.uses_now = mon.uses_now
    out.verdicts = [(f"{lw.out.upper}_VERDICT_{v.upper()}", k) for k, v in enumerate(VERDICTS)]
    out.verdict = {v: name for v, (name, _) in zip(VERDICTS, out.verdicts)}
    out.state_nodes = [n for r in out.requirements for n in r.nodes if n.state]
    out.halting = [r for r in out.requirements if r.halt_code]
    out.triggering = [r for r in out.requirements if r.trigger >= 0]
    out.over_run = [r for r in out.requirements if r.judged == "run"]
    out.prevs_last_first = out.prevs[::-1]
    out.verdict_names = ", ".join(name for name, _ in out.verdicts)
    out.to_double = "(double)" if mon.real == "float" else ""
    if mon.real == "float":
        out.key_c, out.key_one, out.key_inf, out.nan, out.fabs = ("uint32_t", "UINT32_C(1)", "UINT32_C(0x7f800000)",
                                                                 "NAN", "fabsf")
    return out


def _one_line(source_text: str, span) -> str:
    lines = source_text.split("\n")
    if span.line == span.end_line:
        text = lines[span.line - 1][span.col - 1: span.end_col - 1]
    else:
        parts = [lines[span.line - 1][span.col - 1:]] + lines[span.line: span.end_line - 1] + \
                [lines[span.end_line - 1][: span.end_col - 1]]
        text = " ".join(p.strip() for p in parts)
    return " ".join(text.split())


