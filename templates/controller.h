{% extends "banner.j2" %}
{% import "macros.j2" as m %}
{% import "monitors.j2" as mon %}
{% block body %}
#ifndef {{ c.upper }}_H
#define {{ c.upper }}_H

#include <stdbool.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What one call of {{ c.prefix }}_step returned. */
typedef enum {{ c.prefix }}_status {
    {{ c.upper }}_RUNNING = 0,
    {{ c.upper }}_HALT_OK = 1,
    {{ c.upper }}_HALT_ERROR = 2,
    {{ c.upper }}_FAULT = 3
} {{ c.prefix }}_status;

/* The receptor readings of one period, as read (bool: 0 or 1). A reading that is NaN,
 * outside its declared range, or not a bool/integer where one is declared is a fault. */
typedef struct {{ c.prefix }}_inputs {
{% for r in c.receptors %}
    {{ c.real }} {{ r.field }}; /* {{ r.name }} : {{ r.ty }}{% if r.lo %} [{{ r.lo }} .. {{ r.hi }}]{% endif %}, channel "{{ r.channel_comment }}" */
{% endfor %}
{% if not c.receptors %}
    char unused_; /* no receptors */
{% endif %}
} {{ c.prefix }}_inputs;

/* The effectors' values (absolute, not increments). */
typedef struct {{ c.prefix }}_outputs {
{% for e in c.effectors %}
{% if e.components %}
    struct {
{% for comp in e.components %}
        {{ c.real }} {{ comp.field }};
{% endfor %}
    } {{ e.field }}; /* channel "{{ e.channel_comment }}" */
{% else %}
    {{ c.real }} {{ e.field }}; /* channel "{{ e.channel_comment }}" */
{% endif %}
{% endfor %}
{% if not c.effectors %}
    char unused_; /* no effectors */
{% endif %}
} {{ c.prefix }}_outputs;

/* Where a reaction is in its sequence of steps. */
typedef struct {{ c.prefix }}_position {
    uint32_t n;    /* steps executed by this instance */
    {{ c.k_ctype }} k;    /* steps executed of the current steps group */
    {{ c.item_ctype }} item; /* index of the item that runs next */
} {{ c.prefix }}_position;

/* The whole controller state c (plus e and the readings): one per instance, no globals. */
typedef struct {{ c.prefix }}_state {
    struct {{ c.prefix }}_params { /* params, set by reset and {{ c.prefix }}_set_param */
{{ m.struct_fields(c.params, "unused_") }}    } p;
    struct {{ c.prefix }}_memory { /* memory */
{{ m.struct_fields(c.memories, "unused_") }}    } m;
    {{ c.prefix }}_outputs e; /* effectors */
    struct { /* virtual readings of this period */
{{ m.struct_fields(c.virtual_columns, "unused_") }}    } v;
    int64_t cycle;  /* periods run; time = cycle * dt */
    {{ c.prefix }}_position main; /* the main reaction's position, kept while suspended */
    {{ c.prefix }}_position corr; /* the running corrective reaction's position */
    uint32_t trace_step; /* 1-based index of the step executed this period, 0 none */
    {{ c.index_ctype }} task;           /* current task */
    {{ c.index_ctype }} reaction;       /* current reaction, -1 none */
    {{ c.index_ctype }} trace_task;     /* task of this period's step */
    {{ c.index_ctype }} trace_subspace; /* subspace classified: -1 none, -2 fault */
    {{ c.index_ctype }} trace_reaction; /* reaction that executed a step, -1 none */
    uint8_t status;  /* a {{ c.prefix }}_status */
    {{ c.halt_ctype }} halt;    /* which halt error message, 0 none */
    bool fault;      /* a run-time fault this period (int overflow, division by zero, ...) */
    {{ c.cause_ctype }} fault_cause; /* why this period faults ({{ c.prefix }}_fault names it), 0 none */
    struct { /* receptor readings of this period */
{{ m.struct_fields(c.receptors, "unused_") }}    } r;
    struct { /* readings of the previous period, for rise() and fall() */
{{ m.struct_fields(c.edge_receptors, "unused_") }}    } prev;
{% if c.monitors %}
{{ mon.state(c) }}
{% endif %}
} {{ c.prefix }}_state;

/* Start over: params at their defaults, memory at its initial values, the first task. */
void {{ c.prefix }}_reset({{ c.prefix }}_state *s, const {{ c.prefix }}_outputs *initial);

/* Set a param by its spec name; 0, or -1 for an unknown name or a value of the wrong kind. */
int {{ c.prefix }}_set_param({{ c.prefix }}_state *s, const char *name, double value);

/* Run one control period. After a halt, returns the same status and changes nothing. */
{{ c.prefix }}_status {{ c.prefix }}_step({{ c.prefix }}_state *s, const {{ c.prefix }}_inputs *in,
    {{ c.prefix }}_outputs *out);

/* After a halt with status fault, what faulted (a receptor and its domain, an int
 * overflow, ...); NULL otherwise. */
const char *{{ c.prefix }}_fault(const {{ c.prefix }}_state *s);

/* After a halt on a fault reading, the receptor's index in {{ c.prefix }}_inputs order; else -1. */
int {{ c.prefix }}_fault_receptor(const {{ c.prefix }}_state *s);

/* The message of a halt error, or NULL. */
const char *{{ c.prefix }}_message(const {{ c.prefix }}_state *s);

/* Names for traces: the task, subspace ("" none, "fault") and reaction ("" none). */
const char *{{ c.prefix }}_task_name(int task);
const char *{{ c.prefix }}_subspace_name(int task, int subspace);
const char *{{ c.prefix }}_reaction_name(int reaction);
{% if c.monitors %}
{{ mon.header(c) }}
{% endif %}

#ifdef __cplusplus
}
#endif
#endif
{% endblock %}
