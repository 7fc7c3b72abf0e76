"""What `reactc refine` reports beside the proof (checks/refine.py): how the spec's
structure changed (tasks and reactions added, removed or rewritten), and whether the
generated C changed only the way the paper says refinement changes a controller: "new
reaction procedures are supplied and new case statements are added to the switch"."""

from __future__ import annotations

import difflib
import re

from . import ast as A
from .checks.model import Model


def _text(source: str, node: A.Node) -> str:
    """A node's source text with comments dropped and blanks collapsed, for comparing."""
    lines = source.split("\n")[node.span.line - 1: node.span.end_line]
    if lines:
        lines[-1] = lines[-1][: node.span.end_col - 1] if node.span.line != node.span.end_line else \
            lines[-1][node.span.col - 1: node.span.end_col - 1]
        if node.span.line != node.span.end_line:
            lines[0] = lines[0][node.span.col - 1:]
    text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", "\n".join(lines), flags=re.S)
    return " ".join(text.split())


def structure_changes(old: Model, new: Model, old_text: str, new_text: str) -> list[str]:
    """One line per change: tasks added or removed; per common task, reactions added,
    removed or whose body changed."""
    out = []
    old_tasks = {t.name: t for t in old.spec.tasks}
    new_tasks = {t.name: t for t in new.spec.tasks}
    for name in new_tasks.keys() - old_tasks.keys():
        out.append(f"task {name}: added")
    for name in old_tasks.keys() - new_tasks.keys():
        out.append(f"task {name}: removed")
    for name, t in new_tasks.items():
        if name not in old_tasks:
            continue
        before = {r.name: r for r in old_tasks[name].reactions}
        after = {r.name: r for r in t.reactions}
        added = [r for r in after if r not in before]
        removed = [r for r in before if r not in after]
        changed = [r for r in after if r in before
                   and _text(new_text, after[r]) != _text(old_text, before[r])]
        for label, names in (("added", added), ("removed", removed), ("changed", changed)):
            if names:
                out.append(f"task {name}: reaction{'s' if len(names) > 1 else ''} {', '.join(names)} {label}")
    return sorted(out)


# Lines that a refinement may add or remove in the C: case labels, the statements of a
# case (return a subspace, trigger or run a reaction, name it), enum entries, the
# reaction functions themselves (their whole text is new), and blank lines.
_ALLOWED = [re.compile(p) for p in (
    r"\s*case [^:]+:.*", r"\s*return RC_S\d+_\w+;.*", r'\s*return ".*";', r"\s*return rc_r#_\w+_atomic\(.*\);",
    r"\s*rc_trigger\(s, RC_R#_\w+\);", r"\s*(break|return);", r"\s*ended = rc_r#_\w+\(s, pos\);",
    r"\s*s->reaction = RC_NONE;",
    r"\s*RC_[RS][#\d]*_\w+ = \d+,?( /\*.*\*/)?", r"\s*", r"\s*rc_halt\(s, \w+_HALT_(OK|ERROR), \d+\);",
)]


def _normal(c: str) -> list[str]:
    """The C without comments (they name source lines, which move), and with reaction ids
    blanked (adding a reaction renumbers those after it)."""
    c = re.sub(r"/\*.*?\*/", "", c, flags=re.S)
    c = re.sub(r"\b(rc_r|RC_R)\d+_", r"\1#_", c)
    return [line.rstrip() for line in c.split("\n") if line.strip()]


def _functions(lines: list[str]) -> dict[str, list[str]]:
    """Top-level C definitions by their first line, each with its text."""
    out: dict[str, list[str]] = {}
    key, body = "", []
    for line in lines:
        if not line[0].isspace() and line not in ("{", "}", "};") and not line.startswith("#"):
            if key:
                out[key] = body
            key, body = line, []
        body.append(line)
    if key:
        out[key] = body
    return out


def c_changes(old_c: str, new_c: str) -> list[str]:
    """What else than new case labels, new reaction functions and their enum entries the
    generated C gained or lost; empty when the paper's sentence holds."""
    old_f, new_f = _functions(_normal(old_c)), _functions(_normal(new_c))
    out = []
    for head in old_f.keys() - new_f.keys():
        out.append(f"removed: {head}")
    for head in new_f.keys() - old_f.keys():
        if not re.match(r"static bool rc_r#_\w+(_atomic)?\(", head):
            out.append(f"added: {head}")
    for head in new_f.keys() & old_f.keys():
        for line in difflib.unified_diff(old_f[head], new_f[head], lineterm="", n=0):
            if line.startswith(("---", "+++", "@@")):
                continue
            if not any(p.fullmatch(line[1:]) for p in _ALLOWED):
                out.append(f"in {head.strip()}: {line}")
    return out
