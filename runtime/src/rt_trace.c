/* rt_trace.c - the host's --trace file: the rows of rt_trace_write.c into an output file that
 * appears whole or not at all (rt_file.h). */
#include "rt_trace.h"

#include <stdlib.h>
#include <string.h>

#define TRACE_BUFFER_SIZE 65536

static int write_file(void *ctx, const char *data, size_t n)
{
    return fwrite(data, 1, n, (FILE *)ctx) == n ? 0 : -1;
}

static size_t effector_slots(const rt_effector_desc_t *e)
{
    return e->n_components == 0 ? 1 : e->n_components;
}

/* The layout's arrays and the output names ("robot.x") in one block, then the buffer. */
static int make_layout(rt_trace_t *tr, const rt_controller_t *ctl)
{
    size_t i, k, slot = 0, n_out = 0, text_len = 0;
    const char **names;
    unsigned char *kinds;
    char *text, *buffer;
    for (i = 0; i < ctl->n_effectors; i++) {
        const rt_effector_desc_t *e = &ctl->effectors[i];
        n_out += effector_slots(e);
        for (k = 0; k < e->n_components; k++)
            text_len += strlen(e->name) + strlen(e->components[k]) + 2;
    }
    tr->layout.cells = calloc(ctl->n_receptors + ctl->n_virtuals + n_out + 1, sizeof *tr->layout.cells);
    names = malloc((ctl->n_receptors + ctl->n_virtuals + n_out + ctl->n_requirements + 1) * sizeof *names
                   + ctl->n_virtuals + 1 + text_len + TRACE_BUFFER_SIZE);
    if (names == NULL || tr->layout.cells == NULL) {
        free(names);
        free(tr->layout.cells);
        tr->layout.cells = NULL;
        return RT_ERR_USAGE;
    }
    kinds = (unsigned char *)(names + ctl->n_receptors + ctl->n_virtuals + n_out + ctl->n_requirements + 1);
    text = (char *)(kinds + ctl->n_virtuals + 1);
    buffer = text + text_len;
    tr->storage = names;
    tr->layout.n_receptors = ctl->n_receptors;
    tr->layout.receptors = names;
    for (i = 0; i < ctl->n_receptors; i++)
        names[i] = ctl->receptors[i].channel;
    tr->layout.n_virtuals = ctl->n_virtuals;
    tr->layout.virtuals = names + ctl->n_receptors;
    tr->layout.virtual_kinds = kinds;
    for (i = 0; i < ctl->n_virtuals; i++) {
        names[ctl->n_receptors + i] = ctl->virtuals[i].name;
        kinds[i] = (unsigned char)ctl->virtuals[i].kind;
    }
    tr->layout.outputs = names + ctl->n_receptors + ctl->n_virtuals;
    tr->layout.n_outputs = n_out;
    for (i = 0; i < ctl->n_effectors; i++) {
        const rt_effector_desc_t *e = &ctl->effectors[i];
        char **at = (char **)&tr->layout.outputs[slot];
        if (e->n_components == 0)
            *at = (char *)e->name;
        for (k = 0; k < e->n_components; k++) {
            size_t len = strlen(e->name) + strlen(e->components[k]) + 2;
            at[k] = text;
            memcpy(text, e->name, strlen(e->name));
            text[strlen(e->name)] = '.';
            memcpy(text + strlen(e->name) + 1, e->components[k], strlen(e->components[k]) + 1);
            text += len;
        }
        slot += effector_slots(e);
    }
    tr->layout.n_requirements = ctl->n_requirements;
    tr->layout.requirements = names + ctl->n_receptors + ctl->n_virtuals + n_out;
    for (i = 0; i < ctl->n_requirements; i++)
        names[ctl->n_receptors + ctl->n_virtuals + n_out + i] = ctl->requirements[i].name;
    rt_out_init(&tr->out, buffer, TRACE_BUFFER_SIZE, write_file, NULL);
    return RT_OK;
}

int rt_trace_open(rt_trace_t *tr, const char *path, const rt_controller_t *ctl, char *err,
                  size_t errlen)
{
    tr->storage = NULL;
    tr->layout.cells = NULL;
    if (rt_afile_open(&tr->file, path, err, errlen) != RT_OK)
        return RT_ERR_USAGE;
    if (make_layout(tr, ctl) != RT_OK) {
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        rt_afile_abort(&tr->file);
        return RT_ERR_USAGE;
    }
    tr->out.ctx = tr->file.f;
    /* The rows are buffered here, in blocks of TRACE_BUFFER_SIZE: a file needs no stdio buffer
     * of its own (stdout keeps its own, which the rest of the run writes through too). */
    if (tr->file.mode != RT_AFILE_STDOUT)
        setvbuf(tr->file.f, NULL, _IONBF, 0);
    rt_trace_put_header(&tr->out, &tr->layout);
    return RT_OK;
}

void rt_trace_row(rt_trace_t *tr, double t, const rt_step_info_t *info, const double *inputs,
                  const double *virtuals, const double *outputs)
{
    rt_trace_put_row(&tr->out, &tr->layout, t, info, inputs, virtuals, outputs);
}

int rt_trace_commit(rt_trace_t *tr, char *err, size_t errlen)
{
    int rc;
    rt_out_flush(&tr->out); /* a failed fwrite leaves ferror set, which the commit sees */
    rc = rt_afile_commit(&tr->file, err, errlen);
    free(tr->storage);
    free(tr->layout.cells);
    tr->storage = NULL;
    tr->layout.cells = NULL;
    return rc;
}

void rt_trace_abort(rt_trace_t *tr)
{
    if (tr->storage != NULL && tr->file.mode == RT_AFILE_STDOUT)
        rt_out_flush(&tr->out); /* a stream keeps what it was sent */
    rt_afile_abort(&tr->file);
    free(tr->storage);
    free(tr->layout.cells);
    tr->storage = NULL;
    tr->layout.cells = NULL;
}
