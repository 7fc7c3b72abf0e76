/* rt_trace.h - the trace CSV: one header, then one row per period (docs/semantics.md, "The trace row"). */
#ifndef REACTC_RT_TRACE_H
#define REACTC_RT_TRACE_H

#include "rt.h"
#include "rt_file.h"
#include "rt_io.h"
#include "rt_value.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- the rows, on any platform: text into a buffered writer ---------------------------- */

/* The columns after the fixed ones, as flat lists: what a row needs to know of a controller. */
typedef struct rt_trace_layout {
    size_t n_receptors;
    const char *const *receptors;       /* channel names, one per input slot */
    size_t n_virtuals;
    const char *const *virtuals;        /* names */
    const unsigned char *virtual_kinds; /* rt_kind_t of each */
    size_t n_outputs;
    const char *const *outputs;         /* "conveyor", "robot.x", ... one per output slot */
    rt_value_cell_t *cells;             /* n_receptors + n_virtuals + n_outputs, zeroed; or NULL */
    size_t n_requirements;
    const char *const *requirements;    /* names: the columns rob.NAME */
} rt_trace_layout_t;

/* Longest text one value takes in a row: its comma, then the number. */
#define RT_TRACE_VALUE_MAX 40

/* Write the header line. */
void rt_trace_put_header(rt_out_t *o, const rt_trace_layout_t *layout);

/* Write the row of one period: time, step info, receptors (as the raw doubles read, whatever
 * their kind, so that replay is exact), virtuals by kind, effector components, and each
 * requirement's robustness in the period it judged (info->judgements; empty where none). */
void rt_trace_put_row(rt_out_t *o, const rt_trace_layout_t *layout, double t, const rt_step_info_t *info,
                      const double *inputs, const double *virtuals, const double *outputs);

/* ---- the host's trace file ------------------------------------------------------------ */

/* A trace being written to a file for one controller. */
typedef struct rt_trace {
    rt_afile_t file;
    rt_out_t out;
    rt_trace_layout_t layout;
    void *storage; /* the buffer and the layout's arrays, allocated at open so that rows never allocate */
} rt_trace_t;

/* Start a trace at path (atomically) and write its header; 0 or RT_ERR_USAGE. */
int rt_trace_open(rt_trace_t *tr, const char *path, const rt_controller_t *ctl, char *err,
                  size_t errlen);

/* Write the row of one period. */
void rt_trace_row(rt_trace_t *tr, double t, const rt_step_info_t *info, const double *inputs,
                  const double *virtuals, const double *outputs);

/* Finish the trace and move it into place; 0 or RT_ERR_USAGE (e.g. the disk filled up). */
int rt_trace_commit(rt_trace_t *tr, char *err, size_t errlen);

/* Drop the trace, leaving any earlier file at its path untouched; safe on a zeroed trace. */
void rt_trace_abort(rt_trace_t *tr);

#ifdef __cplusplus
}
#endif
#endif
