/* hw_ctl.c - the handwritten conveyor controller (examples/conveyor/handwritten.c, with main
 * renamed), exposed to the step benchmark through the same reset/step interface. */
#include "bench_ctl.h"

#define main hw_main
#include "handwritten.c"
#undef main

const bench_ctl_t bench_handwritten = {"handwritten", conveyor_reset, conveyor_step,
                                       sizeof(conveyor_state_t)};
