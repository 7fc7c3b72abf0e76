/* rt_trace_write.c - the trace's header and rows as text into a buffered writer: the one
 * trace writer, of the host's --trace and of the bare-metal harness alike. */
#include "rt_trace.h"

#include "rt_value.h"

#include <stdio.h>
#include <string.h>

static void put_field(rt_out_t *o, const char *s)
{
    rt_out_write(o, ",", 1);
    if (s != NULL)
        rt_out_puts(o, s);
}

void rt_trace_put_header(rt_out_t *o, const rt_trace_layout_t *layout)
{
    size_t i;
    rt_out_puts(o, RT_TRACE_FIXED_COLUMNS);
    for (i = 0; i < layout->n_receptors; i++)
        put_field(o, layout->receptors[i]);
    for (i = 0; i < layout->n_virtuals; i++)
        put_field(o, layout->virtuals[i]);
    for (i = 0; i < layout->n_outputs; i++)
        put_field(o, layout->outputs[i]);
    rt_out_write(o, "\n", 1);
}

static void put_value(rt_out_t *o, rt_kind_t kind, double v)
{
    char text[RT_VALUE_TEXT_MAX];
    rt_value_format(text, kind, v);
    put_field(o, text);
}

void rt_trace_put_row(rt_out_t *o, const rt_trace_layout_t *layout, double t, const rt_step_info_t *info,
                      const double *inputs, const double *virtuals, const double *outputs)
{
    char text[RT_VALUE_TEXT_MAX + 24];
    size_t i;
    rt_value_format_real(text, t);
    rt_out_puts(o, text);
    put_field(o, info->task);
    put_field(o, info->subspace);
    put_field(o, info->reaction);
    snprintf(text, sizeof text, ",%ld", info->step);
    rt_out_puts(o, text);
    for (i = 0; i < layout->n_receptors; i++)
        put_value(o, RT_REAL, inputs[i]);
    for (i = 0; i < layout->n_virtuals; i++)
        put_value(o, (rt_kind_t)layout->virtual_kinds[i], virtuals[i]);
    for (i = 0; i < layout->n_outputs; i++)
        put_value(o, RT_REAL, outputs[i]);
    rt_out_write(o, "\n", 1);
}
