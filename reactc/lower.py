"""Lowering: a pure function from the checked spec to the IR. Names are mangled,
constants folded, expressions printed as C and as Python, step tables flattened and
each partition's classification decided (switch, decision tree or comparison chain)."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

from . import __version__
from . import ast as A
from . import ir
from .checks import intervals as iv
from .checks.consteval import evaluate
from .checks.model import Model, Ty
from .checks.pyexpr import RUNTIME, PyExpr
from .checks.walk import names_in, subexprs

C_RESERVED = frozenset("""
auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef
union unsigned void volatile while _Bool _Complex _Imaginary bool true false NULL errno
assert EOF FILE stdin stdout stderr NAN INFINITY HUGE_VAL M_PI isnan isinf main s in out
rt rc linux unix BUFSIZ FILENAME_MAX FOPEN_MAX L_tmpnam SEEK_CUR SEEK_END SEEK_SET TMP_MAX
HUGE_VALF HUGE_VALL MATH_ERRNO MATH_ERREXCEPT math_errhandling SIZE_MAX PTRDIFF_MIN
PTRDIFF_MAX SIG_ATOMIC_MIN SIG_ATOMIC_MAX WCHAR_MIN WCHAR_MAX WINT_MIN WINT_MAX
""".split())
# Object-like macros that a spec name must not meet, since names become struct members:
# the generator's own (K_ consts, RC_ and RT_ symbols, the <NAME>_H header guard) and
# those of <stdint.h> and <math.h> (INT64_MIN, UINTPTR_MAX, FP_NAN, M_SQRT2, ...).
_MACRO_LIKE = re.compile(r"(K|RC|RT|FP|M)_\w*|\w*_H|U?INT(MAX|PTR|_LEAST\d+|_FAST\d+|\d+)_(MIN|MAX|C)")

SWITCH_LIMIT = 4096  # largest finite domain classified by a switch on its values


def mangle(name: str) -> str:
    """A spec name as a C identifier: reserved words and names ending in '_' get a '_' added
    (injective: unchanged names never end in '_')."""
    if (name in C_RESERVED or name.endswith("_") or name.startswith("_")
            or _MACRO_LIKE.fullmatch(name)):
        return name + "_"
    return name


def c_string(text: str) -> str:
    """A C string literal for any text: escapes quotes, backslashes, controls, non-ASCII,
    and splits trigraph-looking sequences."""
    out = []
    for ch in text:
        o = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif ch == "?":
            out.append("\\?")
        elif 32 <= o < 127:
            out.append(ch)
        else:
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8"))
    return '"' + "".join(out) + '"'


def c_comment(text: str) -> str:
    """Spec text made safe inside a /* */ comment on one line."""
    flat = " ".join(text.split())
    return flat.replace("*/", "* /").replace("/*", "/ *").replace("\\", "\\ ")[:160]


def c_real(v: float) -> str:
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "HUGE_VAL" if v > 0 else "(-HUGE_VAL)"
    text = repr(float(v))
    return text if any(c in text for c in ".en") else text + ".0"


def c_int(v: int) -> str:
    if -(2**31) < v < 2**31:
        return str(v)
    return f"INT64_C({v})"


def c_literal(v: int | float | bool, kind: str) -> str:
    if kind == "bool":
        return "true" if v else "false"
    if kind == "int":
        return c_int(int(v))
    return c_real(float(v))


def strip_parens(c: str) -> str:
    """Drop one pair of parentheses that encloses the whole expression."""
    if not (c.startswith("(") and c.endswith(")")):
        return c
    depth = 0
    for i, ch in enumerate(c):
        depth += ch == "("
        depth -= ch == ")"
        if depth == 0 and i < len(c) - 1:
            return c
    return c[1:-1]


CTYPE = {"bool": "bool", "int": "int64_t", "real": "double"}


class _Names:
    """How each spec name reads in C and in the interpreter's Python."""

    def __init__(self, model: Model):
        self.m = model

    def place(self, name: str, component: str | None = None) -> ir.Place:
        sym = self.m.symbols[name]
        f = mangle(name)
        if sym.kind == "effector":
            if component is not None:
                return ir.Place("effector", f"{name}.{component}", f"s->e.{f}.{mangle(component)}",
                                "double", "real")
            return ir.Place("effector", name, f"s->e.{f}", "double", "real")
        ty = sym.ty.kind  # type: ignore[union-attr]
        space = {"receptor": "r", "memory": "m", "param": "p", "virtual": "v"}[sym.kind]
        return ir.Place(sym.kind, name, f"s->{space}.{f}", CTYPE[ty], ty)

    @staticmethod
    def py_key(place: ir.Place) -> str:
        space = {"receptor": "R", "memory": "M", "param": "P", "virtual": "V", "effector": "E"}[place.kind]
        return f"{space}[{place.name!r}]"


class _CExpr:
    """Typed AST expression -> C99 text that compiles cleanly under -Wconversion."""

    def __init__(self, model: Model, names: _Names, local: dict[str, str]):
        self.m, self.names, self.local = model, names, local

    def kind(self, e: A.Expr) -> str:
        return self.m.types[e].kind

    def as_real(self, e: A.Expr) -> str:
        if isinstance(e, A.Number) and self.kind(e) == "int":
            return c_real(float(e.value))  # 2 -> 2.0 rather than (double)2
        s = self.expr(e)
        return f"(double){s}" if self.kind(e) == "int" else s

    def as_kind(self, e: A.Expr, kind: str) -> str:
        return self.as_real(e) if kind == "real" else self.expr(e)

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, A.Number):
            return c_literal(e.value, self.kind(e))
        if isinstance(e, A.BoolLit):
            return "true" if e.value else "false"
        if isinstance(e, A.Name):
            if e.name in self.local:
                return self.local[e.name]
            if e.name == "time":
                return "rc_now(s)"
            if e.name == "dt":
                return "RC_DT"
            sym = self.m.symbols[e.name]
            if sym.kind == "const":
                return f"K_{mangle(e.name)}"
            return self.names.place(e.name).c
        if isinstance(e, A.Field):
            return self.names.place(e.base, e.component).c
        if isinstance(e, A.Unary):
            if e.op == "not":
                return f"(!{self.expr(e.operand)})"
            return f"(-{self.expr(e.operand)})"
        if isinstance(e, A.IfExpr):
            k = self.kind(e)
            return f"({self.expr(e.cond)} ? {self.as_kind(e.then, k)} : {self.as_kind(e.other, k)})"
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e)
        raise AssertionError(f"no C for {type(e).__name__}")

    def _binary(self, e: A.Binary) -> str:
        op = e.op
        if op in ("and", "or"):
            cop = "&&" if op == "and" else "||"
            return f"({self.expr(e.left)} {cop} {self.expr(e.right)})"
        lk, rk = self.kind(e.left), self.kind(e.right)
        k = "int" if lk == rk == "int" else ("bool" if lk == "bool" else "real")
        a, b = self.as_kind(e.left, k), self.as_kind(e.right, k)
        if op in ("==", "!=", "<", "<=", ">", ">="):
            if a == b:  # x op x: C compilers reject the tautology, so say what it means
                return self._self_compare(op, a, k)
            return f"({a} {op} {b})"
        if op in ("/", "%") and k == "int":
            if self._safe_divisor(e.right):
                return f"({a} {op} {b})"
            return f"rc_i{'div' if op == '/' else 'mod'}(s, {a}, {b})"
        if op == "%":
            return f"fmod({a}, {b})"
        return f"({a} {op} {b})"

    @staticmethod
    def _self_compare(op: str, a: str, kind: str) -> str:
        """`a op a`, evaluating a once: true for == <= >= and false for != < >, except that
        a real NaN is equal to nothing."""
        holds = op in ("==", "<=", ">=")
        if kind == "real" and op in ("==", "<=", ">=", "!="):
            return f"({'!' if op != '!=' else ''}isnan({strip_parens(a)}))"
        return f"((void){a}, {'true' if holds else 'false'})"

    def _safe_divisor(self, e: A.Expr) -> bool:
        if any(isinstance(n, A.Field) or self.m.symbols.get(n.name) is None
               or self.m.symbols[n.name].kind != "const" for n in names_in(e)):
            return False
        try:
            v = evaluate(e, lambda n: self.m.const_values[n])
        except Exception:  # noqa: BLE001 - any failure: keep the checked division
            return False
        return v not in (0, -1)

    def _call(self, e: A.Call) -> str:
        f, args = e.func, e.args
        if f == "bits":
            n = len(args)
            parts = [f"((int64_t){self.expr(a)} << {n - 1 - i})" if i < n - 1 else f"(int64_t){self.expr(a)}"
                     for i, a in enumerate(args)]
            return "(" + " | ".join(parts) + ")"
        if f in ("rise", "fall"):
            r = mangle(args[0].name)  # type: ignore[attr-defined]
            cur, prev = f"s->r.{r}", f"s->prev.{r}"
            return f"({cur} && !{prev})" if f == "rise" else f"({prev} && !{cur})"
        k = self.kind(e)
        conv = [strip_parens(self.as_kind(a, k)) for a in args]
        pre = "rc_i" if k == "int" else "rc_f"
        if f == "abs":
            return f"rc_iabs({conv[0]})" if k == "int" else f"fabs({conv[0]})"
        if f in ("min", "max"):
            out = conv[0]
            for a in conv[1:]:
                out = f"{pre}{f}({out}, {a})"
            return out
        if f == "clamp":
            return f"{pre}min({pre}max({conv[0]}, {conv[1]}), {conv[2]})"
        if f == "atan2":
            return f"atan2({strip_parens(self.as_real(args[0]))}, {strip_parens(self.as_real(args[1]))})"
        return f"{f}({strip_parens(self.as_real(args[0]))})"


def _span_text(source: str, span) -> str:
    lines = source.split("\n")
    if span.line == span.end_line:
        return lines[span.line - 1][span.col - 1: span.end_col - 1]
    first = lines[span.line - 1][span.col - 1:]
    return first + " ..."


class _Lowerer:
    def __init__(self, model: Model, source_path: str, source_text: str, line_directives: bool):
        self.m = model
        self.text = source_text
        self.names = _Names(model)
        spec = model.spec
        prefix = mangle(spec.name)
        self.out = ir.Controller(
            name=spec.name, prefix=prefix, upper=prefix.upper(),
            source_file=c_string(source_path)[1:-1], source_name=os.path.basename(source_path),
            period=model.period_seconds, period_c=c_real(model.period_seconds),
            version=__version__, line_directives=line_directives)
        self.reaction_ids: dict[tuple[str, str], int] = {}

    # ---- expressions ------------------------------------------------------------
    def src(self, node: A.Node) -> str:
        return _span_text(self.text, node.span)

    def expr(self, e: A.Expr, local: dict[str, tuple[str, str]] | None = None) -> ir.Expr:
        local = local or {}
        c = _CExpr(self.m, self.names, {k: v[0] for k, v in local.items()}).expr(e)

        def py_name(x: A.Expr) -> str:
            if isinstance(x, A.Call):  # rise / fall
                n = x.args[0].name  # type: ignore[attr-defined]
                cur, prev = f"R[{n!r}]", f"PREV[{n!r}]"
                return f"({cur} and not {prev})" if x.func == "rise" else f"({prev} and not {cur})"
            if isinstance(x, A.Field):
                return f"E[{x.base + '.' + x.component!r}]"
            assert isinstance(x, A.Name)
            if x.name in local:
                return local[x.name][1]
            if x.name == "time":
                return "T"
            if x.name == "dt":
                return "DT"
            sym = self.m.symbols[x.name]
            if sym.kind == "const":
                return repr(self.m.const_values[x.name])
            return _Names.py_key(self.names.place(x.name))

        py = PyExpr(self.m, py_name).expr(e)
        return ir.Expr(c, py, c_comment(self.src(e)))

    def assign(self, st: A.Assign, local: dict[str, tuple[str, str]] | None = None) -> ir.Assign:
        place = self.names.place(st.target.name, st.component.name if st.component else None)
        value = self.expr(st.expr, local)
        rhs = value.c
        if place.ty == "real" and self.m.types[st.expr].kind == "int":
            rhs = f"(double){rhs}"
            value = ir.Expr(rhs, f"float({value.py})", value.src)
        return ir.Assign(place, st.op, value, f"{place.c} {st.op} {strip_parens(rhs)};", st.span.line,
                         c_comment(self.src(st)))

    # ---- declarations -----------------------------------------------------------
    def declarations(self) -> None:
        m, out, spec = self.m, self.out, self.m.spec
        for c in spec.consts:
            v = m.const_values[c.name]
            kind = "bool" if isinstance(v, bool) else ("int" if isinstance(v, int) else "real")
            out.consts.append(ir.Const(c.name, f"K_{mangle(c.name)}", c_literal(v, kind), v, c.span.line))
        for p in spec.params:
            ty = m.symbols[p.name].ty.kind  # type: ignore[union-attr]
            v = m.param_defaults[p.name]
            pty: Ty = m.symbols[p.name].ty  # type: ignore[assignment]
            lo_v = float(pty.lo) if pty.lo is not None else None
            hi_v = float(pty.hi) if pty.hi is not None else None
            out.params.append(ir.Value(p.name, mangle(p.name), ty, CTYPE[ty], c_literal(v, ty), v, p.span.line,
                                       lo=c_real(lo_v) if lo_v is not None else None,
                                       hi=c_real(hi_v) if hi_v is not None else None,
                                       lo_value=lo_v, hi_value=hi_v, default_c=c_real(float(v))))
        edge = {x.args[0].name for x in self._all_exprs() if isinstance(x, A.Call)  # type: ignore[attr-defined]
                and x.func in ("rise", "fall")}
        for r in spec.receptors:
            ty: Ty = m.symbols[r.name].ty  # type: ignore[assignment]
            lo = c_literal(ty.lo, ty.kind) if ty.lo is not None else None
            hi = c_literal(ty.hi, ty.kind) if ty.hi is not None else None
            field = mangle(r.name)
            lo_v = float(ty.lo) if ty.lo is not None else None
            hi_v = float(ty.hi) if ty.hi is not None else None
            if ty.kind == "bool":
                read = f"rc_read_bool(in->{field}, &fault)"
            else:
                big = "9.0e18" if ty.kind == "int" else "HUGE_VAL"
                lo_c = c_real(lo_v) if lo_v is not None else "-" + big
                hi_c = c_real(hi_v) if hi_v is not None else big
                read = f"rc_read_{ty.kind}(in->{field}, {lo_c}, {hi_c}, &fault)"
            out.receptors.append(ir.Receptor(
                r.name, field, r.channel or r.name, ty.kind, CTYPE[ty.kind], lo, hi, lo_v, hi_v,
                r.name in edge, r.span.line, read, c_string(r.channel or r.name)))
        for e in spec.effectors:
            comps = tuple(ir.Component(c.name, mangle(c.name)) for c in e.components)
            out.effectors.append(ir.Effector(e.name, mangle(e.name), e.channel or e.name, comps, e.span.line,
                                             c_string(e.channel or e.name)))
        for mem in spec.memories:
            ty = m.symbols[mem.name].ty  # type: ignore[assignment]
            v = evaluate(mem.init, lambda n: m.const_values[n])
            if ty.kind == "real":
                v = float(v)
            out.memories.append(ir.Value(mem.name, mangle(mem.name), ty.kind, CTYPE[ty.kind],
                                         c_literal(v, ty.kind), v, mem.span.line))
        by_name = {}
        for v in m.virtual_order:
            ty = m.symbols[v.name].ty  # type: ignore[assignment]
            e = self.expr(v.expr)
            if ty.kind == "real" and m.types[v.expr].kind == "int":
                e = ir.Expr(f"(double){e.c}", f"float({e.py})", e.src)
            lo = c_literal(ty.lo, ty.kind) if ty.lo is not None else None
            hi = c_literal(ty.hi, ty.kind) if ty.hi is not None else None
            val = ir.Value(v.name, mangle(v.name), ty.kind, CTYPE[ty.kind], "", None, v.span.line, e, lo, hi,
                           float(ty.lo) if ty.lo is not None else None,
                           float(ty.hi) if ty.hi is not None else None)
            out.virtuals.append(val)
            by_name[v.name] = val
        out.virtual_columns = [by_name[v.name] for v in spec.virtuals]
        for h in spec.handlers:
            out.handlers.append(ir.Handler(self.expr(h.event), tuple(self.assign(s) for s in h.body),
                                           h.span.line))

    def _all_exprs(self):
        spec = self.m.spec
        roots: list[A.Expr] = [v.expr for v in spec.virtuals] + [h.event for h in spec.handlers]
        roots += [s.expr for h in spec.handlers for s in h.body]
        for t in spec.tasks:
            if t.until is not None:
                roots.append(t.until)
            for p in t.partitions:
                roots += [r.pred for r in p.rules if r.pred is not None]
            for r in t.reactions:
                for item in r.items:
                    roots += [s.expr for s in item.body]
        for root in roots:
            yield from subexprs(root)

    # ---- tasks and reactions ----------------------------------------------------------
    def outcome(self, then: A.Then | None, fallthrough: ir.Outcome | None) -> ir.Outcome | None:
        if then is None:
            return fallthrough
        if then.task is not None:
            idx = next(i for i, t in enumerate(self.m.spec.tasks) if t.name == then.task.name)
            return ir.Outcome("task", idx)
        return self.halt(then.halt)  # type: ignore[arg-type]

    def halt(self, h: A.Halt) -> ir.Outcome:
        kind = {"ok": "halt_ok", "error": "halt_error"}[h.kind]
        if kind == "halt_ok":
            return ir.Outcome(kind)
        msg = h.message if h.message is not None else "halted with an error"
        literal = c_string(msg)
        if literal not in self.out.messages:
            self.out.messages.append(literal)
        return ir.Outcome(kind, message=msg, code=self.out.messages.index(literal) + 1)

    def tasks(self) -> None:
        spec = self.m.spec
        for ti, t in enumerate(spec.tasks):
            for r in t.reactions:
                self.reaction_ids[(t.name, r.name)] = len(self.reaction_ids)
        for ti, t in enumerate(spec.tasks):
            default_next = ir.Outcome("task", ti + 1) if ti + 1 < len(spec.tasks) else ir.Outcome("halt_ok")
            main = t.main
            assert main is not None, "checked: every task has a main reaction"
            task_next = self.outcome(main.then, None) or self.outcome(t.then, default_next)
            rids = []
            for r in t.reactions:
                rid = self.reaction_ids[(t.name, r.name)]
                rids.append(rid)
                then = task_next if r.is_main else self.outcome(r.then, None)
                self.out.reactions.append(ir.Reaction(
                    rid, r.name, f"rc_r{rid}_{mangle(r.name)}", ti, r.is_main,
                    tuple(self.step(i, item) for i, item in enumerate(r.items)), then, r.span.line,
                    f"RC_R{rid}_{mangle(r.name)}"))
            part = self.partition(t, t.partition) if t.partition is not None else None
            self.out.tasks.append(ir.Task(
                ti, t.name, f"RC_TASK_{mangle(t.name).upper()}_{ti}",
                self.expr(t.until) if t.until is not None else None, part,
                self.reaction_ids[(t.name, main.name)], tuple(rids), task_next, t.span.line))  # type: ignore[arg-type]

    def step(self, index: int, item: A.StepItem) -> ir.Step:
        local: dict[str, tuple[str, str]] = {}
        var = var_py = None
        if item.var is not None:
            var, var_py = f"l_{item.var.name}", "L"
            local[item.var.name] = (var, "L")
        count = count_const = None
        if item.count is not None:
            count = self.expr(item.count)
            if all(self.m.symbols[n.name].kind == "const" for n in names_in(item.count)
                   if isinstance(n, A.Name)):
                count_const = int(evaluate(item.count, lambda n: self.m.const_values[n]))
        head = {"step": "step", "steps": f"steps {self.src(item.count) if item.count else ''}",
                "repeat": "repeat"}[item.kind]
        if item.var is not None:
            head += f" as {item.var.name}"
        label = ("atomic " if item.atomic else "") + head
        return ir.Step(index, item.kind, item.atomic, tuple(self.assign(s, local) for s in item.body),
                       count, count_const, var, var_py, item.span.line, c_comment(label))

    # ---- partitions ---------------------------------------------------------------
    def partition(self, task: A.Task, part: A.Partition) -> ir.Partition:
        subs = []
        for i, rule in enumerate(part.subspaces):
            name = rule.ident.name  # type: ignore[union-attr]
            target = rule.target
            kw = dict(id=i, name=name, enum=f"RC_S{self.task_index(task)}_{mangle(name)}",
                      pred=self.expr(rule.pred) if rule.pred is not None else None, line=rule.span.line,
                      src=c_comment(self.src(rule)), empty=(task.name, name) in self.m.empty_subspaces)
            if target.is_continue:
                subs.append(ir.Subspace(target="continue", **kw))
            elif target.reaction is not None:
                subs.append(ir.Subspace(target="reaction",
                                        reaction=self.reaction_ids[(task.name, target.reaction.name)], **kw))
            else:
                subs.append(ir.Subspace(target="halt", halt=self.halt(target.halt), **kw))  # type: ignore[arg-type]
        fault = None
        if part.fault is not None:
            f = part.fault
            kw = dict(id=len(subs), name="fault", enum="RC_FAULT",
                      pred=None, line=f.span.line, src=c_comment(self.src(f)))
            if f.target.reaction is not None:
                fault = ir.Subspace(target="reaction",
                                    reaction=self.reaction_ids[(task.name, f.target.reaction.name)], **kw)
            else:
                fault = ir.Subspace(target="halt", halt=self.halt(f.target.halt), **kw)  # type: ignore[arg-type]
        return ir.Partition(tuple(subs), self.classifier(part, subs), fault, self.fault_checks(part),
                            part.span.line)

    def task_index(self, task: A.Task) -> int:
        return next(i for i, t in enumerate(self.m.spec.tasks) if t is task)

    def fault_checks(self, part: A.Partition) -> tuple[ir.Expr, ...]:
        """Virtuals named by the partition: a NaN or out-of-range value is a fault."""
        named = []
        for rule in part.subspaces:
            if rule.pred is None:
                continue
            for n in names_in(rule.pred):
                sym = self.m.symbols.get(n.name) if isinstance(n, A.Name) else None
                if sym is not None and sym.kind == "virtual" and n.name not in named:
                    named.append(n.name)
        checks = []
        for name in named:
            ty: Ty = self.m.symbols[name].ty  # type: ignore[assignment]
            place = self.names.place(name)
            key = _Names.py_key(place)
            c_parts, py_parts = [], []
            if ty.kind == "real":
                c_parts.append(f"isnan({place.c})")
                py_parts.append(f"math.isnan({key})")
            if ty.lo is not None and not self._bits_exact(name, ty):
                lo, hi = c_literal(ty.lo, ty.kind), c_literal(ty.hi, ty.kind)
                c_parts.append(f"{place.c} < {lo} || {place.c} > {hi}")
                py_parts.append(f"{key} < {ty.lo!r} or {key} > {ty.hi!r}")
            if c_parts:
                checks.append(ir.Expr(" || ".join(c_parts), " or ".join(py_parts), name))
        return tuple(checks)

    def _bits_exact(self, name: str, ty: Ty) -> bool:
        """A bits() virtual with its natural range can never leave it."""
        decl = self.m.symbols[name].decl
        e = decl.expr  # type: ignore[attr-defined]
        return (isinstance(e, A.Call) and e.func == "bits" and decl.type is None)  # type: ignore[attr-defined]

    def classifier(self, part: A.Partition, subs: list[ir.Subspace]) -> ir.Classifier:
        rules = list(part.subspaces)
        preds = [r.pred for r in rules]
        keys = {n.name for p in preds if p is not None for n in names_in(p)
                if isinstance(n, A.Name) and self.m.symbols.get(n.name) is not None
                and self.m.symbols[n.name].kind != "const"}
        has_edges = any(isinstance(x, A.Call) and x.func in ("rise", "fall")
                        for p in preds if p is not None for x in subexprs(p))
        chain = ir.Classifier("chain", chain=self._chain_order(rules))
        if len(keys) != 1 or has_edges:
            return chain
        (key,) = keys
        ty: Ty = self.m.symbols[key].ty  # type: ignore[assignment]
        if self.m.symbols[key].kind == "param":
            return chain
        fns = [self._py_fn(p, key) if p is not None else None for p in preds]
        if ty.kind == "int" and ty.lo is not None and ty.hi - ty.lo < SWITCH_LIMIT:  # type: ignore[operator]
            return self._switch(key, ty, fns)
        if ty.kind == "real":
            tree = self._tree(key, ty, preds)
            if tree is not None:
                return ir.Classifier("tree", tree=tree)
        return chain

    @staticmethod
    def _chain_order(rules: list[A.Subspace]) -> tuple[int, ...]:
        order = [i for i, r in enumerate(rules) if not r.is_otherwise]
        order += [i for i, r in enumerate(rules) if r.is_otherwise]
        return tuple(order)

    def _py_fn(self, pred: A.Expr, key: str):
        def name(x: A.Expr) -> str:
            assert isinstance(x, A.Name)
            return "x" if x.name == key else repr(self.m.const_values[x.name])
        return eval("lambda x: " + PyExpr(self.m, name).expr(pred), dict(RUNTIME))  # noqa: S307

    @staticmethod
    def _which(fns, x) -> int:
        hits = []
        for i, f in enumerate(fns):
            try:
                if f is not None and f(x):
                    hits.append(i)
            except (ZeroDivisionError, ValueError, OverflowError):
                return -1
        if hits:
            return hits[0]
        return next((i for i, f in enumerate(fns) if f is None), -1)

    def _switch(self, key: str, ty: Ty, fns) -> ir.Classifier:
        groups: dict[int, list[int]] = {}
        for value in range(int(ty.lo), int(ty.hi) + 1):  # type: ignore[arg-type]
            j = self._which(fns, value)
            if j >= 0:
                groups.setdefault(j, []).append(value)
        cases = tuple(ir.SwitchCase(tuple(vs), j) for j, vs in sorted(groups.items(), key=lambda kv: kv[1][0]))
        return ir.Classifier("switch", c_value=self.names.place(key).c, cases=cases)

    def _tree(self, key: str, ty: Ty, preds) -> ir.TreeNode | None:
        """Interval classification of one real reading as a balanced decision tree: the
        subspaces' exact interval sets, cut at their boundaries, searched by halving."""
        try:
            sets = [iv.pred_set(p, key, lambda n: self.m.const_values[n]) if p is not None else None
                    for p in preds]
        except (iv.NotIntervals, KeyError):
            return None
        claimed: iv.Set = []
        for st in sets:
            claimed = iv.union(claimed, st or [])
        sets = [st if st is not None else iv.complement(claimed) for st in sets]
        if ty.lo is not None:
            domain = [iv.Piece(float(ty.lo), False, float(ty.hi), False)]  # type: ignore[arg-type]
            sets = [iv.intersect(st, domain) for st in sets]
        pieces = sorted(((p, j) for j, st in enumerate(sets) for p in st), key=lambda t: (t[0].lo, t[0].lo_open))
        if not pieces:
            return None
        # Leaves in order; the cut between two neighbours is `x < v` when v belongs to the
        # right one, `x <= v` when it belongs to the left. Outside the domain is a fault.
        leaves, cuts = [pieces[0][1]], []
        for (p, _), (q, j) in zip(pieces, pieces[1:]):
            if j == leaves[-1]:
                continue
            cuts.append(("<" if p.hi_open else "<=", p.hi))
            leaves.append(j)
        place = self.names.place(key).c

        def build(lo: int, hi: int) -> ir.TreeNode:  # leaves[lo..hi]
            if lo == hi:
                return ir.TreeNode(subspace=leaves[lo])
            mid = (lo + hi) // 2
            op, v = cuts[mid]
            return ir.TreeNode(c_test=f"{place} {op} {c_real(v)}", low=build(lo, mid), high=build(mid + 1, hi))

        return build(0, len(leaves) - 1)


def _small_types(c: ir.Controller) -> None:
    """The narrowest C types for the state's indices and counters (state size matters)."""
    most_subspaces = max((len(t.partition.subspaces) for t in c.tasks if t.partition), default=0)
    biggest = max(len(c.tasks), len(c.reactions), most_subspaces + 1)
    c.index_ctype = "int8_t" if biggest < 127 else "int16_t"
    c.item_ctype = "uint8_t" if max(len(r.steps) for r in c.reactions) < 255 else "uint16_t"
    counts = [st.count_const for r in c.reactions for st in r.steps if st.kind == "steps"]
    c.k_ctype = "uint16_t" if all(n is not None and n <= 65535 for n in counts) else "uint32_t"


def lower(model: Model, source_path: str | Path, source_text: str, line_directives: bool = True) -> ir.Controller:
    """The IR of a checked spec. Pure: the same model always gives the same IR."""
    lw = _Lowerer(model, str(source_path), source_text, line_directives)
    lw.declarations()
    lw.tasks()
    _small_types(lw.out)
    return lw.out
