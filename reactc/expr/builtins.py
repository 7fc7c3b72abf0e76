"""The one table of the language's built-in functions and operators.

Each entry says, in one place, what a built-in takes and gives and what it means in
every form reactc writes it in:
- its arity and the kinds of its operands, and the rule for the kind of its result;
- its value, by the rules of `arith` (a faulting int operation raises `Fault`);
- its Python text over `arith.runtime()`: the interpreter's and the enumerating
  prover's text (`pyexpr`);
- its C text, for double and for float (`cexpr`);
- its SMT-LIB text in floating point, for the prover's z3 queries (`checks/solver`), with
  the condition under which it faults; or the reason the prover refuses it.

`consteval`, `pyexpr`, `cexpr`, `checks/types` and `checks/solver` dispatch through
these tables; the list of names exists here only. tests/expr/test_builtins.py fails when
an entry lacks a part."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

from . import arith
from .arith import Value, edge

Texts = Sequence[str]

# ---- text helpers ---------------------------------------------------------------------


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


def _fold(args: Texts, pair: Callable[[str, str], str]) -> str:
    out = args[0]
    for a in args[1:]:
        out = pair(out, a)
    return out


class CText:
    """What a C text needs of the walker that prints it: `call(helper, *args)` records the
    runtime helper it calls; `math` is <math.h>'s suffix for the real type ("" or "f");
    `checked` says whether an int operation may fault (then it calls the checked helper)."""

    def __init__(self, call: Callable[..., str], math_suffix: str, checked: bool = True):
        self.call, self.math, self.checked = call, math_suffix, checked


# ---- SMT-LIB ---------------------------------------------------------------------------

INT_BITS = 64
_INT_MIN = "#x8000000000000000"
_ZERO = "#x0000000000000000"
_MINUS_ONE = "#xffffffffffffffff"


@dataclass(frozen=True)
class Smt:
    """An SMT-LIB term, and the condition under which computing it faults (None: never),
    as the generated C computes it: a faulting int operation gives 0 and flags the fault."""

    term: str
    fault: str | None = None


class Sort:
    """The IEEE format of the language's real in a proof: binary64, or binary32 under
    --real float. Every operation rounds to nearest, ties to even (RNE)."""

    def __init__(self, real: str = "double"):
        assert real in ("double", "float"), real
        self.real = real
        self.eb, self.sb = (11, 53) if real == "double" else (8, 24)
        self.width = self.eb + self.sb

    @property
    def name(self) -> str:
        return f"(_ FloatingPoint {self.eb} {self.sb})"

    def bits(self, v: float) -> int:
        """The IEEE bits of v in this format (v already a value of it)."""
        if self.real == "double":
            return struct.unpack("<Q", struct.pack("<d", v))[0]
        return struct.unpack("<I", struct.pack("<f", v))[0]

    def value(self, bits: int) -> float:
        if self.real == "double":
            return struct.unpack("<d", struct.pack("<Q", bits))[0]
        return struct.unpack("<f", struct.pack("<I", bits))[0]

    def literal(self, v: float) -> str:
        """v (a value of this format) as an SMT-LIB floating-point literal."""
        return f"((_ to_fp {self.eb} {self.sb}) #x{self.bits(v):0{self.width // 4}x})"

    def from_bits(self, bv: str) -> str:
        return f"((_ to_fp {self.eb} {self.sb}) {bv})"

    def from_int(self, t: str) -> str:
        """An int64 as this format, rounded once, as C converts an int64_t to double/float."""
        return f"((_ to_fp {self.eb} {self.sb}) RNE {t})"


def _faults(*fs: str | None) -> str | None:
    present = [f for f in fs if f is not None]
    if not present:
        return None
    return present[0] if len(present) == 1 else f"(or {' '.join(present)})"


def _int_op(term: Callable[[str, str], str], fault: Callable[[str, str], str]):
    """An int operation whose fault gives 0, as the C's checked helper does."""
    def encode(args: Sequence[Smt], _sort: Sort) -> Smt:
        a, b = args[0].term, args[1].term
        own = fault(a, b)
        return Smt(f"(ite {own} {_ZERO} {term(a, b)})", _faults(args[0].fault, args[1].fault, own))
    return encode


def _sext(t: str, n: int) -> str:
    return f"((_ sign_extend {n}) {t})"


def _overflows(op: str, widen: int) -> Callable[[str, str], str]:
    """The exact result, computed `widen` bits wider, differs from the wrapped one."""
    return lambda a, b: f"(not (= {_sext(f'({op} {a} {b})', widen)} ({op} {_sext(a, widen)} {_sext(b, widen)})))"


def _div_fault(a: str, b: str) -> str:
    return f"(or (= {b} {_ZERO}) (and (= {a} {_INT_MIN}) (= {b} {_MINUS_ONE})))"


def _fp(op: str, rounded: bool = True):
    def encode(args: Sequence[Smt], _sort: Sort) -> Smt:
        mode = "RNE " if rounded else ""
        return Smt(f"({op} {mode}{' '.join(a.term for a in args)})", _faults(*(a.fault for a in args)))
    return encode


def _plain(op: str, negate: bool = False):
    """A term with no fault of its own (comparisons, bool logic without short circuit)."""
    def encode(args: Sequence[Smt], _sort: Sort) -> Smt:
        t = f"({op} {' '.join(a.term for a in args)})"
        return Smt(f"(not {t})" if negate else t, _faults(*(a.fault for a in args)))
    return encode


def _pick(test: str):
    """min/max as the C's helpers compute them, `(b OP a) ? b : a`, folded left."""
    def encode(args: Sequence[Smt], _sort: Sort) -> Smt:
        out = args[0].term
        for b in args[1:]:
            out = f"(ite ({test} {b.term} {out}) {b.term} {out})"
        return Smt(out, _faults(*(a.fault for a in args)))
    return encode


# ---- functions --------------------------------------------------------------------------

def _same_kind(kinds: Sequence[str]) -> str:
    """int when every argument is an int, else real (the ints converted)."""
    return "int" if all(k == "int" for k in kinds) else "real"


@dataclass(frozen=True)
class Function:
    """A built-in function. Number arguments are converted to the result's kind (an int
    argument of a real function is converted to a real) before the call."""

    name: str
    arity: tuple[int, int]
    takes: str  # "number", "bool", or "bool receptor" (rise/fall)
    kind: Callable[[Sequence[str]], str]  # the result's kind, from the arguments' kinds
    value: Callable[..., Value] | None  # (kind, *args): the value; None: never constant
    py: Callable[[str, Texts], str]  # (kind, args) -> Python text, before any rounding
    c: Callable[[str, Texts, CText], str]  # (kind, args, context) -> C text
    smt: Callable[[str, Sequence[Smt], Sort], Smt] | None  # (kind, args, sort) -> SMT-LIB
    refusal: str | None = None  # why the prover cannot encode it, where smt is None
    rounds: bool = False  # its real result is rounded by the C library: f32() under --real float
    doc: str = ""

    def arity_problem(self, n: int) -> str | None:
        """Why this function cannot take n arguments, or None."""
        lo, hi = self.arity
        if lo <= n <= hi:
            return None
        want = str(lo) if lo == hi else f"{lo} to {hi}"
        return f"{self.name}() takes {want} argument{'s' if hi > 1 else ''}, not {n}"


def _bits_py(_k: str, a: Texts) -> str:
    n = len(a)
    parts = [f"({x} << {n - 1 - i})" for i, x in enumerate(a[:-1])]
    return "(" + " | ".join(parts + [f"int({a[-1]})"]) + ")"


def _bits_c(_k: str, a: Texts, _cx: CText) -> str:
    n = len(a)
    parts = [f"((int64_t){x} << {n - 1 - i})" for i, x in enumerate(a[:-1])]
    return "(" + " | ".join(parts + [f"(int64_t){a[-1]}"]) + ")"


def _bits_smt(_k: str, a: Sequence[Smt], _s: Sort) -> Smt:
    bits = [f"(ite {x.term} #b1 #b0)" for x in a]
    packed = bits[0] if len(bits) == 1 else f"(concat {' '.join(bits)})"
    return Smt(f"((_ zero_extend {INT_BITS - len(a)}) {packed})", _faults(*(x.fault for x in a)))


def _edge(func: str) -> Function:
    """rise(x)/fall(x): the arguments are x's current and previous readings' texts."""
    def py(_k: str, a: Texts) -> str:
        true, false = edge(func, a[0], a[1])
        return f"({true} and not {false})"

    def c(_k: str, a: Texts, _cx: CText) -> str:
        true, false = edge(func, a[0], a[1])
        return f"({true} && !{false})"

    def smt(_k: str, a: Sequence[Smt], _s: Sort) -> Smt:
        true, false = edge(func, a[0].term, a[1].term)
        return Smt(f"(and {true} (not {false}))")

    verb = "changed from false to true" if func == "rise" else "changed from true to false"
    return Function(func, (1, 1), "bool receptor", lambda _: "bool", None, py, c, smt,
                    doc=f"true in the period where the bool receptor {verb}")


def _abs_value(k: str, x):
    return arith.int_abs(x) if k == "int" else arith.fabs(x)


def _abs_c(k: str, a: Texts, cx: CText) -> str:
    return cx.call("rc_iabs", "s", a[0]) if k == "int" else f"fabs{cx.math}({a[0]})"


def _abs_smt(k: str, a: Sequence[Smt], _s: Sort) -> Smt:
    x = a[0]
    if k == "int":
        return Smt(f"(ite (= {x.term} {_INT_MIN}) {_ZERO} (ite (bvslt {x.term} {_ZERO}) (bvneg {x.term}) {x.term}))",
                   _faults(x.fault, f"(= {x.term} {_INT_MIN})"))
    return Smt(f"(fp.abs {x.term})", x.fault)


def _min_max(name: str) -> Function:
    pick = arith.c_min if name == "min" else arith.c_max

    def value(_k: str, *xs):
        out = xs[0]
        for x in xs[1:]:
            out = pick(out, x)
        return out

    def c(k: str, a: Texts, cx: CText) -> str:
        helper = f"rc_{'i' if k == 'int' else 'f'}{name}"
        return _fold(a, lambda x, y: cx.call(helper, x, y))

    def smt(k: str, a: Sequence[Smt], s: Sort) -> Smt:
        test = {("int", "min"): "bvslt", ("int", "max"): "bvsgt",
                ("real", "min"): "fp.lt", ("real", "max"): "fp.gt"}[(k, name)]
        return _pick(test)(a, s)

    return Function(name, (2, 16), "number", _same_kind, value,
                    lambda _k, a: _fold(a, lambda x, y: f"c_{name}({x}, {y})"), c, smt,
                    doc=f"computed as `b {'<' if name == 'min' else '>'} a ? b : a`, folded left")


def _clamp_c(k: str, a: Texts, cx: CText) -> str:
    pre = "rc_i" if k == "int" else "rc_f"
    return cx.call(f"{pre}min", cx.call(f"{pre}max", a[0], a[1]), a[2])


def _clamp_smt(k: str, a: Sequence[Smt], s: Sort) -> Smt:
    low = _min_max("max").smt(k, a[:2], s)  # type: ignore[misc]
    return _min_max("min").smt(k, [low, a[2]], s)  # type: ignore[misc]


def _libm(name: str, n: int, smt=None, refusal: str | None = None, rounds: bool = True, doc: str = "") -> Function:
    """A <math.h> function of reals: sqrt, sin, ... (floor and ceil are exact: no rounding)."""
    fn = getattr(arith, name)
    return Function(name, (n, n), "number", lambda _: "real", lambda _k, *xs: fn(*xs),
                    lambda _k, a: f"c_{name}({', '.join(a)})",
                    lambda _k, a, cx: f"{name}{cx.math}({', '.join(a)})", smt, refusal, rounds, doc)


def _not_rounded_correctly(name: str) -> str:
    return (f"the partition checker cannot reason about {name}() of a reading: C libraries do not round "
            "it correctly, so no proof can say what the C computes; compute it in a virtual and classify on that")


FUNCTIONS: dict[str, Function] = {f.name: f for f in [
    Function("bits", (1, 62), "bool", lambda _: "int", lambda _k, *xs: arith.bits(*(bool(x) for x in xs)),
             _bits_py, _bits_c, _bits_smt, doc="the bools packed, the first one most significant"),
    _edge("rise"),
    _edge("fall"),
    Function("abs", (1, 1), "number", _same_kind, _abs_value,
             lambda k, a: f"i_abs({a[0]})" if k == "int" else f"c_fabs({a[0]})", _abs_c, _abs_smt,
             doc="an int's abs faults at INT64_MIN"),
    _min_max("min"),
    _min_max("max"),
    Function("clamp", (3, 3), "number", _same_kind,
             lambda _k, x, lo, hi: arith.c_min(arith.c_max(x, lo), hi),
             lambda _k, a: f"c_min(c_max({a[0]}, {a[1]}), {a[2]})", _clamp_c, _clamp_smt,
             doc="`min(max(x, lo), hi)`"),
    _libm("sqrt", 1, smt=lambda _k, a, _s: _fp("fp.sqrt")(a, _s), doc="correctly rounded, in C and in the proof"),
    _libm("sin", 1, refusal=_not_rounded_correctly("sin")),
    _libm("cos", 1, refusal=_not_rounded_correctly("cos")),
    _libm("tan", 1, refusal=_not_rounded_correctly("tan")),
    _libm("atan2", 2, refusal=_not_rounded_correctly("atan2")),
    _libm("floor", 1, rounds=False, smt=lambda _k, a, _s: Smt(f"(fp.roundToIntegral RTN {a[0].term})", a[0].fault),
          doc="exact; floor(-0.5) is -0"),
    _libm("ceil", 1, rounds=False, smt=lambda _k, a, _s: Smt(f"(fp.roundToIntegral RTP {a[0].term})", a[0].fault),
          doc="exact; ceil(-0.5) is -0"),
]}

VALUES: dict[str, str] = {"time": "real", "dt": "real"}  # built-in values and their kinds


# ---- operators ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Operator:
    """A unary or binary operator, or `if`. Its entries are by the kind it works in: for
    arithmetic and comparisons the operands' common kind (arith.operand_kind: int when
    both are int, else real), for and/or/not "bool"."""

    name: str
    arity: int
    operands: str  # "bool", "number", or "any" (== and !=: two bools or two numbers)
    kind: Callable[[str], str]  # the result's kind, from the kind it works in
    value: Mapping[str, Callable[..., Value]]
    py: Mapping[str, Callable[[Texts], str]]
    c: Mapping[str, Callable[[Texts, CText], str]]
    smt: Mapping[str, Callable[[Sequence[Smt], Sort], Smt] | str]  # a str: the refusal
    rounds: bool = False  # a real result is rounded: f32() under --real float


def _c_arith(op: str, helper: str):
    def int_c(a: Texts, cx: CText) -> str:
        if cx.checked:
            return cx.call(helper, "s", strip_parens(a[0]), strip_parens(a[1]))
        return f"({a[0]} {op} {a[1]})"

    def real_c(a: Texts, cx: CText) -> str:
        if op == "%":
            return f"fmod{cx.math}({strip_parens(a[0])}, {strip_parens(a[1])})"
        return f"({a[0]} {op} {a[1]})"
    return {"int": int_c, "real": real_c}


def _arith(op: str, helper: str, int_value, real_value, py_int: str, py_real, smt_int, smt_real) -> Operator:
    """An arithmetic operator: on ints C's checked helper (where it may fault), on reals
    the IEEE operation (`%` is fmod)."""
    return Operator(op, 2, "number", lambda k: k, {"int": int_value, "real": real_value},
                    {"int": lambda a: f"{py_int}({a[0]}, {a[1]})", "real": py_real},
                    _c_arith(op, helper), {"int": smt_int, "real": smt_real}, rounds=True)


def _compare(op: str, bv: str, fp: str) -> Operator:
    fn = {"==": lambda a, b: a == b, "!=": lambda a, b: a != b, "<": lambda a, b: a < b,
          "<=": lambda a, b: a <= b, ">": lambda a, b: a > b, ">=": lambda a, b: a >= b}[op]
    negate = op == "!="
    kinds = ("int", "real", "bool") if op in ("==", "!=") else ("int", "real")
    smt: dict[str, Callable[[Sequence[Smt], Sort], Smt] | str] = {"int": _plain(bv, negate), "real": _plain(fp, negate)}
    if "bool" in kinds:
        smt["bool"] = _plain("=", negate)
    return Operator(op, 2, "any" if op in ("==", "!=") else "number", lambda _k: "bool",
                    {k: fn for k in kinds}, {k: (lambda a, op=op: f"({a[0]} {op} {a[1]})") for k in kinds},
                    {k: (lambda a, _cx, op=op: f"({a[0]} {op} {a[1]})") for k in kinds}, smt)


def _logic(op: str) -> Operator:
    """and/or, short-circuit in every form: the right operand faults only where it is read."""
    def smt(args: Sequence[Smt], _s: Sort) -> Smt:
        a, b = args
        read_b = a.term if op == "and" else f"(not {a.term})"
        fb = None if b.fault is None else f"(and {read_b} {b.fault})"
        return Smt(f"({op} {a.term} {b.term})", _faults(a.fault, fb))

    fn = (lambda a, b: bool(a) and bool(b)) if op == "and" else (lambda a, b: bool(a) or bool(b))
    cop = "&&" if op == "and" else "||"
    return Operator(op, 2, "bool", lambda _k: "bool", {"bool": fn}, {"bool": lambda a: f"({a[0]} {op} {a[1]})"},
                    {"bool": lambda a, _cx: f"({a[0]} {cop} {a[1]})"}, {"bool": smt})


def _if_smt(args: Sequence[Smt], _s: Sort) -> Smt:
    c, a, b = args
    branch = None
    if a.fault is not None or b.fault is not None:
        branch = f"(ite {c.term} {a.fault or 'false'} {b.fault or 'false'})"
    return Smt(f"(ite {c.term} {a.term} {b.term})", _faults(c.fault, branch))


def _neg_int_smt(args: Sequence[Smt], _s: Sort) -> Smt:
    x = args[0]
    own = f"(= {x.term} {_INT_MIN})"
    return Smt(f"(ite {own} {_ZERO} (bvneg {x.term}))", _faults(x.fault, own))


def _neg_int_c(a: Texts, cx: CText) -> str:
    return cx.call("rc_ineg", "s", strip_parens(a[0])) if cx.checked else f"(-{a[0]})"


_REAL_MOD_REFUSAL = "the partition checker cannot reason about '%' of real readings; compute it in a virtual"

OPERATORS: dict[str, Operator] = {o.name: o for o in [
    _arith("+", "rc_iadd", arith.int_add, lambda a, b: a + b, "i_add", lambda a: f"({a[0]} + {a[1]})",
           _int_op(lambda a, b: f"(bvadd {a} {b})", _overflows("bvadd", 1)), _fp("fp.add")),
    _arith("-", "rc_isub", arith.int_sub, lambda a, b: a - b, "i_sub", lambda a: f"({a[0]} - {a[1]})",
           _int_op(lambda a, b: f"(bvsub {a} {b})", _overflows("bvsub", 1)), _fp("fp.sub")),
    _arith("*", "rc_imul", arith.int_mul, lambda a, b: a * b, "i_mul", lambda a: f"({a[0]} * {a[1]})",
           _int_op(lambda a, b: f"(bvmul {a} {b})", _overflows("bvmul", INT_BITS)), _fp("fp.mul")),
    _arith("/", "rc_idiv", arith.int_div, arith.real_div, "i_div", lambda a: f"r_div({a[0]}, {a[1]})",
           _int_op(lambda a, b: f"(bvsdiv {a} {b})", _div_fault), _fp("fp.div")),
    _arith("%", "rc_imod", arith.int_mod, arith.real_mod, "i_mod", lambda a: f"r_mod({a[0]}, {a[1]})",
           _int_op(lambda a, b: f"(bvsrem {a} {b})", _div_fault), _REAL_MOD_REFUSAL),
    _compare("==", "=", "fp.eq"),
    _compare("!=", "=", "fp.eq"),
    _compare("<", "bvslt", "fp.lt"),
    _compare("<=", "bvsle", "fp.leq"),
    _compare(">", "bvsgt", "fp.gt"),
    _compare(">=", "bvsge", "fp.geq"),
    _logic("and"),
    _logic("or"),
    Operator("not", 1, "bool", lambda _k: "bool", {"bool": lambda a: not a}, {"bool": lambda a: f"(not {a[0]})"},
             {"bool": lambda a, _cx: f"(!{a[0]})"}, {"bool": _plain("not")}),
    Operator("neg", 1, "number", lambda k: k, {"int": arith.int_neg, "real": lambda a: -a},
             {"int": lambda a: f"i_neg({a[0]})", "real": lambda a: f"(-{a[0]})"},
             {"int": _neg_int_c, "real": lambda a, _cx: f"(-{a[0]})"},
             {"int": _neg_int_smt, "real": _plain("fp.neg")}),
    Operator("if", 3, "any", lambda k: k,
             {k: (lambda c, a, b: a if c else b) for k in ("int", "real", "bool")},
             {k: (lambda a: f"({a[1]} if {a[0]} else {a[2]})") for k in ("int", "real", "bool")},
             {k: (lambda a, _cx: f"({a[0]} ? {a[1]} : {a[2]})") for k in ("int", "real", "bool")},
             {k: _if_smt for k in ("int", "real", "bool")}),
]}

COMPARISONS = ("==", "!=", "<", "<=", ">", ">=")
ARITHMETIC = ("+", "-", "*", "/", "%")


def unary_name(op: str) -> str:
    """The table's name of a unary operator as the AST spells it (`-` is `neg`)."""
    return "neg" if op == "-" else op


def is_finite_number(v: object) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
