/* step_bench.c - ns per controller step, generated vs handwritten, on one recorded input
 * sequence. Both controllers are called through the rt_controller_t that their own main()
 * hands to rt_main (double arrays in and out, one rt_step_info_t), on the instance that
 * main() owns, exactly as rt_main calls them, minus the backend and the trace.
 *
 * usage: step_bench INPUTS [SECONDS] [REPS]
 *   INPUTS: line 1 "N n_in n_out", line 2 the n_out initial outputs, line 3 the n_out
 *   final outputs the run must end with, then N lines of n_in receptor readings.
 * Each measurement runs whole passes (reset + N steps) for about SECONDS; the two
 * controllers alternate, REPS measurements each; prints the median ns/step of each.
 *        step_bench --columns
 *   prints the generated controller's receptor names on one line and its output columns
 *   (the trace's names: robot.x) on the next, so that the inputs can be cut from a trace. */
#define _POSIX_C_SOURCE 199309L /* clock_gettime */
#include "bench_ctl.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_OUT 64
#define MAX_REPS 101

typedef struct adopted {
    const rt_controller_t *ctl;
    void *state;
} adopted_t;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The run's arguments and the recorded input, read before either controller starts. */
static long n_rows;
static size_t n_in, n_out;
static double *inputs, initial[MAX_OUT], final_out[MAX_OUT];
static double target_s = 0.5;
static int reps = 7;
static adopted_t generated;
static volatile double sink;

/* One pass over the input sequence; returns the number of steps run and leaves outputs. */
static long pass(const adopted_t *c, double *out, double *virt)
{
    rt_step_info_t info;
    long i;
    c->ctl->reset(c->state, initial);
    for (i = 0; i < n_rows; i++) {
        rt_status_t st = c->ctl->step(c->state, inputs + (size_t)i * n_in, out, virt, &info);
        if (st != RT_RUNNING) {
            i++;
            break;
        }
    }
    return i;
}

static double measure(const adopted_t *c, double *virt, long passes, long *steps)
{
    double out[MAX_OUT], t0, t1, acc = 0;
    long p, n = 0;
    t0 = now_s();
    for (p = 0; p < passes; p++) {
        n += pass(c, out, virt);
        acc += out[n_out > 1 ? 1 : 0];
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

/* The recorded run again: every step, and the outputs it ended with. */
static int check(const adopted_t *c, double *virt)
{
    double out[MAX_OUT];
    long n = pass(c, out, virt);
    size_t k;
    if (n != n_rows) {
        fprintf(stderr, "%s halted after %ld of %ld steps\n", c->ctl->name, n, n_rows);
        return 1;
    }
    for (k = 0; k < n_out; k++)
        if (fabs(out[k] - final_out[k]) > 1e-12) {
            fprintf(stderr, "%s: output %zu is %.17g, the recorded run ended at %.17g\n", c->ctl->name,
                    k, out[k], final_out[k]);
            return 1;
        }
    return 0;
}

static int print_columns(const rt_controller_t *ctl, void *state)
{
    size_t i, k;
    (void)state;
    for (i = 0; i < ctl->n_receptors; i++)
        printf("%s%s", i ? " " : "", ctl->receptors[i].name);
    printf("\n");
    for (i = 0; i < ctl->n_effectors; i++) {
        const rt_effector_desc_t *e = &ctl->effectors[i];
        if (e->n_components == 0)
            printf("%s%s", i ? " " : "", e->name);
        for (k = 0; k < e->n_components; k++)
            printf("%s%s.%s", i || k ? " " : "", e->name, e->components[k]);
    }
    printf("\n");
    return 0;
}

static int with_both(const rt_controller_t *hw_ctl, void *hw_state)
{
    adopted_t ctls[2];
    double ns[2][MAX_REPS], *virt;
    long passes[2], steps = 0;
    int r, k;
    ctls[0] = generated;
    ctls[1].ctl = hw_ctl;
    ctls[1].state = hw_state;
    for (k = 0; k < 2; k++)
        if (ctls[k].ctl->n_receptors != n_in || ctls[k].ctl->n_outputs != n_out) {
            fprintf(stderr, "%s has %zu receptors and %zu outputs; the input has %zu and %zu\n",
                    ctls[k].ctl->name, ctls[k].ctl->n_receptors, ctls[k].ctl->n_outputs, n_in, n_out);
            return 1;
        }
    virt = calloc(ctls[0].ctl->n_virtuals + ctls[1].ctl->n_virtuals + 1, sizeof *virt);
    if (virt == NULL)
        return 2;
    for (k = 0; k < 2; k++) {
        if (check(&ctls[k], virt))
            return 1;
        /* calibrate: passes for about target_s seconds */
        passes[k] = 1;
        while (measure(&ctls[k], virt, passes[k], &steps) * (double)steps * 1e-9 < target_s / 4)
            passes[k] *= 2;
        passes[k] = (long)((double)passes[k] * target_s /
                           (measure(&ctls[k], virt, passes[k], &steps) * (double)steps * 1e-9)) + 1;
    }
    for (r = 0; r < reps; r++)
        for (k = 0; k < 2; k++) {
            int which = (r % 2 == 0) ? k : 1 - k; /* alternate, and alternate who goes first */
            ns[which][r] = measure(&ctls[which], virt, passes[which], &steps);
        }
    for (k = 0; k < 2; k++) {
        qsort(ns[k], (size_t)reps, sizeof(double), cmp);
        printf("%s %.3f %.3f %.3f %ld\n", k == 0 ? "generated" : "handwritten", ns[k][reps / 2], ns[k][0],
               ns[k][reps - 1], passes[k] * n_rows);
    }
    free(virt);
    return 0;
}

static int with_generated(const rt_controller_t *ctl, void *state)
{
    generated.ctl = ctl;
    generated.state = state;
    return bench_handwritten(with_both);
}

static int read_inputs(const char *path)
{
    FILE *f = fopen(path, "r");
    size_t k;
    long i;
    int ok;
    if (f == NULL)
        return 0;
    ok = fscanf(f, "%ld %zu %zu", &n_rows, &n_in, &n_out) == 3 && n_rows > 0 && n_out <= MAX_OUT;
    for (k = 0; ok && k < n_out; k++)
        ok = fscanf(f, "%lf", &initial[k]) == 1;
    for (k = 0; ok && k < n_out; k++)
        ok = fscanf(f, "%lf", &final_out[k]) == 1;
    if (ok)
        ok = (inputs = malloc(sizeof(double) * (size_t)n_rows * n_in)) != NULL;
    for (i = 0; ok && i < n_rows * (long)n_in; i++)
        ok = fscanf(f, "%lf", &inputs[i]) == 1;
    fclose(f);
    return ok;
}

int main(int argc, char **argv)
{
    int code;
    if (argc == 2 && strcmp(argv[1], "--columns") == 0)
        return bench_generated(print_columns);
    if (argc > 2)
        target_s = atof(argv[2]);
    if (argc > 3)
        reps = atoi(argv[3]);
    if (argc < 2 || reps < 1 || reps > MAX_REPS || !read_inputs(argv[1])) {
        fprintf(stderr, "usage: step_bench INPUTS [SECONDS] [REPS (1 .. %d)] | step_bench --columns\n",
                MAX_REPS);
        return 2;
    }
    code = bench_generated(with_generated);
    free(inputs);
    return code;
}
