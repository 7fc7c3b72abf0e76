{% extends "banner.j2" %}
{% import "macros.j2" as m %}
{% import "monitors.j2" as mon %}
{% block body %}
#include "{{ c.prefix }}.h"

{% for h in c.c_headers %}
#include <{{ h }}>
{% endfor %}

/* The partitions were proven in IEEE arithmetic with every operation rounded on its own,
 * in the type of its operands (docs/generated-code.md, "Floating point"). gcc ignores the
 * pragma (and warns); -ffp-contract=off (runtime/strict.mk) says the same to it. */
#if !defined(__GNUC__) || defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#endif
#if !defined(FLT_EVAL_METHOD) || FLT_EVAL_METHOD != 0
#error "reactc's partition proofs assume FLT_EVAL_METHOD == 0: no evaluation wider than the type (x87)"
#endif

#define RC_DT {{ c.dt_c }} /* the control period dt, s */
#define RC_NONE (-1)
#define RC_FAULT (-2)
{% if c.monitors.triggers %}
#define RC_REQUIREMENT (-3) /* a requirement violated last period starts its reaction */
{% endif %}

enum { /* why a fault: {{ c.prefix }}_fault() names each one */
{% for f in c.fault_causes %}
    {{ f.enum }} = {{ f.code }}{{ "," if not loop.last }}
{% endfor %}
};

/* The names the fixed helpers below are written over (reactc's templates/helpers/). */
typedef {{ c.prefix }}_state rc_state;
typedef {{ c.prefix }}_inputs rc_inputs;
typedef {{ c.prefix }}_outputs rc_outputs;
typedef {{ c.prefix }}_status rc_status;
typedef {{ c.index_ctype }} rc_index; /* a task, reaction or subspace */
typedef {{ c.cause_ctype }} rc_cause; /* a fault cause */
typedef {{ c.halt_ctype }} rc_message; /* a halt error message */
typedef {{ c.real }} rc_real; /* the language's real */
typedef {{ c.real_type.bits }} rc_real_bits; /* its bits */
#define RC_REAL_EXPONENT {{ c.real_type.exponent }} /* every exponent bit: all set is an infinity or a NaN */
#define RC_REAL_ONE {{ c.real_type.one }} /* the bits of 1.0 */
#define RC_REAL_FLOOR {{ c.real_type.floor }}
{{ m.helper(c, "rc_runtime_fault") }}{{ m.helper(c, "rc_reading_fault") }}{% for k in c.consts %}
#define {{ k.macro }} {{ k.c }} /* const {{ k.name }} */
{% endfor %}
{% for name, init in c.long_texts_c %}
/* A halt message longer than one C99 string literal may be (4095 bytes). */
static const char {{ name }}[] = {{ init }};
{% endfor %}

enum { /* tasks */
{% for t in c.tasks %}
    {{ t.enum }} = {{ t.id }}{{ "," if not loop.last }} /* {{ t.name }} */
{% endfor %}
};

enum { /* reactions */
{% for r in c.reactions %}
    {{ r.enum }} = {{ r.id }}{{ "," if not loop.last }} /* {{ r.name }} of task {{ c.tasks[r.task].name }} */
{% endfor %}
};

{% if c.outputs %}
/* Where each effector component is in {{ c.prefix }}_outputs, in declaration order: the
 * step checks them in one loop, and RC_FAULT_EFFECTOR_0 + i is the fault of the ith. */
static const size_t rc_output_at[{{ c.outputs | length }}] = {
{% for col in c.outputs %}
    offsetof({{ c.prefix }}_outputs, {{ col.c }}){{ "," if not loop.last }}
{% endfor %}
};
{{ m.helper(c, "rc_output") }}
{% endif %}
/* ---- arithmetic as the language defines it ---------------------------------------- */
{% for h in ("rc_now", "rc_fmin", "rc_fmax", "rc_imin", "rc_imax", "rc_ifault", "rc_iadd", "rc_isub", "rc_imul",
              "rc_ineg", "rc_iabs", "rc_idiv", "rc_imod") %}
{{ m.helper(c, h) }}{% endfor %}

/* ---- reading the receptors: anything but a value of the declared domain is a fault -- */
{{ m.helper(c, "rc_read_bool") }}{% if c.bool_reads %}

/* The bool receptors that the step reads in a loop (runs of them in declaration order):
 * where each is in {{ c.prefix }}_inputs and in the state's readings, and its index. */
static const struct {
    size_t in, at;
    int receptor;
} rc_bool_reads[{{ c.bool_reads | length }}] = {
{% for k, r in c.bool_reads %}
    {{ "{" }}offsetof({{ c.prefix }}_inputs, {{ r.field }}), offsetof({{ c.prefix }}_state, r.{{ r.field }}), {{ k }}{{ "}" }}{{ "," if not loop.last }}
{% endfor %}
};
{{ m.helper(c, "rc_bool_at") }}{% endif %}
{{ m.helper(c, "rc_read_int") }}{{ m.helper(c, "rc_read_real") }}
/* ---- reactions: one function per reaction, one case per step item ------------------ */
{% for r in c.reactions %}

/* {{ "main reaction" if r.is_main else "reaction" }} {{ r.name }} of task {{ c.tasks[r.task].name }} ({{ c.source_comment }}:{{ r.line }}).
 * Executes the step at *pos and advances it; true when the reaction has ended. */
static bool {{ r.func }}({{ c.prefix }}_state *s, {{ c.prefix }}_position *pos)
{
    switch (pos->item) {
{% for st in r.steps %}
    case {{ st.index }}: { /* {{ st.label }} */
{% for line in st.prologue %}
        {{ line }}
{% endfor %}
{{ m.statements(c, st.body, "        ") }}{{ m.restore(c) }}{% for line in st.advance %}
        {{ line }}
{% endfor %}
        break;
    }
{% endfor %}
    default:
        break;
    }
    pos->n++;
    return pos->item >= {{ r.steps | length }};
}

{% if c.has_partition %}
/* Is the next step of {{ r.name }} atomic? */
static bool {{ r.func }}_atomic(const {{ c.prefix }}_position *pos)
{
{% for line in r.atomic_c %}
    {{ line }}
{% endfor %}
}
{% endif %}
{% endfor %}

/* ---- what follows a task or a reaction ------------------------------------------------ */
{{ m.helper(c, "rc_halt") }}{{ m.helper(c, "rc_enter") }}
/* The current task has ended: start its successor, or halt. */
static void rc_task_ended({{ c.prefix }}_state *s)
{
    switch (s->task) {
{% for t in c.tasks %}
    case {{ t.enum }}:
        {{ t.next.c }}
        break;
{% endfor %}
    default:
        break;
    }
}

{% if c.has_partition %}
{{ m.helper(c, "rc_trigger") }}static bool rc_next_atomic(const {{ c.prefix }}_state *s)
{
    switch (s->reaction) {
{% for r in c.reactions %}
    case {{ r.enum }}:
        return {{ r.func }}_atomic(&s->{{ "main" if r.is_main else "corr" }});
{% endfor %}
    default:
        return false;
    }
}
{% endif %}

/* Execute one step of the current reaction (the main one, resumed, if none is current). */
static void rc_run({{ c.prefix }}_state *s)
{
    bool ended = false;
    {{ c.prefix }}_position *pos = &s->corr;
    if (s->reaction == RC_NONE) {
        switch (s->task) {
{% for t in c.tasks %}
        case {{ t.enum }}:
            s->reaction = {{ c.reactions[t.main].enum }};
            break;
{% endfor %}
        default:
            break;
        }
    }
    switch (s->reaction) {
{% for r in c.reactions %}
    case {{ r.enum }}: /* {{ r.name }} */
{% if r.is_main %}
        pos = &s->main;
{% endif %}
        ended = {{ r.func }}(s, pos);
        break;
{% endfor %}
    default:
        return;
    }
    s->trace_reaction = s->reaction;
    s->trace_step = pos->n;
    if (!ended || s->fault)
        return;
    switch (s->reaction) {
{% for r in c.reactions %}
    case {{ r.enum }}: /* {{ r.name }} has ended */
        {{ r.ended_c }}
        break;
{% endfor %}
    default:
        break;
    }
}

/* ---- tasks: classify the readings, choose the reaction, run one step ------------------- */
{% for t in c.tasks %}
{% set p = t.partition %}
{% if p %}

enum { /* the subspaces of task {{ t.name }} */
{% for sub in p.subspaces %}
    {{ sub.enum }} = {{ sub.id }}{{ "," if not loop.last }}{% if sub.empty %} /* can never hold */{% endif %}

{% endfor %}
};

/* The partition of task {{ t.name }} ({{ c.source_comment }}:{{ p.line }}): which subspace holds. */
static int rc_classify_{{ t.id }}({{ c.prefix }}_state *s)
{
{% if not p.classifier.reads_state %}
    (void)s; /* one subspace holds whatever is read */
{% endif %}
{% if p.classifier.kind == "switch" %}
    switch ({{ p.classifier.c_value }}) {
{% for case in p.classifier.cases %}
{% for v in case.values %}
    case {{ v }}:
{% endfor %}
        return {{ p.subspaces[case.subspace].enum }};
{% endfor %}
    default:
        return RC_FAULT;
    }
{% elif p.classifier.kind == "tree" %}
{{ m.tree(p.classifier.tree, "    ", p.subspaces) }}
{% else %}
{% for j in p.classifier.chain %}
{{ m.line(c, p.subspaces[j].line) }}    if ({{ p.subspaces[j].cond_c }})
        return {{ p.subspaces[j].enum }};
{% endfor %}
{{ m.restore(c) }}{% if p.classifier.otherwise is not none %}
    return {{ p.subspaces[p.classifier.otherwise].enum }}; /* otherwise */
{% else %}
    return RC_FAULT; /* unreachable: the partition is proven complete */
{% endif %}
{% endif %}
}
{% endif %}

/* Task {{ t.name }} ({{ c.source_comment }}:{{ t.line }}): steps 4 to 7 of one period. */
static void rc_task_{{ t.id }}({{ c.prefix }}_state *s, bool fault)
{
{% if p %}
    int j = RC_FAULT;
{% for chk in p.checks %}
    if ({{ chk.test.c }}) { /* virtual {{ chk.test.src }} */
        rc_reading_fault(s, RC_FAULT_VIRTUAL_{{ chk.virtual }});
        fault = true;
    }
{% endfor %}
    if (!fault)
        j = rc_classify_{{ t.id }}(s);
    s->trace_subspace = ({{ c.index_ctype }})j;
    if (j == RC_FAULT) { /* {{ p.fault.src }} */
        {{ p.fault.act_c }}
{% if p.fault.halts %}
        return;
{% endif %}
    } else if (s->reaction == RC_NONE || !rc_next_atomic(s)) {
{% if t.id in c.monitors.trigger_c %}
        if ({{ c.monitors.trigger_c[t.id] }})
            j = RC_REQUIREMENT; /* as a subspace naming its reaction would (a fault or a halt outranks it) */
{% endif %}
        switch (j) {
{% if t.id in c.monitors.trigger_c %}
        case RC_REQUIREMENT:
            rc_trigger(s, s->q.trigger);
            break;
{% endif %}
{% for sub in p.subspaces %}
        case {{ sub.enum }}: /* {{ sub.src }} */
{% if sub.act_c %}
            {{ sub.act_c }}
{% endif %}
            {{ "return;" if sub.halts else "break;" }}
{% endfor %}
        default:
            break;
        }
    }
{% else %}
    if (fault) { /* no partition: a fault reading halts */
        s->trace_subspace = RC_FAULT;
        rc_halt(s, {{ c.upper }}_FAULT, 0);
        return;
    }
{% endif %}
    rc_run(s);
}
{% endfor %}

{% if c.monitors %}
{{ mon.code(c) }}

{% endif %}
/* ---- the public API ------------------------------------------------------------------- */

{% if c.params %}
/* The params' defaults: reset copies them in whole. */
static const struct {{ c.prefix }}_params rc_param_defaults = {
{% for v in c.params %}
    .{{ v.field }} = {{ v.init }}{{ "," if not loop.last }}
{% endfor %}
};

{% endif %}
{% if c.memories %}
/* The memory's initial values. */
static const struct {{ c.prefix }}_memory rc_memory_initial = {
{% for v in c.memories %}
    .{{ v.field }} = {{ v.init }}{{ "," if not loop.last }}
{% endfor %}
};

{% endif %}
void {{ c.prefix }}_reset({{ c.prefix }}_state *s, const {{ c.prefix }}_outputs *initial)
{
    memset(s, 0, sizeof *s);
{% if c.params %}
    s->p = rc_param_defaults;
{% endif %}
{% if c.memories %}
    s->m = rc_memory_initial;
{% endif %}
    s->e = *initial;
    s->status = {{ c.upper }}_RUNNING;
    s->trace_task = 0;
    s->trace_subspace = RC_NONE;
    s->trace_reaction = RC_NONE;
{% if c.monitors %}
{{ mon.reset(c) }}
{% endif %}
    rc_enter(s, 0);
}

{% if c.params %}
/* The params set_param may change: the name, where the value is in the state, its type,
 * and the declared range, if one is. The names are arrays, not
 * pointers, so that the table holds no address to relocate and stays read-only data. */
typedef struct {
    char name[{{ c.param_name_size }}];
    size_t at;
    uint8_t type;
    bool ranged; /* a range is declared: lo .. hi */
    double lo, hi;
} rc_param;

enum { RC_PARAM_REAL, RC_PARAM_INT, RC_PARAM_BOOL };

static const rc_param rc_params[{{ c.params | length }}] = {
{% for v in c.params %}
    {{ v.row_c }}{{ "," if not loop.last }}
{% endfor %}
};

int {{ c.prefix }}_set_param({{ c.prefix }}_state *s, const char *name, double value)
{
    size_t i;
    for (i = 0; i < {{ c.params | length }}u; i++) {
        const rc_param *d = &rc_params[i];
        void *field = (char *)s + d->at;
        if (strcmp(name, d->name) != 0)
            continue;
        if (d->ranged && !(value >= d->lo && value <= d->hi))
            return -1; /* outside the declared range */
{% if "bool" in c.param_kinds %}
        if (d->type == RC_PARAM_BOOL) {
            if (value != 0.0 && value != 1.0)
                return -1;
            *(bool *)field = value == 1.0;
            return 0;
        }
{% endif %}
{% if "int" in c.param_kinds %}
        if (d->type == RC_PARAM_INT) {
            if (!(value >= -{{ int_value_max }} && value <= {{ int_value_max }}) || value != floor(value))
                return -1;
            *(int64_t *)field = (int64_t)value;
            return 0;
        }
{% endif %}
{% if "real" in c.param_kinds %}
        if (isnan(value))
            return -1;
{% for line in c.real_type.param_store %}
        {{ line }}
{% endfor %}
        return 0;
{% else %}
        return -1;
{% endif %}
    }
    return -1;
}
{% else %}
int {{ c.prefix }}_set_param({{ c.prefix }}_state *s, const char *name, double value)
{
    (void)s;
    (void)name;
    (void)value;
    return -1; /* the spec declares no param */
}
{% endif %}

/* One control period, steps 1 to 8, of a controller that is running. */
static void rc_period({{ c.prefix }}_state *s, const {{ c.prefix }}_inputs *in)
{
    bool fault;
    {{ c.prefix }}_outputs before;
{% if c.outputs or c.bool_reads %}
    size_t i;
{% endif %}
    before = s->e;
    s->trace_task = s->task;
    s->trace_subspace = RC_NONE;
    s->trace_reaction = RC_NONE;
    s->trace_step = 0;
    s->fault_cause = 0;

    /* 1. read every receptor */
{% for run in c.read_runs %}
{% if run.loop %}
    for (i = {{ run.first }}; i < {{ run.end }}u; i++) /* {{ run.fields }} */
        *rc_bool_at(s, i) = rc_read_bool(s, rc_bool_reads[i].receptor, *rc_bool_input(in, i));
{% else %}
{% set r = c.receptors[run.start] %}
    s->r.{{ r.field }} = {{ r.read_c }};
{% endif %}
{% endfor %}
{% if not c.receptors %}
    (void)in;
{% endif %}
    fault = s->fault_cause != 0; /* a fault reading */
{% if c.edge_receptors %}
    if (s->cycle == 0) { /* no edge fires in the first period */
{% for r in c.edge_receptors %}
        s->prev.{{ r.field }} = s->r.{{ r.field }};
{% endfor %}
    }
{% endif %}

    /* 2. the on handlers whose event fired, in source order; then the virtuals */
{% for h in c.handlers %}
{{ m.line(c, h.line) }}    if ({{ h.event.c }}) {
{{ m.statements(c, h.body, "        ") }}    }
{% endfor %}
{% for v in c.virtuals %}
{{ m.line(c, v.line) }}    s->v.{{ v.field }} = {{ v.expr.c }};
{% endfor %}
{{ m.restore(c) }}
    /* 3. a task whose until holds ends; its successor starts now */
    switch (s->task) {
{% for t in c.until_tasks %}
    case {{ t.enum }}:
{{ m.line(c, t.line) }}        if ({{ t.until.c }}) {
{{ m.restore(c) }}            rc_task_ended(s);
        }
        break;
{% endfor %}
    default:
        break;
    }
{% if c.until_tasks %}
    s->trace_task = s->task; /* the successor, if a task ended */
{% endif %}

    /* 4-7. classify, choose the reaction, execute one step */
    if (s->status == {{ c.upper }}_RUNNING) {
        switch (s->task) {
{% for t in c.tasks %}
        case {{ t.enum }}:
            rc_task_{{ t.id }}(s, fault);
            break;
{% endfor %}
        default:
            break;
        }
    }
{% if c.outputs %}
    /* 8. an effector left infinite or NaN is a run-time fault: it keeps its last value */
    for (i = 0; i < {{ c.outputs | length }}u; i++) {
        {{ c.real }} *now = rc_output(&s->e, i);
        if (!rc_finite(*now)) {
            *now = *rc_output(&before, i);
            rc_runtime_fault(s, RC_FAULT_EFFECTOR_0 + (int)i);
        }
    }
{% else %}
    (void)before;
{% endif %}
    if (s->fault)
        rc_halt(s, {{ c.upper }}_FAULT, 0);
{% if c.monitors %}
{% if c.monitors.triggers %}
    s->q.trigger = RC_NONE;
{% endif %}
    rc_monitor(s, s->cycle, 0); /* the requirements, on this period's readings and effectors */
    if (s->status != {{ c.upper }}_RUNNING)
        {{ c.prefix }}_finish(s);
{% endif %}
{% for r in c.edge_receptors %}
    s->prev.{{ r.field }} = s->r.{{ r.field }};
{% endfor %}
    if (s->cycle < INT64_MAX) /* saturates: after 2^63 - 1 periods, time stays put */
        s->cycle++;
}

{{ c.prefix }}_status {{ c.prefix }}_step({{ c.prefix }}_state *s, const {{ c.prefix }}_inputs *in,
    {{ c.prefix }}_outputs *out)
{
    if (s->status == {{ c.upper }}_RUNNING)
        rc_period(s, in);
    *out = s->e; /* a halted controller keeps its last outputs */
    return ({{ c.prefix }}_status)s->status;
}

const char *{{ c.prefix }}_message(const {{ c.prefix }}_state *s)
{
    switch (s->halt) {
{% for msg in c.messages %}
    case {{ loop.index }}:
        return {{ msg }};
{% endfor %}
    default:
        return NULL;
    }
}

const char *{{ c.prefix }}_fault(const {{ c.prefix }}_state *s)
{
    if (s->status != {{ c.upper }}_FAULT)
        return NULL;
    switch (s->fault_cause) {
{% for f in c.fault_causes %}
    case {{ f.enum }}:
        return {{ f.text_c }};
{% endfor %}
    default:
        return NULL;
    }
}

int {{ c.prefix }}_fault_receptor(const {{ c.prefix }}_state *s)
{
{% if c.receptors %}
    if (s->status == {{ c.upper }}_FAULT && s->fault_cause >= RC_FAULT_READING_0
        && s->fault_cause < RC_FAULT_READING_0 + {{ c.receptors | length }})
        return {{ c.fault_receptor_c }};
{% else %}
    (void)s; /* no receptors */
{% endif %}
    return -1;
}

const char *{{ c.prefix }}_task_name(int task)
{
    switch (task) {
{% for t in c.tasks %}
    case {{ t.enum }}:
        return {{ t.name_c }};
{% endfor %}
    default:
        return "";
    }
}

const char *{{ c.prefix }}_subspace_name(int task, int subspace)
{
    if (subspace == RC_FAULT)
        return "fault";
    switch (task) {
{% for t in c.partitioned_tasks %}
    case {{ t.enum }}:
        switch (subspace) {
{% for sub in t.partition.subspaces %}
        case {{ sub.enum }}:
            return {{ sub.name_c }};
{% endfor %}
        default:
            return "";
        }
{% endfor %}
    default:
        (void)subspace;
        return "";
    }
}

const char *{{ c.prefix }}_reaction_name(int reaction)
{
    switch (reaction) {
{% for r in c.reactions %}
    case {{ r.enum }}:
        return {{ r.name_c }};
{% endfor %}
    default:
        return "";
    }
}
{% if c.monitors %}
{{ mon.api(c) }}
{% endif %}
{% endblock %}
