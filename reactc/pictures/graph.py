"""The task graph of a spec as Graphviz DOT text: a node per task holding its `until`, its
partition as a table (subspace, predicate, target) and its reactions with their step
items; edges to each task's successor and to the halts. Spec text reaches the DOT only
through `html()`, the escaping for Graphviz's HTML-like labels."""

from __future__ import annotations

from .. import ast as A
from ..source import Source

_MAIN_COLOR = "#1f6feb"
_HALT_OK = "#2da44e"
_HALT_ERROR = "#cf222e"
_REQUIRE = "#8250df"  # a requirement's else: the reaction it starts


def html(text: str) -> str:
    """text inside a Graphviz HTML-like label: the XML escapes, line ends as spaces, and
    every character outside printable ASCII as a numeric reference (so no byte of the spec
    can end the label or the graph)."""
    out = []
    for ch in text.replace("\r", " ").replace("\n", " ").replace("\t", " "):
        if ch == "&":
            out.append("&amp;")
        elif ch == "<":
            out.append("&lt;")
        elif ch == ">":
            out.append("&gt;")
        elif ch == '"':
            out.append("&quot;")
        elif ch == "]":  # harmless in HTML labels, but keeps `]]` out of any context
            out.append("&#93;")
        elif " " <= ch <= "~":
            out.append(ch)
        else:
            out.append(f"&#{ord(ch)};")
    return "".join(out)


def _text(source: Source, node: A.Node, limit: int = 400) -> str:
    """The node's source text on one line, shortened to `limit` characters."""
    s = node.span
    lines = source.text.splitlines()[s.line - 1:s.end_line]
    if not lines:
        return ""
    if len(lines) == 1:
        text = lines[0][s.col - 1:s.end_col - 1]
    else:
        text = " ".join([lines[0][s.col - 1:], *(ln.strip() for ln in lines[1:-1]), lines[-1][:s.end_col - 1].strip()])
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _item(source: Source, item: A.StepItem) -> str:
    word = {"step": "step", "repeat": "repeat", "steps": "steps"}[item.kind]
    if item.kind == "steps" and item.count is not None:
        word += " " + _text(source, item.count, 40)
        if item.var is not None:
            word += f" as {item.var.name}"
    if item.atomic:
        word = "atomic " + word
    return word


def _halt_text(h: A.Halt) -> str:
    if h.kind == "error":
        return f'halt error "{h.message if h.message is not None else "halted with an error"}"'
    return f"halt {h.kind}"


def _target(t: A.Target) -> str:
    if t.is_continue:
        return "continue"
    if t.reaction is not None:
        return t.reaction.name
    assert t.halt is not None
    return _halt_text(t.halt)


def _task_label(source: Source, task: A.Task, index: int) -> str:
    rows = [f'<tr><td colspan="3" bgcolor="#eaeef2"><b>task {html(task.name)}</b></td></tr>']
    if task.until is not None:
        import textwrap

        wrapped = '<br align="left"/>'.join(html(t) for t in textwrap.wrap("until " + _text(source, task.until), 70))
        rows.append(f'<tr><td colspan="3" align="left">{wrapped}<br align="left"/></td></tr>')
    part = task.partitions[0] if task.partitions else None
    if part is not None:
        rows.append('<tr><td><i>subspace</i></td><td><i>predicate</i></td><td><i>target</i></td></tr>')
        for j, rule in enumerate(part.rules):
            name = "fault" if rule.is_fault else rule.ident.name if rule.ident else "?"
            pred = "otherwise" if rule.is_otherwise else "(a fault reading)" if rule.is_fault else \
                _text(source, rule.pred) if rule.pred is not None else ""
            rows.append(f'<tr><td align="left">{html(name)}</td><td align="left">{html(pred)}</td>'
                        f'<td align="left" port="s{j}">{html(_target(rule.target))}</td></tr>')
    for k, q in enumerate(task.requirements):
        rows.append(f'<tr><td colspan="3" align="left" port="q{k}">{_require_text(source, q)}</td></tr>')
    for k, r in enumerate(task.reactions):
        items = ", ".join(_item(source, it) for it in r.items)
        head = f'<font color="{_MAIN_COLOR}"><b>main reaction {html(r.name)}</b></font>' if r.is_main \
            else f"reaction {html(r.name)}"
        rows.append(f'<tr><td colspan="3" align="left" port="r{k}">{head}: {html(items)}</td></tr>')
    return '<<table border="0" cellborder="1" cellspacing="0" cellpadding="4">' + "".join(rows) + "</table>>"


def _require_text(source: Source, q: A.Require) -> str:
    """A requirement's row: its name and formula (and its else, which an edge draws too)."""
    words = f"<i>require</i> {html(q.name)}: {html(_text(source, q.formula, 160))}"
    if q.reaction is not None:
        words += f" <i>else</i> {html(q.reaction.name)}"
    elif q.halt is not None:
        words += f" <i>else</i> {html(_halt_text(q.halt))}"
    return words


def _requirements_label(source: Source, spec: A.Spec) -> str:
    """The top-level requirements: they apply in every task."""
    rows = ['<tr><td bgcolor="#eaeef2"><b>requirements</b> (in every task)</td></tr>']
    rows += [f'<tr><td align="left" port="q{k}">{_require_text(source, q)}</td></tr>'
             for k, q in enumerate(spec.requirements)]
    return '<<table border="0" cellborder="1" cellspacing="0" cellpadding="4">' + "".join(rows) + "</table>>"


def _successor(spec: A.Spec, index: int) -> tuple[str, A.Halt | None, A.Reaction | None]:
    """What follows task `index`: ('task', None, main) with the task name in the first
    slot, or ('', halt, main)."""
    task = spec.tasks[index]
    main = next((r for r in task.reactions if r.is_main), None)
    then = task.then or (main.then if main is not None else None)
    if then is not None and then.task is not None:
        return then.task.name, None, main
    if then is not None and then.halt is not None:
        return "", then.halt, main
    if index + 1 < len(spec.tasks):
        return spec.tasks[index + 1].name, None, main
    return "", A.Halt(span=task.span, kind="ok"), main


def task_graph(spec: A.Spec, source: Source) -> str:
    """The DOT text of the spec's task graph."""
    names = {t.name: i for i, t in enumerate(spec.tasks)}
    period = f", {html(_text(source, spec.periods[0]))}" if spec.periods else ""
    lines = ["digraph reactc {",
             '  graph [rankdir=TB, fontname="Helvetica", fontsize=11, nodesep=0.4, ranksep=0.5];',
             '  node [shape=plain, fontname="Helvetica", fontsize=10];',
             '  edge [fontname="Helvetica", fontsize=9];',
             f'  label=<controller <b>{html(spec.name)}</b>{period}>;',
             "  labelloc=t;",
             '  start [shape=circle, label="", width=0.15, style=filled, fillcolor=black];']
    halts: dict[str, str] = {}

    def halt_node(h: A.Halt) -> str:
        text = _halt_text(h)
        if text not in halts:
            halts[text] = f"halt{len(halts)}"
            color = _HALT_OK if h.kind == "ok" else _HALT_ERROR
            lines.append(f'  {halts[text]} [shape=box, style="rounded,filled", fillcolor="{color}", '
                         f'fontcolor=white, label=<{html(text)}>];')
        return halts[text]

    for i, task in enumerate(spec.tasks):
        lines.append(f"  task{i} [label={_task_label(source, task, i)}];")
    if spec.requirements:
        lines.append(f"  requirements [label={_requirements_label(source, spec)}];")
        for k, q in enumerate(spec.requirements):
            if q.halt is not None:
                lines.append(f'  requirements:q{k} -> {halt_node(q.halt)} [label=<violated>, style=dotted, '
                             f'color="{_HALT_ERROR}"];')
    if spec.tasks:
        lines.append("  start -> task0;")
    for i, task in enumerate(spec.tasks):
        succ, halt, main = _successor(spec, i)
        why = []
        if task.until is not None:
            why.append("until holds")
        if main is not None and not any(it.kind == "repeat" for it in main.items):
            why.append(f"{main.name} ends")
        label = html(" or ".join(why))
        target = f"task{names[succ]}" if succ in names else halt_node(halt) if halt is not None else None
        if target is not None:
            lines.append(f'  task{i} -> {target} [label=<{label}>];')
        for k, r in enumerate(task.reactions):  # corrective reactions that halt
            if not r.is_main and r.then is not None and r.then.halt is not None:
                lines.append(f'  task{i}:r{k} -> {halt_node(r.then.halt)} [label=<{html(r.name)} ends>, '
                             f'color="{_HALT_ERROR if r.then.halt.kind != "ok" else _HALT_OK}"];')
        part = task.partitions[0] if task.partitions else None
        for j, rule in enumerate(part.rules if part is not None else ()):
            if rule.target.halt is not None:
                lines.append(f'  task{i}:s{j} -> {halt_node(rule.target.halt)} [style=dashed];')
        for k, q in enumerate(task.requirements):  # a violated requirement: its reaction, or a halt
            if q.reaction is not None:
                m = next((m for m, r in enumerate(task.reactions) if r.name == q.reaction.name), None)
                if m is not None:
                    lines.append(f'  task{i}:q{k}:w -> task{i}:r{m}:w [label=<violated>, style=dotted, '
                                 f'color="{_REQUIRE}"];')
            elif q.halt is not None:
                lines.append(f'  task{i}:q{k} -> {halt_node(q.halt)} [label=<violated>, style=dotted, '
                             f'color="{_HALT_ERROR}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"
