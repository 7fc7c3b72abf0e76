"""Files for `reactc graph`: the DOT text, rendered by Graphviz's `dot` for SVG and PNG,
and each partition's map rendered by matplotlib, all written whole (temp file + rename)."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from ..diagnostics import Diagnostics
from ..driver import FrontEnd
from ..errors import UsageError
from ..files import write_whole
from ..parser import parse
from .graph import task_graph
from .maps import draw_partition

FORMATS = (".dot", ".svg", ".png")


def render_dot(dot: str, fmt: str) -> bytes:
    exe = shutil.which("dot")
    if exe is None:
        raise UsageError(f"rendering {fmt.upper()} needs Graphviz's dot, which is not installed "
                         "(Debian/Ubuntu: apt-get install graphviz); -o F.dot writes the DOT text without it")
    done = subprocess.run([exe, f"-T{fmt}"], input=dot.encode(), capture_output=True)
    if done.returncode != 0:
        raise UsageError(f"dot failed (this is a bug in reactc's DOT): {done.stderr.decode(errors='replace').strip()}")
    return done.stdout


def graph_files(fe: FrontEnd, out: Path, maps: bool = True) -> tuple[list[Path], list[str]]:
    """Write the graph and the maps; the paths written, and notes for stderr."""
    suffix = out.suffix.lower()
    if suffix not in FORMATS:
        raise UsageError(f"-o {out}: the file name must end in .dot, .svg or .png")
    spec = fe.model.spec if fe.model is not None else parse(fe.source, Diagnostics())
    if spec is None:
        raise UsageError(f"{fe.path} does not parse; there is nothing to draw")
    dot = task_graph(spec, fe.source)
    data = dot.encode() if suffix == ".dot" else render_dot(dot, suffix[1:])
    written, notes = [], []
    drawings = []
    if maps:
        if fe.proof is None:
            notes.append(f"{fe.path}: the partitions are not drawn until the errors above are fixed")
        else:
            drawings = [draw_partition(fe.checked, fe.proof, t) for t in spec.tasks if t.partitions]
    write_whole(out, data)
    written.append(out)
    ext = ".png" if suffix == ".png" else ".svg"
    for d in drawings:
        if d.figure is None:
            notes.append(f"{fe.path}: task {d.task}: no partition map: {d.reason}")
            continue
        import io

        import matplotlib.pyplot as plt

        buf = io.BytesIO()
        d.figure.savefig(buf, format=ext[1:], dpi=110, metadata={"Date": None} if ext == ".svg" else {"Software": None})
        plt.close(d.figure)
        path = out.with_name(f"{out.stem}.{d.task}.partition{ext}")
        write_whole(path, buf.getvalue())
        written.append(path)
        if d.broken:
            notes.append(f"{path}: gaps and overlaps in red" +
                         (f", witness {'; '.join(d.witnesses)}" if d.witnesses else ""))
    return written, notes
