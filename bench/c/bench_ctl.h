/* bench_ctl.h - a controller as the step benchmark sees it: the rt_controller_t that its own
 * main() hands to rt_main, and the instance storage that main() owns. Nothing here names a
 * generated function: the benchmark takes the controller from rt_main's arguments, the one
 * interface both controllers are written against, so a renamed internal cannot break it. */
#ifndef BENCH_CTL_H
#define BENCH_CTL_H

#include "rt.h"

/* What the benchmark does with a controller: called from inside that controller's main(),
 * so `state` (main's local instance) is alive for the whole call. */
typedef int (*bench_body_t)(const rt_controller_t *ctl, void *state);

/* Run the generated main.c's main() with rt_main replaced by `body`; returns body's value. */
int bench_generated(bench_body_t body);
/* The same for examples/conveyor/handwritten.c's main(). */
int bench_handwritten(bench_body_t body);

#endif
