/* bench_ctl.h - a controller as the step benchmark sees it: the runtime's reset/step pair. */
#ifndef BENCH_CTL_H
#define BENCH_CTL_H

#include "rt.h"

typedef struct bench_ctl {
    const char *name;
    void (*reset)(void *state, const double *initial_outputs);
    rt_status_t (*step)(void *state, const double *inputs, double *outputs, double *virtuals,
                        rt_step_info_t *info);
    size_t state_size;
} bench_ctl_t;

extern const bench_ctl_t bench_generated; /* gen_ctl.c: the generated main.c's ctl_step */
extern const bench_ctl_t bench_handwritten; /* hw_ctl.c: handwritten.c's conveyor_step */

#endif
