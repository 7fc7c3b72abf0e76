"""docs/tutorial.md runs as written: its spec, its fix, and every `$ command` of its shell
sessions, in order, in a fresh directory, each printing what the tutorial shows. In the
shown output, `...` stands for any text and `~/.cache/reactc` for wherever the cache is."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = ROOT / "docs" / "tutorial.md"


def _blocks(text: str) -> list[tuple[str, str]]:
    """(the section heading above, the block's text) for every fenced block."""
    out, heading = [], ""
    lines = text.splitlines(keepends=True)
    i = 0
    while i < len(lines):
        if lines[i].startswith("## "):
            heading = lines[i][3:].strip()
        if lines[i].startswith("```"):
            j = i + 1
            while not lines[j].startswith("```"):
                j += 1
            out.append((heading, "".join(lines[i + 1:j])))
            i = j
        i += 1
    return out


def _session(block: str) -> list[tuple[str, list[str]]]:
    """The commands of a shell block and the lines each is shown to print."""
    cmds: list[tuple[str, list[str]]] = []
    lines = block.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("$ "):
            cmd = line[2:]
            here = re.search(r"<<'(\w+)'", cmd)
            if here:
                end = here.group(1)
                i += 1
                while lines[i] != end:
                    cmd += "\n" + lines[i]
                    i += 1
                cmd += "\n" + end
            cmds.append((cmd, []))
        elif cmds:
            cmds[-1][1].append(line)
        i += 1
    return cmds


def _pattern(line: str) -> re.Pattern[str]:
    text = re.escape(line).replace(re.escape("..."), ".*").replace(re.escape("~/.cache/reactc"), ".*")
    return re.compile(text + r"\s*")


@pytest.mark.usefixtures("runtime_build")
def test_the_tutorial_runs_as_written(tmp_path: Path) -> None:
    blocks = _blocks(DOC.read_text())
    spec = next(b for h, b in blocks if h.startswith("1.") and b.startswith("//"))
    fix = next(b for h, b in blocks if h.startswith("3.") and not b.startswith("$"))
    rule = fix.strip()
    assert rule.startswith("crossing:")
    lines = spec.splitlines(keepends=True)
    at = next(i for i, x in enumerate(lines) if x.strip().startswith("drift_l:"))
    fixed = "".join(lines[:at + 1]) + "    " + rule + "\n" + "".join(lines[at + 1:])
    (tmp_path / "line.react").write_text(spec)
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    # a cache of its own, so that the first `reactc run` builds, as on a new machine
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ['PATH']}",
               REACTC_CACHE=str(tmp_path / "cache"))
    ran, last = 0, 0
    for heading, block in blocks:
        for cmd, shown in _session(block):
            if heading.startswith("3.") and cmd == "reactc check line.react":
                (tmp_path / "line.react").write_text(fixed)  # the fix is made before this check
            if cmd == "echo $?":  # each command runs in a shell of its own: the last one's code
                got = [str(last)]
            else:
                done = subprocess.run(["bash", "-c", cmd], cwd=tmp_path, env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True, timeout=300)
                got, last = done.stdout.splitlines(), done.returncode
            want = [x for x in shown if x.strip()]
            ok = len(got) == len(want) and all(_pattern(w).fullmatch(g) for w, g in zip(want, got))
            assert ok, f"{heading}: `{cmd}` printed:\n" + "\n".join(got) + "\nthe tutorial shows:\n" + "\n".join(want)
            ran += 1
    assert ran >= 10
