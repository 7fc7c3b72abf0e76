/* rt_trace.c - the trace CSV: one header, then one row per period (docs/semantics.md, "The trace row"). */
#include "rt_trace.h"

#include "rt_value.h"

#include <stdlib.h>

#define TRACE_BUFFER_SIZE 65536

void rt_trace_write_header(FILE *f, const rt_controller_t *ctl)
{
    size_t i, k;
    fputs(RT_TRACE_FIXED_COLUMNS, f);
    for (i = 0; i < ctl->n_receptors; i++)
        fprintf(f, ",%s", ctl->receptors[i].channel);
    for (i = 0; i < ctl->n_virtuals; i++)
        fprintf(f, ",%s", ctl->virtuals[i].name);
    for (i = 0; i < ctl->n_effectors; i++) {
        const rt_effector_desc_t *e = &ctl->effectors[i];
        if (e->n_components == 0)
            fprintf(f, ",%s", e->name);
        for (k = 0; k < e->n_components; k++)
            fprintf(f, ",%s.%s", e->name, e->components[k]);
    }
    fputc('\n', f);
}

int rt_trace_open(rt_trace_t *tr, const char *path, const rt_controller_t *ctl, char *err,
                  size_t errlen)
{
    tr->ctl = ctl;
    tr->buffer = NULL;
    if (rt_afile_open(&tr->file, path, err, errlen) != RT_OK)
        return RT_ERR_USAGE;
    tr->buffer = malloc(TRACE_BUFFER_SIZE);
    if (tr->buffer == NULL) {
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        rt_afile_abort(&tr->file);
        return RT_ERR_USAGE;
    }
    /* stdout outlives the trace, so it must keep a buffer of its own (the header below
     * makes stdio allocate it before the first period). */
    if (tr->file.mode != RT_AFILE_STDOUT)
        setvbuf(tr->file.f, tr->buffer, _IOFBF, TRACE_BUFFER_SIZE);
    rt_trace_write_header(tr->file.f, ctl);
    return RT_OK;
}

static void put_value(FILE *f, rt_kind_t kind, double v)
{
    char text[RT_VALUE_TEXT_MAX];
    rt_value_format(text, kind, v);
    fputc(',', f);
    fputs(text, f);
}

static const char *or_empty(const char *s)
{
    return s != NULL ? s : "";
}

void rt_trace_row(rt_trace_t *tr, double t, const rt_step_info_t *info, const double *inputs,
                  const double *virtuals, const double *outputs)
{
    const rt_controller_t *ctl = tr->ctl;
    FILE *f = tr->file.f;
    char text[RT_VALUE_TEXT_MAX];
    size_t i;
    rt_value_format_real(text, t);
    fprintf(f, "%s,%s,%s,%s,%ld", text, or_empty(info->task), or_empty(info->subspace),
            or_empty(info->reaction), info->step);
    /* Receptors print as the raw doubles read, whatever their kind, so replay is exact. */
    for (i = 0; i < ctl->n_receptors; i++)
        put_value(f, RT_REAL, inputs[i]);
    for (i = 0; i < ctl->n_virtuals; i++)
        put_value(f, ctl->virtuals[i].kind, virtuals[i]);
    for (i = 0; i < ctl->n_outputs; i++)
        put_value(f, RT_REAL, outputs[i]);
    fputc('\n', f);
}

/* The buffer may only go after fclose, which the commit/abort below perform. */
int rt_trace_commit(rt_trace_t *tr, char *err, size_t errlen)
{
    int rc = rt_afile_commit(&tr->file, err, errlen);
    free(tr->buffer);
    tr->buffer = NULL;
    return rc;
}

void rt_trace_abort(rt_trace_t *tr)
{
    rt_afile_abort(&tr->file);
    free(tr->buffer);
    tr->buffer = NULL;
}
