"""The monitors' part of the IR: what the templates print and the interpreter evaluates for
each requirement. Two views of one formula: `Term`, the formula as the language defines it
(the interpreter evaluates its definitions over the run's history), and `Node`, the same
formula made past-time with a latency (the C computes it online in the state struct, in
bounded memory). Lowering (monitors/lower.py) decides every field; docs/semantics.md
("Requirements") is what both compute."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Term:
    """A formula node as the language defines it. op: `cmp` (robustness `py`, a real, with
    its tie rule `tie`), `bool` (`py` a bool), `const` (`value`), `state` (`py` a bool of
    the interpreter's trace ids), `not and or implies prev once historically always
    eventually since`, over [lo, hi] periods (hi None: inf)."""

    op: str
    args: tuple["Term", ...] = ()
    lo: int = 0
    hi: int | None = None
    py: str = ""  # cmp: the minuend of the robustness (`c` of `x < c`); bool, state: the value
    sub: str = ""  # cmp: the subtrahend (`x` of `x < c`)
    tie: str = ""  # cmp: strict (< >), weak (<= >=), eq (-|d|), ne (|d|)
    value: bool = True


@dataclass(frozen=True)
class Node:
    """One stage of the online monitor, computed every period into the local `v<id>`.

    `lat`: the node's output at monitor period n is its subformula's value at period
    n - lat (a future operator's window is seen lat periods late). `valid`: the first n at
    which it is. `kind`: `bool` (a subformula whose robustness is only +-inf) or `key`
    (a robustness as an ordered integer key: rc_key in the C). `c`: the C statements that
    compute it (reading `v<arg>` and the node's own state `s->q.n<id>`), and `state`: the
    C declaration of that state, if any."""

    id: int
    op: str  # ratom batom const state not and or prev delay hist histall since sinceall
    kind: str
    args: tuple[int, ...]
    lat: int
    valid: int
    c: str
    state: str = ""
    bytes: int = 0  # the size of its state (the ring buffers), for reactc size
    flush_c: str = ""  # what it computes instead in a flush past the end of the run, if it differs


@dataclass(frozen=True)
class Requirement:
    """One `require`, lowered. `horizon`: the root's latency, in periods (the judgement of
    period k is known at k + horizon). `judged`: each (every period) or run (the best over
    the run: a top-level unbounded eventually). `active`: the node whose value says the
    requirement applies in the judged period (its task is current), or -1 (always). On a
    violation `halt` (the message's code) or `trigger` (a reaction's C enumerator and id)."""

    index: int
    name: str
    name_c: str  # the name as a C string literal
    text: str  # the formula as written, on one line
    text_c: str
    task: int  # -1: applies everywhere
    judged: str
    horizon: int
    root: int  # node id
    active: int
    nodes: tuple[Node, ...]
    term: Term
    halt_code: int = 0  # index in Controller.messages (1-based), 0: none
    halt_message: str | None = None
    trigger: int = -1  # reaction id
    trigger_enum: str = ""
    line: int = 0
    column: str = ""  # its trace column: rob.NAME
    column_c: str = ""
    comment: str = ""  # the formula, safe in a C comment
    root_key: str = ""  # the root's value as a key, in C
    applies: str = "true"  # in C: whether it applies at the period judged
    trigger_name: str = ""  # the reaction's name, safe in a C comment


@dataclass(frozen=True)
class PrevValue:
    """A `prev x` inside an atom: x's value of the period before, kept in the state."""

    index: int
    c: str  # x as C
    py: str  # x as Python
    ctype: str
    ty: str  # bool int real


@dataclass
class Monitors:
    """Every requirement of a controller, and what their C needs: the key type (rc_key is
    uint64_t over double robustness, uint32_t over float), the helpers the nodes call, the
    prev values and the longest horizon (the flush at the end of a run)."""

    requirements: list[Requirement] = field(default_factory=list)
    prevs: list[PrevValue] = field(default_factory=list)
    helpers: frozenset[str] = frozenset()
    horizon: int = 0
    key_bits: int = 64
    key_c: str = "uint64_t"
    key_one: str = "UINT64_C(1)"
    key_inf: str = "UINT64_C(0x7ff0000000000000)"  # the bits of +inf
    nan: str = "(double)NAN"
    fabs: str = "fabs"
    uses_now: bool = False  # some node reads `now` (a window's index)
    verdicts: list[tuple[str, int]] = field(default_factory=list)  # the C enumerators, by facts.VERDICTS
    verdict: dict[str, str] = field(default_factory=dict)  # word -> its enumerator
    judged_run: bool = False  # some requirement is judged over the whole run
    triggers: dict[int, list[int]] = field(default_factory=dict)  # task id -> reaction ids a requirement starts
    inits: list[tuple[str, str]] = field(default_factory=list)  # (lvalue, value) that reset sets
    # task id -> the C condition, over the task's classification j, on which the reaction a
    # requirement violated last period starts (not where the partition halts)
    trigger_c: dict[int, str] = field(default_factory=dict)
    # What the templates loop over, chosen here: the nodes that keep state (in order), the
    # requirements that halt, that start a reaction, that are judged over the run, the prev
    # values last to first (each is stored after the atoms that read it), the verdicts'
    # enumerators as a comment, and the cast of a robustness to the runtime's double.
    state_nodes: list[Node] = field(default_factory=list)
    halting: list[Requirement] = field(default_factory=list)
    triggering: list[Requirement] = field(default_factory=list)
    over_run: list[Requirement] = field(default_factory=list)
    prevs_last_first: list[PrevValue] = field(default_factory=list)
    verdict_names: str = ""
    to_double: str = ""

    def __bool__(self) -> bool:
        return bool(self.requirements)
