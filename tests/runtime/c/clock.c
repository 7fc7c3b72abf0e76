/* clock.c - a test backend: SPD = cycle / 2, CMD = 0, for `--set n=N` periods; with
 * `--set slow_us=U` (and `--set slow_every=E`, default 1) every Eth read sleeps U us, a
 * slow input for the --realtime overrun tests. */
#define _POSIX_C_SOURCE 200809L /* nanosleep */

#include "clock.h"

#include <time.h>

#include <stdlib.h>
#include <string.h>

#define MAX_SLOTS 16

typedef struct clock {
    long n;
    long slow_us, slow_every;
    long written;
    int is_speed[MAX_SLOTS]; /* per input slot: SPD (1) or CMD (0) */
    size_t n_outputs;
} clock_backend_t;

static int clock_open(void **impl, const rt_options_t *opt, char *err, size_t errlen)
{
    clock_backend_t *c = calloc(1, sizeof *c);
    (void)opt;
    if (c == NULL) {
        snprintf(err, errlen, "out of memory");
        return RT_ERR_USAGE;
    }
    c->n = 3;
    c->slow_every = 1;
    *impl = c;
    return RT_OK;
}

static int clock_set(void *impl, const char *key, const char *value, char *err, size_t errlen)
{
    clock_backend_t *c = impl;
    char *end = NULL;
    long *slot = strcmp(key, "n") == 0            ? &c->n
                 : strcmp(key, "slow_us") == 0    ? &c->slow_us
                 : strcmp(key, "slow_every") == 0 ? &c->slow_every
                                                  : NULL;
    if (slot == NULL) {
        snprintf(err, errlen, "clock has no setting '%s'", key);
        return RT_ERR_USAGE;
    }
    *slot = strtol(value, &end, 10);
    if (end == value || *end != '\0' || *slot < (slot == &c->slow_every ? 1 : 0)) {
        snprintf(err, errlen, "clock: %s must be a count, not '%s'", key, value);
        return RT_ERR_USAGE;
    }
    return RT_OK;
}

static int clock_bind_receptor(void *impl, const char *channel, rt_kind_t kind, size_t slot,
                               char *err, size_t errlen)
{
    clock_backend_t *c = impl;
    (void)kind;
    if (slot >= MAX_SLOTS || (strcmp(channel, "SPD") != 0 && strcmp(channel, "CMD") != 0)) {
        snprintf(err, errlen, "clock has no channel '%s'", channel);
        return RT_ERR_BIND;
    }
    c->is_speed[slot] = strcmp(channel, "SPD") == 0;
    return RT_OK;
}

static int clock_bind_effector(void *impl, const char *channel, size_t n_components,
                               const char *const *components, size_t first_slot, char *err,
                               size_t errlen)
{
    clock_backend_t *c = impl;
    size_t end = first_slot + (n_components == 0 ? 1 : n_components);
    (void)channel;
    (void)components;
    (void)err;
    (void)errlen;
    if (end > c->n_outputs)
        c->n_outputs = end;
    return RT_OK;
}

static int clock_start(void *impl, double *initial, char *err, size_t errlen)
{
    clock_backend_t *c = impl;
    size_t i;
    (void)err;
    (void)errlen;
    for (i = 0; i < c->n_outputs; i++)
        initial[i] = (double)(i + 1);
    return RT_OK;
}

static int clock_read(void *impl, long cycle, double t, double *inputs, char *err,
                      size_t errlen)
{
    clock_backend_t *c = impl;
    size_t i;
    (void)t;
    (void)err;
    (void)errlen;
    if (cycle >= c->n)
        return RT_END;
    if (c->slow_us > 0 && cycle % c->slow_every == 0) {
        struct timespec ts;
        ts.tv_sec = (time_t)(c->slow_us / 1000000);
        ts.tv_nsec = (c->slow_us % 1000000) * 1000;
        while (nanosleep(&ts, &ts) != 0)
            ;
    }
    for (i = 0; i < MAX_SLOTS && i < 2; i++)
        inputs[i] = c->is_speed[i] ? (double)cycle / 2.0 : 0.0;
    return RT_OK;
}

static int clock_write(void *impl, long cycle, double t, const double *outputs, char *err,
                       size_t errlen)
{
    clock_backend_t *c = impl;
    (void)cycle;
    (void)t;
    (void)outputs;
    (void)err;
    (void)errlen;
    c->written++;
    return RT_OK;
}

static int clock_report(void *impl, FILE *f, rt_status_t status, int ran_out, long cycles)
{
    clock_backend_t *c = impl;
    fprintf(f, "{\"backend\": \"clock\", \"status\": %d, \"ran_out\": %d, \"cycles\": %ld, "
               "\"written\": %ld}\n",
            (int)status, ran_out, cycles, c->written);
    return RT_OK;
}

static void clock_close(void *impl)
{
    free(impl);
}

const rt_backend_ops_t test_backend_clock = {
    .name = "clock",
    .open = clock_open,
    .set = clock_set,
    .bind_receptor = clock_bind_receptor,
    .bind_effector = clock_bind_effector,
    .start = clock_start,
    .read = clock_read,
    .write = clock_write,
    .report = clock_report,
    .close = clock_close,
};
