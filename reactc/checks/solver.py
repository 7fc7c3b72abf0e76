"""The z3 prover of partitions, in the machine's arithmetic: each real reading an IEEE
binary64 (binary32 under --real float) and every operation of a predicate or an unfolded
virtual what the generated C computes, through the one table of built-ins
(expr/builtins.py): `+ - * /` rounded to nearest, ties to even, comparisons as IEEE
comparisons (a NaN compares false, -0 == +0), an int64 as a 64-bit vector whose overflow
or division by zero faults, an int met by a real converted in one rounding.

The queries are SMT-LIB text parsed in a context of the proof's own (z3py's helpers
would otherwise build terms in z3's main context), every subterm defined once by name so
that the text grows with the expression, not with its unfolding. Each query is bounded by
z3's deterministic resource limit, not by wall-clock time."""

from __future__ import annotations

import os

from .. import ast as A
from ..expr.arith import Value, operand_kind
from ..expr.builtins import FUNCTIONS, OPERATORS, Smt, Sort, unary_name
from ..expr.literals import single_cut, to_real
from .evaluate import fault_rule, named_virtuals
from .model import Model
from .readings import Reading, as_read

# z3's resource limit per query: a count of the solver's own steps, so that whether a
# spec checks does not depend on how busy the machine is. The partitions we know take
# under 10^7; the default leaves room for far larger ones.
DEFAULT_RLIMIT = 50_000_000
RLIMIT_ENV = "REACTC_SOLVER_RLIMIT"
_MIRROR = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}


class Unprovable(Exception):
    """The partition cannot be decided: the message says why, the node where."""

    def __init__(self, node: A.Node, message: str):
        super().__init__(message)
        self.node, self.message = node, message


def rlimit() -> int:
    text = os.environ.get(RLIMIT_ENV, "")
    return int(text) if text.isdigit() and int(text) > 0 else DEFAULT_RLIMIT


def _bv(v: int) -> str:
    return f"#x{v & (2**64 - 1):016x}"


class Encoder:
    """A proof's readings, unfolded virtuals and predicates as SMT-LIB definitions."""

    def __init__(self, model: Model, readings: dict[str, Reading], unfolded: list[str], real: str,
                 share: "Encoder | None" = None):
        """`share`: another spec's encoder over the same readings (refinement compares two
        specs); this one adds its definitions to the same text under its own names."""
        self.m, self.readings, self.real = model, readings, real
        self.sort = Sort(real)
        self.memo: dict[int, Smt] = {}
        self.faults: list[str] = []  # when computing an unfolded virtual faults
        if share is not None:
            self.lines, self.domain = share.lines, share.domain
            self.names = {k: share.names[k] for k in readings}
        else:
            self.lines: list[str] = []  # type: ignore[no-redef]
            self.names: dict[str, str] = {}  # type: ignore[no-redef]  # a reading's key or a virtual's name -> its term
            self.domain: list[str] = []  # type: ignore[no-redef]  # what the C classifies: the readings' domains
            for i, (key, r) in enumerate(readings.items()):
                self._declare(i, key, r)
        for v in model.virtual_order:
            if v.name in unfolded:
                self._define_virtual(v)

    # ---- readings -----------------------------------------------------------------------
    def _sort_of(self, kind: str) -> str:
        return {"bool": "Bool", "int": "(_ BitVec 64)", "real": self.sort.name}[kind]

    def _declare(self, i: int, key: str, r: Reading) -> None:
        kind = r.ty.kind
        if kind == "real":
            self.lines.append(f"(declare-const r{i} (_ BitVec {self.sort.width}))")
            self.lines.append(f"(define-fun x{i} () {self.sort.name} {self.sort.from_bits(f'r{i}')})")
            x = f"x{i}"
            self.domain.append(f"(not (fp.isNaN {x}))")
            lo, hi = r.real_bounds(self.real)
            if lo != float("-inf"):
                self.domain.append(f"(fp.leq {self.sort.literal(lo)} {x})")
            if hi != float("inf"):
                self.domain.append(f"(fp.leq {x} {self.sort.literal(hi)})")
        else:
            self.lines.append(f"(declare-const r{i} {self._sort_of(kind)})")
            x = f"r{i}"
            if kind == "int":
                lo, hi = r.int_bounds(self.real)
                self.domain.append(f"(bvsle {_bv(lo)} {x})")
                self.domain.append(f"(bvsle {x} {_bv(hi)})")
                if not r.represented(self.real):  # read as a real: only the ints it holds
                    self.domain.append(f"(= {x} ((_ fp.to_sbv 64) RTZ {self.sort.from_int(x)}))")
        self.names[key] = x

    def variable(self, i: int) -> tuple[str, int]:
        """The SMT name and width of the ith reading's declared constant."""
        r = list(self.readings.values())[i]
        return f"r{i}", {"real": self.sort.width, "int": 64, "bool": 0}[r.ty.kind]

    def _define_virtual(self, v: A.Virtual) -> None:
        body = self.expr(v.expr)
        ty = self.m.symbols[v.name].ty
        assert ty is not None
        term = body.term
        if ty.kind == "real" and self.m.kind(v.expr) == "int":
            term = self.sort.from_int(term)
        name = f"v{len(self.lines)}"
        self.lines.append(f"(define-fun {name} () {self._sort_of(ty.kind)} {term})")
        if body.fault is not None:
            self.faults.append(body.fault)
        self.names[v.name] = name

    def checked(self, preds: list[A.Expr]) -> list[str]:
        """What the C tests of the unfolded virtuals the predicates name: NaN, a range."""
        out = []
        for n in named_virtuals(self.m, preds):
            rule = fault_rule(self.m, n)
            if n not in self.names or n in self.readings or rule is None:
                continue
            x = self.names[n]
            if rule.nan:
                out.append(f"(not (fp.isNaN {x}))")
            if rule.lo is not None:
                if rule.nan:  # a real: the bounds as the C cuts them, exactly
                    lo, hi = Reading(n, n, self.m.symbols[n].ty, kind="virtual").real_bounds(self.real)  # type: ignore[arg-type]
                    out.append(f"(fp.leq {self.sort.literal(lo)} {x})")
                    out.append(f"(fp.leq {x} {self.sort.literal(hi)})")
                else:
                    out.append(f"(bvsle {_bv(int(rule.lo))} {x})")
                    out.append(f"(bvsle {x} {_bv(int(rule.hi))})")  # type: ignore[arg-type]
        return out

    # ---- expressions ---------------------------------------------------------------------
    def _named(self, smt: Smt, kind: str) -> Smt:
        """smt with its term (and fault) defined once by name."""
        term, fault = smt.term, smt.fault
        if term.startswith("("):
            name = f"t{len(self.lines)}"
            self.lines.append(f"(define-fun {name} () {self._sort_of(kind)} {term})")
            term = name
        if fault is not None and fault.startswith("("):
            name = f"f{len(self.lines)}"
            self.lines.append(f"(define-fun {name} () Bool {fault})")
            fault = name
        return Smt(term, fault)

    def expr(self, e: A.Expr) -> Smt:
        done = self.memo.get(id(e))
        if done is None:
            done = self.memo[id(e)] = self._named(self._expr(e), self.m.kind(e))
        return done

    def literal(self, v: Value, kind: str) -> str:
        if kind == "bool":
            return "true" if v else "false"
        if kind == "int":
            return _bv(int(v))
        return self.sort.literal(to_real(float(v), self.real))

    def _as(self, e: A.Expr, kind: str) -> Smt:
        """e converted to kind: an int as a real, in one rounding, as C converts it. An int
        literal is the real the C prints for it."""
        if kind == "real" and self.m.kind(e) == "int":
            if isinstance(e, A.Number):
                return Smt(self.literal(as_read(e.value, self.real), "real"))
            x = self.expr(e)
            return Smt(self.sort.from_int(x.term), x.fault)
        return self.expr(e)

    def _expr(self, e: A.Expr) -> Smt:
        kind = self.m.kind(e)
        if isinstance(e, (A.Number, A.BoolLit)):
            return Smt(self.literal(e.value, kind))
        if isinstance(e, A.Name):
            if e.name in self.names:
                return Smt(self.names[e.name])
            folded = self.m.fold(e)
            if folded is None and e.name == "dt":
                folded = self.m.period_seconds
            if folded is None:
                raise Unprovable(e, f"the partition checker cannot reason about '{e.name}' here")
            return Smt(self.literal(folded, kind))
        if isinstance(e, A.Unary):
            k = "bool" if e.op == "not" else kind
            return _encoding(OPERATORS[unary_name(e.op)].smt[k], e)([self.expr(e.operand)], self.sort)
        if isinstance(e, A.IfExpr):
            return _encoding(OPERATORS["if"].smt[kind], e)(
                [self.expr(e.cond), self._as(e.then, kind), self._as(e.other, kind)], self.sort)
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e, kind)
        raise Unprovable(e, "the partition checker cannot reason about this expression")

    def _binary(self, e: A.Binary) -> Smt:
        op = OPERATORS[e.op]
        if op.operands == "bool":
            return _encoding(op.smt["bool"], e)([self.expr(e.left), self.expr(e.right)], self.sort)
        k = operand_kind(self.m.kind(e.left), self.m.kind(e.right))
        a, b = self._as(e.left, k), self._as(e.right, k)
        if k == "real" and self.real == "float" and e.op in _MIRROR:  # as cexpr: the exact cut
            right, left = self.m.fold(e.right), self.m.fold(e.left)
            if right is not None and left is None:
                b = Smt(self.sort.literal(single_cut(e.op, float(right))))
            elif left is not None and right is None:
                a = Smt(self.sort.literal(single_cut(_MIRROR[e.op], float(left))))
        return _encoding(op.smt[k], e)([a, b], self.sort)

    def _call(self, e: A.Call, kind: str) -> Smt:
        fn = FUNCTIONS[e.func]
        if fn.smt is None:
            raise Unprovable(e, fn.refusal or f"the partition checker cannot reason about {e.func}()")
        if fn.takes == "bool receptor":
            n = e.args[0].name  # type: ignore[attr-defined]
            return fn.smt("bool", [Smt(self.names[n]), Smt(self.names["prev " + n])], self.sort)
        args = [self.expr(a) for a in e.args] if fn.takes == "bool" else [self._as(a, kind) for a in e.args]
        return fn.smt(kind, args, self.sort)

    def text(self, formulas: list[str]) -> str:
        return "\n".join(self.lines + [f"(assert {f})" for f in formulas])


def _encoding(entry, e: A.Node):
    if isinstance(entry, str):
        raise Unprovable(e, entry)
    return entry


def conj(fs: list[str]) -> str:
    return "true" if not fs else fs[0] if len(fs) == 1 else f"(and {' '.join(fs)})"


class Query:
    """One proof's queries in one z3 context: `ask(name, formula)` is sat with a model of
    the readings, unsat, or raises Undecided. Each query is a solver of its own: z3's
    incremental core is many times slower on floating point than its one-shot tactic."""

    def __init__(self, enc: Encoder, base: list[str], formulas: list[str], where: A.Node):
        import z3  # imported only when a partition needs it

        self.z3, self.enc, self.where = z3, enc, where
        self.ctx = z3.Context()  # a file's proof shares nothing with another's, nor with z3's main context
        parsed = z3.parse_smt2_string(enc.text([conj(base)] + formulas), ctx=self.ctx)
        self.base, self.formulas = parsed[0], [parsed[i + 1] for i in range(len(formulas))]

    def ask(self, what: str, *formulas) -> dict[str, Value] | None:
        s = self.z3.Solver(ctx=self.ctx)
        s.set("rlimit", rlimit())
        s.add(self.base, *formulas)
        res = s.check()
        if res == self.z3.unknown:
            raise Undecided(what)
        if res != self.z3.sat:
            return None
        return self._values(s.model())

    def _values(self, mdl) -> dict[str, Value]:
        z3, out = self.z3, {}
        for i, (key, r) in enumerate(self.enc.readings.items()):
            name, width = self.enc.variable(i)
            if r.ty.kind == "bool":
                out[key] = z3.is_true(mdl.eval(z3.Bool(name, self.ctx), model_completion=True))
                continue
            bits = mdl.eval(z3.BitVec(name, width, self.ctx), model_completion=True).as_long()
            if r.ty.kind == "int":
                out[key] = bits - 2**64 if bits >= 2**63 else bits
            else:
                out[key] = self.enc.sort.value(bits)
        return out


class Undecided(Exception):
    """z3 reached its resource limit on a query: `what` names it."""

    def __init__(self, what: str):
        super().__init__(what)
        self.what = what


def undecided_message(what: str) -> str:
    return (f"the solver could not decide this partition within its resource limit "
            f"({RLIMIT_ENV}={rlimit()}): the query was {what}; simplify the predicates, "
            f"or raise the limit, e.g. {RLIMIT_ENV}={rlimit() * 10}")
