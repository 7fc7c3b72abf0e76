"""The facts that the C runtime, the worlds and the Python side all need, written once.

The tables below are the one source: `runtime/include/rt_facts.h` is generated from them
(`python -m reactc.facts` rewrites it, `--check` compares), the header is committed so
that building the C needs no Python, and tests/runtime/test_facts.py fails when the two
differ or when a copy of a fact turns up anywhere else. The strict C flags are the one
fact kept the other way round: `runtime/strict.mk` is their source, which every Makefile
includes, and `strict_cflags()` reads it for the builds Python starts.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path
from typing import NamedTuple

from .files import write_whole
from .resources import runtime_dir

# ---- the trace ---------------------------------------------------------------------------

# The columns every trace row starts with, before the receptors' channels, the virtuals and
# the effector components (docs/semantics.md, "The trace row").
TRACE_FIXED_COLUMNS = ("t", "task", "subspace", "reaction", "step")

# The columns of a --results file (one row per episode of a --batch), after its `row`.
RESULT_COLUMNS = ("exit", "outcome", "halt", "impact", "impact_time", "cycles", "settle_periods",
                  "message")

# The worlds a controller binary runs against, by the names its --backend takes (and
# `reactc run --backend`); a binary built without MuJoCo refuses mujoco when it starts.
BACKENDS = ("sim", "replay", "mujoco")


# ---- requirements --------------------------------------------------------------------------

# A requirement's verdict on a run, numbered as the generated C's <NAME>_SATISFIED ... and
# the runtime's RT_VERDICT_*: the words of the report, --results and episodes.csv.
VERDICTS = ("satisfied", "violated", "fault")
# The trace column of a requirement's robustness (one per period), and the --results /
# episodes.csv columns of its verdict and its run's robustness: PREFIX + the name.
ROBUSTNESS_PREFIX = "rob."
VERDICT_PREFIX = "req."


# ---- how a run ends -------------------------------------------------------------------------

class Ending(NamedTuple):  # not a dataclass: `reactc --version` would load dataclasses for it
    """One way a run of a controller binary ends: its exit code, and where it has them, the
    report's `outcome` and `halt` words and the words of the summary line on stderr
    ("NAME: <says> after N periods (T s)")."""

    name: str            # RT_EXIT_<name> in C
    exit: int
    outcome: str | None  # the generic report's "outcome"
    halt: str | None     # the report's "halt"
    says: str | None     # the summary line's words
    meaning: str


ENDINGS = (
    Ending("HALT_OK", 0, "halted_ok", "ok", "halt ok", "the controller halted ok"),
    Ending("HALT_ERROR", 1, "halted_error", "error", "halt error", "the controller halted with an error"),
    Ending("USAGE", 2, None, None, None, "a usage, binding or environment error: no run"),
    Ending("FAULT", 3, "fault", "fault", "fault", "a fault with no fault reaction"),
    Ending("END", 4, "input_end", "none", "ran out of input or time", "the backend ran out of input or time"),
    Ending("STOPPED", 5, None, None, None, "SIGTERM or SIGINT: the period in hand finished, outputs dropped"),
    Ending("OVERRUN", 6, "overrun", "none", "halted by overruns",
           "--realtime --max-overruns N: the Nth overrun halted the run"),
    Ending("BACKEND_FAULT", 7, "backend_fault", "none", "backend fault",
           "the backend's world became invalid (its physics diverged): the run ends there"),
)
ENDING = {e.name: e for e in ENDINGS}
EXIT = {e.name: e.exit for e in ENDINGS}
BY_EXIT = {e.exit: e for e in ENDINGS}
# The exit codes of a run that ran its periods and wrote its trace (and report).
RAN = frozenset(e.exit for e in ENDINGS if e.outcome is not None)

# The report's outcome words that the controller's status alone gives (a world adds its own).
GENERIC_OUTCOMES = tuple(ENDING[n].outcome for n in ("HALT_OK", "HALT_ERROR", "FAULT", "END"))

# Outcomes a world (the sim, MuJoCo) reports of its own, whatever the model: a jaw touched
# before closing; the controller halted ok but the world's task was not done in time.
WORLD_OUTCOMES = ("impact", "timeout")
# The conveyor world's words for its task done or not; MuJoCo's defaults, which a model renames.
SUCCESS_OUTCOME, FAILURE_OUTCOME = "grasped", "missed"
# What a success or failure name may not be: every outcome that means something else.
RESERVED_OUTCOMES = (*GENERIC_OUTCOMES, ENDING["OVERRUN"].outcome, ENDING["BACKEND_FAULT"].outcome,
                     *WORLD_OUTCOMES)


# ---- values -----------------------------------------------------------------------------

# The kinds of a channel value, numbered as rt_kind_t (every value travels as a double).
KINDS = ("bool", "int", "real")

# An int reading, or an int param's --set value, is an integer double within +-this: every
# such double converts to int64_t exactly (2^63 is about 9.22e18). The C text is the one the
# generated code prints; a test holds the two to each other.
INT_VALUE_MAX = 9.0e18
INT_VALUE_MAX_C = "9.0e18"


# The rt_kind_t constant of each kind, as the generated C names it.
KIND_C = {k: f"RT_{k.upper()}" for k in KINDS}

# What the text of a --set value of each kind may be, in words (the binary's error says it).
KIND_TAKES = {"bool": "true, false, 0 or 1", "int": "an integer", "real": "a finite number"}
_BOOL_TEXT = {"true": 1.0, "1": 1.0, "false": 0.0, "0": 0.0}
_INT_TEXT = re.compile(r"[+-]?[0-9]+")
# The replay's number syntax (docs/replay-input.md) without its nan and inf.
_REAL_TEXT = re.compile(r"[+-]?([0-9]+(\.[0-9]+)?|\.[0-9]+)([eE][+-]?[0-9]+)?")


def parse_value(kind: str, text: str) -> float | None:
    """The text of a --set value of a param of kind, read as the binary reads it
    (rt_value_parse in runtime/src/rt_value.c; tests/runtime/test_facts.py holds the two
    together): bool true, false, 0 or 1; int a decimal integer that int64 holds; real a
    finite decimal number. None where the text is not one."""
    if kind == "bool":
        return _BOOL_TEXT.get(text)
    if kind == "int":
        return float(int(text)) if _INT_TEXT.fullmatch(text) and -2**63 <= int(text) < 2**63 else None
    if not _REAL_TEXT.fullmatch(text):
        return None
    x = float(text)
    return x if math.isfinite(x) else None


# ---- the generated header -----------------------------------------------------------------

HEADER_PATH = Path("runtime") / "include" / "rt_facts.h"


def _c_string(s: str) -> str:
    assert re.fullmatch(r"[A-Za-z0-9_ ,.+-]*", s), s  # the table's words need no escaping
    return f'"{s}"'


def c_header() -> str:
    """The text of rt_facts.h."""
    lines = [
        "/* rt_facts.h - the facts the runtime shares with reactc's Python side, generated from",
        " * reactc/facts.py by `python -m reactc.facts`: do not edit (tests/runtime/test_facts.py",
        " * fails when the two differ). */",
        "#ifndef REACTC_RT_FACTS_H",
        "#define REACTC_RT_FACTS_H",
        "",
        "/* The trace's first columns, before the receptors, virtuals and effector components. */",
        f"#define RT_TRACE_FIXED_COLUMNS {_c_string(','.join(TRACE_FIXED_COLUMNS))}",
        f"#define RT_TRACE_N_FIXED {len(TRACE_FIXED_COLUMNS)}",
        "",
        "/* The header of a --results file. */",
        f"#define RT_RESULTS_HEADER {_c_string(','.join(('row', *RESULT_COLUMNS)))}",
        "",
        "/* Process exit codes of a controller binary. */",
    ]
    lines += [f"#define RT_EXIT_{e.name} {e.exit} /* {e.meaning} */" for e in ENDINGS]
    lines += ["", "/* The report's \"outcome\", \"halt\" and the summary's words for the ends that have them. */"]
    for e in ENDINGS:
        if e.outcome is not None:
            lines += [f"#define RT_OUTCOME_{e.name} {_c_string(e.outcome)}",
                      f"#define RT_HALT_WORD_{e.name} {_c_string(e.halt or '')}",
                      f"#define RT_SAYS_{e.name} {_c_string(e.says or '')}"]
    lines += [f"#define RT_HALT_WORD_NONE {_c_string(ENDING['END'].halt or '')}", ""]
    lines += ["/* Outcomes a world reports of its own, and its success and failure words by default. */"]
    lines += [f"#define RT_OUTCOME_{w.upper()} {_c_string(w)}" for w in WORLD_OUTCOMES]
    lines += [f"#define RT_OUTCOME_SUCCESS {_c_string(SUCCESS_OUTCOME)}",
              f"#define RT_OUTCOME_FAILURE {_c_string(FAILURE_OUTCOME)}",
              "/* What a success or failure name may not be (an initializer list). */",
              f"#define RT_RESERVED_OUTCOMES {', '.join(_c_string(o) for o in RESERVED_OUTCOMES)}",
              f"#define RT_N_RESERVED_OUTCOMES {len(RESERVED_OUTCOMES)}",
              "",
              "/* Kind of a channel value; all values travel as double (bool as 0/1). */",
              "typedef enum rt_kind { "
              + ", ".join(f"{KIND_C[k]} = {i}" for i, k in enumerate(KINDS)) + " } rt_kind_t;",
              "/* The kinds' names, indexed by rt_kind_t (an initializer list). */",
              f"#define RT_KIND_NAMES {', '.join(_c_string(k) for k in KINDS)}",
              "/* What the text of a --set value of each kind may be, in words (an initializer list). */",
              f"#define RT_KIND_TAKES {', '.join(_c_string(KIND_TAKES[k]) for k in KINDS)}",
              "",
              "/* An int value is an integer double within +-RT_INT_VALUE_MAX (exact as int64_t). */",
              f"#define RT_INT_VALUE_MAX {INT_VALUE_MAX_C}",
              "",
              "/* A requirement's verdict, and its words (an initializer list, by verdict). */",
              *[f"#define RT_VERDICT_{v.upper()} {i}" for i, v in enumerate(VERDICTS)],
              f"#define RT_VERDICT_WORDS {', '.join(_c_string(v) for v in VERDICTS)}",
              "/* The prefixes of a requirement's columns: its robustness (trace, --results), its verdict. */",
              f"#define RT_ROBUSTNESS_PREFIX {_c_string(ROBUSTNESS_PREFIX)}",
              f"#define RT_VERDICT_PREFIX {_c_string(VERDICT_PREFIX)}",
              "",
              "#endif",
              ""]
    return "\n".join(lines)


# ---- the strict flags -------------------------------------------------------------------------

STRICT_MK = Path("runtime") / "strict.mk"


def strict_flags(variable: str = "RC_STRICT_CFLAGS", root: Path | None = None) -> list[str]:
    """The words of a `NAME := ...` line of runtime/strict.mk (RC_STRICT_CFLAGS, the C99
    flags; RC_STRICT_CXXFLAGS, the C++17 ones), as the Makefiles that include it see them."""
    path = runtime_dir() / "strict.mk" if root is None else root / STRICT_MK
    text = path.read_text().replace("\\\n", " ")
    for line in text.splitlines():
        m = re.match(rf"\s*{re.escape(variable)}\s*:=(.*)", line)
        if m:
            return m.group(1).split()
    raise AssertionError(f"{path} has no {variable} := line")


def strict_cflags() -> list[str]:
    """-std=c99 and the warnings every C build of reactc is held to, -Werror among them."""
    return strict_flags("RC_STRICT_CFLAGS")


def main(argv: list[str]) -> int:
    """Rewrite runtime/include/rt_facts.h from the tables (or --check it); run from the checkout."""
    root = Path(__file__).resolve().parent.parent
    path = root / HEADER_PATH
    text = c_header()
    if argv[1:] == ["--check"]:
        same = path.exists() and path.read_text() == text
        if not same:
            print(f"{path} differs from reactc/facts.py: run python -m reactc.facts", file=sys.stderr)
        return 0 if same else 1
    write_whole(path, text)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
