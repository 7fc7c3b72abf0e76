/* rt_trace.h - the trace CSV: one header, then one row per period (docs/semantics.md, "The trace row"). */
#ifndef REACTC_RT_TRACE_H
#define REACTC_RT_TRACE_H

#include "rt.h"
#include "rt_file.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A trace being written for one controller. */
typedef struct rt_trace {
    rt_afile_t file;
    const rt_controller_t *ctl;
    char *buffer; /* stdio buffer, allocated at open so that rows never allocate */
} rt_trace_t;

/* Start a trace at path (atomically) and write its header; 0 or RT_ERR_USAGE. */
int rt_trace_open(rt_trace_t *tr, const char *path, const rt_controller_t *ctl, char *err,
                  size_t errlen);

/* Write the row of one period: time, step info, receptors, virtuals, effector components. */
void rt_trace_row(rt_trace_t *tr, double t, const rt_step_info_t *info, const double *inputs,
                  const double *virtuals, const double *outputs);

/* Finish the trace and move it into place; 0 or RT_ERR_USAGE (e.g. the disk filled up). */
int rt_trace_commit(rt_trace_t *tr, char *err, size_t errlen);

/* Drop the trace, leaving any earlier file at its path untouched; safe on a zeroed trace. */
void rt_trace_abort(rt_trace_t *tr);

/* Write the header line alone to f (the trace's first line). */
void rt_trace_write_header(FILE *f, const rt_controller_t *ctl);

#ifdef __cplusplus
}
#endif
#endif
