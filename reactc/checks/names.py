"""Names: every name declared once, none shadowing a built-in, every use resolved and
allowed where it stands (a const expression names only consts, and so on)."""

from __future__ import annotations

import difflib
from typing import Iterable, Iterator

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..facts import TRACE_FIXED_COLUMNS
from ..scope import BUILT_IN_FUNCTION, BUILT_IN_VALUE, DECL_KINDS, LOCAL, TASK
from .model import BUILTIN_FUNCS, BUILTIN_VALUES, BUILTINS, Model, Symbol
from .walk import subexprs

# Where an expression stands, and which kinds of name it may use there.
CONTEXTS: dict[str, tuple[set[str], str]] = {
    "const": ({"const"}, "a const is computed at compile time"),
    "range": ({"const"}, "a declared range is fixed at compile time"),
    "param": ({"const"}, "a param's default is fixed at compile time"),
    "memory": ({"const"}, "memory is initialised before params are set"),
    "period": ({"const"}, "the period is fixed at compile time"),
    "count": ({"const", "param"}, "a step count is a constant expression of consts and params"),
    "virtual": ({"const", "param", "receptor", "memory", "effector", "virtual", "time"}, ""),
    "on": ({"const", "param", "receptor", "memory", "effector", "time"},
           "on handlers run before the virtuals are computed"),
    "until": ({"const", "param", "receptor", "memory", "effector", "virtual", "time"}, ""),
    "predicate": ({"const", "param", "receptor", "virtual"},
                  "a partition predicate may name only receptors, virtuals, consts and params "
                  "(to classify on anything else, declare a virtual for it)"),
    "step": ({"const", "param", "receptor", "memory", "effector", "virtual", "time", "local"}, ""),
    # a requirement's atoms (checks/requirements.py); "world" where a run gives it
    "require": ({"const", "param", "receptor", "memory", "effector", "virtual", "time"}, ""),
    "require_world": ({"const", "param", "receptor", "memory", "effector", "virtual", "time", "world"}, ""),
    "bound": ({"const"}, "a bound of a requirement's interval is fixed at compile time"),
}

WORLD = "world"  # `world.SIGNAL`: a signal of the world the controller runs in


def suggest(name: str, candidates: Iterable[str]) -> tuple[Note, ...]:
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.75)
    return (Note(f"did you mean '{close[0]}'?"),) if close else ()


def _declare(model: Model, diags: Diagnostics) -> None:
    """A symbol for each value the scope resolves to; a built-in's name, or a name declared
    again, is an error at the declaration that the scope does not resolve to."""
    spec, scope = model.spec, model.scope
    for decl in spec.decls:
        if type(decl) not in DECL_KINDS:
            continue
        ident = decl.ident  # type: ignore[attr-defined]
        first = scope.values.get(ident.name)
        if first is None:
            diags.error(ident.span, f"'{ident.name}' is a built-in and cannot be redeclared")
        elif first is not decl:
            diags.error(ident.span, f"'{ident.name}' is already declared",
                        Note(f"the {scope.kind(first)} '{ident.name}' is declared here",
                             first.ident.span))  # type: ignore[attr-defined]
        else:
            model.symbols[ident.name] = Symbol(scope.kind(decl), ident.name, decl)
    for eff in spec.effectors:
        seen: dict[str, A.Ident] = {}
        for comp in eff.components:
            if comp.name in seen:
                diags.error(comp.span, f"component '{comp.name}' of '{eff.name}' is listed twice",
                            Note("first listed here", seen[comp.name].span))
            seen[comp.name] = comp
    if len(spec.periods) > 1:
        diags.error(spec.periods[1].span, "the period is declared twice",
                    Note("first declared here", spec.periods[0].span))
    if not spec.periods:
        diags.error(spec.ident.span, "the controller has no period; add e.g. 'period 2 ms'")
    tasks: dict[str, A.Task] = {}
    for task in spec.tasks:
        if task.name in tasks:
            diags.error(task.ident.span, f"task '{task.name}' is already declared",
                        Note("first declared here", tasks[task.name].ident.span))
        tasks[task.name] = task
    if not spec.tasks:
        diags.error(spec.ident.span, "the controller has no task; it would do nothing")
    _check_trace_columns(spec, diags)


def _check_trace_columns(spec: A.Spec, diags: Diagnostics) -> None:
    """Every trace column has its own name: a receptor's channel, a virtual or an effector
    (component) named like a fixed column or like another column would make the trace
    ambiguous to read back (replay takes the first column of a name)."""
    columns: dict[str, tuple[str, A.Node]] = {}
    declared: set[str] = set()  # a name declared twice is reported as such, once
    fresh = []
    for d in spec.decls:
        if isinstance(d, (A.Receptor, A.Virtual, A.Effector)) and d.name not in declared:
            fresh.append(d)
        if hasattr(d, "ident"):
            declared.add(d.ident.name)

    def claim(column: str, what: str, node: A.Node) -> None:
        if column in TRACE_FIXED_COLUMNS:
            diags.error(node.span, f"{what} would be the trace column '{column}', which every trace "
                        f"already has ({', '.join(TRACE_FIXED_COLUMNS)}); rename it")
            return
        if column in columns:
            first, where = columns[column]
            diags.error(node.span, f"{what} would be the trace column '{column}', like {first}",
                        Note(f"{first} is declared here", where.span))
            return
        columns[column] = (what, node)

    for r in (d for d in fresh if isinstance(d, A.Receptor)):
        channel = r.channel or r.name
        claim(channel, f"the receptor '{r.name}'" + (f" (channel '{channel}')" if r.channel else ""), r.ident)
    for v in (d for d in fresh if isinstance(d, A.Virtual)):
        claim(v.name, f"the virtual '{v.name}'", v.ident)
    for e in (d for d in fresh if isinstance(d, A.Effector)):
        if e.components:
            listed: set[str] = set()
            for c in e.components:
                if c.name in listed:  # listed twice: reported as such
                    continue
                listed.add(c.name)
                claim(f"{e.name}.{c.name}", f"the effector component '{e.name}.{c.name}'", c)
        else:
            claim(e.name, f"the effector '{e.name}'", e.ident)


def check_use(model: Model, e: A.Expr, context: str, diags: Diagnostics,
              local: dict[str, A.Ident] | None = None) -> None:
    """Resolve every name in e and check that its kind may be used in `context`."""
    allowed, why = CONTEXTS[context]
    local = local or {}
    for x in subexprs(e):
        if isinstance(x, A.Call):
            if x.func not in BUILTIN_FUNCS:
                what = "not a function" if (x.func in model.symbols or x.func in local) else "unknown function"
                diags.error(x.span, f"'{x.func}' is {what}", *suggest(x.func, BUILTIN_FUNCS))
            elif x.func in ("rise", "fall") and "time" not in allowed and context != "predicate":
                diags.error(x.span, f"'{x.func}' depends on the run; {why}")
            continue
        if isinstance(x, A.Name):
            _check_name(model, x, allowed, why, local, diags)
        elif isinstance(x, A.Field):
            _check_field(model, x, allowed, why, diags)


def _check_name(model: Model, x: A.Name, allowed: set[str], why: str,
                local: dict[str, A.Ident], diags: Diagnostics) -> None:
    meaning = model.scope.resolve(x.name, local)
    if meaning is None:
        names = list(model.symbols) + list(local) + list(BUILTIN_VALUES)
        diags.error(x.span, f"undefined name '{x.name}'", *suggest(x.name, names))
        return
    if meaning.kind == LOCAL:
        return
    if meaning.kind == BUILT_IN_VALUE:
        if x.name == "time" and "time" not in allowed:
            diags.error(x.span, f"'time' changes while the controller runs; {why}")
        return
    if meaning.kind == BUILT_IN_FUNCTION:
        diags.error(x.span, f"'{x.name}' is a function; call it, e.g. {x.name}(...)")
        return
    if meaning.kind == TASK:
        diags.error(x.span, f"'{x.name}' is a task, not a value")
        return
    sym = model.symbols[x.name]
    if sym.kind == "effector" and sym.decl.components:  # type: ignore[attr-defined]
        comps = ", ".join(f"{x.name}.{c.name}" for c in sym.decl.components)  # type: ignore[attr-defined]
        diags.error(x.span, f"'{x.name}' has components; name one of them ({comps})")
        return
    if sym.kind not in allowed:
        diags.error(x.span, f"the {sym.kind} '{x.name}' cannot be used here; {why}",
                    Note(f"'{x.name}' is declared here", sym.decl.ident.span))  # type: ignore[attr-defined]


def _check_field(model: Model, x: A.Field, allowed: set[str], why: str, diags: Diagnostics) -> None:
    sym = model.symbols.get(x.base)
    if sym is None and x.base == WORLD:
        if "world" not in allowed:
            diags.error(x.span, f"'{WORLD}.{x.component}' is a signal of the world a run happens in: "
                        "name it only in a requirement given to a run (reactc run --require, "
                        "a scenario's [require] table), not in a spec")
        return
    if sym is None:
        diags.error(x.span, f"undefined name '{x.base}'", *suggest(x.base, model.symbols))
        return
    if sym.kind != "effector" or not sym.decl.components:  # type: ignore[attr-defined]
        diags.error(x.span, f"'{x.base}' has no components; '.{x.component}' names nothing")
        return
    comps = [c.name for c in sym.decl.components]  # type: ignore[attr-defined]
    if x.component not in comps:
        diags.error(x.span, f"effector '{x.base}' has no component '{x.component}' "
                    f"(its components: {' '.join(comps)})", *suggest(x.component, comps))
        return
    if "effector" not in allowed:
        diags.error(x.span, f"the effector '{x.base}' cannot be used here; {why}")


def check_target(model: Model, st: A.Assign, diags: Diagnostics, memory_only: bool = False) -> None:
    """A statement assigns an effector, an effector component or memory, nothing else."""
    name = st.target.name
    sym = model.symbols.get(name)
    if sym is None:
        diags.error(st.target.span, f"undefined name '{name}'", *suggest(name, model.symbols))
        return
    if sym.kind in ("receptor", "virtual"):
        what = "a real sensor's reading" if sym.kind == "receptor" else "computed from the readings"
        diags.error(st.target.span, f"the {sym.kind} '{name}' cannot be assigned: it is {what}")
        return
    if sym.kind in ("const", "param"):
        diags.error(st.target.span, f"the {sym.kind} '{name}' cannot be assigned; use a memory")
        return
    if memory_only and sym.kind != "memory":
        diags.error(st.target.span, f"an on handler may assign only memory, not the {sym.kind} '{name}'")
        return
    if sym.kind == "memory":
        if st.component is not None:
            diags.error(st.component.span, f"memory '{name}' has no components")
        return
    comps = [c.name for c in sym.decl.components]  # type: ignore[attr-defined]
    if st.component is None and comps:
        diags.error(st.target.span, f"'{name}' has components; assign one of them "
                    f"({', '.join(name + '.' + c for c in comps)})")
    elif st.component is not None and not comps:
        diags.error(st.component.span, f"'{name}' has no components")
    elif st.component is not None and st.component.name not in comps:
        diags.error(st.component.span, f"effector '{name}' has no component '{st.component.name}' "
                    f"(its components: {' '.join(comps)})", *suggest(st.component.name, comps))


def _check_body(model: Model, body: tuple[A.Assign, ...], context: str, diags: Diagnostics,
                local: dict[str, A.Ident] | None = None) -> None:
    for st in body:
        check_target(model, st, diags, memory_only=(context == "on"))
        check_use(model, st.expr, context, diags, local)


# Longest name: a name is also a C string literal of the generated code (trace and
# --set names), which strict C99 compilers take up to 4095 bytes; and no one writes more.
MAX_NAME = 255


def _idents(spec: A.Spec) -> Iterator[A.Ident]:
    """Every name the spec declares: the controller, declarations and components, tasks,
    reactions, subspaces and step variables (a name used but not declared is reported
    as undefined anyway)."""
    yield spec.ident
    for d in spec.decls:
        if isinstance(d, A.Decl):
            yield d.ident
        if isinstance(d, A.Effector):
            yield from d.components
    for t in spec.tasks:
        yield t.ident
        for part in t.partitions:
            yield from (r.ident for r in part.rules if r.ident is not None)
        for r in t.reactions:
            yield r.ident
            yield from (item.var for item in r.items if item.var is not None)


def _check_lengths(spec: A.Spec, diags: Diagnostics) -> None:
    seen = set()
    for ident in _idents(spec):
        if len(ident.name) > MAX_NAME and ident.name not in seen:
            seen.add(ident.name)
            diags.error(ident.span, f"this name is {len(ident.name)} characters long; "
                        f"the longest a name may be is {MAX_NAME}")


def check_names(model: Model, diags: Diagnostics) -> None:
    _declare(model, diags)
    _check_lengths(model.spec, diags)
    spec = model.spec
    for p in spec.periods:
        check_use(model, p.value, "period", diags)
    for d in spec.consts:
        check_use(model, d.expr, "const", diags)
    for d in spec.params:
        check_use(model, d.expr, "param", diags)
    for d in spec.memories:
        check_use(model, d.init, "memory", diags)
    for d in spec.virtuals:
        check_use(model, d.expr, "virtual", diags)
    for decl in spec.decls:
        ty = getattr(decl, "type", None)
        if isinstance(ty, A.TypeRef):
            for bound in (ty.lo, ty.hi):
                if bound is not None:
                    check_use(model, bound, "range", diags)
    for h in spec.handlers:
        check_use(model, h.event, "on", diags)
        _check_body(model, h.body, "on", diags)
    for task in spec.tasks:
        if task.until is not None:
            check_use(model, task.until, "until", diags)
        for part in task.partitions:
            for rule in part.rules:
                if rule.pred is not None:
                    check_use(model, rule.pred, "predicate", diags)
        for r in task.reactions:
            for item in r.items:
                local: dict[str, A.Ident] = {}
                if item.count is not None:
                    check_use(model, item.count, "count", diags)
                if item.var is not None:
                    v = item.var
                    if v.name in model.symbols or v.name in BUILTINS:
                        diags.error(v.span, f"step variable '{v.name}' hides a declared or built-in name")
                    local[v.name] = v
                _check_body(model, item.body, "step", diags, local)
