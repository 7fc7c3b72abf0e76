"""What reactc loads to start (issue 26 item 3): the import graph of `reactc check` of the
conveyor and of `reactc --version`, read from `python -X importtime`, holds no module that
the command does not use. bench/startup.py measures the time; this only holds the graph
honest, so a test on a busy machine asserts nothing about seconds."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CONVEYOR = ROOT / "examples" / "conveyor" / "conveyor.react"

# Heavy third-party modules only the commands that draw, solve or compile load.
HEAVY = {"z3", "jinja2", "matplotlib", "numpy"}
# reactc past the front end: lowering, the C, running binaries, pictures, sweeps, the interpreter.
BACK_END = {"reactc.lower", "reactc.emit", "reactc.cnames", "reactc.cexpr", "reactc.compilation",
            "reactc.build", "reactc.run", "reactc.interp", "reactc.sweep", "reactc.pictures", "reactc.plot",
            "reactc.embedded", "reactc.lsp", "reactc.fmt"}
# The front end: what `reactc --version` has no need of.
FRONT_END = {"lark", "reactc.driver", "reactc.parser", "reactc.grammar", "reactc.ast", "reactc.checks",
             "reactc.diagnostics", "reactc.source"}


def imported(*argv: str, cwd: Path = ROOT) -> set[str]:
    """Every module `python -m reactc ARGV` imports, by its full name."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "reactc", *argv], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    names = {line.split("|")[2].strip() for line in done.stderr.splitlines()
             if line.startswith("import time:") and line.count("|") == 2}
    names.discard("imported package")  # the header line's third column
    assert "reactc.cli" in names, "python -X importtime printed no import graph"
    return names


def under(names: set[str], roots: set[str]) -> set[str]:
    """The names that are one of `roots` or inside one of them (a package's modules)."""
    return {n for n in names if any(n == r or n.startswith(r + ".") for r in roots)}


def test_check_of_the_conveyor_loads_the_front_end_only() -> None:
    names = imported("check", str(CONVEYOR))
    assert {"reactc.driver", "reactc.checks", "lark"} <= names
    assert not under(names, HEAVY), "the conveyor's partitions are decided by intervals: no z3, no jinja2"
    assert not under(names, BACK_END)
    assert "subprocess" not in names, "nothing on the way to a check starts a process"


def test_version_loads_no_front_end() -> None:
    names = imported("--version")
    assert not under(names, HEAVY | BACK_END | FRONT_END)


def test_the_graph_read_shows_what_a_command_loads(tmp_path: Path) -> None:
    """The same reading of `-X importtime` sees what compile loads: the test above can fail."""
    names = imported("compile", str(CONVEYOR), "-o", str(tmp_path / "c"))
    assert {"jinja2", "reactc.lower", "reactc.emit", "reactc.compilation"} <= names
