"""Spec text as C: identifiers mangled so that no spec name can meet a generated name,
a C or C++ keyword or a library macro; and the escaping functions, one per context where
spec text or a path may appear: a C string literal (c_string, or c_char_array when it is
too long for one), a C comment (c_comment), a Makefile comment (make_comment) and a
Makefile variable's value (make_value)."""

from __future__ import annotations

import re

from .checks.model import Model
from . import ir

C_RESERVED = frozenset("""
auto break case char const continue default do double else enum extern float for goto if
inline int long register restrict return short signed sizeof static struct switch typedef
union unsigned void volatile while _Bool _Complex _Imaginary bool true false NULL errno
assert EOF FILE stdin stdout stderr NAN INFINITY HUGE_VAL M_PI isnan isinf main s in out
rt rc linux unix i386 BUFSIZ FILENAME_MAX FOPEN_MAX L_tmpnam P_tmpdir SEEK_CUR SEEK_END
SEEK_SET TMP_MAX HUGE_VALF HUGE_VALL MATH_ERRNO MATH_ERREXCEPT math_errhandling SIZE_MAX
PTRDIFF_MIN PTRDIFF_MAX SIG_ATOMIC_MIN SIG_ATOMIC_MAX WCHAR_MIN WCHAR_MAX WINT_MIN WINT_MAX
""".split())
# The generated header is also C++ (it has extern "C"): the C++17 keywords, the alternative
# tokens, and the C++20 keywords and contextual words, so that a newer compiler agrees.
CXX_RESERVED = frozenset("""
alignas alignof and and_eq asm bitand bitor catch char8_t char16_t char32_t class compl
concept consteval constexpr constinit const_cast co_await co_return co_yield decltype delete
dynamic_cast explicit export final friend import module mutable namespace new noexcept not
not_eq nullptr operator or or_eq override private protected public reinterpret_cast requires
static_assert static_cast template this thread_local throw try typeid typename using virtual
wchar_t xor xor_eq
""".split())
# Object-like macros that a spec name must not meet, since names become struct members:
# the generator's own (RC_ and RT_ symbols, the <NAME>_H header guard) and those of
# <stdint.h>, <math.h>, <stdio.h> and <stddef.h> (INT64_MIN, UINTPTR_MAX, FP_NAN, M_SQRT2,
# _IOFBF ...). tests/security/test_names.py holds this to every macro the headers define.
_MACRO_LIKE = re.compile(r"(RC|RT|REACTC|FP|M)_\w*|\w*_H|U?INT(MAX|PTR|_LEAST\d+|_FAST\d+|\d+)_(MIN|MAX|C)")
# File names and make targets of a compiled controller beside <name>.c and <name>.h:
# a controller of one of these names would overwrite a file or meet a target.
_PREFIX_TAKEN = frozenset("makefile gnumakefile backends all runtime clean force".split())

CTYPE = {"bool": "bool", "int": "int64_t", "real": "double"}


def mangle(name: str) -> str:
    """A spec name as a C identifier. A name that starts with '_' (C reserves `_X` and `__`
    for the library's macros: `_T_SIZE_` is one) or with 'rc_u' becomes 'rc_u' + name;
    otherwise C and C++ reserved words, macro-like names and names ending in '_' get a '_'
    added. Injective: only the first kind starts with 'rc_u', and of the others only the
    changed ones end in '_'."""
    if name.startswith(("_", "rc_u")):
        return "rc_u" + name
    if (name in C_RESERVED or name in CXX_RESERVED or name.endswith("_")
            or _MACRO_LIKE.fullmatch(name)):
        return name + "_"
    return name


# The generated code keeps its own names under RC_/rc_, and the runtime its API, macros and
# headers under RT_/rt_/REACTC_. A controller name that is one of these words or starts
# with one (in any case) would put the controller's API among them: Rt would make the
# enumerator RT_RUNNING that rt.h already has, rt_sim the header rt_sim.h.
RESERVED_PREFIXES = ("RC", "RT", "REACTC")


def reserved_controller_name(name: str) -> bool:
    up = name.upper()
    return any(up == p or up.startswith(p + "_") for p in RESERVED_PREFIXES)


def prefix_of(controller: str) -> str:
    """The controller's C prefix, file names and binary name: mangled; a name in the
    generated code's or the runtime's namespace, or one that would meet one of the other
    files or make targets, gets a '_' too. Its API names then hold '__' (`Rt_` gives
    RT__RUNNING), which neither the generated code nor the runtime ever uses. Still
    injective: of the changed names only these end in '_' twice or once where mangle left none."""
    prefix = mangle(controller)
    if prefix.endswith("_"):
        return prefix
    return prefix + "_" if prefix.lower() in _PREFIX_TAKEN or reserved_controller_name(controller) else prefix


# C99 5.2.4.1: a string literal of up to 4095 characters is portable; gcc and clang say
# so under -Wpedantic (-Woverlength-strings), and concatenating literals does not help.
C_STRING_MAX = 4095
# Bidirectional controls: gcc rejects them raw in comments and strings (-Wbidi-chars).
BIDI = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069")


def _utf8(text: str) -> bytes:
    """text's bytes: UTF-8, a byte that os.fsdecode made a surrogate back to that byte, and
    any other lone surrogate as its (CESU) three bytes, so that nothing raises."""
    out = bytearray()
    for ch in text:
        try:
            out += ch.encode("utf-8", errors="surrogateescape")
        except UnicodeEncodeError:
            out += ch.encode("utf-8", errors="surrogatepass")
    return bytes(out)


def _c_chars(data: bytes) -> list[str]:
    """Each byte as it is written inside a C string literal: printable ASCII as itself
    (`"` and `\\` escaped, `?` too, so no trigraph forms), every other byte as a three-digit
    octal escape (three digits, so a following digit never extends it). The source
    stays ASCII, so no bidi control, NUL or line break is ever written raw."""
    out = []
    for b in data:
        ch = chr(b)
        if ch in '"\\?':
            out.append("\\" + ch)
        elif 32 <= b < 127:
            out.append(ch)
        else:
            out.append(f"\\{b:03o}")
    return out


def c_string(text: str) -> str:
    """A C string literal whose bytes are text's UTF-8 (see _utf8), for any text. A text of
    more than C_STRING_MAX bytes gives a literal that strict compilers refuse: use
    the lowering's long-text arrays (c_char_array) for those (and #line, which takes one literal, takes a path that is short)."""
    return '"' + "".join(_c_chars(_utf8(text))) + '"'


def c_char_array(text: str) -> str:
    """An initialiser for a `static const char NAME[]` holding text and a NUL, for a text
    too long for one string literal: `{'a', '\\342', ..., 0}`."""
    chars = ["'\\''" if c == "'" else f"'{c}'" for c in _c_chars(_utf8(text))]
    return "{" + ", ".join(chars + ["0"]) + "}"


def fits_one_literal(text: str) -> bool:
    return len(_utf8(text)) <= C_STRING_MAX


def _shown(text: str, width: int) -> str:
    """Text for one line of a comment: whitespace runs (line breaks included) become one
    space, controls, lone surrogates and bidi controls are replaced by U+FFFD, then cut to
    width characters."""
    flat = " ".join(text.split())
    flat = "".join("\ufffd" if (ord(c) < 32 or 127 <= ord(c) < 160 or 0xD800 <= ord(c) < 0xE000
                                or c in BIDI) else c for c in flat)
    return flat[:width]


def c_comment(text: str) -> str:
    """Spec text made safe inside a /* */ comment on one line: no `*/` (it would end the
    comment) or `/*` (-Wcomment), no backslash (one at the end of the line would splice the
    next line in) and no `??` (a trigraph `??/` is a backslash), no line break, control,
    lone surrogate or bidi control."""
    flat = _shown(text, 160)
    return flat.replace("*/", "* /").replace("/*", "/ *").replace("\\", "\\ ").replace("??", "? ?")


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
    """Text made safe inside a Makefile comment: one line (make reads no further), no
    control or NUL, and no trailing backslash (it would carry the comment on to the next
    line). make never expands a comment, so `$` needs nothing."""
    return _shown(text, 160).rstrip("\\")


# What a Makefile variable's value may hold, since the generated recipes pass it to the
# shell unquoted (`-C $(RC_RUNTIME)`): nothing make or the shell would read as syntax.
_MAKE_SAFE = re.compile(r"[\w/.+@%:,=-]*")


def make_value(text: str) -> str:
    """A path as the value of a Makefile variable that recipes give to the shell: letters
    and digits (any script), `_ / . + @ % : , = -`. Anything else (whitespace, `$`, `#`,
    quotes, `;`, a backslash, a line break ...) would be make or shell syntax: ValueError,
    and the caller refuses the path with a usage error."""
    if not _MAKE_SAFE.fullmatch(text) or text.startswith("-"):
        raise ValueError(f"this path cannot be written into the generated Makefile (only letters, "
                         f"digits and _ / . + @ % : , = - are): {text!r}")
    return text
