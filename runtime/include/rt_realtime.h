/* rt_realtime.h - --realtime: the period loop on absolute deadlines, its jitter and overruns
 * (Linux; elsewhere every call fails with "not supported"). Kept out of rt_main.c, which is
 * portable C99 + POSIX, because affinity needs _GNU_SOURCE. */
#ifndef REACTC_RT_REALTIME_H
#define REACTC_RT_REALTIME_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Wake-up lateness is counted in 1 us bins up to this; later ones go in one overflow bin
 * (the max is kept exactly), so the loop never allocates and any run length fits. */
#define RT_RT_HIST_US 20000

/* The clock a run keeps: the time now and a sleep until an absolute time, both in ns of
 * one monotonic clock. rt_realtime_setup puts CLOCK_MONOTONIC here; a test may put its own
 * (simulated time) after setup, so that the accounting below is tested exactly. */
typedef struct rt_clock {
    long long (*now_ns)(void *ctx);
    int (*sleep_until_ns)(void *ctx, long long t_ns); /* 0, or an errno value */
    void *ctx;
} rt_clock_t;

/* The state of one real-time run; zero it, then rt_realtime_setup. */
typedef struct rt_realtime {
    rt_clock_t clock;
    long long period_ns;
    long long start_ns;    /* CLOCK_MONOTONIC time of deadline 0 */
    long long deadline;    /* index of the deadline the next period waits for */
    long periods;          /* periods waited for (lateness samples) */
    long overruns;         /* periods whose step and I/O passed their next deadline */
    long skipped;          /* deadlines dropped by the overruns (no catch-up) */
    long long max_late_ns;
    unsigned long *hist;   /* RT_RT_HIST_US + 1 bins, allocated by setup */
} rt_realtime_t;

/* The figures of a run, in microseconds. */
typedef struct rt_realtime_stats {
    long periods, overruns, skipped;
    double median_us, p99_us, max_us;
} rt_realtime_stats_t;

/* Before the first period: SCHED_FIFO at priority (if >= 0), affinity to cpu (if >= 0), the
 * histogram. 0, or -1 with a one-line reason in err. */
int rt_realtime_setup(rt_realtime_t *rt, double period, long priority, long cpu, char *err,
                      size_t errlen);

/* Sleep until the next deadline (the first call takes now as deadline 0) and record how
 * late the wake-up was. 0, or -1 with err set. */
int rt_realtime_wait(rt_realtime_t *rt, char *err, size_t errlen);

/* After a period's read, step and write: 1 if it passed its next deadline (an overrun,
 * counted; the next deadline is then the first one still in the future), else 0. */
int rt_realtime_end_period(rt_realtime_t *rt);

void rt_realtime_stats(const rt_realtime_t *rt, rt_realtime_stats_t *out);

/* Release what setup allocated; safe on a zeroed rt. */
void rt_realtime_free(rt_realtime_t *rt);

#ifdef __cplusplus
}
#endif
#endif
