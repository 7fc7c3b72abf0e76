{% extends "banner.j2" %}
{% import "macros.j2" as m %}
{% block body %}
/* Binds the controller {{ c.name }} to the bare-metal replay harness (runtime/embedded/hx.h):
 * the flat arrays of one trace row to the controller's structs and back. Written by
 * `reactc build --target`, not by `reactc compile`. */
#include "{{ c.prefix }}.h"

#include "hx.h"
{% if c.real_type.glue_headers %}

{% for h in c.real_type.glue_headers %}
#include <{{ h }}>
{% endfor %}
{% endif %}
{{ m.glue_helper(c, "rc_single") }}

static void rc_reset(void *state, const double *initial)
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

static int rc_set_param(void *state, const char *name, double value)
{
    return {{ c.prefix }}_set_param(({{ c.prefix }}_state *)state, name, value);
}

static int rc_step(void *state, const double *inputs, double *outputs, double *virtuals)
{
    {{ c.prefix }}_state *s = ({{ c.prefix }}_state *)state;
    {{ c.prefix }}_inputs in;
    {{ c.prefix }}_outputs out;
    {{ c.prefix }}_status status;
{{ m.step_flat(c) }}{# it ends its own last line #}
    return (int)status;
}

static void rc_info(const void *state, hx_step_info *info)
{
    const {{ c.prefix }}_state *s = (const {{ c.prefix }}_state *)state;
    info->task = {{ c.prefix }}_task_name(s->trace_task);
    info->subspace = {{ c.prefix }}_subspace_name(s->trace_task, s->trace_subspace);
    info->reaction = {{ c.prefix }}_reaction_name(s->trace_reaction);
    info->step = (long)s->trace_step;
}

static const char *rc_message(const void *state)
{
    const {{ c.prefix }}_state *s = (const {{ c.prefix }}_state *)state;
    const char *fault = {{ c.prefix }}_fault(s);
    return fault != NULL ? fault : {{ c.prefix }}_message(s);
}

static int rc_fault_receptor(const void *state)
{
    return {{ c.prefix }}_fault_receptor((const {{ c.prefix }}_state *)state);
}

{% if c.monitors %}
static int rc_judged(const void *state, size_t i, double *value)
{
    {{ c.prefix }}_judgement j;
    {{ c.prefix }}_judge((const {{ c.prefix }}_state *)state, (int)i, &j);
    *value = {{ c.monitors.to_double }}j.value;
    return j.judged;
}

static void rc_finish(void *state)
{
    {{ c.prefix }}_finish(({{ c.prefix }}_state *)state);
}

{% endif %}
int main(void)
{
    static const char *const receptors[] = {
{% for r in c.receptors %}
        {{ r.channel_c }},
{% endfor %}
        0
    };
    static const char *const virtual_names[] = {
{% for v in c.virtual_columns %}
        {{ v.name_c }},
{% endfor %}
        0
    };
    static const unsigned char virtual_kinds[] = {
{% for v in c.virtual_columns %}
        {{ kinds[v.ty] }},
{% endfor %}
        0
    };
    static const char *const output_names[] = {
{% for col in c.outputs %}
        {{ col.name_c }},
{% endfor %}
        0
    };
{% if c.monitors %}
    static const char *const requirement_names[] = {
{% for r in c.monitors.requirements %}
        {{ r.name_c }},
{% endfor %}
        0
    };
{% endif %}
    static {{ c.prefix }}_state state;
    hx_controller ctl;
    ctl.period = {{ c.period_c }};
    ctl.n_receptors = {{ c.receptors | length }};
    ctl.receptor_channels = receptors;
    ctl.n_virtuals = {{ c.virtual_columns | length }};
    ctl.virtual_names = virtual_names;
    ctl.virtual_kinds = virtual_kinds;
    ctl.n_outputs = {{ c.outputs | length }};
    ctl.output_names = output_names;
    ctl.state = &state;
    ctl.reset = rc_reset;
    ctl.set_param = rc_set_param;
    ctl.step = rc_step;
    ctl.info = rc_info;
    ctl.message = rc_message;
    ctl.fault_receptor = rc_fault_receptor;
    ctl.name = {{ c.name_c }};
{% if c.monitors %}
    ctl.n_requirements = {{ c.monitors.requirements | length }};
    ctl.requirement_names = requirement_names;
    ctl.judged = rc_judged;
    ctl.finish = rc_finish;
{% else %}
    ctl.n_requirements = 0;
    ctl.requirement_names = 0;
    ctl.judged = 0;
    ctl.finish = 0;
{% endif %}
    return hx_main(&ctl);
}
{% endblock %}
