/* fake_hw.c - a stand-in for a hardware backend, in one file: a wall 1.5 m ahead of a
 * base that moves where it is commanded; channel "range" reads the distance to it. */
#include "rt.h"

#include <stdlib.h>
#include <string.h>

typedef struct fake {
    double wall;     /* wall position, m */
    double base;     /* the base's position, as last commanded */
    size_t range_slot;
    size_t base_slot;
    int have_range, have_base;
} fake_t;

static int fake_open(void **impl, const rt_options_t *opt, char *err, size_t errlen)
{
    fake_t *f = calloc(1, sizeof *f);
    (void)opt;
    if (f == NULL) {
        snprintf(err, errlen, "out of memory");
        return RT_ERR_USAGE;
    }
    f->wall = 1.5;
    *impl = f;
    return RT_OK;
}

static int fake_set(void *impl, const char *key, const char *value, char *err, size_t errlen)
{
    fake_t *f = impl;
    if (strcmp(key, "wall") == 0) {
        f->wall = strtod(value, NULL);
        return RT_OK;
    }
    snprintf(err, errlen, "fake has no setting '%s'", key);
    return RT_ERR_USAGE;
}

static int fake_bind_receptor(void *impl, const char *channel, rt_kind_t kind, size_t slot,
                              char *err, size_t errlen)
{
    fake_t *f = impl;
    (void)kind;
    if (strcmp(channel, "range") != 0) {
        snprintf(err, errlen, "fake hardware has no sensor '%s'", channel);
        return RT_ERR_BIND;
    }
    f->range_slot = slot;
    f->have_range = 1;
    return RT_OK;
}

static int fake_bind_effector(void *impl, const char *channel, size_t n, const char *const *components,
                              size_t first_slot, char *err, size_t errlen)
{
    fake_t *f = impl;
    (void)components;
    if (strcmp(channel, "base") != 0 || n != 0) {
        snprintf(err, errlen, "fake hardware has no actuator '%s'", channel);
        return RT_ERR_BIND;
    }
    f->base_slot = first_slot;
    f->have_base = 1;
    return RT_OK;
}

static int fake_start(void *impl, double *initial, char *err, size_t errlen)
{
    fake_t *f = impl;
    (void)err;
    (void)errlen;
    if (f->have_base)
        initial[f->base_slot] = f->base;
    return RT_OK;
}

static int fake_read(void *impl, long cycle, double t, double *inputs, char *err, size_t errlen)
{
    fake_t *f = impl;
    (void)t;
    (void)err;
    (void)errlen;
    if (cycle >= 5000)
        return RT_END;
    if (f->have_range)
        inputs[f->range_slot] = f->wall - f->base;
    return RT_OK;
}

static int fake_write(void *impl, long cycle, double t, const double *outputs, char *err, size_t errlen)
{
    fake_t *f = impl;
    (void)cycle;
    (void)t;
    (void)err;
    (void)errlen;
    if (f->have_base)
        f->base = outputs[f->base_slot];
    return RT_OK;
}

static void fake_close(void *impl) { free(impl); }

const rt_backend_ops_t rt_backend_fake = {
    .name = "fake",
    .open = fake_open,
    .set = fake_set,
    .bind_receptor = fake_bind_receptor,
    .bind_effector = fake_bind_effector,
    .start = fake_start,
    .read = fake_read,
    .write = fake_write,
    .report = NULL,
    .close = fake_close,
};
