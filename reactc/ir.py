"""The IR: a flat, fully decided description of a controller that templates render
without thinking and the interpreter executes. Every expression carries its C text and
its Python text, printed from the same typed AST node, and the names it reads; every
choice the C's shape depends on (which helpers, which statement follows a task, which
steps are atomic, how a partition classifies) is a field here, decided by lowering."""

from __future__ import annotations

from dataclasses import dataclass, field

from .monitors.ir import Monitors


@dataclass(frozen=True)
class RealType:
    """The language's real as the generated C declares, tests and converts it: double, or
    float (--real float). The runtime's values are doubles; from_runtime and to_runtime
    are the C that takes one to this type and back."""

    name: str  # the C type
    bits: str  # the unsigned integer type of its size, for tests on its bits
    exponent: str  # every exponent bit as a C constant: all of them set is an infinity or a NaN
    one: str  # the bits of 1.0
    floor: str  # libm's floor of the type
    huge: str  # its infinity
    suffix: str  # of its literals
    narrow: str  # the C function from the runtime's double to it; "" when it is double
    c_headers: tuple[str, ...]  # what <name>.c includes for it, beyond math.h, stddef.h and string.h
    glue_headers: tuple[str, ...]  # what main.c and <name>_embedded.c include for narrow
    param_store: tuple[str, ...]  # set_param's statements storing a real `value` into `field`

    def from_runtime(self, x: str) -> str:
        return f"{self.narrow}({x})" if self.narrow else x

    def to_runtime(self, x: str) -> str:
        return x if self.name == "double" else f"(double){x}"


@dataclass(frozen=True)
class Expr:
    c: str  # C99 expression text, reading state through `s`
    py: str  # Python expression text over the interpreter's namespaces
    src: str = ""  # the spec's own text, safe inside a C comment
    names: frozenset[str] = frozenset()  # spec names and step variables it reads


@dataclass(frozen=True)
class Place:
    """A named value in the state: kind is receptor memory param effector virtual."""

    kind: str
    name: str  # spec name ("robot.x" for a component)
    c: str  # C lvalue, e.g. s->e.robot.x
    ty: str  # bool int real


@dataclass(frozen=True)
class Receptor:
    name: str
    field: str  # mangled C field
    channel: str
    ty: str  # bool int real
    ctype: str
    lo: str | None  # C literal bounds, or None
    hi: str | None
    lo_value: float | None
    hi_value: float | None
    edges: bool  # rise()/fall() read its previous value
    line: int
    read_c: str  # C expression converting in->field to its type, flagging a fault
    channel_c: str  # the channel as a C string literal
    channel_comment: str  # the channel, safe inside a C comment
    name_c: str
    from_runtime_c: str = ""  # its reading taken from the runtime's inputs[] (main.c, the harness)


# Consecutive bool receptors from this many on are read in a loop: one reading inlined is
# about 40 bytes of Thumb-2, the loop and its table about as much as two.
BOOL_LOOP_MIN = 3


@dataclass(frozen=True)
class ReadRun:
    start: int  # receptors[start:stop]
    stop: int
    first: int  # their rows in the bool_reads table, when loop
    end: int
    loop: bool
    fields: str = ""  # the receptors' fields, for a comment


@dataclass(frozen=True)
class Output:
    """One effector output slot, in declaration order: its name (`robot.x`), its C access
    path in the outputs struct, and how main.c and the harness binding move it from the
    runtime's initial[] and to its outputs[] (in the runtime's double)."""

    name: str
    c: str
    name_c: str
    from_runtime_c: str  # e.g. rc_single(initial[3])
    to_runtime_c: str  # e.g. (double)out.robot.x


@dataclass(frozen=True)
class Component:
    name: str
    field: str
    name_c: str  # the component's name as a C string literal


@dataclass(frozen=True)
class Effector:
    name: str
    field: str
    channel: str
    components: tuple[Component, ...]  # empty: scalar
    line: int
    channel_c: str
    channel_comment: str
    name_c: str

    @property
    def columns(self) -> tuple[str, ...]:
        if not self.components:
            return (self.name,)
        return tuple(f"{self.name}.{c.name}" for c in self.components)


@dataclass(frozen=True)
class Value:
    """A param, memory or virtual: a typed field of the state."""

    name: str
    field: str
    ty: str
    ctype: str
    init: str  # C literal (param default, memory initial value); "" for virtuals
    init_value: int | float | bool | None
    line: int
    name_c: str  # the spec name as a C string literal
    expr: Expr | None = None  # virtuals
    lo: str | None = None  # params: the declared range, C literals
    hi: str | None = None
    lo_value: float | None = None
    hi_value: float | None = None
    default_c: str = "0.0"  # params: the default as a C double
    row_c: str = ""  # params: the initializer of its row in <name>.c's table of params
    to_runtime_c: str = ""  # virtuals: its value as the runtime's double (main.c, the harness)


@dataclass(frozen=True)
class Const:
    name: str
    macro: str
    c: str
    value: int | float | bool
    line: int


@dataclass(frozen=True)
class Assign:
    place: Place
    op: str  # = += -=
    expr: Expr  # the value assigned (for += and -=, the increment)
    c: str  # the whole C statement
    line: int
    src: str


@dataclass(frozen=True)
class Handler:
    event: Expr
    body: tuple[Assign, ...]
    line: int


@dataclass(frozen=True)
class Step:
    """One item of a reaction: a single step, a group of `count` steps, or repeat."""

    index: int
    kind: str  # step steps repeat
    atomic: bool
    body: tuple[Assign, ...]
    count: Expr | None  # steps only
    count_const: int | None  # when the count is known at compile time
    var: str | None  # the spec's group variable (1-based), or None
    var_c: str | None  # its C name
    var_used: bool  # whether the body reads it
    line: int
    label: str  # e.g. "steps i_T - 2 as i", safe in a C comment
    prologue: tuple[str, ...] = ()  # C lines before the body: a group's count and variable
    advance: tuple[str, ...] = ()  # C lines after the body that move the position on (none: repeat stays)


@dataclass(frozen=True)
class Outcome:
    """What follows: kind task | halt_ok | halt_error | halt_fault; for a task its id. `c` is the one
    C statement that makes it happen."""

    kind: str
    c: str
    task: int = -1
    message: str | None = None
    code: int = 0  # halt_error: index of the message in Controller.messages (1-based)


@dataclass(frozen=True)
class Reaction:
    id: int  # global across the controller
    name: str
    func: str  # C function name
    task: int
    is_main: bool
    steps: tuple[Step, ...]
    then: Outcome | None  # after its last step (main: the task's successor; corrective: a halt, or None)
    ended_c: str  # the C statement run when it has executed its last step
    atomic_items: tuple[int, ...]  # indices of its atomic step items
    line: int
    enum: str  # C enumerator, e.g. RC_R2_B00
    name_c: str
    atomic_c: tuple[str, ...] = ()  # the C lines of "is the next step atomic?", from atomic_items


@dataclass(frozen=True)
class Subspace:
    id: int  # index within the task's partition
    name: str
    enum: str  # C enumerator
    pred: Expr | None  # None for otherwise
    target: str  # continue | reaction | halt
    act_c: str  # the C statement the subspace triggers ("" for continue)
    halts: bool  # the statement ends the period's work (return, not break)
    reaction: int = -1
    halt: Outcome | None = None
    line: int = 0
    src: str = ""
    empty: bool = False
    name_c: str = '""'
    cond_c: str = ""  # pred as the condition of an `if`: no outer parentheses (clang's
    # -Wparentheses-equality refuses `if ((a == b))`)


@dataclass(frozen=True)
class SwitchCase:
    values: tuple[int, ...]
    subspace: int


@dataclass(frozen=True)
class TreeNode:
    """Binary decision over one real reading: `c_test` true -> low side, else high side."""

    c_test: str = ""
    low: "TreeNode | None" = None
    high: "TreeNode | None" = None
    subspace: int = -1  # a leaf when >= 0


@dataclass(frozen=True)
class Classifier:
    kind: str  # switch | tree | chain
    reads_state: bool = True  # False when one subspace holds whatever is read
    c_value: str = ""  # switch: the int expression switched on
    cases: tuple[SwitchCase, ...] = ()
    tree: TreeNode | None = None
    chain: tuple[int, ...] = ()  # subspace ids whose predicates are tested in order
    otherwise: int | None = None  # chain: the subspace when none of them holds


@dataclass(frozen=True)
class FaultCheck:
    """A virtual the partition names: NaN or out of its declared range, it is a fault."""

    test: Expr  # true when the virtual's value is a fault
    virtual: int  # its index in Controller.virtuals (the order they are computed in)


@dataclass(frozen=True)
class Partition:
    subspaces: tuple[Subspace, ...]
    classifier: Classifier
    fault: Subspace  # the `fault -> ...` rule, or one that halts with status fault
    checks: tuple[FaultCheck, ...]  # virtuals the partition names: NaN or out of range is a fault
    line: int


@dataclass(frozen=True)
class Task:
    id: int
    name: str
    enum: str
    until: Expr | None
    partition: Partition | None
    main: int  # reaction id
    reactions: tuple[int, ...]
    next: Outcome  # what follows the task
    line: int
    name_c: str


@dataclass(frozen=True)
class FaultCause:
    """Why a controller can halt with status fault: `kind` (reading, virtual, overflow,
    division, steps, effector), the index of the receptor, virtual (in evaluation order)
    or effector output it names, and the text both implementations report."""

    code: int  # the C's RC_FAULT_* value
    kind: str
    index: int
    text: str
    text_c: str
    enum: str = ""  # its C enumerator, RC_FAULT_<KIND>_<index>


FAULT_KINDS = ("reading", "virtual", "overflow", "division", "steps", "effector")


@dataclass
class Controller:
    name: str  # the spec's controller name
    prefix: str  # C identifier prefix (== name, mangled)
    upper: str
    source_file: str  # for #line, escaped for a C string literal
    source_comment: str  # the spec file's base name, safe in a C comment
    source_make: str  # the same, safe in a Makefile comment
    period: float
    period_c: str  # the period as a C double, for the runtime and the harness
    dt_c: str  # the same in the controller's real type: RC_DT
    version: str
    name_c: str = '""'  # the controller name as a C string literal
    consts: list[Const] = field(default_factory=list)
    params: list[Value] = field(default_factory=list)
    receptors: list[Receptor] = field(default_factory=list)
    effectors: list[Effector] = field(default_factory=list)
    memories: list[Value] = field(default_factory=list)
    virtuals: list[Value] = field(default_factory=list)  # in evaluation order
    virtual_columns: list[Value] = field(default_factory=list)  # in declaration order
    handlers: list[Handler] = field(default_factory=list)
    tasks: list[Task] = field(default_factory=list)
    reactions: list[Reaction] = field(default_factory=list)
    line_directives: bool = True
    real: str = "double"  # the C type of the language's real: double, or float (--real float)
    real_type: RealType | None = None  # its C names and conversions
    c_headers: tuple[str, ...] = ()  # what <name>.c includes
    main_headers: tuple[str, ...] = ()  # what main.c includes of the C library, beyond stdio.h
    outputs: list[Output] = field(default_factory=list)  # effector output slots, in order
    param_kinds: frozenset[str] = frozenset()  # the kinds of the params: which set_param stores
    param_name_size: int = 0  # the longest param name, with its NUL: the table's name field
    glue_helpers: frozenset[str] = frozenset()  # the helpers main.c and the harness binding call
    messages: list[str] = field(default_factory=list)  # halt error messages, C expressions
    # Texts too long for one C string literal, as (array name, initialiser): declared at the
    # top of <name>.c (halt messages) and of main() in main.c (channels).
    long_texts_c: list[tuple[str, str]] = field(default_factory=list)
    long_texts_main: list[tuple[str, str]] = field(default_factory=list)
    helpers: frozenset[str] = frozenset()  # the rc_ helper functions the C text calls
    fault_causes: list[FaultCause] = field(default_factory=list)
    needs_trigger: bool = False  # some subspace or fault rule (or a requirement's else) starts a reaction
    monitors: Monitors = field(default_factory=Monitors)  # the requirements' (false when none)
    index_ctype: str = "int8_t"  # holds task, reaction and subspace ids, -1 and -2
    item_ctype: str = "uint8_t"  # holds a reaction's step item index
    k_ctype: str = "uint16_t"  # holds a count within a steps group
    cause_ctype: str = "uint8_t"  # holds a fault cause (RC_FAULT_*), 0 none
    halt_ctype: str = "uint8_t"  # holds a halt message's number, 0 none
    fault_receptor_c: str = ""  # <name>_fault_receptor's value: the receptor's index

    @property
    def effector_columns(self) -> list[str]:
        return [c for e in self.effectors for c in e.columns]

    @property
    def has_partition(self) -> bool:
        return any(t.partition is not None for t in self.tasks)

    @property
    def read_runs(self) -> list[ReadRun]:
        """The receptors in declaration order, a run of BOOL_LOOP_MIN or more consecutive bool
        receptors as one run that the step reads in a loop over a table (slots first..end of
        bool_reads), every other receptor as a run of its own."""
        runs: list[ReadRun] = []
        i, slot, rs = 0, 0, self.receptors
        while i < len(rs):
            j = i
            while j < len(rs) and rs[j].ty == "bool":
                j += 1
            if j - i >= BOOL_LOOP_MIN:
                runs.append(ReadRun(i, j, slot, slot + (j - i), True, ", ".join(r.field for r in rs[i:j])))
                slot += j - i
                i = j
            else:
                runs.append(ReadRun(i, i + 1, 0, 0, False))
                i += 1
        return runs

    @property
    def bool_reads(self) -> list[tuple[int, Receptor]]:
        """The receptors read in a loop, with their indexes: the rows of the step's table."""
        return [(k, self.receptors[k]) for run in self.read_runs if run.loop
                for k in range(run.start, run.stop)]

    @property
    def edge_receptors(self) -> list[Receptor]:
        return [r for r in self.receptors if r.edges]

    @property
    def until_tasks(self) -> list[Task]:
        """The tasks that end when their until holds."""
        return [t for t in self.tasks if t.until is not None]

    @property
    def partitioned_tasks(self) -> list[Task]:
        return [t for t in self.tasks if t.partition is not None]

    @property
    def compound_effectors(self) -> list[Effector]:
        """The effectors with components (main.c lists their names)."""
        return [e for e in self.effectors if e.components]
