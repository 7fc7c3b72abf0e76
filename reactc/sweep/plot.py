"""sweep.png: success and impact rate against the first varied key, the 95 % Wilson
interval as a band, one line per spec (and per value of any other grid key)."""

from __future__ import annotations

import io
from itertools import cycle

from .plan import Plan


def _groups(summary: dict, plan: Plan) -> dict[str, list[dict]]:
    """Points by line: the spec, and the values of the grid keys other than the x key."""
    x_key = plan.varies[0].key if plan.varies else None
    others = [v.key for v in plan.varies[1:] if v.n is not None]
    groups: dict[str, list[dict]] = {}
    for pt in summary["points"]:
        label = pt["spec"]
        if others:
            label += " (" + ", ".join(f"{k}={pt['values'][k]:g}" for k in others) + ")"
        groups.setdefault(label, []).append(pt)
    if x_key is not None:
        for pts in groups.values():
            pts.sort(key=lambda pt: pt["values"][x_key])
    return groups


def sweep_png(summary: dict, plan: Plan) -> bytes | None:
    """The figure as PNG bytes; None (with a note on stderr) without matplotlib."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        import sys

        print("reactc: matplotlib is not installed; sweep.png not drawn", file=sys.stderr)
        return None
    x_key = plan.varies[0].key if plan.varies else None
    sampled = bool(plan.varies) and plan.varies[0].n is None
    groups = _groups(summary, plan)
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True, constrained_layout=True)
    colors = cycle(plt.rcParams["axes.prop_cycle"].by_key()["color"])
    for label, pts in groups.items():
        color = next(colors)
        for ax, what in zip(axes, ("success", "impact")):
            if x_key is None:
                xs = [list(groups).index(label)]
            else:
                xs = [pt["values"][x_key] for pt in pts]
            ys = [pt[what]["rate"] for pt in pts]
            lo = [pt[what]["low"] for pt in pts]
            hi = [pt[what]["high"] for pt in pts]
            if x_key is None or sampled or len(xs) == 1:
                ax.errorbar(xs, ys, yerr=[[y - a for y, a in zip(ys, lo)], [b - y for y, b in zip(ys, hi)]],
                            fmt="o", color=color, capsize=3, label=label, markersize=4)
            else:
                ax.plot(xs, ys, "-o", color=color, label=label, markersize=3)
                ax.fill_between(xs, lo, hi, color=color, alpha=0.2, linewidth=0)
    runs = summary["runs"]
    axes[0].set_ylabel("success rate")
    axes[1].set_ylabel("impact rate")
    for ax in axes:
        ax.set_ylim(-0.02, 1.02)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small", loc="best")
    if x_key is None:
        axes[1].set_xticks(range(len(groups)), list(groups))
    else:
        axes[1].set_xlabel(x_key + (" (sampled)" if sampled else ""))
    success = "/".join(summary["success_outcomes"])
    axes[0].set_title(f"{success}: {runs} episodes per point, 95 % Wilson interval shaded", fontsize="medium")
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
