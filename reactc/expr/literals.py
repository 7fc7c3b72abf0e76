"""Values as text: C99 literals for the generated code, and the trace's number format."""

from __future__ import annotations

import math

from .arith import INT_MAX, INT_MIN, Value


def c_real(v: float) -> str:
    """A double literal that reads back as exactly v (repr is the shortest round trip)."""
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        return "HUGE_VAL" if v > 0 else "(-HUGE_VAL)"
    text = repr(float(v))
    return text if any(c in text for c in ".en") else text + ".0"


def c_int(v: int) -> str:
    """An int64_t literal. INT64_MIN has no literal of its own in C."""
    assert INT_MIN <= v <= INT_MAX, f"int literal {v} outside int64: the checker refuses it"
    if v == INT_MIN:
        return "INT64_MIN"
    if -(2**31) < v < 2**31:
        return str(v)
    return f"INT64_C({v})"


def c_literal(v: Value, kind: str) -> str:
    if kind == "bool":
        return "true" if v else "false"
    if kind == "int":
        return c_int(int(v))
    return c_real(float(v))


def trace_real(x: float) -> str:
    """A real as the runtime's trace writer prints it (%.17g, nan, inf, -inf)."""
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return "%.17g" % x


def trace_value(x: Value, kind: str) -> str:
    if kind == "bool":
        return "1" if x else "0"
    if kind == "int":
        return str(int(x))
    return trace_real(float(x))


def shortest(v: Value) -> str:
    """A number as a person types it: the shortest text that reads back as the same
    double (0.34, not 0.33999999999999997); ints and bools as themselves."""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    text = repr(float(v))
    return text.removesuffix(".0") if text.endswith(".0") else text
