/* printer_probe.c - the runtime's trace number format (rt_value_format_real, rt_value_format)
 * against C's own printf: N doubles of every kind, each printed both ways; prints the first
 * differences and "checked N, differ D". Usage: printer_probe N SEED */
#include "rt.h"
#include "rt_value.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t state;

static uint64_t next(void)
{
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
}

/* A double of one of the kinds a trace holds, or any bit pattern. */
static double draw(long i)
{
    uint64_t r = next();
    double v;
    switch (i % 6) {
    case 0:
        memcpy(&v, &r, sizeof v);
        return v;
    case 1:
        return (double)(r >> 11) / 9007199254740992.0 * pow(10.0, (double)(int)(r % 40) - 20);
    case 2:
        return (double)(int64_t)(r % 2000001) / 1000.0 - 1000.0;
    case 3:
        return (double)(r % 1000000) * 0.002;
    case 4:
        return (double)(int64_t)(r >> 1) * (r & 1 ? 1.0 : -1.0) / (double)(1u + (r % 7));
    default: /* next to a power of ten, where the exponent and the rounding turn */
        v = pow(10.0, (double)(int)(r % 44) - 22);
        memcpy(&r, &v, sizeof v);
        r += (uint64_t)(int64_t)((int)(next() % 7) - 3);
        memcpy(&v, &r, sizeof v);
        return v;
    }
}

int main(int argc, char **argv)
{
    long n, i, differ = 0;
    char mine[RT_VALUE_TEXT_MAX], libc[64];
    if (argc != 3)
        return 2;
    n = atol(argv[1]);
    state = (uint64_t)strtoull(argv[2], NULL, 10) | 1u;
    for (i = 0; i < n; i++) {
        double v = draw(i);
        rt_value_format_real(mine, v);
        if (isnan(v))
            strcpy(libc, "nan");
        else
            snprintf(libc, sizeof libc, "%.17g", v);
        if (strcmp(mine, libc) != 0 && differ++ < 10)
            printf("real %a: %s, printf %s\n", v, mine, libc);
        if (isfinite(v) && fabs(v) < 1e18) { /* beyond, int columns print %.17g: none gets there */
            double whole = trunc(v) + 0.0;
            rt_value_format(mine, RT_INT, v);
            snprintf(libc, sizeof libc, "%.0f", whole);
            if (strcmp(mine, libc) != 0 && differ++ < 10)
                printf("int %a: %s, printf %s\n", v, mine, libc);
        }
    }
    printf("checked %ld, differ %ld\n", n, differ);
    return differ != 0;
}
