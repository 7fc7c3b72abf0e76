"""How the generated C is laid out, decided from the lowered controller: the language's
real as C (its names, bits and conversions), the fault causes and their texts, the
narrowest types of the state's indices and counters, and which fixed helpers
(templates/helpers/) the controller needs."""

from __future__ import annotations

from . import ir
from .checks.model import Model
from .cnames import c_string

# The language's real as C: the type, its bits and libm's names, and what main.c and the
# harness binding need to take the runtime's doubles to it (rc_single, beside it in main.c).
REAL_TYPES = {
    "double": ir.RealType("double", "uint64_t", "UINT64_C(0x7ff0000000000000)", "UINT64_C(0x3ff0000000000000)",
                          "floor", "HUGE_VAL", "", "", (), (), ("*(double *)field = value;",)),
    "float": ir.RealType("float", "uint32_t", "UINT32_C(0x7f800000)", "UINT32_C(0x3f800000)", "floorf",
                         "HUGE_VALF", "f", "rc_single", ("float.h",), ("math.h", "string.h"),
                         ("if (!isinf(value) && (value > (double)FLT_MAX || value < -(double)FLT_MAX))",
                          "    return -1; /* no float holds it */",
                          "*(float *)field = (float)value;")),
}


# The checked int operations: each flags its fault through rc_ifault.
CHECKED_INT = frozenset({"rc_iadd", "rc_isub", "rc_imul", "rc_ineg", "rc_iabs", "rc_idiv", "rc_imod"})


def helpers_needed(c: ir.Controller, called: set[str]) -> frozenset[str]:
    """The fixed helpers of <name>.c: those its C text calls (`called`), and those they and
    the step call in turn."""
    helpers = set(called) | {"rc_halt", "rc_enter"}  # every controller halts and enters its first task
    if helpers & CHECKED_INT:
        helpers.add("rc_ifault")
    steps_checked = any(st.kind == "steps" and st.count_const is None for r in c.reactions for st in r.steps)
    if "rc_ifault" in helpers or steps_checked or c.effectors:
        helpers.add("rc_runtime_fault")
    if c.receptors or any(t.partition and t.partition.checks for t in c.tasks):
        helpers.add("rc_reading_fault")
    helpers |= {"rc_output"} if c.outputs else set()
    helpers |= {"rc_bool_at"} if c.bool_reads else set()
    helpers |= {"rc_trigger"} if c.needs_trigger and c.has_partition else set()
    return frozenset(helpers)


def fault_causes(c: ir.Controller, model: Model) -> list[ir.FaultCause]:
    """Every cause of a fault the controller can meet, with the text that names it."""
    texts: list[tuple[str, int, str]] = []
    for i, r in enumerate(c.receptors):
        ty = model.symbols[r.name].ty
        texts.append(("reading", i, f"receptor {r.name} read a value outside its declared domain {ty}"))
    for i, v in enumerate(c.virtuals):
        ty = model.symbols[v.name].ty
        texts.append(("virtual", i, f"virtual {v.name} is NaN or outside its declared range {ty}"
                      if ty is not None and ty.lo is not None else f"virtual {v.name} is NaN"))
    texts += [("overflow", 0, "an int result outside the 64-bit range"),
              ("division", 0, "an int division or remainder by zero"),
              ("steps", 0, "a steps count below 1")]
    texts += [("effector", i, f"effector {col} would be infinite or NaN")
              for i, col in enumerate(c.effector_columns)]
    return [ir.FaultCause(n + 1, kind, index, text, c_string(text), f"RC_FAULT_{kind.upper()}_{index}")
            for n, (kind, index, text) in enumerate(texts)]


def _signed(largest: int) -> str:
    """The narrowest signed C type that holds -2 .. largest."""
    bits = next(b for b in (8, 16, 32) if largest <= 2 ** (b - 1) - 1)
    return f"int{bits}_t"


def _unsigned(largest: int) -> str:
    """The narrowest unsigned C type that holds 0 .. largest."""
    bits = next(b for b in (8, 16, 32) if largest <= 2 ** b - 1)
    return f"uint{bits}_t"


def size_types(c: ir.Controller) -> None:
    """The narrowest C types for the state's indices and counters (state size matters), each
    sized from what it counts: ids of tasks, reactions and subspaces (with -1 none and -2
    fault), step items, the fault causes and the halt messages that the switches of <name>.c
    take as case labels. A spec is at most MAX_BYTES, so no count reaches 2^31 (the next()
    would fail, a bug, not the user's)."""
    most_subspaces = max((len(t.partition.subspaces) for t in c.tasks if t.partition), default=0)
    c.index_ctype = _signed(max(len(c.tasks), len(c.reactions), most_subspaces))
    c.item_ctype = _unsigned(max(len(r.steps) for r in c.reactions))
    counts = [st.count_const for r in c.reactions for st in r.steps if st.kind == "steps"]
    c.k_ctype = "uint16_t" if all(n is not None and n <= 65535 for n in counts) else "uint32_t"
    c.cause_ctype = _unsigned(len(c.fault_causes))
    c.halt_ctype = _unsigned(len(c.messages))
    # the receptor a fault reading names, as an int: a uint32_t cause does not promote to int
    c.fault_receptor_c = ("s->fault_cause - RC_FAULT_READING_0" if c.cause_ctype != "uint32_t"
                          else "(int)(s->fault_cause - RC_FAULT_READING_0)")
