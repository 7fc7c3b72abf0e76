{% extends "banner.j2" %}
{% import "macros.j2" as m %}
{% block body %}
/* Binds the controller {{ c.name }} to a backend through the reactc runtime: receptors and
 * effectors to channels by name, the period loop, traces and reports (see rt.h). */
#include "{{ c.prefix }}.h"

#include "rt.h"
#include "rt_replay.h"
#include "rt_sim.h"
#include "rt_value.h"

#include <stdio.h>

{% for h in c.main_headers %}
#include <{{ h }}>
{% endfor %}

/* Backends beyond sim and replay: the generated Makefile writes backends.h from its
 * BACKENDS variable (make BACKENDS=rt_backend_mybot BACKEND_SRC=rt_mybot.c). */
#ifdef RC_BACKENDS_H
#include "backends.h"
#endif
#ifndef RC_EXTRA_BACKENDS
#define RC_EXTRA_BACKENDS
#endif
/* The MuJoCo backend, when the Makefile found the reactc[mujoco] extra (RC_HAVE_MUJOCO);
 * without it, --backend mujoco is refused with how to get it. */
#ifdef RC_HAVE_MUJOCO
#include "rt_mujoco.h"
#define RC_MUJOCO_BACKEND , &rt_backend_mujoco
#else
#define RC_MUJOCO_BACKEND
#endif
{{ m.glue_helper(c, "rc_single") }}

static void rc_ctl_reset(void *state, const double *initial)
{
    {{ c.prefix }}_outputs o;
{% for col in c.outputs %}
    o.{{ col.c }} = {{ col.from_runtime_c }};
{% endfor %}
{% if not c.outputs %}
    (void)initial;
    o.unused_ = 0;
{% endif %}
    {{ c.prefix }}_reset(({{ c.prefix }}_state *)state, &o);
}

static int rc_ctl_set_param(void *state, size_t index, double value)
{
{% if not c.params %}
    (void)state;
    (void)index;
    (void)value;
    return RT_ERR_USAGE; /* no params */
{% else %}
    static const char *const names[] = {
{% for v in c.params %}
        {{ v.name_c }},
{% endfor %}
        NULL
    };
    if (index >= {{ c.params | length }})
        return RT_ERR_USAGE;
    return {{ c.prefix }}_set_param(({{ c.prefix }}_state *)state, names[index], value) == 0
        ? RT_OK : RT_ERR_USAGE;
{% endif %}
}

/* One controller instance, and the text of its fault message (the state comes first, so a
 * pointer to the instance is a pointer to the state). */
typedef struct rc_instance {
    {{ c.prefix }}_state s;
    char message[RT_MESSAGE_MAX];
} rc_instance;

/* Why the controller halted with status fault, with the reading that did it. */
static const char *rc_fault_message(rc_instance *self, const double *inputs)
{
    const char *what = {{ c.prefix }}_fault(&self->s);
    int receptor = {{ c.prefix }}_fault_receptor(&self->s);
    char value[RT_VALUE_TEXT_MAX];
    if (what == NULL || receptor < 0)
        return what;
    rt_value_format_real(value, inputs[receptor]);
    snprintf(self->message, sizeof self->message, "%s (it read %s)", what, value);
    return self->message;
}

static rt_status_t rc_ctl_step(void *state, const double *inputs, double *outputs, double *virtuals,
                            rt_step_info_t *info)
{
    rc_instance *self = (rc_instance *)state;
    {{ c.prefix }}_state *s = &self->s;
    {{ c.prefix }}_inputs in;
    {{ c.prefix }}_outputs out;
    {{ c.prefix }}_status status;
{{ m.step_flat(c) }}{# it ends its own last line #}
    info->task = {{ c.prefix }}_task_name(s->trace_task);
    info->subspace = {{ c.prefix }}_subspace_name(s->trace_task, s->trace_subspace);
    info->reaction = {{ c.prefix }}_reaction_name(s->trace_reaction);
    info->step = (long)s->trace_step;
    info->message = status == {{ c.upper }}_FAULT ? rc_fault_message(self, inputs) : {{ c.prefix }}_message(s);
    switch (status) {
    case {{ c.upper }}_HALT_OK:
        return RT_HALT_OK;
    case {{ c.upper }}_HALT_ERROR:
        return RT_HALT_ERROR;
    case {{ c.upper }}_FAULT:
        return RT_FAULT;
    default:
        return RT_RUNNING;
    }
}

{% if c.monitors %}
/* Every requirement's judgement so far, for the trace and the report. */
static void rc_ctl_judge(const void *state, rt_judgement_t *out)
{
    const {{ c.prefix }}_state *s = (const {{ c.prefix }}_state *)state;
    {{ c.prefix }}_judgement j;
    int i;
    for (i = 0; i < {{ c.upper }}_REQUIREMENTS; i++) {
        {{ c.prefix }}_judge(s, i, &j);
        out[i].judged = j.judged;
        out[i].period = (long)j.period;
        out[i].value = {{ c.monitors.to_double }}j.value;
        out[i].verdict = j.verdict;
        out[i].robustness = {{ c.monitors.to_double }}j.robustness;
        out[i].first_violation = (long)j.first_violation;
        out[i].first_fault = (long)j.first_fault;
        out[i].periods = (long)j.periods;
    }
}

static void rc_ctl_finish(void *state)
{
    {{ c.prefix }}_finish(({{ c.prefix }}_state *)state);
}

{% endif %}
int main(int argc, char **argv)
{
{% for name, init in c.long_texts_main %}
    static const char {{ name }}[] = {{ init }}; /* a channel too long for one literal */
{% endfor %}
    static const rt_receptor_desc_t receptors[] = {
{% for r in c.receptors %}
        { {{ r.name_c }}, {{ r.channel_c }}, {{ kinds[r.ty] }} },
{% endfor %}
        {NULL, NULL, RT_REAL}
    };
{% for e in c.compound_effectors %}
    static const char *const rc_components_{{ e.field }}[] = {
        {% for comp in e.components %}{{ comp.name_c }}, {% endfor %}NULL
    };
{% endfor %}
    static const rt_effector_desc_t effectors[] = {
{% for e in c.effectors %}
        { {{ e.name_c }}, {{ e.channel_c }}, {{ e.components | length }}, {{ ("rc_components_" ~ e.field) if e.components else "NULL" }} },
{% endfor %}
        {NULL, NULL, 0, NULL}
    };
    static const rt_column_desc_t virtuals[] = {
{% for v in c.virtual_columns %}
        { {{ v.name_c }}, {{ kinds[v.ty] }} },
{% endfor %}
        {NULL, RT_REAL}
    };
    static const rt_param_desc_t params[] = {
{% for v in c.params %}
        { {{ v.name_c }}, {{ kinds[v.ty] }}, {{ v.default_c }} },
{% endfor %}
        {NULL, RT_REAL, 0.0}
    };
{% if c.monitors %}
    static const rt_requirement_desc_t requirements[] = {
{% for r in c.monitors.requirements %}
        { {{ r.name_c }}, {{ r.text_c }}, {{ r.horizon }} },
{% endfor %}
    };
{% endif %}
    static const rt_backend_ops_t *const backends[] = {&rt_backend_sim, &rt_backend_replay RC_MUJOCO_BACKEND RC_EXTRA_BACKENDS};
    rt_controller_t ctl;
    rc_instance state;

    ctl.name = {{ c.name_c }};
    ctl.period = {{ c.period_c }};
    ctl.n_receptors = {{ c.receptors | length }};
    ctl.receptors = receptors;
    ctl.n_virtuals = {{ c.virtual_columns | length }};
    ctl.virtuals = virtuals;
    ctl.n_effectors = {{ c.effectors | length }};
    ctl.effectors = effectors;
    ctl.n_outputs = {{ c.outputs | length }};
    ctl.n_params = {{ c.params | length }};
    ctl.params = params;
    ctl.reset = rc_ctl_reset;
    ctl.set_param = rc_ctl_set_param;
    ctl.step = rc_ctl_step;
{% if c.monitors %}
    ctl.n_requirements = {{ c.monitors.requirements | length }};
    ctl.requirements = requirements;
    ctl.judge = rc_ctl_judge;
    ctl.finish = rc_ctl_finish;
{% else %}
    ctl.n_requirements = 0;
    ctl.requirements = NULL;
    ctl.judge = NULL;
    ctl.finish = NULL;
{% endif %}
    return rt_main(&ctl, &state, backends, sizeof backends / sizeof backends[0], argc, argv);
}
{% endblock %}
