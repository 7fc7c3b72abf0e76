/* rt.h - the reactc runtime: how a controller and a backend meet in the period loop. */
#ifndef REACTC_RT_H
#define REACTC_RT_H

#include "rt_facts.h" /* exit codes, value kinds, the trace's columns, outcome words */

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Errors: every rt_ function returns 0 or one of these (negative). */
#define RT_OK 0
#define RT_ERR_USAGE (-1)   /* bad flag, bad --set, unreadable file */
#define RT_ERR_BIND (-2)    /* a channel the backend does not have */
#define RT_ERR_INPUT (-3)   /* malformed input (replay row, scenario line) */
#define RT_END (-4)         /* the backend has no more input or time */
#define RT_ERR_WORLD (-5)   /* read/write: the backend's world cannot go on (its state is
                             * invalid, e.g. diverged physics): the run ends there as a
                             * backend fault (RT_EXIT_BACKEND_FAULT), its trace and report
                             * written, err saying why */
#define RT_ERR_UNKNOWN (-6) /* set: the backend has no such key (RT_ERR_USAGE: a bad value) */

/* What one controller step returned. */
typedef enum rt_status {
    RT_RUNNING = 0,
    RT_HALT_OK = 1,
    RT_HALT_ERROR = 2,
    RT_FAULT = 3
} rt_status_t;

/* A receptor: `name` is the spec's name, `channel` the backend channel (trace column). */
typedef struct rt_receptor_desc {
    const char *name;
    const char *channel;
    rt_kind_t kind;
} rt_receptor_desc_t;

/* An effector: scalar when n_components == 0, else components named e.g. "x" "y". */
typedef struct rt_effector_desc {
    const char *name;
    const char *channel;
    size_t n_components;
    const char *const *components;
} rt_effector_desc_t;

/* A trace column computed by the controller (a virtual reading). */
typedef struct rt_column_desc {
    const char *name;
    rt_kind_t kind;
} rt_column_desc_t;

/* A run-time parameter, settable with --set NAME=VALUE. */
typedef struct rt_param_desc {
    const char *name;
    rt_kind_t kind;
    double default_value;
} rt_param_desc_t;

/* A requirement the controller monitors (docs/requirements.md): its name (the trace column
 * rob.NAME), its formula as written, and its horizon: period k is judged at k + horizon. */
typedef struct rt_requirement_desc {
    const char *name;
    const char *text;
    long horizon;
} rt_requirement_desc_t;

/* How a requirement has gone: the period the last step judged, and the run so far. */
typedef struct rt_judgement {
    int judged;           /* the last step judged a period of it: `period`, robustness `value` */
    long period;
    double value;
    int verdict;          /* RT_VERDICT_SATISFIED, _VIOLATED, _FAULT (rt_facts.h) */
    double robustness;    /* the run's: the least judged (the best, for one judged over the run) */
    long first_violation; /* the first period violated, -1 none */
    long first_fault;     /* the first period whose robustness was NaN, -1 none */
    long periods;         /* the periods judged */
} rt_judgement_t;

/* Longest message (halt error or fault) a controller reports, with its NUL. */
#define RT_MESSAGE_MAX 512

/* What the controller says about the period it just ran (one trace row). */
typedef struct rt_step_info {
    const char *task;      /* current task name */
    const char *subspace;  /* subspace classified, "fault", or "" without a partition */
    const char *reaction;  /* reaction that executed a step, or "" */
    long step;             /* 1-based step index executed, 0 if none */
    const char *message;   /* halt error message, or NULL */
    const rt_judgement_t *judgements; /* the requirements' (n_requirements), or NULL: set by the runtime */
} rt_step_info_t;

/* A controller as the runtime sees it. Slots: receptors in declaration order;
 * outputs are the effector components flattened in declaration order. */
typedef struct rt_controller {
    const char *name;
    double period;  /* seconds */
    size_t n_receptors;
    const rt_receptor_desc_t *receptors;
    size_t n_virtuals;
    const rt_column_desc_t *virtuals;
    size_t n_effectors;
    const rt_effector_desc_t *effectors;
    size_t n_outputs;
    size_t n_params;
    const rt_param_desc_t *params;
    /* Reset the controller state given the backend's initial effector values. */
    void (*reset)(void *state, const double *initial_outputs);
    /* Set parameter `index` (after reset); 0 or RT_ERR_USAGE. */
    int (*set_param)(void *state, size_t index, double value);
    /* Run one period: inputs[n_receptors] -> outputs[n_outputs], virtuals[n_virtuals]. */
    rt_status_t (*step)(void *state, const double *inputs, double *outputs,
                        double *virtuals, rt_step_info_t *info);
    /* The requirements it monitors (may be 0), and their judgements so far into
     * out[n_requirements]; finish judges the periods still pending at the end of a run that
     * did not halt (a step that halts has done it). Both NULL when there are none. */
    size_t n_requirements;
    const rt_requirement_desc_t *requirements;
    void (*judge)(const void *state, rt_judgement_t *out);
    void (*finish)(void *state);
} rt_controller_t;

/* Options the runtime hands a backend when opening it. */
typedef struct rt_options {
    const char *scenario;  /* --scenario F or NULL */
    const char *input;     /* --input F or NULL */
    double period;         /* controller period, seconds */
    int batch;             /* nonzero in a --batch run: the backend is opened once to check
                            * the rows, then once per episode, and finish is never called */
    const char *model;     /* --model F or NULL: the world's model (the mujoco backend's MJCF) */
} rt_options_t;

/* How one run (one episode of a --batch) ended, as the backend judges it: a --results row.
 * The sim's report says the same in its fields of the same names. */
typedef struct rt_result {
    const char *outcome;   /* the report's "outcome": grasped, impact, halted_ok ... */
    int impact;            /* 1 or 0; -1 when the backend has no notion of one */
    double impact_time;    /* s; NaN when there was none (or no notion) */
    long settle_periods;   /* periods run on after the halt; -1 when the backend does not */
} rt_result_t;

/* A backend: one file implements one of these. `impl` is the backend's opaque handle.
 * Every function returns 0 or a negative RT_ERR_*, writing a one-line reason to err. */
typedef struct rt_backend_ops {
    const char *name;  /* value of --backend */
    int (*open)(void **impl, const rt_options_t *opt, char *err, size_t errlen);
    /* A --set KEY=VALUE the controller did not claim; RT_ERR_USAGE if unknown. */
    int (*set)(void *impl, const char *key, const char *value, char *err, size_t errlen);
    /* Bind receptor channel to input slot. RT_ERR_BIND if the backend lacks it. */
    int (*bind_receptor)(void *impl, const char *channel, rt_kind_t kind, size_t slot,
                         char *err, size_t errlen);
    /* Bind effector channel (n components, names or NULL if scalar) to output slots from first_slot. */
    int (*bind_effector)(void *impl, const char *channel, size_t n_components,
                         const char *const *components, size_t first_slot, char *err,
                         size_t errlen);
    /* All bound: fill initial_outputs (the world's initial effector values). */
    int (*start)(void *impl, double *initial_outputs, char *err, size_t errlen);
    /* Fill inputs for period `cycle` (time t); RT_END when there is no more input/time. */
    int (*read)(void *impl, long cycle, double t, double *inputs, char *err, size_t errlen);
    /* Apply the outputs the controller sent in period `cycle`. */
    int (*write)(void *impl, long cycle, double t, const double *outputs, char *err,
                 size_t errlen);
    /* Write the --report JSON (may be NULL: no report for this backend). */
    int (*report)(void *impl, FILE *f, rt_status_t status, int ran_out, long cycles);
    /* Judge the run for --results (may be NULL: the generic outcome, no impact). Called at
     * most once per open, instead of report, after the last period. */
    int (*result)(void *impl, rt_status_t status, int ran_out, long cycles, rt_result_t *out);
    /* Write the backend's --set keys as a JSON array of {"key", "kind", "value", "default",
     * "min", "max", "unit", "meaning"} for --settings (may be NULL: no table); "value" is
     * the key's value once --scenario and --set are applied. */
    int (*settings)(void *impl, FILE *f);
    void (*close)(void *impl);
    /* The run ended as a run ends (a halt, a fault, RT_END) and its trace is written: commit
     * what the backend writes of its own, e.g. the sim's world trace (may be NULL). Called at
     * most once per open, before the report; never after an error or a stop signal, nor in a
     * --batch, so close must drop anything uncommitted. */
    int (*finish)(void *impl, char *err, size_t errlen);
} rt_backend_ops_t;

/* Run a controller binary: parse argv, open the chosen backend, bind, loop, trace,
 * report; returns the process exit code (RT_EXIT_*). `state` is caller-owned storage. */
int rt_main(const rt_controller_t *ctl, void *state, const rt_backend_ops_t *const *backends,
            size_t n_backends, int argc, char **argv);

#ifdef __cplusplus
}
#endif
#endif
