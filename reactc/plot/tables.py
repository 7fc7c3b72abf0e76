"""Reading what `reactc plot` draws: a trace, a world trace and a report, each checked
against the others (the same run), and what each column of the trace is."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from ..compilation import Compilation, Options
from ..errors import UsageError
from ..facts import ROBUSTNESS_PREFIX, TRACE_FIXED_COLUMNS
from ..replay import InputError, is_replay_number, read_lines, show_field
from ..run import load_report

FIXED = TRACE_FIXED_COLUMNS
CATEGORIES = ("task", "subspace", "reaction")
# The world trace's columns that the plot reads (runtime/sim/README.md, "World trace").
WORLD_COLUMNS = ("t", "cylinder_x", "cylinder_y", "cylinder_r", "held", "rear_tip_x", "rear_tip_y",
                 "rear_root_x", "rear_root_y", "front_tip_x", "front_tip_y", "front_root_x",
                 "front_root_y", "impact")
WORLD_X, WORLD_Y, WORLD_TOP = "world:x", "world:y", "world:top"

# --- reading ----------------------------------------------------------------------------

@dataclass
class Table:
    """A CSV in the trace's format: the header, the text columns, the numbers of the rest."""

    path: str
    header: list[str]
    texts: dict[str, list[str]]
    numbers: dict[int, list[float]]  # by header position
    n_rows: int

    def column(self, name: str) -> list[float]:
        return self.numbers[self.header.index(name)]


def _utf8(latin1: str) -> str:
    """A field read byte for byte (read_lines) as the UTF-8 text it was written as."""
    return latin1.encode("latin-1").decode("utf-8", errors="replace")


def read_table(path: str, what: str, required: Sequence[str], text_columns: Sequence[str] = ()) -> Table:
    """Read a CSV of the trace's kind, or raise UsageError naming the file and line. Every
    column but `text_columns` must hold numbers in the replay syntax (docs/replay-input.md)."""
    try:
        with open(path, "rb") as f:
            return _read_table(f, path, what, required, text_columns)
    except InputError as e:
        raise UsageError(f"{e}; expected {what}") from None
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None


def _read_table(f, path: str, what: str, required: Sequence[str], text_columns: Sequence[str]) -> Table:
    lines = read_lines(f, path)
    first = next(lines, None)
    if first is None or first[1] == "":
        raise UsageError(f"{path}:1: no header line; expected {what}")
    header = [_utf8(name) for name in first[1].split(",")]
    missing = [name for name in required if name not in header]
    if missing:
        listed = ", ".join(f"'{m}'" for m in missing)
        raise UsageError(f"{path}:1: not {what}: the header has no column{'s' if len(missing) > 1 else ''} {listed}")
    text_at = {header.index(name): name for name in text_columns}
    texts: dict[str, list[str]] = {name: [] for name in text_columns}
    numbers: dict[int, list[float]] = {i: [] for i in range(len(header)) if i not in text_at}
    n_rows, blank = 0, 0
    for number, line in lines:
        if line == "":
            blank = blank or number
            continue
        if blank:
            raise UsageError(f"{path}:{blank}: blank line inside the file")
        fields = line.split(",")
        if len(fields) != len(header):
            raise UsageError(f"{path}:{number}: row has {len(fields)} fields, the header has {len(header)}")
        for i, text in enumerate(fields):
            if i in text_at:
                texts[text_at[i]].append(_utf8(text))
            elif is_replay_number(text):
                numbers[i].append(float(text))
            elif text == "" and header[i].startswith(ROBUSTNESS_PREFIX):
                numbers[i].append(None)  # a requirement that judged no period in this row
            else:
                raise UsageError(f"{path}:{number}: column '{header[i]}': '{show_field(text)}' is not a number")
        n_rows += 1
    if n_rows == 0:
        raise UsageError(f"{path}: no rows to plot, only a header")
    return Table(path, header, texts, numbers, n_rows)


def read_trace(path: str) -> Table:
    trace = read_table(path, f"a trace CSV ({','.join(FIXED)}, then the values)", FIXED, CATEGORIES)
    for t in trace.column("t"):
        if not math.isfinite(t):
            raise UsageError(f"{path}: column 't' holds '{t}'; a trace's times are finite")
    return trace


def read_world(path: str, trace: Table) -> Table:
    """The world trace of the same run as `trace`: one row per period, on the same clock."""
    world = read_table(path, "a world trace CSV (--set sim.world_trace=F)", WORLD_COLUMNS)
    if world.n_rows != trace.n_rows:
        raise UsageError(f"{path}: {world.n_rows} rows, but {trace.path} has {trace.n_rows}; "
                         "a world trace and its trace come from the same run")
    for k, (a, b) in enumerate(zip(world.column("t"), trace.column("t"))):
        if a != b:
            raise UsageError(f"{path}:{k + 2}: t = {a:g} where {trace.path} has {b:g}; "
                             "a world trace and its trace come from the same run")
    return world


def report_of(path: str, trace: Table) -> dict:
    """The run's report (run.load_report), which must count the trace's periods."""
    report = load_report(path)
    cycles = report.get("cycles")
    if type(cycles) is int and cycles != trace.n_rows:
        raise UsageError(f"{path}: the report counts {cycles} periods, but {trace.path} has "
                         f"{trace.n_rows} rows; a report and its trace come from the same run")
    return report


# --- what the columns are ---------------------------------------------------------------

@dataclass(frozen=True)
class Signal:
    """One value column of the trace: what it is and how it is drawn."""

    name: str
    index: int  # position in the header
    role: str  # receptor, virtual, effector, requirement; value when only the trace was read
    ty: str  # bool (a 0/1 band), int (a step curve), real (a curve), robustness (rob.NAME)


def classify(trace: Table, controller=None) -> list[Signal]:
    """With the spec's IR the kinds are exact. Without it: the effectors come last in the
    header and a component is `name.comp`, so everything from the first dotted column on is
    an effector (real); before it, a column whose values are all 0 or 1 is taken as a bool,
    one of whole numbers as an int, any other as a real."""
    names = trace.header[len(FIXED):]
    judged = [n for n in names if n.startswith(ROBUSTNESS_PREFIX)]  # the requirements, last
    names = names[:len(names) - len(judged)] if names[len(names) - len(judged):] == judged else names
    if controller is not None:
        expected = ([r.channel for r in controller.receptors] + [v.name for v in controller.virtual_columns]
                    + controller.effector_columns)
        judged_expected = [ROBUSTNESS_PREFIX + r.name for r in controller.monitors.requirements]
        if judged[:len(judged_expected)] != judged_expected:
            expected += judged_expected  # said in the error below
        if trace.header[:len(FIXED)] != list(FIXED) or names != expected:
            raise UsageError(f"{trace.path}:1: not a trace of controller '{controller.name}': its columns "
                             f"should be {','.join([*FIXED, *expected])}")
        kinds = ([("receptor", r.ty) for r in controller.receptors]
                 + [("virtual", v.ty) for v in controller.virtual_columns]
                 + [("effector", "real")] * len(controller.effector_columns))
    else:
        first_dotted = next((i for i, n in enumerate(names) if "." in n), len(names))
        kinds = []
        for i in range(len(names)):
            values = trace.numbers[len(FIXED) + i]
            if i >= first_dotted:
                kinds.append(("effector", "real"))
            elif all(v in (0.0, 1.0) for v in values):
                kinds.append(("value", "bool"))
            elif all(math.isfinite(v) and v == int(v) for v in values):
                kinds.append(("value", "int"))
            else:
                kinds.append(("value", "real"))
    signals = []
    for k, (name, (role, ty)) in enumerate(zip(names, kinds)):
        index = len(FIXED) + k
        if ty == "bool" and not all(v in (0.0, 1.0) for v in trace.numbers[index]):
            ty = "int"  # a reading outside the domain (a fault) is drawn as it was read
        signals.append(Signal(name, index, role, ty))
    start = len(FIXED) + len(names)
    signals += [Signal(name, start + k, "requirement", "robustness") for k, name in enumerate(judged)]
    return signals


def load_controller(spec: str, real: str = "double"):
    """The IR of a spec that checks (proven in `real`), for the exact kinds of its trace's columns."""
    comp = Compilation.of(spec, Options(real=real))
    if not comp.ok:
        raise UsageError(f"{spec} has errors (above); fix them or plot without --spec")
    return comp.ir
