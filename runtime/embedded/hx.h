/* hx.h - the bare-metal replay harness: a trace CSV in through semihosting, one step of the
 * controller per row, the trace out again in the host binary's --trace format, and the
 * cost of every step in instructions (docs/embedded.md). The controller side is the
 * generated <name>_embedded.c; nothing here knows a controller. */
#ifndef REACTC_HX_H
#define REACTC_HX_H

#include "rt_facts.h" /* rt_kind_t, the exit codes */

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* What one period did, for its trace row. */
typedef struct hx_step_info {
    const char *task;
    const char *subspace;
    const char *reaction;
    long step;
} hx_step_info;

/* Statuses a step returns, as <name>_status numbers them. */
enum { HX_RUNNING = 0, HX_HALT_OK = 1, HX_HALT_ERROR = 2, HX_FAULT = 3 };

typedef struct hx_controller {
    double period;                         /* s */
    size_t n_receptors;
    const char *const *receptor_channels;  /* trace column of each input slot */
    size_t n_virtuals;
    const char *const *virtual_names;
    const unsigned char *virtual_kinds;    /* rt_kind_t: RT_BOOL, RT_INT or RT_REAL */
    size_t n_outputs;
    const char *const *output_names;       /* "conveyor", "robot.x", ... */
    void *state;
    void (*reset)(void *state, const double *initial);
    /* A param by its spec name (set.NAME=VALUE on the command line); 0, or -1. */
    int (*set_param)(void *state, const char *name, double value);
    /* One period; returns an HX_* status. Only this call is counted. */
    int (*step)(void *state, const double *inputs, double *outputs, double *virtuals);
    void (*info)(const void *state, hx_step_info *info);
    /* After a halt error, its message; after a fault, what faulted; else NULL. */
    const char *(*message)(const void *state);
    /* After a fault reading, the input slot of the receptor that read it; else -1. */
    int (*fault_receptor)(const void *state);
    const char *name; /* the controller's, for the summary on stderr */
    /* The requirements it monitors (0: none, and the rest NULL): their names (the trace's
     * rob.NAME columns), requirement i's robustness in the period just run (1, with *value;
     * 0 when it judged none), and the pending periods judged when the replay runs out. */
    size_t n_requirements;
    const char *const *requirement_names;
    int (*judged)(const void *state, size_t i, double *value);
    void (*finish)(void *state);
} hx_controller;

/* Run the replay the semihosting command line asks for, say on stderr how it ended as the
 * host binary says it (the halt error's message, the fault's cause, the periods run), then
 * exit through semihosting with the host binary's exit code (0 halt ok, 1 halt error,
 * 2 usage, 3 fault, 4 out of input). */
int hx_main(const hx_controller *ctl);

#ifdef __cplusplus
}
#endif
#endif
