/* gen_ctl.c - the generated conveyor controller's runtime adaptor (its main.c, with main
 * renamed), exposed to the step benchmark. Compile with -I<compiled dir> -I runtime/include. */
#include "bench_ctl.h"

#define main gen_main
#include "main.c"
#undef main

const bench_ctl_t bench_generated = {"generated", ctl_reset, ctl_step, sizeof(conveyor_grasp_state)};

/* The bare C API, for a second figure without the runtime adaptor. */
size_t gen_state_size(void) { return sizeof(conveyor_grasp_state); }
