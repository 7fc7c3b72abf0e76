"""What the language server knows about one document: the checker's diagnostics, found
exactly as `reactc check` finds them, and an index of every name declared and used in
it, for hover, go to definition and completion. Positions here are reactc's own (1-based
lines and columns in code points); server.py turns them into LSP positions. Nothing here
raises, whatever the text, and nothing here writes a file."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cache
from typing import Iterable

import lark

from .. import ast as A
from ..checks import run_passes
from ..checks.model import BUILTIN_FUNCS, BUILTIN_VALUES, Model
from ..checks.proof import Proof
from ..checks.witness import number
from ..diagnostics import Diagnostic, Diagnostics
from ..grammar import FORMULA_WORDS, lark_parser
from ..parser import parse_with_rest
from ..source import MAX_BYTES, NO_SPAN, Source, Span
from .index import Entity, Occurrence, index


@dataclass
class Analysis:
    source: Source
    diagnostics: list[Diagnostic]
    spec: A.Spec | None  # the whole spec, or what parsed past the syntax errors, or None
    parsed: bool  # the whole text parsed: no syntax error
    model: Model | None  # what the checker's passes learnt, errors or not
    entities: list[Entity] = field(default_factory=list)
    occurrences: list[Occurrence] = field(default_factory=list)

    def at(self, line: int, col: int) -> Occurrence | None:
        """The name under a cursor before column col of line (or just after the name)."""
        hits = [o for o in self.occurrences if _contains(o.span, line, col)]
        inside = [o for o in hits if (line, col) < (o.span.end_line, o.span.end_col)]
        return (inside or hits or [None])[0]

    def text_of(self, span: Span) -> str:
        return text_of(self.source.text, span)


def _contains(span: Span, line: int, col: int) -> bool:
    return (span.line, span.col) <= (line, col) <= (span.end_line, span.end_col)


def text_of(text: str, span: Span) -> str:
    """The source text a span covers."""
    lines = text.split("\n")
    starts = [0]
    for ln in lines:
        starts.append(starts[-1] + len(ln) + 1)

    def offset(line: int, col: int) -> int:
        line = min(max(line, 1), len(lines))
        return starts[line - 1] + min(max(col - 1, 0), len(lines[line - 1]))

    return text[offset(span.line, span.col):offset(span.end_line, span.end_col)]


def analyse(text: str, path: str, real: str = "double") -> Analysis:
    """Parse and check text as `reactc check --real REAL` would the file path, and index its
    names. A failure inside reactc becomes a diagnostic too."""
    text = text.encode("utf-8", "replace").decode("utf-8")  # as Source.read: no lone surrogates
    source = Source(path, text)
    diags = Diagnostics()
    spec = rest = model = None
    try:
        if len(text.encode("utf-8")) > MAX_BYTES:
            diags.error(NO_SPAN, f"this document is larger than {MAX_BYTES >> 20} MiB; is it a .react spec?")
        else:
            spec, rest = parse_with_rest(source, diags)
            if spec is not None:
                model = run_passes(spec, diags, real)
    except Exception as e:  # noqa: BLE001 - a bug in reactc: shown on the document, not a crash
        diags.error(NO_SPAN, f"internal error: {type(e).__name__}: {e}; this is a bug in reactc, "
                    "not in your spec (`REACTC_TRACEBACK=1 reactc check` shows where)")
    found = Analysis(source, sorted(diags.items, key=lambda d: (d.span.line, d.span.col)), rest,
                     spec is not None, model)
    if rest is not None:
        try:
            found.entities, found.occurrences = index(rest)
        except Exception:  # noqa: BLE001 - no index is better than no server
            pass
    return found


# ---- the index ------------------------------------------------------------------------

# ---- hover ----------------------------------------------------------------------------

def hover(an: Analysis, line: int, col: int) -> tuple[str, Span] | None:
    """Markdown about the name under the cursor, and the span of that name."""
    occ = an.at(line, col)
    if occ is None:
        return None
    if occ.entity is None:
        return f"`{occ.name}`: nothing of this name is declared", occ.span
    return describe(an, occ.entity), occ.span


def type_of(an: Analysis, e: Entity) -> str | None:
    """The entity's type as the checker has it (with its declared range), else as written."""
    if e.kind in ("effector", "component"):
        return "real"
    if e.kind == "step variable":
        return "int"
    if e.kind == "built-in value":
        return str(BUILTIN_VALUES[e.name])
    sym = an.model.symbols.get(e.name) if an.model is not None else None
    if sym is not None and sym.decl is e.node:
        if sym.ty is not None:
            return str(sym.ty)
        if e.name in an.model.const_values:  # type: ignore[union-attr]
            v = an.model.const_values[e.name]  # type: ignore[union-attr]
            return "bool" if isinstance(v, bool) else "int" if isinstance(v, int) else "real"
    ty = getattr(e.node, "type", None)
    if isinstance(ty, A.TypeRef):
        return " ".join(an.text_of(ty.span).split())
    return None


def _line(an: Analysis, span: Span) -> str:
    return an.source.line_text(span.line).strip()


def _target(an: Analysis, t: A.Target) -> str:
    if t.reaction is not None:
        return f"reaction `{t.reaction.name}`"
    if t.halt is not None:
        return f"`{an.text_of(t.halt.span)}`"
    return "`continue` (the main reaction goes on)"


def _then(an: Analysis, then: A.Then | None) -> str | None:
    if then is None:
        return None
    return f"then task `{then.task.name}`" if then.task is not None else f"then `{an.text_of(then.halt.span)}`"  # type: ignore[union-attr]


_METHODS = {"intervals": "an interval sweep", "enumeration": "enumerating every reading",
            "solver": "z3's floating-point theory"}


def _proven(an: Analysis, task: str | None, sub: A.Subspace) -> list[str]:
    """What the partition's proof (checks.proof, as `reactc check` made it) says of a
    subspace: whether the partition holds, in which arithmetic and by which method, the
    machine numbers it holds where they were swept, its overlaps and whether it can hold."""
    proof = an.model.proof if an.model is not None else None
    tp = proof.tasks.get(task or "") if isinstance(proof, Proof) else None
    if tp is None or sub.ident is None:
        return []
    index = next((i for i, s in enumerate(tp.subspaces) if s.ident is not None and s.ident.name == sub.ident.name), None)
    if index is None or tp.refusal is not None:
        return []
    arith = "IEEE double" if tp.real == "double" else "IEEE single (`--real float`)"
    how = _METHODS.get(tp.method, tp.method)
    out = [f"partition {'proven disjoint and complete' if tp.holds else 'not proven (see its errors)'} "
           f"in {arith}, by {how}"]
    if index in tp.empty:
        out.append("can never hold over the declared domains")
    elif tp.sets is not None and tp.reading is not None and index < len(tp.sets):
        pieces = [p.machine_ends(tp.real) for p in tp.sets[index]]
        shown = ", ".join(f"[{number(lo, tp.real)}, {number(hi, tp.real)}]" for lo, hi in pieces[:6] if lo <= hi)
        more = f" and {len(pieces) - 6} more" if len(pieces) > 6 else ""
        out.append(f"holds for `{tp.reading}` in {shown}{more}")
    for (i, j), w in sorted(tp.overlaps.items()):
        if index in (i, j):
            other = tp.subspaces[j if index == i else i]
            out.append(f"overlaps `{other.ident.name if other.ident else 'fault'}`: {w.text}")
    if sub.is_otherwise and tp.gap is not None:
        out.append(f"takes, for one, {tp.gap.text}")
    return out


def describe(an: Analysis, e: Entity) -> str:
    """The hover text of an entity: kind, name and type; what the kind has to say (a
    subspace's predicate and target, a const's value, ...); where it is declared."""
    ty = type_of(an, e)
    shown = f"{e.owner}.{e.name}" if e.kind == "component" else e.name
    head = f"**{e.kind}** `{shown}`" + (f" : `{ty}`" if ty else "")
    facts: list[str] = []
    n = e.node
    model = an.model
    if isinstance(n, A.Const):
        v = model.const_values.get(e.name) if model is not None else None
        facts.append(f"value: `{number(v)}`" if v is not None else f"value: `{an.text_of(n.expr.span)}`")
    elif isinstance(n, A.Param):
        facts.append(f"default: `{an.text_of(n.expr.span)}`; set it at run time with `--set {e.name}=VALUE`")
    elif isinstance(n, A.Receptor):
        facts.append(f"trace column and channel: `{n.channel or n.name}`")
    elif isinstance(n, A.Memory):
        facts.append(f"initial value: `{an.text_of(n.init.span)}`")
    elif isinstance(n, A.Virtual):
        facts.append(f"definition: `{' '.join(an.text_of(n.expr.span).split())}`")
    elif isinstance(n, A.Effector) and e.kind == "effector":
        if n.components:
            facts.append("components: " + ", ".join(f"`{e.name}.{c.name}`" for c in n.components))
    elif isinstance(n, A.Effector):
        facts.append(f"a component of the effector `{e.owner}`")
    elif isinstance(n, A.Subspace):
        pred = "`otherwise` (every reading no other subspace holds)" if n.is_otherwise else \
            f"`{' '.join(an.text_of(n.pred.span).split())}`" if n.pred is not None else "`fault`"
        facts.append(f"in the partition of task `{e.owner}`")
        facts.append(f"predicate: {pred}")
        facts.append(f"target: {_target(an, n.target)}")
        facts.extend(_proven(an, e.owner, n))
    elif isinstance(n, A.Reaction):
        facts.append(f"{'the main reaction' if n.is_main else 'a reaction'} of task `{e.owner}`")
        task = next((t for t in an.spec.tasks if t.name == e.owner), None) if an.spec else None
        chosen = [r.ident.name for p in (task.partitions if task else ()) for r in p.rules
                  if r.ident is not None and r.target.reaction is not None and r.target.reaction.name == e.name]
        if chosen:
            facts.append("chosen by subspace" + ("s " if len(chosen) > 1 else " ") + ", ".join(f"`{c}`" for c in chosen))
        if (t := _then(an, n.then)) is not None:
            facts.append(t)
    elif isinstance(n, A.Task):
        if n.until is not None:
            facts.append(f"until `{' '.join(an.text_of(n.until.span).split())}`")
        if n.partition is not None:
            facts.append("subspaces: " + ", ".join(f"`{r.ident.name}`" for r in n.partition.rules if r.ident))
        if n.reactions:
            facts.append("reactions: " + ", ".join(f"`{r.name}`" + (" (main)" if r.is_main else "")
                                                  for r in n.reactions))
        if (t := _then(an, n.then)) is not None:
            facts.append(t)
    elif isinstance(n, A.Require):
        facts.append(f"formula: `{' '.join(an.text_of(n.formula.span).split())}`")
        facts.append(f"applies while task `{e.owner}` is current" if e.owner else "applies in every period")
        if n.halt is not None:
            facts.append(f"when violated: `{an.text_of(n.halt.span)}`")
        elif n.reaction is not None:
            facts.append(f"when violated: reaction `{n.reaction.name}` starts in the next period")
        else:
            facts.append("when violated: recorded (report, trace column `rob." + e.name + "`)")
    elif isinstance(n, A.StepItem):
        count = " ".join(an.text_of(n.count.span).split()) if n.count is not None else "?"
        facts.append(f"numbers the steps of `steps {count} as {e.name}` in reaction `{e.owner}`: 1 to {count}")
    elif isinstance(n, A.Spec) and n.periods:
        facts.append(f"period: `{an.text_of(n.periods[0].span)}`")
    elif e.kind == "built-in function":
        facts.append("a function built into the language (docs/language.md, Expressions)")
    parts = [head]
    if facts:
        parts.append("\n".join(f"- {f}" for f in facts))
    if e.span is not None:
        parts.append(f"declared at line {e.span.line}, column {e.span.col}:\n```react\n{_line(an, e.span)}\n```")
    return "\n\n".join(parts)


# ---- go to definition -----------------------------------------------------------------

def definition(an: Analysis, line: int, col: int) -> Span | None:
    """Where the name under the cursor is declared (None for a built-in or an unknown name)."""
    occ = an.at(line, col)
    return occ.entity.span if occ is not None and occ.entity is not None else None


# ---- completion -----------------------------------------------------------------------

@cache
def keywords() -> tuple[str, ...]:
    """The grammar's keywords: its literal terminals that are words (from the Lark grammar
    itself, so that a new keyword is offered without a change here)."""
    words = {t.pattern.value for t in lark_parser().terminals
             if isinstance(t.pattern, lark.lexer.PatternStr) and re.fullmatch(r"[A-Za-z_]\w*", t.pattern.value)}
    return tuple(sorted(words | set(FORMULA_WORDS) | {"inf"}))  # and the words of a formula


@dataclass(frozen=True)
class Completion:
    label: str
    kind: str  # "keyword" or an Entity kind
    detail: str


_AFTER_DOT = re.compile(r"([A-Za-z_]\w*)\s*\.\s*\w*$")


def completions(an: Analysis, line_before: str, extra: Iterable[Entity] = ()) -> list[Completion]:
    """What may be typed at a cursor with line_before left of it: after `robot.`, the
    effector's components; elsewhere the keywords, the names the document declares (with
    those of extra, say the last version that parsed, when not declared again) and the
    built-ins."""
    entities = list(an.entities)
    mine = set(entities)
    seen = {(e.kind, e.name) for e in entities}
    entities += [e for e in extra if (e.kind, e.name) not in seen]
    m = _AFTER_DOT.search(line_before)
    if m is not None:
        comps = [e for e in entities if e.kind == "component" and e.owner == m.group(1)]
        return _unique(Completion(e.name, e.kind, f"component of {e.owner}") for e in comps)
    out = [Completion(k, "keyword", "keyword") for k in keywords()]
    for e in entities:
        if e.kind == "component":
            out.append(Completion(f"{e.owner}.{e.name}", e.kind, f"component of {e.owner}"))
        elif e.kind != "controller":
            ty = type_of(an, e) if e in mine else None  # an extra one's node is of another text
            where = f" of {e.owner}" if e.owner and e.kind in ("reaction", "subspace", "step variable") else ""
            out.append(Completion(e.name, e.kind, e.kind + where + (f" : {ty}" if ty else "")))
    for n in sorted(BUILTIN_VALUES):
        out.append(Completion(n, "built-in value", f"built-in value : {BUILTIN_VALUES[n]}"))
    for n in sorted(BUILTIN_FUNCS):
        out.append(Completion(n, "built-in function", "built-in function"))
    return _unique(out)


def _unique(items) -> list[Completion]:
    seen: set[str] = set()
    out = []
    for c in items:
        if c.label not in seen:
            seen.add(c.label)
            out.append(c)
    return out
