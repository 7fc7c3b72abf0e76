/* realtime_clock.c - the --realtime accounting of rt_realtime.c on a simulated clock, so that
 * overruns, dropped deadlines and lateness are exact whatever the machine is doing.
 *
 *   realtime_clock PERIODS PERIOD_US WORK_US SLOW_US SLOW_EVERY LATE_US LATE_EVERY LATE_OTHER_US
 *
 * Each period waits for its deadline (waking LATE_US late every LATE_EVERY-th period, else
 * LATE_OTHER_US), then works WORK_US, or SLOW_US every SLOW_EVERY-th period; one line of
 * figures at the end: periods overruns skipped median_us p99_us max_us end_us. */
#include "rt_realtime.h"

#include <stdio.h>
#include <stdlib.h>

typedef struct sim_clock {
    long long now; /* ns */
    long long late;
} sim_clock_t;

static long long sim_now(void *ctx)
{
    return ((sim_clock_t *)ctx)->now;
}

static int sim_sleep_until(void *ctx, long long t_ns)
{
    sim_clock_t *c = ctx;
    c->now = (t_ns > c->now ? t_ns : c->now) + c->late;
    return 0;
}

static long arg(char **argv, int i)
{
    return strtol(argv[i], NULL, 10);
}

int main(int argc, char **argv)
{
    rt_realtime_t rt;
    rt_realtime_stats_t st;
    sim_clock_t clock = {1000000000LL, 0}; /* any start: the deadlines are relative to it */
    char err[256];
    long k, n;
    if (argc != 9) {
        fprintf(stderr, "usage: realtime_clock PERIODS PERIOD_US WORK_US SLOW_US SLOW_EVERY "
                        "LATE_US LATE_EVERY LATE_OTHER_US\n");
        return 2;
    }
    n = arg(argv, 1);
    if (rt_realtime_setup(&rt, (double)arg(argv, 2) * 1e-6, -1, -1, err, sizeof err) != 0) {
        fprintf(stderr, "%s\n", err);
        return 2;
    }
    rt.clock.now_ns = sim_now;
    rt.clock.sleep_until_ns = sim_sleep_until;
    rt.clock.ctx = &clock;
    for (k = 0; k < n; k++) {
        clock.late = 1000LL * (k % arg(argv, 7) == 0 ? arg(argv, 6) : arg(argv, 8));
        if (rt_realtime_wait(&rt, err, sizeof err) != 0) {
            fprintf(stderr, "%s\n", err);
            return 2;
        }
        clock.now += 1000LL * ((k + 1) % arg(argv, 5) == 0 ? arg(argv, 4) : arg(argv, 3));
        rt_realtime_end_period(&rt);
    }
    rt_realtime_stats(&rt, &st);
    printf("%ld %ld %ld %g %g %g %lld\n", st.periods, st.overruns, st.skipped, st.median_us,
           st.p99_us, st.max_us, (clock.now - 1000000000LL) / 1000);
    rt_realtime_free(&rt);
    return 0;
}
