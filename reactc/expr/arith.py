"""What the language's operators and built-ins compute, as the generated C computes it.

Ints are 64-bit two's complement: a result outside that range is a fault (`Fault`), as
is an int division or remainder by zero. Reals are IEEE doubles; where Python raises
(division by zero, fmod, floor of inf) these functions return what C returns."""

from __future__ import annotations

import math

Value = int | float | bool

INT_MIN = -(2**63)
INT_MAX = 2**63 - 1


class Fault(Exception):
    """A run-time fault of an int operation: overflow, or division by zero."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def is_int(v: Value) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def in_range(v: int) -> bool:
    return INT_MIN <= v <= INT_MAX


def _checked(v: int, op: str) -> int:
    if not in_range(v):
        raise Fault(f"integer overflow in '{op}'")
    return v


# ---- ints ------------------------------------------------------------------------------

def int_add(a: int, b: int) -> int:
    return _checked(a + b, "+")


def int_sub(a: int, b: int) -> int:
    return _checked(a - b, "-")


def int_mul(a: int, b: int) -> int:
    return _checked(a * b, "*")


def int_neg(a: int) -> int:
    return _checked(-a, "-")


def int_abs(a: int) -> int:
    return _checked(abs(a), "abs")


def _trunc(a: int, b: int) -> int:
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def int_div(a: int, b: int) -> int:
    """C99 division: truncates toward zero."""
    if b == 0:
        raise Fault("integer division by zero")
    return _checked(_trunc(a, b), "/")


def int_mod(a: int, b: int) -> int:
    """C99 remainder: takes the sign of the dividend. INT_MIN % -1 faults like its
    quotient (C leaves both undefined)."""
    if b == 0:
        raise Fault("integer remainder by zero")
    _checked(_trunc(a, b), "%")
    return a - b * _trunc(a, b)


# ---- reals -----------------------------------------------------------------------------

def real_div(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        if a == 0 or math.isnan(a):
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def real_mod(a: float, b: float) -> float:
    """C's fmod: NaN where Python raises (a divisor of 0, an infinite dividend)."""
    try:
        return math.fmod(a, b)
    except (ValueError, ZeroDivisionError):
        return math.nan


def _rounding(f):
    def g(x: float) -> float:
        if math.isnan(x) or math.isinf(x) or x == 0:
            return x  # floor(-0.0) is -0.0; floor(inf) is inf, as in C
        r = float(f(x))
        return math.copysign(r, x) if r == 0 else r  # ceil(-0.5) is -0.0
    return g


floor = _rounding(math.floor)
ceil = _rounding(math.ceil)


def _nan_outside(f):
    def g(*xs: float) -> float:
        try:
            return float(f(*xs))
        except (ValueError, OverflowError):
            return math.nan  # sqrt(-1), sin(inf): C gives NaN
    return g


sqrt = _nan_outside(math.sqrt)
sin = _nan_outside(math.sin)
cos = _nan_outside(math.cos)
tan = _nan_outside(math.tan)
atan2 = _nan_outside(math.atan2)


def fabs(x: float) -> float:
    return math.fabs(x)


# ---- both --------------------------------------------------------------------------------

def c_min(a, b):
    """min as the generated C computes it: (b < a) ? b : a (so a NaN in `a` stays)."""
    return b if b < a else a


def c_max(a, b):
    return b if b > a else a


def bits(*flags: bool) -> int:
    """bits(b1, ..., bn): the bools packed, the first one most significant."""
    out = 0
    for f in flags:
        out = (out << 1) | (1 if f else 0)
    return out


def edge(func: str, current: str, previous: str) -> tuple[str, str]:
    """rise(x) holds when x is true and was false; fall(x) when it was true and is not:
    the (must be true, must be false) pair of readings for `func`."""
    return (current, previous) if func == "rise" else (previous, current)


def operand_kind(left: str, right: str) -> str:
    """The kind a binary operator works in: int when both operands are int, bool when
    they are bools (== and !=), else real (an int operand is converted to a double)."""
    if left == right == "int":
        return "int"
    return "bool" if left == "bool" else "real"


def runtime(on_fault=None) -> dict[str, object]:
    """The functions that `pyexpr` text calls, by name. With `on_fault`, a faulting int
    operation calls on_fault(reason) and gives 0, as the generated C does; without, it
    raises Fault."""
    faulting = {"i_add": int_add, "i_sub": int_sub, "i_mul": int_mul, "i_neg": int_neg,
                "i_abs": int_abs, "i_div": int_div, "i_mod": int_mod}
    if on_fault is not None:
        faulting = {name: _giving_zero(f, on_fault) for name, f in faulting.items()}
    return {**faulting, "r_div": real_div, "r_mod": real_mod, "c_min": c_min, "c_max": c_max,
            "c_floor": floor, "c_ceil": ceil, "c_sqrt": sqrt, "c_sin": sin, "c_cos": cos,
            "c_tan": tan, "c_atan2": atan2, "c_fabs": fabs, "isnan": math.isnan}


def _giving_zero(f, on_fault):
    def g(*args):
        try:
            return f(*args)
        except Fault as e:
            on_fault(e.reason)
            return 0
    return g
