"""`reactc report`: one self-contained HTML page about a spec and a run of it in the sim:
the spec with its check result, the task graph and partition maps, the run's outcome, the
trace plot and the world picture. Everything is inline (SVG, PNG as data: URIs), and the
page's Content-Security-Policy forbids loading anything, so it opens the same offline.
Every text that comes from the spec, a path or a run goes through html.escape."""

from __future__ import annotations

import base64
import html
import io
import re
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .. import __version__, plot
from ..compilation import Compilation
from ..diagnostics import Diagnostics, render_all
from ..driver import FrontEnd
from ..errors import UsageError
from ..facts import EXIT
from ..files import write_whole
from ..parser import parse
from ..run import Invocation, load_report, outcome_line
from .graph import task_graph
from .maps import draw_partition
from .render import render_dot

CSP = "default-src 'none'; img-src data:; style-src 'unsafe-inline'"

STYLE = """
body { font-family: Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1100px; color: #1f2328; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; border-bottom: 1px solid #d0d7de; padding-bottom: .2em; }
pre { background: #f6f8fa; padding: .8em; overflow-x: auto; font-size: 12px; line-height: 1.35; }
.ok { color: #1a7f37; } .bad { color: #cf222e; }
table.facts td { padding: 2px 12px 2px 0; vertical-align: top; }
.figure { margin: 1em 0; } .figure svg, .figure img { max-width: 100%; height: auto; }
.ln { color: #8c959f; user-select: none; }
"""


@dataclass
class Section:
    title: str
    body: str


@dataclass
class Page:
    title: str
    sections: list[Section] = field(default_factory=list)

    def add(self, title: str, body: str) -> None:
        self.sections.append(Section(title, body))

    def html(self) -> str:
        parts = ["<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
                 f'<meta http-equiv="Content-Security-Policy" content="{CSP}">',
                 f"<title>{html.escape(self.title)}</title><style>{STYLE}</style></head><body>",
                 f"<h1>{html.escape(self.title)}</h1>"]
        for s in self.sections:
            parts.append(f"<h2>{html.escape(s.title)}</h2>\n{s.body}")
        parts.append(f"<p><small>reactc {html.escape(__version__)}</small></p></body></html>\n")
        return "\n".join(parts)


def inline_svg(svg: str) -> str:
    """An SVG document as an element of the page: no XML prolog, DOCTYPE or comments."""
    svg = re.sub(r"<\?xml[^>]*\?>", "", svg)
    svg = re.sub(r"<!DOCTYPE[^>]*>", "", svg)
    svg = re.sub(r"<!--.*?-->", "", svg, flags=re.S)
    return f'<div class="figure">{svg.strip()}</div>'


def png_img(data: bytes, alt: str) -> str:
    return (f'<div class="figure"><img alt="{html.escape(alt)}" '
            f'src="data:image/png;base64,{base64.b64encode(data).decode()}"></div>')


def source_listing(fe: FrontEnd) -> str:
    lines = fe.source.text.splitlines()
    width = len(str(len(lines)))
    body = "\n".join(f'<span class="ln">{i + 1:>{width}}</span>  {html.escape(t)}' for i, t in enumerate(lines))
    return f"<pre>{body}</pre>"


def diagnostics_text(fe: FrontEnd) -> str:
    return render_all(fe.source, fe.diags) if fe.diags.items else ""


def facts_table(rows: list[tuple[str, str]]) -> str:
    cells = "".join(f"<tr><td><b>{html.escape(k)}</b></td><td>{html.escape(v)}</td></tr>" for k, v in rows)
    return f'<table class="facts">{cells}</table>'


def figure_svg(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    plt.close(fig)
    return inline_svg(buf.getvalue())


def figure_png(fig, alt: str) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, metadata={"Software": None})
    plt.close(fig)
    return png_img(buf.getvalue(), alt)


def spec_sections(page: Page, fe: FrontEnd) -> None:
    """The spec, its check result, the graph and the partition maps."""
    diags = diagnostics_text(fe)
    if fe.model is not None:
        n = len(fe.model.spec.tasks)
        verdict = (f'<p class="ok">{html.escape(fe.path)}: checks clean ({n} task{"s" if n != 1 else ""}'
                   f'{", with warnings" if diags else ""}): every partition is proven disjoint and complete.</p>')
    else:
        verdict = f'<p class="bad">{html.escape(fe.path)}: the spec has errors.</p>'
    page.add("Check", verdict + (f"<pre>{html.escape(diags)}</pre>" if diags else ""))
    spec = fe.model.spec if fe.model is not None else parse(fe.source, Diagnostics())
    if spec is not None:
        dot = task_graph(spec, fe.source)
        try:
            graph = inline_svg(render_dot(dot, "svg").decode())
        except Exception as e:  # no Graphviz: the DOT text, and why  # noqa: BLE001
            graph = f"<p>{html.escape(str(e))}</p><pre>{html.escape(dot)}</pre>"
        page.add("Task graph", graph)
        maps = []
        for task in spec.tasks if fe.proof is not None else ():
            if not task.partitions:
                continue
            d = draw_partition(fe.checked, fe.proof, task)
            if d.figure is None:
                maps.append(f"<p>task {html.escape(task.name)}: no map ({html.escape(d.reason)})</p>")
            else:
                maps.append(figure_svg(d.figure))
        if maps:
            page.add("Partitions", "\n".join(maps))
    page.add("Spec", source_listing(fe))


@dataclass
class RunFiles:
    trace: Path
    report: Path
    world: Path | None
    code: int
    stderr: str


def run_in_sim(fe: FrontEnd, scenario: str | None, sets: list[str], where: Path, world: bool) -> RunFiles:
    binary, _ = Compilation(fe).binary
    trace, report = where / "trace.csv", where / "report.json"
    world_path = where / "world.csv" if world else None
    inv = Invocation(scenario=scenario, trace=str(trace), report=str(report),
                     world=str(world_path) if world_path is not None else None, sets=tuple(sets))
    done = subprocess.run(inv.argv(binary), capture_output=True, text=True)
    return RunFiles(trace, report, world_path, done.returncode, done.stderr)


def run_sections(page: Page, fe: FrontEnd, scenario: str | None, sets: list[str]) -> int:
    """Run the spec in the sim and add the outcome, the trace plot and the world picture;
    the binary's exit code."""
    with tempfile.TemporaryDirectory(prefix="reactc-report-") as tmp:
        files = run_in_sim(fe, scenario, sets, Path(tmp), world=True)
        if files.code == EXIT["USAGE"] or not files.report.exists():
            raise UsageError(f"the run failed:\n{files.stderr.strip()}")
        report = load_report(files.report)
        rows = [("outcome", outcome_line(report).removeprefix("outcome: ")),
                ("scenario", scenario or "(the sim's defaults)"),
                ("--set", " ".join(sets) or "(none)"),
                ("exit code", str(files.code)),
                ("halt", str(report.get("halt"))),
                ("cycles", str(report.get("cycles")))]
        if report.get("impact_time") is not None:
            rows.append(("impact at", f"{report['impact_time']} s"))
        summary = [ln for ln in files.stderr.splitlines() if ln.strip()]
        page.add("Run in the simulator", facts_table(rows) +
                 (f"<pre>{html.escape(chr(10).join(summary))}</pre>" if summary else ""))
        if report.get("requirements"):
            page.add("Requirements", requirements_table(report["requirements"]))
        plots = _plots(fe, files)
        if plots:
            page.add("What happened", "\n".join(plots))
    return files.code


def requirements_table(requirements: dict) -> str:
    """Each requirement as the run judged it: its verdict, its robustness (by how much it
    held or failed), where it first failed, and its formula."""
    head = "<tr><th>requirement</th><th>verdict</th><th>robustness</th><th>first violated</th><th>formula</th></tr>"
    rows = []
    for name, r in requirements.items():
        bad = r.get("first_violation_time")
        when = f"{bad:g} s (period {r.get('first_violation_period')})" if isinstance(bad, (int, float)) else ""
        cells = [name, str(r.get("verdict")), str(r.get("robustness")), when, str(r.get("formula"))]
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    return f"<table>{head}{''.join(rows)}</table>"


def _last_task_window(trace: Path) -> str | None:
    """T0:T1 from the first period of the run's last task to its end (the grasp, for the
    conveyor), or None when the run has one task."""
    import csv

    with open(trace, newline="") as f:
        rows = [(r["t"], r["task"]) for r in csv.DictReader(f)]
    if not rows or rows[0][1] == rows[-1][1]:
        return None
    last = rows[-1][1]
    start = next(t for t, task in rows if task == last)
    return f"{start}:{rows[-1][0]}"


def _plots(fe: FrontEnd, files: RunFiles) -> list[str]:
    """The whole run against time, then its last task up close with the world's truth."""
    world = str(files.world) if files.world is not None and files.world.exists() else None
    out = []
    fig = plot.figure(str(files.trace), report=str(files.report), world=world, spec=fe.path)
    out.append(png_img(plot.render(fig, "png"), "the run against time"))
    window = _last_task_window(files.trace)
    if world is not None and window is not None:
        fig = plot.figure(str(files.trace), report=str(files.report), world=world, spec=fe.path,
                          only="task,reaction,world:x,world:y,world:top", window=window)
        out.append("<p>The last task up close: the finger tips against the cylinder, in its frame.</p>")
        out.append(png_img(plot.render(fig, "png"), "the last task and the world"))
    return out


def write_report(fe: FrontEnd, out: Path, scenario: str | None, sets: list[str]) -> int:
    """Write the page; the exit code (1 for a spec with errors, else the run's exit code
    folded to 0: the page says how the run ended)."""
    page = Page(f"reactc report: {fe.model.spec.name if fe.model is not None else fe.path}")
    spec_sections(page, fe)
    code = 1
    if fe.model is not None:
        run_sections(page, fe, scenario, sets)
        code = 0
    # the run first, then the spec: what happened matters most to a reader
    order = {"Run in the simulator": 0, "Requirements": 1, "What happened": 2, "Check": 3, "Task graph": 4,
             "Partitions": 5, "Spec": 6}
    page.sections.sort(key=lambda s: order.get(s.title, 9))
    write_whole(out, page.html())
    return code
