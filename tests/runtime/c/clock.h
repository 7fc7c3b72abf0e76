/* clock.h - a test backend: SPD = cycle / 2, CMD = 0, for `--set n=N` periods. */
#ifndef TEST_CLOCK_H
#define TEST_CLOCK_H

#include "rt.h"

/* `--backend clock`: synthetic receptors, initial outputs 1 2 3 ..., its own --report. */
extern const rt_backend_ops_t test_backend_clock;

#endif
