/* two_instances.c - two reent_state instances, run interleaved on different inputs, must
 * each give exactly what it gives when run alone: no hidden shared state (reentrancy).
 *
 * Build: cc -std=c99 -I DIR two_instances.c DIR/reent.c -lm, where DIR is
 * `reactc compile tests/codegen/reent.react -o DIR`. Prints "ok ..." and exits 0, or
 * prints the first difference and exits 1. */
#include "reent.h"

#include <stdio.h>
#include <string.h>

#define N 600 /* periods per run: longer than the main reaction, so both halt */

typedef struct record {
    reent_status status[N];
    reent_outputs out[N];
    int16_t subspace[N], reaction[N];
    uint32_t step[N];
} record_t;

/* A deterministic input sequence per seed: trig toggles, level crosses 5 now and then. */
static void make_inputs(unsigned seed, reent_inputs *in)
{
    unsigned x = seed * 2654435761u + 1u;
    int i;
    for (i = 0; i < N; i++) {
        x = x * 1103515245u + 12345u;
        in[i].trig = (x >> 16) % 7u == 0u ? 1.0 : 0.0;
        in[i].level = (double)((x >> 8) % 1000u) / 1000.0 * (i % 97 < 3 ? 9.0 : 4.9);
    }
}

static void note(record_t *r, int i, reent_status st, const reent_state *s, const reent_outputs *o)
{
    r->status[i] = st;
    r->out[i] = *o;
    r->subspace[i] = s->trace_subspace;
    r->reaction[i] = s->trace_reaction;
    r->step[i] = s->trace_step;
}

static int same(const record_t *a, const record_t *b, int i)
{
    return a->status[i] == b->status[i] && a->out[i].arm.x == b->out[i].arm.x &&
           a->out[i].arm.y == b->out[i].arm.y && a->subspace[i] == b->subspace[i] &&
           a->reaction[i] == b->reaction[i] && a->step[i] == b->step[i];
}

static int compare(const char *what, const record_t *alone, const record_t *mixed)
{
    int i;
    for (i = 0; i < N; i++)
        if (!same(alone, mixed, i)) {
            printf("%s: period %d differs: alone x=%.17g y=%.17g status %d reaction %d step %u;"
                   " interleaved x=%.17g y=%.17g status %d reaction %d step %u\n",
                   what, i, alone->out[i].arm.x, alone->out[i].arm.y, (int)alone->status[i],
                   alone->reaction[i], alone->step[i], mixed->out[i].arm.x, mixed->out[i].arm.y,
                   (int)mixed->status[i], mixed->reaction[i], mixed->step[i]);
            return 1;
        }
    return 0;
}

static reent_inputs in_a[N], in_b[N];
static record_t alone_a, alone_b, mixed_a, mixed_b;

int main(void)
{
    reent_state sa, sb;
    reent_outputs init, o;
    int i, ia = 0, ib = 0, failed = 0, differ = 0, corrective = 0;
    memset(&init, 0, sizeof init);
    make_inputs(1u, in_a);
    make_inputs(2u, in_b);

    reent_reset(&sa, &init);
    for (i = 0; i < N; i++)
        note(&alone_a, i, reent_step(&sa, &in_a[i], &o), &sa, &o);
    reent_reset(&sb, &init);
    for (i = 0; i < N; i++)
        note(&alone_b, i, reent_step(&sb, &in_b[i], &o), &sb, &o);
    for (i = 0; i < N; i++) {
        differ += !same(&alone_a, &alone_b, i);
        corrective += alone_a.reaction[i] == 1 || alone_b.reaction[i] == 1;
    }
    if (differ == 0 || corrective == 0) {
        printf("the two input sequences do not exercise the controller (%d differing periods,"
               " %d corrective steps)\n", differ, corrective);
        return 1;
    }

    /* Interleaved, uneven: A steps twice for every step of B, then B catches up. */
    reent_reset(&sa, &init);
    reent_reset(&sb, &init);
    while (ia < N || ib < N) {
        int k;
        for (k = 0; k < 2 && ia < N; k++, ia++)
            note(&mixed_a, ia, reent_step(&sa, &in_a[ia], &o), &sa, &o);
        if (ib < N && (ia >= N || ia % 3 != 0)) {
            note(&mixed_b, ib, reent_step(&sb, &in_b[ib], &o), &sb, &o);
            ib++;
        }
    }
    failed |= compare("instance A", &alone_a, &mixed_a);
    failed |= compare("instance B", &alone_b, &mixed_b);
    if (!failed)
        printf("ok: %d periods each, %d differ between A and B, %d corrective steps, final A status %d"
               " B status %d\n", N, differ, corrective, (int)alone_a.status[N - 1],
               (int)alone_b.status[N - 1]);
    return failed;
}
