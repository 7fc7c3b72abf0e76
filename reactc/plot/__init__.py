"""`reactc plot`: one run drawn against time (docs/plot.md).

The trace gives the panels: the task, subspace and reaction of each period as coloured
bands, then one panel per receptor, virtual and effector column (bool columns as 0/1
bands, the others as curves). The report adds the halt and the impact as vertical lines,
and the sim's world trace (--set sim.world_trace=F) adds the gripper against the cylinder:
the finger tips relative to the cylinder against time, and the belt plane seen from above
in the cylinder's frame.

Reading the files (tables.py) needs nothing but the standard library; matplotlib is
imported only when the figure is built (panels.py), so that the other commands do not pay
for it.
"""

from __future__ import annotations

import io
import re
from pathlib import Path

from ..errors import UsageError
from ..files import write_whole
from .panels import DPI, build, make_run, parse_window
from .tables import classify, load_controller, read_trace, read_world, report_of

__all__ = ["classify", "figure", "image_format", "plot", "read_trace", "render"]

FORMATS = {".png": "png", ".svg": "svg"}


def figure(trace: str, report: str | None = None, world: str | None = None, spec: str | None = None,
           only: str | None = None, window: str | None = None, real: str = "double"):
    """Read the files and build the figure; UsageError for anything wrong with them."""
    span = parse_window(window) if window is not None else None
    table = read_trace(trace)
    controller = load_controller(spec, real) if spec is not None else None
    signals = classify(table, controller)
    run = make_run(table, signals, report_of(report, table) if report is not None else None,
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
