"""Pictures of a partition, where one can be drawn exactly:

- one real reading compared with constants: the interval bar of each subspace, from the
  checker's own interval sets, each end drawn closed (filled) or open (hollow);
- a small finite domain (bools, bits, int ranges): the truth table, a row per reading;
- two readings: a 2-D map of which subspace holds, each cell classified by the predicates
  compiled as the checker compiles them, over the declared ranges.

Where the partition is broken, readings in no subspace or in several are red, and the
checker's witness is marked: the picture of its diagnostic. Everything is read from the
checker's Proof (checks/proof.py): its sets, its witnesses, and its classification of a
reading in the interpreter's arithmetic. matplotlib is imported here only, by
`reactc graph` and `reactc report`."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .. import ast as A
from ..checks import intervals as iv
from ..checks.model import Model
from ..checks.proof import Proof, TaskProof
from ..checks.readings import Reading
from ..checks.walk import subexprs
from ..expr.consteval import ConstError, NotConstant, evaluate

TABLE_LIMIT = 64  # rows of a truth table
GRID = 160        # cells per axis of a 2-D map
RED = "#d1242f"


@dataclass
class Drawing:
    """A partition's picture, or why there is none."""
    task: str
    kind: str  # intervals | table | grid | none
    reason: str = ""
    figure: object = None
    broken: bool = False
    witnesses: list[str] = field(default_factory=list)
    bad: list = field(default_factory=list)  # intervals: red pieces; table: red rows' readings
    marks: list[dict] = field(default_factory=list)  # the witnesses, as readings
    cells: tuple | None = None  # grid: (xs, ys, subspace index per cell, index meaning red)


def _rules(part: A.Partition) -> tuple[list[A.Subspace], list[A.Subspace], A.Subspace | None]:
    rules = list(part.subspaces)
    subs = [s for s in rules if not s.is_otherwise]
    return rules, subs, next((s for s in rules if s.is_otherwise), None)


def _constants(model: Model, preds: list[A.Expr]) -> list[float]:
    out = []
    for p in preds:
        for x in subexprs(p):
            try:
                v = evaluate(x, model.constant)
            except (NotConstant, ConstError):
                continue
            if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v):
                out.append(float(v))
    return out


def _axis(model: Model, reading: Reading, preds: list[A.Expr]) -> tuple[float, float]:
    """The declared range, else the constants the predicates compare with, widened."""
    if reading.ty.lo is not None and reading.ty.hi is not None:
        return float(reading.ty.lo), float(reading.ty.hi)
    cs = _constants(model, preds) or [0.0]
    lo, hi = min(cs), max(cs)
    pad = max(1.0, (hi - lo) * 0.25)
    return lo - pad, hi + pad


# Subspace colours: tab10 without its red (red means a gap or an overlap) and its grey.
_PALETTE = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf",
            "#aec7e8", "#ffbb78", "#98df8a", "#c5b0d5", "#c49c94", "#f7b6d2", "#dbdb8d", "#9edae5"]


def _colors(n: int) -> list[str]:
    return [_PALETTE[i % len(_PALETTE)] for i in range(n)]


def _name(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


def draw_partition(model: Model, proof: Proof, task: A.Task) -> Drawing:
    """The picture of the task's partition, from its proof."""
    tp = proof.tasks.get(task.name)
    if tp is None:
        return Drawing(task.name, "none", "it has no partition")
    if tp.refusal is not None:
        return Drawing(task.name, "none", tp.refusal)
    rules, subs, otherwise = _rules(task.partitions[0])
    if not tp.readings:
        return Drawing(task.name, "none", "its predicates read nothing")
    if tp.method == "intervals" and tp.sets is not None:
        return _interval_bar(model, tp, task, rules, subs, otherwise)
    finite = all(r.finite for r in tp.readings.values())
    if finite and math.prod(r.size for r in tp.readings.values()) <= TABLE_LIMIT:
        return _truth_table(model, tp, task, rules, otherwise)
    if len(tp.readings) == 2 and not any(r.previous for r in tp.readings.values()):
        return _grid(model, tp, task, rules, subs, otherwise)
    return Drawing(task.name, "none", f"it reads {len(tp.readings)} readings ({', '.join(tp.readings)}); "
                   "a map is drawn for one real reading, two readings, or a small finite domain")


def _marks(tp: TaskProof, otherwise) -> list[dict]:
    """The proof's witnesses: its overlaps, and its gap where no otherwise takes it."""
    return [w.values for w in tp.overlaps.values()] + (
        [tp.gap.values] if tp.gap is not None and otherwise is None else [])


def _interval_bar(model, tp: TaskProof, task, rules, subs, otherwise) -> Drawing:
    import matplotlib.pyplot as plt

    key = tp.reading
    reading = tp.readings[key]
    sets = tp.sets
    lo, hi = _axis(model, reading, [s.pred for s in subs])
    ends = [p.lo for s in sets for p in s] + [p.hi for s in sets for p in s]
    finite_ends = [x for x in ends if math.isfinite(x)]
    if reading.ty.lo is None and finite_ends:
        span = max(finite_ends) - min(finite_ends) or 1.0
        lo, hi = min(finite_ends) - 0.25 * span, max(finite_ends) + 0.25 * span
    rows = [(s, sets[rules.index(s)]) for s in subs]
    if otherwise is not None:
        rows.append((otherwise, sets[rules.index(otherwise)]))
    colors = _colors(len(rows))
    fig, ax = plt.subplots(figsize=(8, 0.6 + 0.45 * (len(rows) + 1)), constrained_layout=True)

    def clip(x: float) -> float:
        return min(max(x, lo), hi)

    for k, (s, pieces) in enumerate(rows):
        y = len(rows) - k
        for p in pieces:
            a, b = clip(p.lo), clip(p.hi)
            ax.plot([a, b], [y, y], color=colors[k], linewidth=6, solid_capstyle="butt")
            for x, is_open, inf in ((p.lo, p.lo_open, math.isinf(p.lo)), (p.hi, p.hi_open, math.isinf(p.hi))):
                if not inf and lo <= x <= hi:
                    ax.plot([x], [y], "o", markersize=7, markeredgecolor=colors[k], markeredgewidth=1.5,
                            markerfacecolor="white" if is_open else colors[k], zorder=3)
    # readings in no subspace (without otherwise) and in several: the row below, in red;
    # only where a machine number lies (the proof's uncovered pieces, the sets' overlaps)
    bad: list[iv.Piece] = [] if otherwise is not None else list(tp.uncovered or [])
    bad += iv.overlaps([sets[rules.index(s)] for s in subs], tp.real)
    witnesses = []
    for p in bad:
        a, b = clip(p.lo), clip(p.hi)
        ax.plot([a, b], [0, 0], color=RED, linewidth=6, solid_capstyle="butt")
        if a == b:
            ax.plot([a], [0], "o", color=RED, markersize=7)
    marks = [{key: float(w[key])} for w in _marks(tp, otherwise)]
    for w in marks:
        x = w[key]
        ax.plot([clip(x)], [0], "x", color="black", markersize=10, markeredgewidth=2, zorder=4)
        ax.annotate(f"witness {key} = {x:g}", (clip(x), 0), textcoords="offset points", xytext=(6, -14),
                    fontsize=8)
        witnesses.append(f"{key} = {x:g}")
    labels = [f"{_name(s)} ({'otherwise' if s.is_otherwise else _target(s)})" for s, _ in rows]
    ax.set_yticks([len(rows) - k for k in range(len(rows))] + ([0] if bad else []),
                  labels + (["gap / overlap"] if bad else []))
    ax.set_ylim(-0.7 if bad else 0.3, len(rows) + 0.7)
    ax.set_xlim(lo - (hi - lo) * 0.02, hi + (hi - lo) * 0.02)
    ax.set_xlabel(key + (f"  (declared [{reading.ty.lo:g}, {reading.ty.hi:g}])" if reading.ty.lo is not None else ""))
    ax.set_title(f"task {task.name}: partition over {key} (filled end: closed, hollow: open)", fontsize=9)
    ax.grid(True, axis="x", alpha=0.3)
    return Drawing(task.name, "intervals", figure=fig, broken=bool(bad), witnesses=witnesses, bad=bad, marks=marks)


def _target(s: A.Subspace) -> str:
    t = s.target
    if t.is_continue:
        return "continue"
    if t.reaction is not None:
        return t.reaction.name
    return f"halt {t.halt.kind}" if t.halt is not None else "?"


def _show(model: Model, r: Reading, v) -> str:
    if r.ty.kind == "bool":
        return "1" if v else "0"
    bits = model.bits_definition(r.name)
    if bits is not None:
        return f"0b{int(v):0{len(bits.args)}b}"
    return str(v)


def _truth_table(model, tp: TaskProof, task, rules, otherwise) -> Drawing:
    import itertools

    import matplotlib.pyplot as plt

    keys = list(tp.readings)
    cells, colors, broken, witnesses, bad = [], [], False, [], []
    palette = dict(zip([_name(s) for s in rules], _colors(len(rules))))
    for combo in itertools.product(*(r.values(tp.real) for r in tp.readings.values())):
        values = dict(zip(keys, combo))
        held = tp.holding(values)
        names = [_name(rules[i]) for i in held] if held is not None else []
        if held is None:
            text, color = "(fault)", "#eeeeee"
        elif len(held) == 1:
            text, color = names[0], palette[names[0]]
        else:
            text = "none: a gap" if not held else "overlap: " + ", ".join(names)
            color, broken = RED, True
            bad.append(values)
            witnesses.append(", ".join(f"{k} = {_show(model, tp.readings[k], v)}" for k, v in zip(keys, combo)))
        cells.append([_show(model, tp.readings[k], v) for k, v in zip(keys, combo)] + [text])
        colors.append(["white"] * len(keys) + [color])
    fig, ax = plt.subplots(figsize=(1.4 * (len(keys) + 2), 0.35 * (len(cells) + 2)), constrained_layout=True)
    ax.axis("off")
    table = ax.table(cellText=cells, cellColours=colors, colLabels=[*keys, "subspace"], loc="center",
                     cellLoc="center")
    table.scale(1, 1.2)
    ax.set_title(f"task {task.name}: partition, every reading", fontsize=9)
    return Drawing(task.name, "table", figure=fig, broken=broken, witnesses=witnesses, bad=bad)


def _grid(model, tp: TaskProof, task, rules, subs, otherwise) -> Drawing:
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import ListedColormap

    (kx, rx), (ky, ry) = tp.readings.items()
    preds = [s.pred for s in subs]
    axes = []
    for r in (rx, ry):
        if r.ty.kind == "bool":
            axes.append(np.array([0.0, 1.0]))
        elif r.finite and r.size <= GRID:
            axes.append(np.array([float(v) for v in r.values(tp.real)]))
        else:
            lo, hi = _axis(model, r, preds)
            axes.append(np.linspace(lo, hi, GRID))
    witnesses, witness_marks = [], []
    marks = _marks(tp, otherwise)
    for w in marks:  # the witness is a cell of the map, exactly
        for k, (key, r) in enumerate(((kx, rx), (ky, ry))):
            if r.ty.kind == "real" and math.isfinite(float(w[key])):
                axes[k] = np.unique(np.append(axes[k], float(w[key])))
    xs, ys = axes
    n = len(rules)
    index = np.zeros((len(ys), len(xs)), dtype=int)
    broken = False

    def value(r: Reading, x: float):
        if r.ty.kind == "bool":
            return bool(x)
        return int(x) if r.ty.kind == "int" else float(x)

    for a, y in enumerate(ys):
        for b, x in enumerate(xs):
            held = tp.holding({kx: value(rx, x), ky: value(ry, y)})
            if held is None:
                index[a, b] = n + 1  # a fault reading
            elif len(held) == 1:
                index[a, b] = held[0]
            else:
                index[a, b] = n
                broken = True
    cmap = ListedColormap([*_colors(n), RED, "#eeeeee"])
    fig, ax = plt.subplots(figsize=(6.5, 5), constrained_layout=True)
    ax.pcolormesh(xs, ys, index, cmap=cmap, vmin=-0.5, vmax=n + 1.5, shading="nearest", rasterized=True)
    handles = [plt.Rectangle((0, 0), 1, 1, color=c) for c in _colors(n)]
    labels = [f"{_name(s)} ({'otherwise' if s.is_otherwise else _target(s)})" for s in rules]
    if broken:
        handles.append(plt.Rectangle((0, 0), 1, 1, color=RED))
        labels.append("gap / overlap")
    for w in marks:
        x, y = float(w[kx]), float(w[ky])
        witness_marks.append({kx: x, ky: y})
        ax.plot([x], [y], "x", color="black", markersize=10, markeredgewidth=2)
        ax.annotate("witness", (x, y), textcoords="offset points", xytext=(6, 6), fontsize=8)
        witnesses.append(f"{kx} = {x:g}, {ky} = {y:g}")
    ax.legend(handles, labels, fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1))
    ax.set_xlabel(kx)
    ax.set_ylabel(ky)
    if rx.ty.kind == "bool":
        ax.set_xticks([0, 1], ["false", "true"])
    if ry.ty.kind == "bool":
        ax.set_yticks([0, 1], ["false", "true"])
    ax.set_title(f"task {task.name}: which subspace holds", fontsize=9)
    return Drawing(task.name, "grid", figure=fig, broken=broken, witnesses=witnesses,
                   cells=(xs, ys, index, n), marks=witness_marks)
