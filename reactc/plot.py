"""`reactc plot`: one run drawn against time (docs/plot.md).

The trace gives the panels: the task, subspace and reaction of each period as coloured
bands, then one panel per receptor, virtual and effector column (bool columns as 0/1
bands, the others as curves). The report adds the halt and the impact as vertical lines,
and the sim's world trace (--set sim.world_trace=F) adds the gripper against the cylinder:
the finger tips relative to the cylinder against time, and the belt plane seen from above
in the cylinder's frame.

Reading the files needs nothing but the standard library; matplotlib is imported only when
the figure is built, so that the other commands do not pay for it.
"""

from __future__ import annotations

import io
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from .driver import UsageError
from .facts import ENDING, GENERIC_OUTCOMES, TRACE_FIXED_COLUMNS
from .files import write_whole
from .replay import InputError, is_replay_number, read_lines, show_field

FIXED = TRACE_FIXED_COLUMNS
CATEGORIES = ("task", "subspace", "reaction")
# The world trace's columns that the plot reads (runtime/sim/README.md, "World trace").
WORLD_COLUMNS = ("t", "cylinder_x", "cylinder_y", "cylinder_r", "held", "rear_tip_x", "rear_tip_y",
                 "rear_root_x", "rear_root_y", "front_tip_x", "front_tip_y", "front_root_x",
                 "front_root_y", "impact")
WORLD_X, WORLD_Y, WORLD_TOP = "world:x", "world:y", "world:top"
FORMATS = {".png": "png", ".svg": "svg"}

DPI = 100
WIDTH = 11.0          # inches: the time panels
TOP_WIDTH = 5.5       # inches: the view from above, beside them
BAND_HEIGHT = 0.45    # inches: a band row (task, subspace, reaction, a bool column)
CURVE_HEIGHT = 1.1    # inches: a curve panel
MARGIN = 1.1          # inches: the title and the time axis
FAULT_COLOR = "#d62728"
ROLE_COLORS = {"receptor": "#1f77b4", "virtual": "#9467bd", "effector": "#2ca02c", "value": "#1f77b4"}
HALT_STYLE = {ENDING["HALT_OK"].halt: ("#2ca02c", "halt ok"), ENDING["HALT_ERROR"].halt: ("#ff7f0e", "halt error"),
              ENDING["FAULT"].halt: (FAULT_COLOR, "fault"), ENDING["END"].halt: ("#7f7f7f", "ran out")}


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


def read_report(path: str, trace: Table) -> dict:
    try:
        report = json.loads(Path(path).read_bytes())
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    except json.JSONDecodeError as e:
        raise UsageError(f"{path}:{e.lineno}: not a JSON report: {e.msg}") from None
    except UnicodeDecodeError:
        raise UsageError(f"{path}: not a JSON report: not UTF-8 text") from None
    if not isinstance(report, dict):
        raise UsageError(f"{path}: not a JSON report: expected an object of fields")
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
    role: str  # receptor, virtual, effector; value when only the trace was read
    ty: str  # bool (a 0/1 band), int (a step curve), real (a curve)


def classify(trace: Table, controller=None) -> list[Signal]:
    """With the spec's IR the kinds are exact. Without it: the effectors come last in the
    header and a component is `name.comp`, so everything from the first dotted column on is
    an effector (real); before it, a column whose values are all 0 or 1 is taken as a bool,
    one of whole numbers as an int, any other as a real."""
    names = trace.header[len(FIXED):]
    if controller is not None:
        expected = ([r.channel for r in controller.receptors] + [v.name for v in controller.virtual_columns]
                    + controller.effector_columns)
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
    return signals


def load_controller(spec: str, real: str = "double"):
    """The IR of a spec that checks (proven in `real`), for the exact kinds of its trace's columns."""
    from .driver import front_end
    from .lower import lower

    fe = front_end(spec, real)
    fe.report()
    if fe.model is None:
        raise UsageError(f"{spec} has errors (above); fix them or plot without --spec")
    return lower(fe.model, spec, fe.source.text)


# --- the run and its marks --------------------------------------------------------------

@dataclass(frozen=True)
class Mark:
    """A vertical line through every time panel: a halt, a fault, the impact."""

    t: float
    color: str
    style: str
    label: str


@dataclass
class Run:
    trace: Table  # the rows in the window drawn
    signals: list[Signal]
    report: dict | None
    world: Table | None  # its rows are the trace's, one for one
    t: list[float]
    edges: list[float]  # each row's start, then the end of the last period
    last_t: float  # t of the trace's last row, in the window or not: where the run ended


def _rows(table: Table, a: int, b: int) -> Table:
    return Table(table.path, table.header, {k: v[a:b] for k, v in table.texts.items()},
                 {i: v[a:b] for i, v in table.numbers.items()}, b - a)


def parse_window(text: str) -> tuple[float, float]:
    """--time T0:T1 in seconds; either end may be left out."""
    lo, sep, hi = text.partition(":")
    try:
        if not sep:
            raise ValueError
        window = (float(lo) if lo else -math.inf, float(hi) if hi else math.inf)
    except ValueError:
        raise UsageError(f"--time {text}: expected T0:T1 in seconds (either may be left out: 5.7:)") from None
    if math.isnan(window[0]) or math.isnan(window[1]) or window[0] > window[1]:
        raise UsageError(f"--time {text}: T0 must not be after T1")
    return window


def make_run(trace: Table, signals: list[Signal], report: dict | None, world: Table | None,
             window: tuple[float, float] | None = None) -> Run:
    t = trace.column("t")
    steps = sorted(b - a for a, b in zip(t, t[1:]) if b > a)
    period = steps[len(steps) // 2] if steps else 1.0
    last_t = t[-1]
    if window is not None:
        inside = [k for k, v in enumerate(t) if window[0] <= v <= window[1]]
        if not inside:
            raise UsageError(f"--time: no row of {trace.path} lies in [{window[0]:g}, {window[1]:g}] s "
                             f"(its t runs from {t[0]:g} to {t[-1]:g})")
        a, b = inside[0], inside[-1] + 1
        trace, t = _rows(trace, a, b), t[a:b]
        world = _rows(world, a, b) if world is not None else None
    return Run(trace, signals, report, world, t, [*t, t[-1] + period], last_t)


def marks(run: Run) -> list[Mark]:
    """The halt (from the report; a fault also from the trace) and the impact (from the report,
    else the world trace), those in the window drawn."""
    out = []
    faults = [t for t, s in zip(run.t, run.trace.texts["subspace"]) if s == "fault"]
    report = run.report or {}
    halt = report.get("halt")
    if halt in HALT_STYLE:
        color, words = HALT_STYLE[halt]
        detail = report.get("message")
        if not detail and report.get("outcome") not in GENERIC_OUTCOMES:
            detail = report.get("outcome")
        label = f"{words}: {detail}" if isinstance(detail, str) and detail else words
        out.append(Mark(faults[0] if halt == "fault" and faults else run.last_t, color, "-", label))
    elif faults:
        out.append(Mark(faults[0], FAULT_COLOR, "-", "fault"))
    impact = report.get("impact_time")
    if not isinstance(impact, (int, float)) or isinstance(impact, bool):
        impact = None
        if run.world is not None:
            hits = [t for t, i in zip(run.t, run.world.column("impact")) if i == 1]
            impact = hits[0] if hits else None
    if impact is not None:
        out.append(Mark(float(impact), FAULT_COLOR, "--", f"impact at {impact:g} s"))
    return [m for m in out if run.edges[0] <= m.t <= run.edges[-1]]


# --- panels -----------------------------------------------------------------------------

@dataclass
class Panel:
    name: str  # what --only names
    label: str  # the y axis label
    height: float  # inches
    draw: Callable  # draw(ax, run)
    band: bool = False  # a row of bands: no y ticks


def _runs(values: Sequence) -> list[tuple[int, int, object]]:
    """Maximal runs of equal values as (first, past the last, value)."""
    out, start = [], 0
    for i in range(1, len(values) + 1):
        if i == len(values) or values[i] != values[start]:
            out.append((start, i, values[start]))
            start = i
    return out


def _palette() -> list:
    """tab20's dark colours, then its light ones, without the reds kept for faults."""
    import matplotlib

    colors = list(matplotlib.colormaps["tab20"].colors)
    return [c for i, c in enumerate(colors[0::2] + colors[1::2]) if i not in (3, 13)]


def _draw_categories(name: str) -> Callable:
    def draw(ax, run: Run) -> None:
        from matplotlib.patches import Patch

        edges, span = run.edges, run.edges[-1] - run.edges[0]
        palette, colors, handles = _palette(), {}, []
        for a, b, value in _runs(run.trace.texts[name]):
            if value == "":  # a task without a partition, a period without a reaction
                continue
            if value not in colors:
                fault = name == "subspace" and value == "fault"
                colors[value] = FAULT_COLOR if fault else palette[len(handles) % len(palette)]
                handles.append(Patch(color=colors[value], label=value))
            ax.broken_barh([(edges[a], edges[b] - edges[a])], (0, 1), facecolors=colors[value])
            if edges[b] - edges[a] > 0.06 * span:  # wide enough to be named inside
                ax.text((edges[a] + edges[b]) / 2, 0.5, value, ha="center", va="center",
                        fontsize="x-small", clip_on=True)
        if handles:
            ax.legend(handles=handles, loc="center left", bbox_to_anchor=(1.005, 0.5), fontsize="x-small",
                      frameon=False, ncols=max(1, math.ceil(len(handles) / 3)), handlelength=1,
                      columnspacing=0.8, borderaxespad=0)
    return draw


def _draw_bool(signal: Signal) -> Callable:
    def draw(ax, run: Run) -> None:
        values, edges = run.trace.numbers[signal.index], run.edges
        spans = [(edges[a], edges[b] - edges[a]) for a, b, v in _runs(values) if v == 1.0]
        ax.broken_barh(spans, (0, 1), facecolors=ROLE_COLORS[signal.role])
    return draw


def _draw_curve(signal: Signal) -> Callable:
    def draw(ax, run: Run) -> None:
        style = "steps-post" if signal.ty == "int" else "default"
        ax.plot(run.t, run.trace.numbers[signal.index], color=ROLE_COLORS[signal.role], linewidth=1,
                drawstyle=style)
        finite = [v for v in run.trace.numbers[signal.index] if math.isfinite(v)]
        if signal.ty == "int" and finite:
            ax.yaxis.get_major_locator().set_params(integer=True)
            ax.set_ylim(min(finite) - 0.5, max(finite) + 0.5)
    return draw


@dataclass
class Frame:
    """The world trace in the cylinder's frame: each point relative to its center."""

    r: float
    reach: float  # half the width of the view: room for the fingers around the cylinder
    rear_tip: tuple[list[float], list[float]]
    front_tip: tuple[list[float], list[float]]
    rear_root: tuple[list[float], list[float]]
    front_root: tuple[list[float], list[float]]
    held: list[float]


def _frame(world: Table) -> Frame:
    cx, cy = world.column("cylinder_x"), world.column("cylinder_y")

    def relative(part: str) -> tuple[list[float], list[float]]:
        xs, ys = world.column(f"{part}_x"), world.column(f"{part}_y")
        return [x - c for x, c in zip(xs, cx)], [y - c for y, c in zip(ys, cy)]

    r = world.column("cylinder_r")[0]
    tip, root = relative("rear_tip"), relative("rear_root")
    finger = math.hypot(tip[0][0] - root[0][0], tip[1][0] - root[1][0])
    reach = 2.5 * max(r, finger) if math.isfinite(finger) else 5 * r
    return Frame(r, reach, tip, relative("front_tip"), root, relative("front_root"), world.column("held"))


def _shade_held(ax, run: Run, frame: Frame) -> None:
    """A green background while the jaws hold the cylinder."""
    label = "held"
    for a, b, v in _runs(frame.held):
        if v == 1.0:
            ax.axvspan(run.edges[a], run.edges[b], color="#2ca02c", alpha=0.12, linewidth=0, label=label)
            label = None


def _draw_world_axis(axis: int) -> Callable:
    """The finger tips' x (axis 0) or y (axis 1) less the cylinder's, against time."""
    def draw(ax, run: Run) -> None:
        frame = _frame(run.world)
        ax.axhspan(-frame.r, frame.r, color="#7f7f7f", alpha=0.3, linewidth=0, label="cylinder")
        _shade_held(ax, run, frame)
        ax.plot(run.t, frame.rear_tip[axis], color="#1f77b4", linewidth=1, label="rear tip")
        ax.plot(run.t, frame.front_tip[axis], color="#ff7f0e", linewidth=1, label="front tip")
        if axis == 1:
            ax.plot(run.t, frame.rear_root[1], color="#1f77b4", linewidth=0.8, linestyle=":",
                    label="rear root")
        ax.set_ylim(-frame.reach, frame.reach)
        ax.legend(loc="center left", bbox_to_anchor=(1.005, 0.5), fontsize="x-small", frameon=False,
                  borderaxespad=0)
    return draw


def _draw_top(ax, run: Run) -> None:
    """The belt plane from above in the cylinder's frame (the paper's Fig. 1, over time):
    the cylinder's circle, the paths of the finger tips, and the finger bars in the first row
    of each task, in the last row and in the row of the impact."""
    from matplotlib.patches import Circle

    frame = _frame(run.world)
    ax.add_patch(Circle((0, 0), frame.r, color="#7f7f7f", alpha=0.35, linewidth=0, label="cylinder"))
    ax.plot(*frame.rear_tip, color="#1f77b4", linewidth=0.8, label="rear tip path")
    ax.plot(*frame.front_tip, color="#ff7f0e", linewidth=0.8, label="front tip path")
    shades = _palette()
    moments = [(a, str(task), shades[n % len(shades)])
               for n, (a, _, task) in enumerate(_runs(run.trace.texts["task"])[:6])]
    moments.append((run.trace.n_rows - 1, "last row", "black"))
    hits = [k for k, i in enumerate(run.world.column("impact")) if i == 1]
    moments += [(k, "impact", FAULT_COLOR) for k in hits[:1]]  # drawn last: on top
    for k, what, color in moments:
        label = f"{what}, t = {run.t[k]:g} s"
        for tip, root in ((frame.rear_tip, frame.rear_root), (frame.front_tip, frame.front_root)):
            ax.plot([tip[0][k], root[0][k]], [tip[1][k], root[1][k]], color=color, linewidth=2.2,
                    solid_capstyle="round", label=label)
            label = None
    ax.set_aspect("equal")
    ax.set_xlim(-frame.reach, frame.reach)
    ax.set_ylim(-frame.reach, frame.reach)
    ax.set_xlabel("x − cylinder x [m] (along the belt)")
    ax.set_ylabel("y − cylinder y [m] (across)")
    ax.set_title("fingers around the cylinder, seen from above", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize="x-small", frameon=False, ncols=2)


def panels(run: Run) -> list[Panel]:
    """Every panel the run can draw, top to bottom."""
    out = [Panel(name, name, BAND_HEIGHT, _draw_categories(name), band=True) for name in CATEGORIES]
    for s in run.signals:
        if s.ty == "bool":
            out.append(Panel(s.name, s.name, BAND_HEIGHT, _draw_bool(s), band=True))
        else:
            out.append(Panel(s.name, s.name, CURVE_HEIGHT, _draw_curve(s)))
    if run.world is not None:
        out.append(Panel(WORLD_X, "tips x −\ncylinder x [m]", 1.5 * CURVE_HEIGHT, _draw_world_axis(0)))
        out.append(Panel(WORLD_Y, "tips y −\ncylinder y [m]", 1.5 * CURVE_HEIGHT, _draw_world_axis(1)))
        out.append(Panel(WORLD_TOP, "", 0.0, _draw_top))
    return out


def choose(available: list[Panel], only: str | None, run: Run) -> list[Panel]:
    """The panels --only names, in its order; all of them without it."""
    if only is None:
        return available
    by_name = {p.name: p for p in available}
    chosen: list[Panel] = []
    for name in only.split(","):
        if name not in by_name:
            where = run.trace.path + (f" and {run.world.path}" if run.world is not None else "")
            hint = " (the world:* panels need --world W.csv)" if name.startswith("world:") and run.world is None else ""
            listed = ",".join(by_name)
            raise UsageError(f"--only: no panel '{name}' in {where}{hint}; the panels are {listed}")
        if by_name[name] not in chosen:
            chosen.append(by_name[name])
    return chosen


# --- the figure -------------------------------------------------------------------------

def build(run: Run, only: str | None = None):
    """The matplotlib Figure of the run: the chosen time panels stacked on a shared time
    axis, and the view from above to their right. Each panel's Axes has the panel's name
    as its label (ax.get_label())."""
    from matplotlib.figure import Figure
    from matplotlib.transforms import blended_transform_factory

    chosen = choose(panels(run), only, run)
    stack = [p for p in chosen if p.name != WORLD_TOP]
    top = next((p for p in chosen if p.name == WORLD_TOP), None)
    height = MARGIN + sum(p.height for p in stack) if stack else MARGIN
    if top is not None:
        height = max(height, TOP_WIDTH + MARGIN)
    width = (WIDTH if stack else 0.0) + (TOP_WIDTH if top is not None else 0.0)
    fig = Figure(figsize=(width, round(height, 2)), dpi=DPI, layout="constrained")
    left = right = fig
    if stack and top is not None:
        left, right = fig.subfigures(1, 2, width_ratios=[WIDTH, TOP_WIDTH])
    if top is not None:
        ax = right.subplots()
        ax.set_label(top.name)
        top.draw(ax, run)
    if stack:
        axes = left.subplots(len(stack), 1, sharex=True, squeeze=False,
                             height_ratios=[p.height for p in stack])[:, 0]
        lines = marks(run)
        for ax, p in zip(axes, stack):
            ax.set_label(p.name)
            p.draw(ax, run)
            ax.set_ylabel(p.label, rotation=0, ha="right", va="center", fontsize="small")
            if p.band:
                ax.set_ylim(0, 1)
                ax.set_yticks([])
            else:
                ax.grid(True, alpha=0.3)
                ax.tick_params(axis="y", labelsize="x-small")
            for m in lines:
                ax.axvline(m.t, color=m.color, linestyle=m.style, linewidth=1)
        place = blended_transform_factory(axes[0].transData, axes[0].transAxes)
        for m in lines:
            axes[0].text(m.t, 1.08, m.label, transform=place, color=m.color, fontsize="x-small",
                         ha="right" if m.t > (run.edges[0] + run.edges[-1]) / 2 else "left", va="bottom",
                         gid="mark")
        axes[-1].set_xlim(run.edges[0], run.edges[-1])
        axes[-1].set_xlabel("t [s]")
    fig.suptitle(_title(run), fontsize="medium")
    return fig


def _title(run: Run) -> str:
    from .cli import outcome_line

    title = Path(run.trace.path).name
    if run.report is not None and "outcome" in run.report:
        title += ": " + outcome_line(run.report)
    return title


def figure(trace: str, report: str | None = None, world: str | None = None, spec: str | None = None,
           only: str | None = None, window: str | None = None, real: str = "double"):
    """Read the files and build the figure; UsageError for anything wrong with them."""
    span = parse_window(window) if window is not None else None
    table = read_trace(trace)
    controller = load_controller(spec, real) if spec is not None else None
    signals = classify(table, controller)
    run = make_run(table, signals, read_report(report, table) if report is not None else None,
                   read_world(world, table) if world is not None else None, span)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        raise UsageError("plot needs matplotlib (pip install matplotlib)") from None
    return build(run, only)


def image_format(output: str) -> str:
    fmt = FORMATS.get(Path(output).suffix.lower())
    if fmt is None:
        raise UsageError(f"-o {output}: the image is written as .png or .svg, named by its suffix")
    return fmt


def render(fig, fmt: str) -> bytes:
    """The figure's bytes, the same on every run (no date or software in the metadata)."""
    import matplotlib

    buf = io.BytesIO()
    metadata = {"Software": None} if fmt == "png" else {"Date": None, "Creator": None}
    with matplotlib.rc_context({"svg.hashsalt": "reactc-plot"}):
        fig.savefig(buf, format=fmt, dpi=DPI, metadata=metadata)
    return buf.getvalue() if fmt == "png" else _stable_clip_ids(buf.getvalue())


_CLIP_ID = re.compile(rb'(id="|url\(#)(p[0-9a-f]{10})\b')


def _stable_clip_ids(svg: bytes) -> bytes:
    """matplotlib's SVG names a clip path by a hash that includes the id() of a Python
    object, which differs from run to run; number the clip paths in order of appearance."""
    names: dict[bytes, bytes] = {}

    def rename(m: re.Match) -> bytes:
        name = names.setdefault(m.group(2), b"clip%d" % len(names))
        return m.group(1) + name

    return _CLIP_ID.sub(rename, svg)


def plot(trace: str, output: str, report: str | None = None, world: str | None = None,
         spec: str | None = None, only: str | None = None, window: str | None = None,
         real: str = "double") -> None:
    """`reactc plot`: every input is read and checked before anything is written."""
    fmt = image_format(output)
    fig = figure(trace, report, world, spec, only, window, real)
    write_whole(output, render(fig, fmt))
