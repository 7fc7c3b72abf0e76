"""No spec name meets a generated name: specs whose names (controller, consts, params,
memories, receptors, virtuals, effectors and components, tasks, reactions, subspaces,
step variables) are every identifier and macro of the generated C, of the runtime
headers and of the standard headers they include, as is, lower, UPPER and Capitalised.
Each spec checks, compiles warning-free with gcc and clang, its header compiles as C++,
and its binary agrees with the reference interpreter on a replay input. By default a
fixed sample of the names runs; `--many` runs them all."""

from __future__ import annotations

import functools
import random
import re
import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from reactc import interp
from reactc.build import runtime_build_dir
from reactc.checks.model import BUILTINS
from reactc.cnames import mangle, prefix_of, reserved_controller_name
from reactc.diagnostics import render_all
from reactc.driver import front_end
from reactc.emit import render, write_atomically
from reactc.lower import lower
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parent.parent.parent
INCLUDE = ROOT / "runtime" / "include"
STRICT = strict_cflags()
CXX = ["-std=c++17", "-Wall", "-Wextra", "-Werror"]
# The binary that is compared with the interpreter: built at -O0 and linked by gold where
# binutils has it, as the differential tests build (the strict compiles above are the
# names' test; the strict-C tests prove -O2 warning-free).
BINARY_CFLAGS = " ".join([*STRICT, "-O0"] + (["-fuse-ld=gold"] if shutil.which("ld.gold") else []))
IDENT = re.compile(r"\b[A-Za-z_][A-Za-z0-9_]*\b")
TRACE_COLUMNS = {"t", "task", "subspace", "reaction", "step"}
KEYWORDS = set(re.findall(r'"([A-Za-z_][A-Za-z0-9_]*)"', (ROOT / "grammar" / "react.lark").read_text()))
SAMPLE_SPECS = 24
# C++17's keywords and alternative tokens, written out here rather than taken from
# reactc.cnames, so that a word missing there shows up as a failure here.
CXX17 = set("""alignas alignof and and_eq asm auto bitand bitor bool break case catch char char16_t
char32_t class compl const constexpr const_cast continue decltype default delete do double
dynamic_cast else enum explicit export extern false float for friend goto if inline int long
mutable namespace new noexcept not not_eq nullptr operator or or_eq private protected public
register reinterpret_cast return short signed sizeof static static_assert static_cast struct
switch template this thread_local throw true try typedef typeid typename union unsigned using
virtual void volatile wchar_t while xor xor_eq""".split())

# One spec holds this many names, in these roles (see SPEC); all distinct.
ROLES = ["K", "P", "M", "R", "B", "V", "E", "F", "X", "Y", "T1", "T2", "S1", "S2", "S3", "RM", "RC",
         "RM2", "I"]
SPEC = """controller {C}
period 1 ms
const {K} = 3
param {P} : real [0 .. 10] = 0.5
memory {M} : real = 0
receptor {R} : real [0 .. 10]
receptor {B} : bool
virtual {V} = {R} * {P}
effector {E}
effector {F} {{ {X} {Y} }}
task {T1} {{
  partition {{
    {S1}: {V} < 1 -> continue
    {S2}: {V} >= 1 and not {B} -> {RC}
    {S3}: {V} >= 1 and {B} -> halt error "{S3}"
  }}
  main reaction {RM} {{
    steps {K} as {I} {{ {E} += {I} * dt; {M} += 1 }}
    step {{ {F}.{X} = {M} + {K}; {F}.{Y} = time }}
  }}
  reaction {RC} {{ step {{ {E} -= dt }} }}
}} then {T2}
task {T2} {{ main reaction {RM2} {{ steps 2 {{ {E} = {M} }} }} }}
"""
INPUT = "t,{R},{B}\n" + "".join(f"{i},{x},{b}\n" for i, (x, b) in enumerate(
    [(0, 0), (0.5, 0), (3, 0), (3, 0), (4, 1), (0.1, 0), (0.2, 0), (0.3, 0), (0.4, 0), (9, 0), (1, 1)]))


def strip_c(text: str) -> str:
    """C text without comments, string and char literals, so only code names remain."""
    return re.sub(r'/\*.*?\*/|//[^\n]*|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', " ", text, flags=re.S)


@functools.cache
def _rendered() -> tuple[tuple[str, str], ...]:
    """(prefix, text) of every file of the golden specs and the conveyor example; made once
    (specs_of asks for it in every test that picks a controller name)."""
    out = []
    for spec in [*sorted((ROOT / "tests" / "golden").glob("*/spec.react")),
                 ROOT / "examples" / "conveyor" / "conveyor.react"]:
        fe = front_end(str(spec))
        assert fe.model is not None, spec
        prefix = prefix_of(fe.model.spec.name)
        out += [(prefix, text) for text in render(lower(fe.model, str(spec), fe.source.text)).values()]
    return tuple(out)


def generated_names(tmp: Path) -> set[str]:
    return {n for _, text in _rendered() for n in IDENT.findall(strip_c(text))}


@functools.cache
def api_suffixes() -> frozenset[str]:
    """What the generated code puts after a controller's prefix: `_state`, `_RUNNING` ...
    (made once, like _rendered: every spec batch asks for it)"""
    out = set()
    for prefix, text in _rendered():
        for n in IDENT.findall(strip_c(text)):
            for p in (prefix, prefix.upper()):
                if n.startswith(p + "_"):
                    out.add(n[len(p):].upper())
    return frozenset(out)


def risky_controllers(pool: list[str]) -> list[str]:
    """Controller names X for which some name of the pool is X's prefix plus an API suffix
    (rt + `_STATUS`...): where a controller name could meet a name it does not own."""
    suffixes = api_suffixes()
    risky = set()
    for n in pool:
        for suf in suffixes:
            if n.upper().endswith(suf) and len(n) > len(suf):
                risky |= variants(n[:-len(suf)])
    return sorted(x for x in risky if IDENT.fullmatch(x) and x not in KEYWORDS and x not in BUILTINS
                  and not reserved_controller_name(x))


def header_names() -> set[str]:
    names: set[str] = set()
    for h in INCLUDE.glob("*.h"):
        names |= set(IDENT.findall(strip_c(h.read_text())))
    return names


def predefined_macros(tmp: Path) -> set[str]:
    """Every macro the generated files' includes define, in strict and in GNU mode."""
    src = tmp / "includes.c"
    src.write_text("".join(f"#include <{h}>\n" for h in ("math.h", "string.h", "stdbool.h", "stdint.h",
                                                             "stddef.h", "stdio.h"))
                   + "".join(f'#include "{h.name}"\n' for h in sorted(INCLUDE.glob("*.h"))))
    names: set[str] = set()
    for cc in [c for c in ("cc", "gcc", "clang") if shutil.which(c)]:
        for std in (["-std=c99"], []):
            out = subprocess.run([cc, *std, "-dM", "-E", f"-I{INCLUDE}", str(src)], capture_output=True,
                                 text=True, check=True).stdout
            names |= set(re.findall(r"^#define ([A-Za-z_][A-Za-z0-9_]*)", out, flags=re.M))
    return names


def variants(name: str) -> set[str]:
    return {name, name.lower(), name.upper(), name[:1].upper() + name[1:].lower()}


@pytest.fixture(scope="module")
def pool(tmp_path_factory: pytest.TempPathFactory) -> list[str]:
    tmp = tmp_path_factory.mktemp("names")
    raw = generated_names(tmp) | header_names() | predefined_macros(tmp) | CXX17
    every = {v for n in raw for v in variants(n)}
    # the trace's own columns (t, subspace) are refused as receptor, virtual and effector
    # names by the checker, so that no two columns share a name: they are no case here
    usable = sorted(n for n in every if n not in KEYWORDS and n not in BUILTINS and n not in TRACE_COLUMNS)
    return usable


def specs_of(pool: list[str]) -> list[dict[str, str]]:
    """Batches of distinct names, one per role, until every name has had a role; the
    controller name runs through the names the checker accepts for it."""
    rng = random.Random(7)
    names = pool[:]
    rng.shuffle(names)
    risky = risky_controllers(pool)
    controllers = risky + [n for n in names if not reserved_controller_name(n) and n not in risky]
    out = []
    for i in range(0, len(names), len(ROLES)):
        chunk = names[i:i + len(ROLES)]
        chunk += [f"pad{j}" for j in range(len(ROLES) - len(chunk))]
        roles = dict(zip(ROLES, chunk))
        c = controllers[len(out) % len(controllers)]
        roles["C"] = c if c not in chunk else "ctl_pad"
        out.append(roles)
    return out


def build_and_compare(roles: dict[str, str], d: Path) -> None:
    text = SPEC.format(**roles)
    d.mkdir(parents=True)
    spec = d / "n.react"
    spec.write_text(text)
    fe = front_end(str(spec))
    assert fe.model is not None, f"{text}\n{render_all(fe.source, fe.diags)}"
    controller = lower(fe.model, str(spec), fe.source.text)
    out = d / "out"
    write_atomically(render(controller, str(runtime_build_dir())), out)
    prefix = prefix_of(fe.model.spec.name)
    for cc in [c for c in ("gcc", "clang") if shutil.which(c)]:
        done = subprocess.run([cc, *STRICT, f"-I{INCLUDE}", "-c", f"{prefix}.c", "main.c"], cwd=out,
                              capture_output=True, text=True)
        assert done.returncode == 0 and done.stderr == "", f"{cc}:\n{text}\n{done.stderr[:4000]}"
    (out / "h.cpp").write_text(f'#include "{prefix}.h"\nint main() {{ {prefix}_state s; (void)s; return 0; }}\n')
    done = subprocess.run(["g++", *CXX, "-fsyntax-only", "h.cpp"], cwd=out, capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", f"g++:\n{text}\n{done.stderr[:4000]}"
    done = subprocess.run(["make", "-s", "-C", str(out), f"CFLAGS={BINARY_CFLAGS}", prefix], capture_output=True,
                          text=True)
    assert done.returncode == 0, f"{text}\n{done.stdout}{done.stderr[:4000]}"
    inp, trace = d / "in.csv", d / "trace.csv"
    inp.write_text(INPUT.format(**roles))
    ran = subprocess.run([str(out / prefix), "--backend", "replay", "--input", str(inp), "--trace", str(trace)],
                         capture_output=True, text=True, timeout=60)
    with open(d / "interp.csv", "w") as f:
        code = interp.run(controller, inp, f)
    assert (ran.returncode, trace.read_text()) == (code, (d / "interp.csv").read_text()), text


def test_the_risky_controller_names_all_get_a_spec(pool: list[str]) -> None:
    risky = risky_controllers(pool)
    assert "rt" not in risky and "Rt" not in risky  # refused by the checker
    assert len(risky) <= len(specs_of(pool)), "--many would not try every risky controller name"
    assert {"conveyor", "rc_ctl"} & set(risky) or risky


def test_the_pool_holds_the_dangerous_names(pool: list[str]) -> None:
    for name in ("RC_FAULT", "RC_DT", "rt_main", "RT_OK", "K_tol", "INT64_MIN", "M_PI", "EOF", "stdin",
                 "class", "namespace", "Rc_fault", "uint8_t", "memset", "rc_iadd"):
        assert name in pool, name
    assert "partition" not in pool and "time" not in pool


@pytest.mark.parametrize("controller", ["k", "Rc_x", "Rt", "rt_sim", "Reactc_rt", "RC", "reactc", "rc_", "Rc",
                                        "rt", "RT_main"])
def test_controller_names_in_reserved_namespaces_are_mangled(controller: str, tmp_path: Path) -> None:
    """A name may equal a runtime symbol: the compiler mangles it. The controller's API then
    meets no name of the generated code or of the runtime; it compiles strictly, its header
    as C++, and the binary agrees with the interpreter."""
    prefix = prefix_of(controller)
    if reserved_controller_name(controller):
        assert prefix.endswith("_") and prefix != controller
    roles = dict(specs_of(["x"])[0])
    roles["C"] = controller
    build_and_compare(roles, tmp_path / "b")


def test_every_name_in_every_role(pool: list[str], tmp_path: Path, many: bool) -> None:
    batches = specs_of(pool)
    if not many:
        batches = batches[:SAMPLE_SPECS // 2] + random.Random(3).sample(batches[SAMPLE_SPECS // 2:],
                                                                         SAMPLE_SPECS // 2) + [
            dict(zip(["C", *ROLES], ["k", "RUNNING", "K_RUNNING", "RC_FAULT", "FAULT", "HALT_OK", "class",
                                     "new", "this", "delete", "namespace", "template", "typename", "operator",
                                     "private", "public", "k_state", "k_inputs", "k_outputs", "count"])),
            dict(zip(["C", *ROLES], ["components", "reset", "rc_l_i", "l_i", "ctl", "ctl_step", "rc_ctl_step",
                                     "rc_components_f", "f", "x", "y", "xor", "bitand", "compl", "RC_S0_a",
                                     "a", "not_eq", "rc_r0_b", "rc_text_0", "i"]))]
    for i, roles in enumerate(batches):
        build_and_compare(roles, tmp_path / str(i))


_parts = st.sampled_from(["_", "__", "rc", "rc_u", "u", "x", "K", "RC", "int", "class", "H", "T", "SIZE",
                          "M", "PI", "a", "1"])
identifiers = st.lists(_parts, min_size=1, max_size=5).map("".join).filter(lambda n: IDENT.fullmatch(n) is not None)


@given(names=st.sets(identifiers, max_size=30))
def test_mangle_is_injective_and_leaves_the_reserved_namespaces(names: set[str]) -> None:
    out = {mangle(n) for n in names}
    assert len(out) == len(names)
    for n in names:
        m = mangle(n)
        assert IDENT.fullmatch(m) and not m.startswith("_") and m not in CXX17
        assert m == n or m.endswith("_") or m.startswith("rc_u")
