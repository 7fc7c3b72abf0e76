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
    for (i = 0; i < layout->n_requirements; i++) {
        rt_out_puts(o, "," RT_ROBUSTNESS_PREFIX);
        rt_out_puts(o, layout->requirements[i]);
    }
    rt_out_write(o, "\n", 1);
}

/* ",TEXT" of one value into the writer, through the column's cell where the layout keeps
 * them: most columns of a trace hold still for many periods, and a repeated value is not
 * formatted again. The text is copied as the cell's whole array, a fixed size the compiler
 * copies in two moves, then counted at its length. */
static void put_value(rt_out_t *o, rt_value_cell_t *cell, rt_kind_t kind, double v)
{
    char *at = rt_out_reserve(o, RT_VALUE_TEXT_MAX + 1);
    size_t n;
    if (at == NULL)
        return; /* no writer's buffer is this small */
    at[0] = ',';
    if (cell != NULL) {
        rt_value_format_cell(cell, kind, v, &n);
        memcpy(at + 1, cell->text, RT_VALUE_TEXT_MAX);
    } else {
        rt_value_format(at + 1, kind, v);
        n = strlen(at + 1);
    }
    rt_out_advance(o, n + 1);
}

/* ",N" of the step index, a long. */
static void put_step(rt_out_t *o, long step)
{
    char text[24], *p = text + sizeof text;
    unsigned long u = step < 0 ? 0UL - (unsigned long)step : (unsigned long)step;
    do {
        *--p = (char)('0' + u % 10);
        u /= 10;
    } while (u != 0);
    if (step < 0)
        *--p = '-';
    *--p = ',';
    rt_out_write(o, p, (size_t)(text + sizeof text - p));
}

void rt_trace_put_row(rt_out_t *o, const rt_trace_layout_t *layout, double t, const rt_step_info_t *info,
                      const double *inputs, const double *virtuals, const double *outputs)
{
    char text[RT_VALUE_TEXT_MAX];
    rt_value_cell_t *cells = layout->cells;
    size_t i, at = 0;
    rt_value_format_real(text, t);
    rt_out_puts(o, text);
    put_field(o, info->task);
    put_field(o, info->subspace);
    put_field(o, info->reaction);
    put_step(o, info->step);
    for (i = 0; i < layout->n_receptors; i++, at++)
        put_value(o, cells != NULL ? &cells[at] : NULL, RT_REAL, inputs[i]);
    for (i = 0; i < layout->n_virtuals; i++, at++)
        put_value(o, cells != NULL ? &cells[at] : NULL, (rt_kind_t)layout->virtual_kinds[i], virtuals[i]);
    for (i = 0; i < layout->n_outputs; i++, at++)
        put_value(o, cells != NULL ? &cells[at] : NULL, RT_REAL, outputs[i]);
    for (i = 0; i < layout->n_requirements; i++) { /* robustness moves every period: no cell */
        if (info->judgements != NULL && info->judgements[i].judged)
            put_value(o, NULL, RT_REAL, info->judgements[i].value);
        else
            rt_out_write(o, ",", 1);
    }
    rt_out_write(o, "\n", 1);
}
