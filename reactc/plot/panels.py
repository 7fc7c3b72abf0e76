"""The panels of `reactc plot` and the figure they make: the run in the window drawn, the
marks (halt, fault, impact), a band or a curve per column, the world's truth, and the
figure stacking them on one time axis. matplotlib is imported only here, and only when a
figure is drawn."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from ..errors import UsageError
from ..facts import ENDING, GENERIC_OUTCOMES, ROBUSTNESS_PREFIX
from ..run import outcome_line
from .tables import CATEGORIES, WORLD_TOP, WORLD_X, WORLD_Y, Signal, Table

DPI = 100
WIDTH = 11.0          # inches: the time panels
TOP_WIDTH = 5.5       # inches: the view from above, beside them
BAND_HEIGHT = 0.45    # inches: a band row (task, subspace, reaction, a bool column)
CURVE_HEIGHT = 1.1    # inches: a curve panel
MARGIN = 1.1          # inches: the title and the time axis
FAULT_COLOR = "#d62728"
HELD_COLOR, VIOLATED_COLOR, NAN_COLOR = "#d8f0d2", "#f7c9c9", "#c9a0dc"  # a requirement's verdict bands
ROLE_COLORS = {"receptor": "#1f77b4", "virtual": "#9467bd", "effector": "#2ca02c", "value": "#1f77b4",
               "requirement": "#000000"}
HALT_STYLE = {ENDING["HALT_OK"].halt: ("#2ca02c", "halt ok"), ENDING["HALT_ERROR"].halt: ("#ff7f0e", "halt error"),
              ENDING["FAULT"].halt: (FAULT_COLOR, "fault"), ENDING["END"].halt: ("#7f7f7f", "ran out")}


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


def _held(v: float) -> bool:
    return v == v and (v > 0 or (v == 0 and math.copysign(1.0, v) > 0))


def _draw_robustness(signal: Signal) -> Callable:
    """A requirement's robustness at the periods judged: the row of period n judges period n
    less the requirement's horizon (the report says it), so each value is drawn at the time
    of the period it judges. Behind it the verdict: held, violated (a tie: -0), a fault (NaN);
    an infinite robustness (a bool formula) sits at the top or bottom edge; the first
    violation the report names is marked."""
    def draw(ax, run: Run) -> None:
        name = signal.name[len(ROBUSTNESS_PREFIX):]
        info = ((run.report or {}).get("requirements") or {}).get(name) or {}
        period = (run.edges[-1] - run.edges[0]) / max(1, len(run.t))
        late = float(info.get("horizon") or 0) * period
        rows = [(t - late, v) for t, v in zip(run.t, run.trace.numbers[signal.index]) if v is not None]
        finite = [v for _, v in rows if math.isfinite(v)]
        top = max([abs(v) for v in finite] + [0.0]) or 1.0
        for t, v in rows:
            color = NAN_COLOR if v != v else HELD_COLOR if _held(v) else VIOLATED_COLOR
            ax.axvspan(t, t + period, color=color, linewidth=0)
        shown = [(t, max(-1.2 * top, min(1.2 * top, v))) for t, v in rows if v == v]
        if shown:
            ax.plot([t for t, _ in shown], [v for _, v in shown], color=ROLE_COLORS["requirement"],
                    linewidth=1, drawstyle="steps-post")
        ax.axhline(0.0, color="#7f7f7f", linewidth=0.6)
        ax.set_ylim(-1.3 * top, 1.3 * top)
        bad = info.get("first_violation_time")
        if isinstance(bad, (int, float)) and not isinstance(bad, bool):
            ax.axvline(bad, color=FAULT_COLOR, linestyle=":", linewidth=1.2)
            ax.text(bad, 1.25 * top, f" violated at {bad:g} s", color=FAULT_COLOR, fontsize="x-small",
                    va="top", gid="violation")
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
        if s.ty == "robustness":
            out.append(Panel(s.name, s.name, CURVE_HEIGHT, _draw_robustness(s)))
        elif s.ty == "bool":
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
    title = Path(run.trace.path).name
    if run.report is not None and "outcome" in run.report:
        title += ": " + outcome_line(run.report)
    return title
