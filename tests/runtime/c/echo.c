/* echo.c - a hand-written test controller: echoes two receptors to a scalar and a 3-component
 * effector, halts ok after `limit` periods, halts error when CMD is 1, faults on a NaN speed. */
#include "clock.h"
#include "rt.h"
#include "rt_replay.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

typedef struct echo_state {
    long limit;
    double gain;
    int invert;
    long count;
    double arm[3];
    char message[64];
} echo_state_t;

static const rt_receptor_desc_t receptors[] = {{"speed", "SPD", RT_REAL}, {"cmd", "CMD", RT_INT}};
static const rt_column_desc_t virtuals[] = {{"fast", RT_BOOL}, {"count", RT_INT}, {"ratio", RT_REAL}};
static const char *const arm_components[] = {"x", "y", "z"};
static const rt_effector_desc_t effectors[] = {{"belt", "conveyor", 0, NULL},
                                               {"arm", "ARM", 3, arm_components}};
static const rt_param_desc_t params[] = {
    {"limit", RT_INT, 5}, {"gain", RT_REAL, 1.0}, {"invert", RT_BOOL, 0}};

#ifdef ECHO_COUNT_HEAP
/* Linked with -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc: counts the runtime's heap calls
 * before and after the first step, to prove that the period loop never allocates; with
 * ECHO_FAIL_HEAP=N in the environment the Nth call (1-based) fails, as out of memory. */
void *__real_malloc(size_t n);
void *__real_calloc(size_t n, size_t size);
void *__real_realloc(void *p, size_t n);
void *__wrap_malloc(size_t n);
void *__wrap_calloc(size_t n, size_t size);
void *__wrap_realloc(void *p, size_t n);

static int in_loop;
static long heap_calls[2];

/* Count one heap call; 1 if it is the one ECHO_FAIL_HEAP asks to fail. */
static int count_and_fail(void)
{
    const char *fail_at = getenv("ECHO_FAIL_HEAP");
    heap_calls[in_loop]++;
    return fail_at != NULL && heap_calls[0] + heap_calls[1] == atol(fail_at);
}

void *__wrap_malloc(size_t n)
{
    return count_and_fail() ? NULL : __real_malloc(n);
}

void *__wrap_calloc(size_t n, size_t size)
{
    return count_and_fail() ? NULL : __real_calloc(n, size);
}

void *__wrap_realloc(void *p, size_t n)
{
    return count_and_fail() ? NULL : __real_realloc(p, n);
}
#define ENTER_LOOP() (in_loop = 1)
#else
#define ENTER_LOOP() ((void)0)
#endif

static void echo_reset(void *state, const double *initial)
{
    echo_state_t *s = state;
    s->limit = 5;
    s->gain = 1.0;
    s->invert = 0;
    s->count = 0;
    s->arm[0] = initial[1];
    s->arm[1] = initial[2];
    s->arm[2] = initial[3];
    s->message[0] = '\0';
}

static int echo_set_param(void *state, size_t index, double value)
{
    echo_state_t *s = state;
    if (index == 0) {
        if (value < 1)
            return RT_ERR_USAGE; /* a controller may reject a well-formed value */
        s->limit = (long)value;
    } else if (index == 1) {
        s->gain = value;
    } else {
        s->invert = value != 0.0;
    }
    return RT_OK;
}

static void put_outputs(const echo_state_t *s, double speed, double *out)
{
    out[0] = (s->invert ? -1.0 : 1.0) * s->gain * speed;
    out[1] = s->arm[0];
    out[2] = s->arm[1];
    out[3] = s->arm[2];
}

static rt_status_t echo_step(void *state, const double *in, double *out, double *v,
                             rt_step_info_t *info)
{
    echo_state_t *s = state;
    double speed = in[0];
    int fast = speed > 1.0;
    ENTER_LOOP();
    s->count++;
    v[0] = fast;
    v[1] = (double)s->count;
    v[2] = speed / 2.0;
    info->task = "run";
    if (isnan(speed)) {
        info->subspace = "fault";
        return RT_FAULT;
    }
    s->arm[0] += 0.5 * speed;
    s->arm[1] = in[1];
    s->arm[2] = -speed;
    put_outputs(s, speed, out);
    info->subspace = fast ? "V1" : "V0";
    info->reaction = fast ? "B1" : "";
    info->step = fast ? s->count : 0;
    if (in[1] == 1.0) {
        snprintf(s->message, sizeof s->message, "CMD asked to stop in period %ld", s->count);
        info->message = s->message;
        return RT_HALT_ERROR;
    }
    return s->count >= s->limit ? RT_HALT_OK : RT_RUNNING;
}

#ifndef ECHO_PERIOD
#define ECHO_PERIOD 0.25 /* seconds; test_realtime.py builds a 2 ms variant */
#endif

static const rt_controller_t echo = {
    "echo",       ECHO_PERIOD,     2, receptors,      3,        virtuals, 2, effectors, 4,
    3,            params,   echo_reset,        echo_set_param,     echo_step,
    0,            NULL,     NULL,              NULL, /* no requirements */
};

int main(int argc, char **argv)
{
    static const rt_backend_ops_t *const backends[] = {&rt_backend_replay, &test_backend_clock};
    echo_state_t state;
    int code = rt_main(&echo, &state, backends, 2, argc, argv);
#ifdef ECHO_COUNT_HEAP
    fprintf(stderr, "heap calls: %ld before the loop, %ld in it\n", heap_calls[0], heap_calls[1]);
#endif
    return code;
}
