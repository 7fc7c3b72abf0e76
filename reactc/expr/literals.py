"""Values as text: C99 literals for the generated code, and the trace's number format."""

from __future__ import annotations

import math
import struct

from .arith import INT_MAX, INT_MIN, Value


def to_float32(v: float) -> float:
    """v rounded to the nearest IEEE single (an infinity beyond its range), as a C
    compiler converts a double to float."""
    try:
        return struct.unpack("<f", struct.pack("<f", v))[0]
    except OverflowError:  # struct refuses anything beyond FLT_MAX
        flt_max = 3.4028234663852886e38
        return math.copysign(flt_max if abs(v) < flt_max + 2.0**103 else math.inf, v)  # half an ulp


def int_to_float32(i: int) -> float:
    """The int i as the nearest single (ties to even), as C converts an int64_t to float: in
    one rounding, not through a double, which would round twice beyond 2^53."""
    if abs(i) < 2**53:
        return to_float32(float(i))
    shift = abs(i).bit_length() - 24
    q, r = divmod(abs(i), 1 << shift)
    half = 1 << (shift - 1)
    if r > half or (r == half and q & 1):
        q += 1
    return math.copysign(float(q << shift), i)


def _next_single(f: float, up: bool) -> float:
    """The single next to the single f, towards +inf (up) or -inf."""
    if math.isinf(f):
        return f if (f > 0) == up else math.copysign(3.4028234663852886e38, f)
    bits = struct.unpack("<I", struct.pack("<f", f))[0]
    if f == 0.0:
        bits = 0x00000001 if up else 0x80000001
    elif (f > 0) == up:
        bits += 1
    else:
        bits -= 1
    return struct.unpack("<f", struct.pack("<I", bits))[0]


FLT_MAX = 3.4028234663852886e38


def to_real(v: float, real: str) -> float:
    """v as a value of the C's real type: itself for double, the nearest single for float."""
    return to_float32(v) if real == "float" else v


def next_real(v: float, real: str, up: bool) -> float:
    """The machine number next to the machine number v, towards +inf (up) or -inf; an
    infinity stays where it is in its own direction."""
    if real == "float":
        return _next_single(v, up)
    return math.nextafter(v, math.inf if up else -math.inf)


def least_above(v: float, real: str, strict: bool) -> float:
    """The least machine number x with x > v (strict) or x >= v, for v any double or an
    infinity (+inf when none is finite: the infinities are machine numbers too)."""
    x = to_real(v, real)
    if x < v or (strict and x == v):
        x = next_real(x, real, True)
    return x


def greatest_below(v: float, real: str, strict: bool) -> float:
    """The greatest machine number x with x < v (strict) or x <= v."""
    x = to_real(v, real)
    if x > v or (strict and x == v):
        x = next_real(x, real, False)
    return x


def single_cut(op: str, v: float) -> float:
    """The single c such that, for every single x, `x op c` is exactly `x op v` on the real
    line, for op one of < <= > >= with v a double: x < v is x < (the least single >= v),
    x <= v is x <= (the greatest single <= v), and so for > and >=. A float reading
    compared with a constant is then classified as the partition's proof says."""
    f = to_float32(v)
    if op in ("<", ">="):
        return _next_single(f, True) if f < v else f
    return _next_single(f, False) if f > v else f


def _float_text(v: float) -> str:
    """The shortest decimal that a C compiler reads back, as a float, as exactly the single v."""
    for digits in range(1, 10):
        text = "%.*g" % (digits, v)
        if to_float32(float(text)) == v:
            return text
    return "%.9g" % v  # nine significant digits always round-trip a single


def c_real(v: float, real: str = "double") -> str:
    """A literal of the C real type (double, or float under --real float) that reads back
    as exactly v, rounded to that type (repr is a double's shortest round trip)."""
    if real == "float":
        v = to_float32(float(v))
    if math.isnan(v):
        return "NAN"
    if math.isinf(v):
        big = "HUGE_VALF" if real == "float" else "HUGE_VAL"
        return big if v > 0 else f"(-{big})"
    text = repr(float(v)) if real == "double" else _float_text(v)
    text = text if any(c in text for c in ".en") else text + ".0"
    return text + "f" if real == "float" else text


def c_int(v: int) -> str:
    """An int64_t literal. INT64_MIN has no literal of its own in C."""
    assert INT_MIN <= v <= INT_MAX, f"int literal {v} outside int64: the checker refuses it"
    if v == INT_MIN:
        return "INT64_MIN"
    if -(2**31) < v < 2**31:
        return str(v)
    return f"INT64_C({v})"


def c_literal(v: Value, kind: str, real: str = "double") -> str:
    if kind == "bool":
        return "true" if v else "false"
    if kind == "int":
        return c_int(int(v))
    return c_real(float(v), real)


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


def shortest(v: Value, real: str = "double") -> str:
    """A number as a person types it: the shortest text that reads back as the same
    double (0.34, not 0.33999999999999997), or under float as the same single (0.1 for the
    single nearest 0.1); ints and bools as themselves."""
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    text = repr(v) if real == "double" else _float_text(v)
    if "e" not in text and "." in text:
        text = text.rstrip("0").removesuffix(".")
    return text or "0"
