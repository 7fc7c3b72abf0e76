"""Spec text as C: identifiers mangled so that no spec name can meet a generated name,
a C keyword or a library macro; and the escaping functions, one per context where spec
text or a path may appear (C string literal, C comment, Makefile comment)."""

from __future__ import annotations

import re

from .checks.model import Model
from . import ir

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

CTYPE = {"bool": "bool", "int": "int64_t", "real": "double"}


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
            out.extend(f"\\{b:03o}" for b in ch.encode("utf-8", errors="surrogatepass"))
    return '"' + "".join(out) + '"'


def c_comment(text: str) -> str:
    """Spec text made safe inside a /* */ comment on one line."""
    flat = " ".join(text.split())
    return flat.replace("*/", "* /").replace("/*", "/ *").replace("\\", "\\ ")[:160]


class Places:
    """Where each spec name lives in the generated state, as a C lvalue."""

    SPACE = {"receptor": "r", "memory": "m", "param": "p", "virtual": "v"}

    def __init__(self, model: Model):
        self.m = model

    def place(self, name: str, component: str | None = None) -> ir.Place:
        sym = self.m.symbols[name]
        f = mangle(name)
        if sym.kind == "effector":
            if component is not None:
                return ir.Place("effector", f"{name}.{component}", f"s->e.{f}.{mangle(component)}", "real")
            return ir.Place("effector", name, f"s->e.{f}", "real")
        ty = sym.ty.kind  # type: ignore[union-attr]
        return ir.Place(sym.kind, name, f"s->{self.SPACE[sym.kind]}.{f}", ty)

    @staticmethod
    def py_key(place: ir.Place) -> str:
        """The interpreter's name for the same place: R['x'], M['d'], E['robot.x'] ..."""
        space = {"receptor": "R", "memory": "M", "param": "P", "virtual": "V", "effector": "E"}[place.kind]
        return f"{space}[{place.name!r}]"


def make_comment(text: str) -> str:
    """Text made safe inside a Makefile comment: one line, and no trailing backslash
    (which would carry the comment on to the next line)."""
    return " ".join(text.split()).rstrip("\\")[:160]


def make_value(text: str) -> str:
    """A path or word as the value of a Makefile variable: `$` doubled (no expansion), `#`
    escaped (no comment). A line break cannot be written at all; the caller refuses it."""
    if "\n" in text or "\r" in text:
        raise ValueError(f"a path with a line break cannot go into a Makefile: {text!r}")
    return text.replace("$", "$$").replace("#", "\\#")
