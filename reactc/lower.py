"""Lowering: a pure function from the checked spec to the IR. Names are mangled,
expressions printed as C (cexpr) and as Python (expr.pyexpr), step tables flattened,
what follows each task and reaction decided, and each partition's classifier built
from its proof (classify)."""

from __future__ import annotations

import os
from pathlib import Path

from . import __version__
from . import ast as A
from . import ir
from .checks.model import Model
from .checks.evaluate import as_real_text, fault_rule, named_virtuals, python_text
from .checks.proof import proof_of
from .checks.walk import names_in, subexprs
from .checks.requirements import requirement_atoms
from .classify import classifier
from .cexpr import CExpr, const_macro, strip_parens
from .cnames import (CTYPE, Places, c_char_array, c_comment, c_string, fits_one_literal, make_comment, mangle,
                     prefix_of)
from .expr.consteval import evaluate
from .expr.literals import c_literal, c_real, single_cut
from .expr.pyexpr import PyExpr
from .layout import REAL_TYPES, fault_causes, helpers_needed, size_types
from .monitors.lower import lower_monitors
from .facts import INT_VALUE_MAX_C
from .source import Span


def _span_text(source: str, span: Span) -> str:
    lines = source.split("\n")
    if span.line == span.end_line:
        return lines[span.line - 1][span.col - 1: span.end_col - 1]
    return lines[span.line - 1][span.col - 1:] + " ..."


def _bounds(lo, hi, kind: str, real: str = "double") -> tuple[str | None, str | None, float | None, float | None]:
    if lo is None:
        return None, None, None, None
    return c_literal(lo, kind, real), c_literal(hi, kind, real), float(lo), float(hi)


def ctype(kind: str, real: str) -> str:
    """The C type of a value of the language's kind; a real is `real` (double or float)."""
    return real if kind == "real" else CTYPE[kind]


# How a step item moves its reaction's position on once its body has run: a group counts
# its steps and moves on after the last, a single step moves on, a repeat stays where it is.
_ADVANCE = {
    "steps": lambda i: ("if ((int64_t)++pos->k >= count) {", f"    pos->item = {i + 1};", "    pos->k = 0;", "}"),
    "step": lambda i: (f"pos->item = {i + 1};",),
    "repeat": lambda i: (),
}


class _Lowerer:
    def __init__(self, model: Model, source_path: str, source_text: str, line_directives: bool,
                 real: str = "double"):
        self.m = model
        self.real = real
        self.places = Places(model)
        self.text = source_text
        self.helpers: set[str] = set()
        spec = model.spec
        prefix = prefix_of(spec.name)
        base = os.path.basename(source_path)
        # #line takes one string literal: the path was opened, so it is under PATH_MAX
        # (4096 with its NUL) and c_string's bytes are the path's, within C99's 4095.
        self.out = ir.Controller(
            name=spec.name, prefix=prefix, upper=prefix.upper(),
            source_file=c_string(source_path)[1:-1], source_comment=c_comment(base),
            source_make=make_comment(base),
            period=model.period_seconds, period_c=c_real(model.period_seconds),
            dt_c=c_real(model.period_seconds, real),
            version=__version__, name_c=c_string(spec.name), line_directives=line_directives,
            real=real, real_type=REAL_TYPES[real])
        rt = REAL_TYPES[real]
        # float.h for FLT_EVAL_METHOD, which the controller checks (docs/generated-code.md)
        self.out.c_headers = tuple(sorted({"float.h", "math.h", "stddef.h", "string.h", *rt.c_headers}))
        self.out.main_headers = tuple(sorted(("stddef.h", *rt.glue_headers)))
        self.out.glue_helpers = frozenset({rt.narrow} - {""})
        self.reaction_ids: dict[tuple[str, str], int] = {}
        self._messages: list[str] = []  # halt error messages, as out.messages numbers them

    def _py_real(self, py: str) -> str:
        """An int's Python value as a real: a float, and under --real float the nearest single."""
        return as_real_text(py, self.real)

    def bound(self, lo, hi, kind: str, lo_op: str, hi_op: str) -> tuple[str, str]:
        """A declared range's bounds as C literals, for the test `x lo_op lo` and `x hi_op hi`:
        a float's are cut at the single that keeps the test exact (single_cut)."""
        if kind != "real" or self.real != "float":
            return c_literal(lo, kind, self.real), c_literal(hi, kind, self.real)
        return (c_real(single_cut(lo_op, float(lo)), "float"), c_real(single_cut(hi_op, float(hi)), "float"))

    def c_text(self, text: str, where: list[tuple[str, str]]) -> str:
        """Spec text as a C expression of type const char *: a string literal, or, when it is
        too long for one, a static array declared in `where` (long_texts_c or _main)."""
        if fits_one_literal(text):
            return c_string(text)
        name = f"rc_text_{len(self.out.long_texts_c) + len(self.out.long_texts_main)}"
        where.append((name, c_char_array(text)))
        return name

    # ---- expressions ------------------------------------------------------------
    def src(self, node: A.Node) -> str:
        return c_comment(_span_text(self.text, node.span))

    def expr(self, e: A.Expr, local: dict[str, str] | None = None, c_gen=CExpr, py_gen=PyExpr) -> ir.Expr:
        """e as C and as Python; `local` maps step variables to their C names. c_gen and
        py_gen are the printers (a requirement's atoms print `prev x` their own way)."""
        local = local or {}
        c = c_gen(self.m, self.places, local, self.helpers, self.real).expr(e)
        py = python_text(self.m, e, self.real, local, py_gen)  # the text the proof evaluates, too
        names = frozenset(n.name if isinstance(n, A.Name) else n.base for n in names_in(e))
        return ir.Expr(c, py, self.src(e), names)

    def condition(self, e: A.Expr) -> ir.Expr:
        """e as the condition of an `if`: its outer parentheses dropped (clang's
        -Wparentheses-equality refuses `if ((a == b))`)."""
        x = self.expr(e)
        return ir.Expr(strip_parens(x.c), x.py, x.src, x.names)

    def assign(self, st: A.Assign, local: dict[str, str] | None = None) -> ir.Assign:
        place = self.places.place(st.target.name, st.component.name if st.component else None)
        value = self.expr(st.expr, local)
        rhs = value.c
        if place.ty == "real" and self.m.kind(st.expr) == "int":
            rhs = f"({self.real}){rhs}"
            value = ir.Expr(rhs, self._py_real(value.py), value.src, value.names)
        if place.ty == "int" and st.op != "=":  # the increment can overflow too
            helper = "rc_iadd" if st.op == "+=" else "rc_isub"
            self.helpers.add(helper)
            c = f"{place.c} = {helper}(s, {place.c}, {strip_parens(rhs)});"
        else:
            c = f"{place.c} {st.op} {strip_parens(rhs)};"
        return ir.Assign(place, st.op, value, c, st.span.line, self.src(st))

    # ---- declarations -----------------------------------------------------------
    def declarations(self) -> None:
        m, out, spec = self.m, self.out, self.m.spec
        for c in spec.consts:
            v = m.const_values[c.name]
            kind = "bool" if isinstance(v, bool) else ("int" if isinstance(v, int) else "real")
            out.consts.append(ir.Const(c.name, const_macro(c.name), c_literal(v, kind, self.real), v, c.span.line))
        for p in spec.params:
            ty = m.symbols[p.name].ty
            assert ty is not None
            v = m.param_defaults[p.name]
            lo, hi, lo_v, hi_v = _bounds(ty.lo, ty.hi, "real")
            field = mangle(p.name)
            row = (f"{{{c_string(p.name)}, offsetof({out.prefix}_state, p.{field}), RC_PARAM_{ty.kind.upper()}, "
                   f"{'true' if lo is not None else 'false'}, {lo or '0.0'}, {hi or '0.0'}}}")
            out.params.append(ir.Value(p.name, field, ty.kind, ctype(ty.kind, self.real),
                                       c_literal(v, ty.kind, self.real),
                                       v, p.span.line, c_string(p.name), lo=lo, hi=hi, lo_value=lo_v,
                                       hi_value=hi_v, default_c=c_real(float(v)), row_c=row))
        out.param_kinds = frozenset(p.ty for p in out.params)
        out.param_name_size = max((len(p.name) for p in out.params), default=0) + 1
        edge_names = {x.args[0].name for x in self._all_exprs()  # type: ignore[attr-defined]
                      if isinstance(x, A.Call) and x.func in ("rise", "fall")}
        for r in spec.receptors:
            ty = m.symbols[r.name].ty
            assert ty is not None
            lo, hi, lo_v, hi_v = _bounds(ty.lo, ty.hi, ty.kind, self.real)
            field = mangle(r.name)
            index = len(out.receptors)
            if ty.kind == "bool":
                read = self._helper(f"rc_read_bool(s, {index}, in->{field})", "rc_read_bool")
            else:
                rt = REAL_TYPES[self.real]
                big = INT_VALUE_MAX_C + rt.suffix if ty.kind == "int" else rt.huge
                lo_c, hi_c = self.bound(lo_v, hi_v, "real", ">=", "<=") if lo_v is not None else ("-" + big, big)
                reader = {"int": "rc_read_int", "real": "rc_read_real"}[ty.kind]
                read = self._helper(f"{reader}(s, {index}, in->{field}, {lo_c}, {hi_c})", reader)
            channel = r.channel or r.name
            out.receptors.append(ir.Receptor(
                r.name, field, channel, ty.kind, ctype(ty.kind, self.real), lo, hi, lo_v, hi_v,
                r.name in edge_names, r.span.line, read, self.c_text(channel, self.out.long_texts_main),
                c_comment(channel), c_string(r.name), REAL_TYPES[self.real].from_runtime(f"inputs[{index}]")))
        for e in spec.effectors:
            comps = tuple(ir.Component(c.name, mangle(c.name), c_string(c.name)) for c in e.components)
            channel = e.channel or e.name
            out.effectors.append(ir.Effector(e.name, mangle(e.name), channel, comps, e.span.line,
                                             self.c_text(channel, self.out.long_texts_main), c_comment(channel),
                                             c_string(e.name)))
        out.outputs = self.outputs()
        for mem in spec.memories:
            ty = m.symbols[mem.name].ty
            assert ty is not None
            v = evaluate(mem.init, m.constant)
            if ty.kind == "real":
                v = float(v)
            out.memories.append(ir.Value(mem.name, mangle(mem.name), ty.kind, ctype(ty.kind, self.real),
                                         c_literal(v, ty.kind, self.real), v, mem.span.line, c_string(mem.name)))
        by_name = {}
        for v in m.virtual_order:
            ty = m.symbols[v.name].ty
            assert ty is not None
            e = self.expr(v.expr)
            if ty.kind == "real" and m.kind(v.expr) == "int":
                e = ir.Expr(f"({self.real}){e.c}", self._py_real(e.py), e.src, e.names)
            place = f"s->v.{mangle(v.name)}"
            to_runtime = REAL_TYPES[self.real].to_runtime(place) if ty.kind == "real" else f"(double){place}"
            val = ir.Value(v.name, mangle(v.name), ty.kind, ctype(ty.kind, self.real), "", None, v.span.line,
                           c_string(v.name), e, to_runtime_c=to_runtime)
            out.virtuals.append(val)
            by_name[v.name] = val
        out.virtual_columns = [by_name[v.name] for v in spec.virtuals]
        for h in spec.handlers:
            out.handlers.append(ir.Handler(self.condition(h.event), tuple(self.assign(s) for s in h.body),
                                           h.span.line))

    def outputs(self) -> list[ir.Output]:
        """The effector output slots in declaration order, and their conversions."""
        rt, slots = REAL_TYPES[self.real], []
        for e in self.out.effectors:
            parts = [(f"{e.name}.{x.name}", f"{e.field}.{x.field}") for x in e.components] or [(e.name, e.field)]
            slots += parts
        return [ir.Output(name, c, c_string(name), rt.from_runtime(f"initial[{i}]"), rt.to_runtime(f"out.{c}"))
                for i, (name, c) in enumerate(slots)]

    def _helper(self, text: str, name: str) -> str:
        self.helpers.add(name)
        return text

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
        roots += requirement_atoms(spec)  # rise() in a requirement reads the previous reading too
        for root in roots:
            yield from subexprs(root)

    # ---- what follows -------------------------------------------------------------
    def outcome(self, then: A.Then | None, fallthrough: ir.Outcome | None) -> ir.Outcome | None:
        if then is None:
            return fallthrough
        if then.task is not None:
            return self.enter(next(i for i, t in enumerate(self.m.spec.tasks) if t.name == then.task.name))
        return self.halt(then.halt)  # type: ignore[arg-type]

    def enter(self, task: int) -> ir.Outcome:
        return ir.Outcome("task", f"rc_enter(s, {self.task_enum(task)});", task=task)

    def halt(self, h: A.Halt) -> ir.Outcome:
        up = self.out.upper
        if h.kind == "ok":
            return ir.Outcome("halt_ok", f"rc_halt(s, {up}_HALT_OK, 0);")
        msg = h.message if h.message is not None else "halted with an error"
        if msg not in self._messages:
            self._messages.append(msg)
            self.out.messages.append(self.c_text(msg, self.out.long_texts_c))
        code = self._messages.index(msg) + 1
        return ir.Outcome("halt_error", f"rc_halt(s, {up}_HALT_ERROR, {code});", message=msg, code=code)

    def task_enum(self, index: int) -> str:
        return f"RC_TASK_{mangle(self.m.spec.tasks[index].name).upper()}_{index}"

    # ---- tasks and reactions ----------------------------------------------------------
    def tasks(self) -> None:
        spec = self.m.spec
        for t in spec.tasks:
            for r in t.reactions:
                self.reaction_ids[(t.name, r.name)] = len(self.reaction_ids)
        for ti, t in enumerate(spec.tasks):
            default_next = self.enter(ti + 1) if ti + 1 < len(spec.tasks) else self.halt(A.Halt(t.span, "ok"))
            main = t.main
            assert main is not None, "checked: every task has a main reaction"
            task_next = self.outcome(main.then, None) or self.outcome(t.then, default_next)
            assert task_next is not None
            rids = []
            for r in t.reactions:
                rid = self.reaction_ids[(t.name, r.name)]
                rids.append(rid)
                then = task_next if r.is_main else self.outcome(r.then, None)
                ended = "rc_task_ended(s);" if r.is_main else (then.c if then else "s->reaction = RC_NONE;")
                steps = tuple(self.step(i, item) for i, item in enumerate(r.items))
                atomic = tuple(st.index for st in steps if st.atomic)
                atomic_c = (f"return {' || '.join(f'pos->item == {i}' for i in atomic)};",) if atomic else \
                    ("(void)pos;", "return false;")
                self.out.reactions.append(ir.Reaction(
                    rid, r.name, f"rc_r{rid}_{mangle(r.name)}", ti, r.is_main, steps, then, ended,
                    atomic, r.span.line, f"RC_R{rid}_{mangle(r.name)}", c_string(r.name), atomic_c))
            part = self.partition(ti, t, t.partition) if t.partition is not None else None
            self.out.tasks.append(ir.Task(
                ti, t.name, self.task_enum(ti), self.condition(t.until) if t.until is not None else None, part,
                self.reaction_ids[(t.name, main.name)], tuple(rids), task_next, t.span.line,
                c_string(t.name)))

    def step(self, index: int, item: A.StepItem) -> ir.Step:
        local: dict[str, str] = {}
        var = var_c = None
        if item.var is not None:
            var, var_c = item.var.name, f"rc_l_{mangle(item.var.name)}"
            local[var] = var_c
        count = count_const = None
        if item.count is not None:
            count = self.expr(item.count)
            if all(self.m.symbols[n.name].kind == "const" for n in names_in(item.count) if isinstance(n, A.Name)):
                count_const = int(evaluate(item.count, self.m.constant))
        head = {"step": "step", "steps": f"steps {_span_text(self.text, item.count.span) if item.count else ''}",
                "repeat": "repeat"}[item.kind]
        if item.var is not None:
            head += f" as {item.var.name}"
        body = tuple(self.assign(s, local) for s in item.body)
        used = var is not None and any(var in a.expr.names for a in body)
        prologue: tuple[str, ...] = ()
        if item.kind == "steps":
            if count_const is None:  # a count below 1 is a fault, found when the group starts
                prologue = (f"const int64_t count = {count.c};",  # type: ignore[union-attr]
                            "if (count < 1) { /* a steps count below 1 cannot run */",
                            "    rc_runtime_fault(s, RC_FAULT_STEPS_0);", "    return false;", "}")
            else:
                prologue = (f"const int64_t count = {count_const};",)
            if used:
                prologue += (f"const int64_t {var_c} = (int64_t)pos->k + 1; /* {var} */",)
        return ir.Step(index, item.kind, item.atomic, body, count, count_const, var, var_c, used,
                       item.span.line, c_comment(("atomic " if item.atomic else "") + head), prologue,
                       _ADVANCE[item.kind](index))

    # ---- partitions ---------------------------------------------------------------
    def partition(self, ti: int, task: A.Task, part: A.Partition) -> ir.Partition:
        proof = proof_of(self.m).tasks[task.name]
        subs = []
        for i, rule in enumerate(part.subspaces):
            name = rule.ident.name  # type: ignore[union-attr]
            subs.append(self.subspace(task, rule, i, name, f"RC_S{ti}_{mangle(name)}", i in proof.empty))
        if part.fault is not None:
            fault = self.subspace(task, part.fault, len(subs), "fault", "RC_FAULT", False)
        else:  # without a fault rule a fault reading halts with status fault
            halt = ir.Outcome("halt_fault", f"rc_halt(s, {self.out.upper}_FAULT, 0);")
            fault = ir.Subspace(id=len(subs), name="fault", enum="RC_FAULT", pred=None, target="halt",
                                act_c=halt.c, halts=True, halt=halt, src="no fault rule: halt with status fault")
        return ir.Partition(tuple(subs), classifier(self.m, proof, self.places, self.real), fault,
                            self.fault_checks(part), part.span.line)

    def subspace(self, task: A.Task, rule: A.Subspace, i: int, name: str, enum: str, empty: bool) -> ir.Subspace:
        pred = self.expr(rule.pred) if rule.pred is not None else None
        kw = dict(id=i, name=name, enum=enum, pred=pred, cond_c=strip_parens(pred.c) if pred else "",
                  line=rule.span.line, src=self.src(rule), empty=empty, name_c=c_string(name))
        target = rule.target
        if target.is_continue:
            return ir.Subspace(target="continue", act_c="", halts=False, **kw)
        if target.reaction is not None:
            rid = self.reaction_ids[(task.name, target.reaction.name)]
            self.out.needs_trigger = True
            return ir.Subspace(target="reaction", act_c=f"rc_trigger(s, RC_R{rid}_{mangle(target.reaction.name)});",
                               halts=False, reaction=rid, **kw)
        halt = self.halt(target.halt)  # type: ignore[arg-type]
        return ir.Subspace(target="halt", act_c=halt.c, halts=True, halt=halt, **kw)

    def fault_checks(self, part: A.Partition) -> tuple[ir.FaultCheck, ...]:
        """Virtuals named by the partition: a NaN or out-of-range value is a fault (the
        rule is the proof's, checks/evaluate.fault_rule)."""
        preds = [rule.pred for rule in part.subspaces if rule.pred is not None]
        checks = []
        for name in named_virtuals(self.m, preds):
            rule = fault_rule(self.m, name)
            if rule is None:
                continue
            place = self.places.place(name)
            key = Places.py_key(place)
            c_parts, py_parts = [], []
            if rule.nan:
                c_parts.append(f"isnan({place.c})")
                py_parts.append(f"isnan({key})")
            if rule.lo is not None:  # bits() never leaves its own range: no rule has one
                lo, hi = self.bound(rule.lo, rule.hi, self.m.symbols[name].ty.kind, "<", ">")  # type: ignore[union-attr]
                c_parts.append(f"{place.c} < {lo} || {place.c} > {hi}")
                py_parts.append(f"{key} < {rule.lo!r} or {key} > {rule.hi!r}")
            index = next(i for i, v in enumerate(self.out.virtuals) if v.name == name)
            checks.append(ir.FaultCheck(ir.Expr(" || ".join(c_parts), " or ".join(py_parts),
                                                c_comment(name), frozenset([name])), index))
        return tuple(checks)


def lower(model: Model, source_path: str | Path, source_text: str, line_directives: bool = True,
          real: str | None = None) -> ir.Controller:
    """The IR of a checked spec. Pure: the same model always gives the same IR. `real` is
    the C type of the language's real: double, or float (--real float, docs/embedded.md);
    by default the arithmetic the model's partitions were proven in."""
    real = real or model.real
    lw = _Lowerer(model, str(source_path), source_text, line_directives, real)
    lw.declarations()
    lw.tasks()
    if model.requirements:
        lw.out.monitors = lower_monitors(lw, model.requirements, source_text)
        lw.out.needs_trigger = lw.out.needs_trigger or bool(lw.out.monitors.triggers)
    c = lw.out
    c.helpers = helpers_needed(c, lw.helpers)
    c.fault_causes = fault_causes(c, model)
    size_types(c)
    return c
