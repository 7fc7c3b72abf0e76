"""Types: constants evaluated, declared types resolved, every expression typed, and
assignments, conditions, calls and step counts checked against them."""

from __future__ import annotations

import math

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..expr.consteval import ConstError, NotConstant, evaluate, literal_problem
from ..expr.arith import Value, operand_kind
from ..expr.builtins import FUNCTIONS, OPERATORS, VALUES, unary_name
from .model import BOOL, INT, REAL, TYPE_NAMES, Model, Ty
from .walk import names_in

UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}  # the period's units, in seconds


def _kind_of(v: Value) -> Ty:
    if isinstance(v, bool):
        return BOOL
    return INT if isinstance(v, int) else REAL


class _Typer:
    def __init__(self, model: Model, diags: Diagnostics):
        self.m, self.d = model, diags
        self.failed: set[str] = set()  # consts whose value is unknown (errors already said)

    # ---- constants ------------------------------------------------------------
    def const_value(self, name: str, stack: tuple[str, ...] = ()) -> Value:
        m = self.m
        if name in m.const_values:
            return m.const_values[name]
        sym = m.symbols.get(name)
        if sym is None or sym.kind != "const" or name in self.failed:
            raise NotConstant()
        decl: A.Const = sym.decl  # type: ignore[assignment]
        if name in stack:
            self.d.error(decl.ident.span, f"const '{name}' is defined in terms of itself",
                         Note("through " + " -> ".join(stack + (name,))))
            self.failed.add(name)
            raise NotConstant()
        try:
            value = evaluate(decl.expr, lambda n: self.const_value(n, stack + (name,)))
        except ConstError as e:
            self.d.error(e.node.span, e.message)
            self.failed.add(name)
            raise NotConstant() from None
        m.const_values[name] = value
        sym.ty = _kind_of(value)
        return value

    def constant(self, e: A.Expr, what: str) -> Value | None:
        """Evaluate a compile-time expression, reporting why not where it fails."""
        try:
            return evaluate(e, self.const_value)
        except ConstError as err:
            self.d.error(err.node.span, err.message)
        except NotConstant:
            if not self.d.has_errors:
                self.d.error(e.span, f"{what} must be a constant expression")
        except (OverflowError, ValueError):
            self.d.error(e.span, f"{what} overflows")
        return None

    # ---- declared types ---------------------------------------------------------
    def resolve(self, t: A.TypeRef) -> Ty | None:
        if t.name not in TYPE_NAMES:
            self.d.error(t.span, f"unknown type '{t.name}'; the types are bool, int and real")
            return None
        if t.name == "bool":
            if t.lo is not None:
                self.d.error(t.span, "bool takes no range")
            return BOOL
        if t.lo is None or t.hi is None:
            return Ty(t.name)
        lo, hi = self.constant(t.lo, "a range bound"), self.constant(t.hi, "a range bound")
        if lo is None or hi is None:
            return None
        for bound, node in ((lo, t.lo), (hi, t.hi)):
            if isinstance(bound, bool) or (t.name == "int" and not isinstance(bound, int)):
                self.d.error(node.span, f"a bound of an {t.name} range must be "
                             f"{'an integer' if t.name == 'int' else 'a number'}")
                return None
            if isinstance(bound, float) and math.isnan(bound):
                self.d.error(node.span, "a range bound cannot be NaN")
                return None
        if lo > hi:
            self.d.error(t.span, f"empty range: {lo} is greater than {hi}")
            return None
        return Ty(t.name, lo, hi)

    # ---- expressions ------------------------------------------------------------
    def type_of(self, e: A.Expr, local: frozenset[str] = frozenset()) -> Ty | None:
        ty = self._type(e, local)
        if ty is not None:
            self.m.types[e] = ty
        return ty

    def _type(self, e: A.Expr, local: frozenset[str]) -> Ty | None:
        if isinstance(e, A.Number):
            problem = literal_problem(e.value)
            if problem:
                self.d.error(e.span, problem)
                return None
            return INT if isinstance(e.value, int) else REAL
        if isinstance(e, A.BoolLit):
            return BOOL
        if isinstance(e, A.Name):
            if e.name in local:
                return INT
            if e.name in VALUES:
                return Ty(VALUES[e.name])
            sym = self.m.symbols.get(e.name)
            if sym is None:
                return None
            if sym.kind == "const" and sym.ty is None:
                try:
                    self.const_value(e.name)
                except NotConstant:
                    return None
            return sym.ty
        if isinstance(e, A.Field):
            return REAL
        if isinstance(e, A.Prev):  # a requirement's `prev x`: x's value a period before
            return self.type_of(e.operand, local)
        if isinstance(e, A.Unary):
            t = self.type_of(e.operand, local)
            if t is None:
                return None
            op = OPERATORS[unary_name(e.op)]
            if not self._want(e.operand, t, op.operands, f"'{e.op}'"):
                return None
            return Ty(op.kind(t.kind))
        if isinstance(e, A.Binary):
            return self._binary(e, local)
        if isinstance(e, A.IfExpr):
            c = self.type_of(e.cond, local)
            a, b = self.type_of(e.then, local), self.type_of(e.other, local)
            if c is not None:
                self._want(e.cond, c, "bool", "the condition of 'if'")
            if a is None or b is None:
                return None
            if a.kind == "bool" and b.kind == "bool":
                return BOOL
            if a.numeric and b.numeric:
                return INT if a.kind == b.kind == "int" else REAL
            self.d.error(e.span, f"the branches of 'if' differ: {a.kind} and {b.kind}")
            return None
        if isinstance(e, A.Call):
            return self._call(e, local)
        raise AssertionError(f"untyped expression node {type(e).__name__}")

    def _want(self, e: A.Expr, t: Ty, want: str, where: str) -> bool:
        ok = t.kind == "bool" if want == "bool" else t.numeric
        if not ok:
            article = "a number" if want == "number" else "a bool"
            self.d.error(e.span, f"{where} needs {article}, not {t.kind}")
        return ok

    def _binary(self, e: A.Binary, local: frozenset[str]) -> Ty | None:
        a, b = self.type_of(e.left, local), self.type_of(e.right, local)
        if a is None or b is None:
            return None
        op = OPERATORS[e.op]
        if op.operands == "any":  # == and !=: two bools or two numbers
            if (a.kind == "bool") != (b.kind == "bool"):
                self.d.error(e.span, f"'{e.op}' compares {a.kind} with {b.kind}")
                return None
            return BOOL
        ok = self._want(e.left, a, op.operands, f"'{e.op}'") & self._want(e.right, b, op.operands, f"'{e.op}'")
        if not ok:
            return None
        kind = op.kind(operand_kind(a.kind, b.kind))
        if e.op in ("/", "%"):
            self._division(e, kind == "int")
        return Ty(kind)

    def _division(self, e: A.Binary, ints: bool) -> None:
        if any(not (isinstance(n, A.Name) and self.m.symbols.get(n.name) is not None
                    and self.m.symbols[n.name].kind == "const") for n in names_in(e.right)):
            return  # not constant: a zero divisor is a run-time fault
        try:
            divisor = evaluate(e.right, self.const_value)
        except (NotConstant, ConstError, OverflowError, ValueError):
            return
        if divisor == 0:
            if ints:
                self.d.error(e.right.span, "integer division by zero",
                             Note("the divisor is a constant expression equal to 0"))
            else:
                self.d.warning(e.right.span, "division by zero: the result is infinite or NaN")

    def _call(self, e: A.Call, local: frozenset[str]) -> Ty | None:
        fn, n = FUNCTIONS[e.func], len(e.args)
        problem = fn.arity_problem(n)
        if problem:
            self.d.error(e.span, problem)
            return None
        if fn.takes == "bool receptor":
            arg = e.args[0]
            sym = self.m.symbols.get(arg.name) if isinstance(arg, A.Name) else None
            if sym is None or sym.kind != "receptor" or sym.ty != BOOL:
                self.d.error(arg.span, f"{e.func}() takes a bool receptor")
                return None
            self.m.types[arg] = BOOL
            return BOOL
        tys = [self.type_of(a, local) for a in e.args]
        if any(t is None for t in tys):
            return None
        ok = all([self._want(a, t, fn.takes, f"{e.func}()") for a, t in zip(e.args, tys)])  # type: ignore[arg-type]
        if not ok:
            return None
        kind = fn.kind([t.kind for t in tys])  # type: ignore[union-attr]
        if e.func == "bits":  # n bools packed: every value of [0 .. 2^n - 1]
            return Ty("int", 0, 2 ** n - 1)
        return Ty(kind)

    # ---- statements ---------------------------------------------------------------
    def assign(self, st: A.Assign, local: frozenset[str]) -> None:
        rhs = self.type_of(st.expr, local)
        sym = self.m.symbols[st.target.name]
        target = REAL if sym.kind == "effector" else sym.ty
        if rhs is None or target is None:
            return
        name = st.target.name + (f".{st.component.name}" if st.component else "")
        if st.op != "=" and target.kind == "bool":
            self.d.error(st.span, f"'{st.op}' needs a number, but '{name}' is bool; use '='")
        elif target.kind == "bool" and rhs.kind != "bool":
            self.d.error(st.expr.span, f"'{name}' is bool; cannot assign {rhs.kind}")
        elif target.numeric and not rhs.numeric:
            self.d.error(st.expr.span, f"'{name}' is {target.kind}; cannot assign bool")
        elif target.kind == "int" and rhs.kind == "real":
            self.d.error(st.expr.span, f"'{name}' is int; cannot assign a real "
                         "(use floor() or ceil() in a real memory, or make it real)")

    def condition(self, e: A.Expr, what: str) -> None:
        t = self.type_of(e)
        if t is not None and t.kind != "bool":
            self.d.error(e.span, f"{what} must be bool, not {t.kind}")


def type_expressions(model: Model, diags: Diagnostics, exprs) -> None:
    """Type expressions that stand outside the spec's declarations (a requirement's atoms),
    each entered in model.types as the spec's own are."""
    t = _Typer(model, diags)
    for e in exprs:
        t.type_of(e)


def _virtual_order(model: Model, diags: Diagnostics) -> list[A.Virtual]:
    """Virtuals sorted so each comes after the virtuals it reads; a cycle is an error."""
    virtuals = {v.name: v for v in model.spec.virtuals}
    order: list[A.Virtual] = []
    state: dict[str, int] = {}  # 1 visiting, 2 done

    def visit(v: A.Virtual, path: tuple[str, ...]) -> None:
        if state.get(v.name) == 2:
            return
        if state.get(v.name) == 1:
            diags.error(v.ident.span, f"virtual '{v.name}' depends on itself",
                        Note("through " + " -> ".join(path + (v.name,))))
            return
        state[v.name] = 1
        for n in names_in(v.expr):
            if isinstance(n, A.Name) and n.name in virtuals:
                visit(virtuals[n.name], path + (v.name,))
        state[v.name] = 2
        order.append(v)

    for v in model.spec.virtuals:
        visit(v, ())
    return order


def check_types(model: Model, diags: Diagnostics) -> None:
    t = _Typer(model, diags)
    spec = model.spec
    for c in spec.consts:
        try:
            t.const_value(c.name)
        except NotConstant:
            pass
    for p in spec.periods:
        value = t.constant(p.value, "the period")
        if p.unit.name not in UNITS:
            diags.error(p.unit.span, f"unknown unit '{p.unit.name}'; the period is in s, ms or us")
        elif value is not None:
            if isinstance(value, bool) or not value > 0 or math.isinf(value):
                diags.error(p.value.span, "the period must be a positive number")
            else:
                model.period_seconds = float(value) * UNITS[p.unit.name]
    for e in spec.effectors:
        model.symbols[e.name].ty = REAL
    for r in spec.receptors:
        model.symbols[r.name].ty = t.resolve(r.type)
    for p in spec.params:
        default = t.constant(p.expr, "a param's default")
        declared = t.resolve(p.type) if p.type is not None else None
        if default is None:
            continue
        ty = declared or _kind_of(default)
        if ty.kind == "bool" and not isinstance(default, bool):
            diags.error(p.expr.span, f"param '{p.name}' is bool; its default must be true or false")
        elif ty.numeric and isinstance(default, bool):
            diags.error(p.expr.span, f"param '{p.name}' is {ty.kind}; its default must be a number")
        elif ty.kind == "int" and not isinstance(default, int):
            diags.error(p.expr.span, f"param '{p.name}' is int; its default must be an integer")
        elif ty.lo is not None and not (ty.lo <= default <= ty.hi):  # type: ignore[operator]
            diags.error(p.expr.span, f"the default {default} is outside the declared range {ty}")
        model.symbols[p.name].ty = ty
        model.param_defaults[p.name] = float(default) if ty.kind == "real" else default
    for mem in spec.memories:
        ty = t.resolve(mem.type)
        model.symbols[mem.name].ty = ty
        init = t.constant(mem.init, "a memory's initial value")
        if ty is None or init is None:
            continue
        if (ty.kind == "bool") != isinstance(init, bool):
            diags.error(mem.init.span, f"memory '{mem.name}' is {ty.kind}; its initial value is not")
        elif ty.kind == "int" and not isinstance(init, int):
            diags.error(mem.init.span, f"memory '{mem.name}' is int; its initial value must be an integer")
    if diags.has_errors:
        return
    model.virtual_order = _virtual_order(model, diags)
    for v in model.virtual_order:
        inferred = t.type_of(v.expr)
        declared = t.resolve(v.type) if v.type is not None else None
        if inferred is None:
            continue
        if declared is not None:
            if (declared.kind == "bool") != (inferred.kind == "bool") or (
                    declared.kind == "int" and inferred.kind == "real"):
                diags.error(v.expr.span, f"virtual '{v.name}' is declared {declared.kind} "
                            f"but its expression is {inferred.kind}")
            model.symbols[v.name].ty = declared
        else:
            model.symbols[v.name].ty = inferred
    for h in spec.handlers:
        t.condition(h.event, "an on handler's event")
        for st in h.body:
            t.assign(st, frozenset())
    for task in spec.tasks:
        if task.until is not None:
            t.condition(task.until, "an until condition")
        for part in task.partitions:
            for rule in part.rules:
                if rule.pred is not None:
                    t.condition(rule.pred, "a subspace predicate")
        for r in task.reactions:
            for item in r.items:
                local = frozenset([item.var.name]) if item.var is not None else frozenset()
                if item.count is not None:
                    ct = t.type_of(item.count)
                    if ct is not None and ct.kind != "int":
                        diags.error(item.count.span, f"a step count must be an integer, not {ct.kind}")
                    elif ct is not None and all(
                            model.symbols[n.name].kind == "const" for n in names_in(item.count)
                            if isinstance(n, A.Name)):
                        count = t.constant(item.count, "a step count")
                        if isinstance(count, int) and count < 1:
                            diags.error(item.count.span, f"a step count must be at least 1; this is {count}")
                for st in item.body:
                    t.assign(st, local)
