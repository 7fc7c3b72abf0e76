/* adopt.c - one controller as its own main() binds it, for the step benchmark: the file
 * BENCH_SOURCE (the generated main.c, or examples/conveyor/handwritten.c) is included with
 * its main() renamed and rt_main replaced by a function that hands the rt_controller_t and
 * the instance to the benchmark. Compiled once per controller:
 *   -DBENCH_WHICH=generated '-DBENCH_SOURCE="main.c"'
 *   -DBENCH_WHICH=handwritten '-DBENCH_SOURCE="handwritten.c"' */
#include "bench_ctl.h"

#define BENCH_CAT2(a, b) a##b
#define BENCH_CAT(a, b) BENCH_CAT2(a, b)
#define BENCH_ADOPT BENCH_CAT(BENCH_WHICH, _adopt)
#define BENCH_MAIN BENCH_CAT(BENCH_WHICH, _main)
#define BENCH_ENTRY BENCH_CAT(bench_, BENCH_WHICH)
#define BENCH_STR2(a) #a
#define BENCH_STR(a) BENCH_STR2(a)

int BENCH_ADOPT(const rt_controller_t *ctl, void *state, const rt_backend_ops_t *const *backends,
                size_t n_backends, int argc, char **argv);

#define rt_main BENCH_ADOPT
#define main BENCH_MAIN
#include BENCH_SOURCE
#undef main
#undef rt_main

static bench_body_t body_of_this;

int BENCH_ADOPT(const rt_controller_t *ctl, void *state, const rt_backend_ops_t *const *backends,
                size_t n_backends, int argc, char **argv)
{
    (void)backends;
    (void)n_backends;
    (void)argc;
    (void)argv;
    return body_of_this(ctl, state);
}

int BENCH_ENTRY(bench_body_t body)
{
    static char name[] = BENCH_STR(BENCH_WHICH);
    char *argv[2];
    argv[0] = name;
    argv[1] = NULL;
    body_of_this = body;
    return BENCH_MAIN(1, argv);
}
