/* rt_args.h - the controller binary's command line (docs/generated-code.md, "main.c, the runtime and backends"). */
#ifndef REACTC_RT_ARGS_H
#define REACTC_RT_ARGS_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The parsed command line; strings point into argv (NULL when not given). */
typedef struct rt_args {
    const char *backend;
    const char *scenario;
    const char *input;
    const char *trace;
    const char *report;
    const char *batch;   /* --batch F: run one episode per row of F */
    const char *results; /* --results F: one row per episode of the batch */
    const char *model;   /* --model F: the world's model file (the mujoco backend's MJCF) */
    size_t n_sets;
    const char **sets; /* every --set NAME=VALUE in order, each known to contain '=' */
    int help;
    int settings; /* --settings: print the params and the backend's settings as JSON */
    int realtime; /* --realtime: wake on absolute deadlines (Linux) */
    long priority;     /* --priority N: SCHED_FIFO priority, or -1 */
    long cpu;          /* --cpu K: the one CPU to run on, or -1 */
    long max_overruns; /* --max-overruns N: halt (exit 6) after N overruns, or -1 */
} rt_args_t;

/* Parse argv (both "--flag value" and "--flag=value"); 0 or RT_ERR_USAGE with err set. */
int rt_args_parse(rt_args_t *args, int argc, char **argv, char *err, size_t errlen);

/* Release what rt_args_parse allocated; safe on a zeroed args. */
void rt_args_free(rt_args_t *args);

/* Print --help for controller `name` with the backends it was linked with. */
void rt_args_usage(FILE *f, const rt_controller_t *ctl, const rt_backend_ops_t *const *backends,
                   size_t n_backends);

#ifdef __cplusplus
}
#endif
#endif
