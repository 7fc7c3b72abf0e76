/* rt_trace_read.h - a trace CSV read back as replay input (docs/replay-input.md): the header,
 * its columns by name, then one row per period with its `t` checked against the period. The
 * host's replay backend and the bare-metal harness read through this one reader. */
#ifndef REACTC_RT_TRACE_READ_H
#define REACTC_RT_TRACE_READ_H

#include "rt_io.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Says a warning (one line, no newline at its end) where the platform says them. */
typedef void (*rt_warn_fn)(void *ctx, const char *text);

/* A trace being read. The caller gives the line reader, the header's storage (line_max + 1
 * bytes) and, once the header's fields are counted, the names and fields arrays. */
typedef struct rt_trace_in {
    rt_lines_t lines;
    const char *path;    /* for messages */
    double period;       /* the controller's, s: each row's t is checked against it */
    rt_warn_fn warn;     /* the t warning, once (may be NULL: none) */
    void *warn_ctx;
    char *header;        /* the header line, split into names */
    char **names;
    char **fields;       /* one row split in place */
    size_t n_columns;
    size_t t_column;
    long blank_line;     /* the first blank line seen, 0 if none: fine only at the end */
    int warned;
} rt_trace_in_t;

/* Set up a reader over lines (initialised) into header[lines.line_max + 1]. */
void rt_trace_in_init(rt_trace_in_t *in, const rt_lines_t *lines, const char *path, double period,
                      char *header, rt_warn_fn warn, void *warn_ctx);

/* Read the header line and count its fields (in->n_columns); 0 or RT_ERR_INPUT. */
int rt_trace_in_read_header(rt_trace_in_t *in, char *err, size_t errlen);

/* Split the header into names[n_columns] (fields[n_columns] is the rows' storage) and find
 * its `t`; 0 or RT_ERR_INPUT. */
int rt_trace_in_split_header(rt_trace_in_t *in, char **names, char **fields, char *err, size_t errlen);

/* The column named name: 1 and *column, or 0 with the reason in err (and a hint when a
 * column has the name with blanks around it). */
int rt_trace_in_column(const rt_trace_in_t *in, const char *name, size_t *column, char *err,
                       size_t errlen);

/* The next row, for period cycle at time t: 0, RT_END after the last, or RT_ERR_INPUT (a blank
 * line before more rows, the wrong number of fields). A t that is off by more than half a
 * period is warned about once, and the row is read all the same. */
int rt_trace_in_row(rt_trace_in_t *in, long cycle, double t, char *err, size_t errlen);

/* The number in column `column` of the row: 0, or RT_ERR_INPUT when it is not one. */
int rt_trace_in_number(const rt_trace_in_t *in, size_t column, double *out, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
