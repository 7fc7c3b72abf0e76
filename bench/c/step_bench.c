/* step_bench.c - ns per controller step, generated vs handwritten, on one recorded input
 * sequence. Both are called through the runtime's step interface (double arrays in and
 * out, one rt_step_info_t), exactly as rt_main calls them, minus the backend and trace.
 *
 * usage: step_bench INPUTS [SECONDS] [REPS]
 *   INPUTS: line 1 "N n_in n_out", line 2 the n_out initial outputs, line 3 the n_out
 *   final outputs the run must end with, then N lines of n_in receptor readings.
 * Each measurement runs whole passes (reset + N steps) for about SECONDS; the two
 * controllers alternate, REPS measurements each; prints the median ns/step of each. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include "bench_ctl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_IN 16
#define MAX_OUT 16
#define MAX_REPS 101

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static long n_rows;
static int n_in, n_out;
static double *inputs, initial[MAX_OUT], final_out[MAX_OUT];
static volatile double sink;

/* One pass over the input sequence; returns the number of steps run and leaves outputs. */
static long pass(const bench_ctl_t *c, void *state, double *out)
{
    double virt[8];
    rt_step_info_t info;
    long i;
    c->reset(state, initial);
    for (i = 0; i < n_rows; i++) {
        rt_status_t st = c->step(state, inputs + i * n_in, out, virt, &info);
        if (st != RT_RUNNING) {
            i++;
            break;
        }
    }
    return i;
}

static double measure(const bench_ctl_t *c, void *state, long passes, long *steps)
{
    double out[MAX_OUT], t0, t1, acc = 0;
    long p, n = 0;
    t0 = now_s();
    for (p = 0; p < passes; p++) {
        n += pass(c, state, out);
        acc += out[1];
    }
    t1 = now_s();
    sink = acc;
    *steps = n;
    return (t1 - t0) * 1e9 / (double)n;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int check(const bench_ctl_t *c, void *state)
{
    double out[MAX_OUT];
    long n = pass(c, state, out);
    int k;
    if (n != n_rows) {
        fprintf(stderr, "%s halted after %ld of %ld steps\n", c->name, n, n_rows);
        return 1;
    }
    for (k = 0; k < n_out; k++)
        if (fabs(out[k] - final_out[k]) > 1e-12) {
            fprintf(stderr, "%s: output %d is %.17g, the recorded run ended at %.17g\n", c->name, k,
                    out[k], final_out[k]);
            return 1;
        }
    return 0;
}

int main(int argc, char **argv)
{
    const bench_ctl_t *ctls[2] = {&bench_generated, &bench_handwritten};
    double target = argc > 2 ? atof(argv[2]) : 0.5, ns[2][MAX_REPS];
    int reps = argc > 3 ? atoi(argv[3]) : 7, r, k;
    long i, passes[2], steps = 0;
    void *state[2];
    FILE *f;
    if (argc < 2 || !(f = fopen(argv[1], "r"))) {
        fprintf(stderr, "usage: step_bench INPUTS [SECONDS] [REPS]\n");
        return 2;
    }
    if (reps < 1 || reps > MAX_REPS || fscanf(f, "%ld %d %d", &n_rows, &n_in, &n_out) != 3 ||
        n_in > MAX_IN || n_out > MAX_OUT)
        return 2;
    for (k = 0; k < n_out; k++)
        if (fscanf(f, "%lf", &initial[k]) != 1)
            return 2;
    for (k = 0; k < n_out; k++)
        if (fscanf(f, "%lf", &final_out[k]) != 1)
            return 2;
    inputs = malloc(sizeof(double) * (size_t)(n_rows * n_in));
    for (i = 0; i < n_rows * n_in; i++)
        if (fscanf(f, "%lf", &inputs[i]) != 1)
            return 2;
    fclose(f);

    for (k = 0; k < 2; k++) {
        state[k] = calloc(1, ctls[k]->state_size);
        if (check(ctls[k], state[k]))
            return 1;
        /* calibrate: passes for about `target` seconds */
        passes[k] = 1;
        while (measure(ctls[k], state[k], passes[k], &steps) * (double)steps * 1e-9 < target / 4)
            passes[k] *= 2;
        passes[k] = (long)((double)passes[k] * target /
                           (measure(ctls[k], state[k], passes[k], &steps) * (double)steps * 1e-9)) + 1;
    }
    for (r = 0; r < reps; r++)
        for (k = 0; k < 2; k++) {
            int which = (r % 2 == 0) ? k : 1 - k; /* alternate, and alternate who goes first */
            ns[which][r] = measure(ctls[which], state[which], passes[which], &steps);
        }
    for (k = 0; k < 2; k++) {
        qsort(ns[k], (size_t)reps, sizeof(double), cmp);
        printf("%s %.3f %.3f %.3f %ld\n", ctls[k]->name, ns[k][reps / 2], ns[k][0], ns[k][reps - 1],
               passes[k] * n_rows);
    }
    printf("state_size %zu %zu\n", ctls[0]->state_size, ctls[1]->state_size);
    free(inputs);
    free(state[0]);
    free(state[1]);
    return 0;
}
