/* rt_realtime.c - --realtime: absolute deadlines on CLOCK_MONOTONIC, SCHED_FIFO, affinity,
 * wake-up lateness and overruns (rt_realtime.h). Linux only; elsewhere a clear error. */
#ifdef __linux__
#define _GNU_SOURCE /* sched_setaffinity, CPU_SET */
#endif

#include "rt_realtime.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef __linux__

#include <errno.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#define NS_PER_S 1000000000LL

static long long monotonic_now(void *ctx)
{
    struct timespec ts;
    (void)ctx;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (long long)ts.tv_sec * NS_PER_S + ts.tv_nsec;
}

static int monotonic_sleep_until(void *ctx, long long t_ns)
{
    struct timespec ts;
    int rc;
    (void)ctx;
    ts.tv_sec = (time_t)(t_ns / NS_PER_S);
    ts.tv_nsec = (long)(t_ns % NS_PER_S);
    /* A signal (SIGTERM, SIGINT) cuts the sleep short; the deadline is absolute, so sleeping
     * again loses nothing, and the loop sees the signal once the period has run. */
    while ((rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL)) == EINTR)
        ;
    return rc;
}

static long long now_ns(const rt_realtime_t *rt)
{
    return rt->clock.now_ns(rt->clock.ctx);
}

static int set_priority(long priority, char *err, size_t errlen)
{
    struct sched_param sp;
    int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    if (priority < lo || priority > hi) {
        snprintf(err, errlen, "--priority %ld: SCHED_FIFO priorities are %d to %d", priority,
                 lo, hi);
        return -1;
    }
    memset(&sp, 0, sizeof sp);
    sp.sched_priority = (int)priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) {
        int e = errno;
        snprintf(err, errlen, "--priority %ld: cannot switch to SCHED_FIFO: %s%s", priority,
                 strerror(e),
                 e == EPERM ? " (needs root, CAP_SYS_NICE, or an rtprio limit in "
                              "/etc/security/limits.conf)"
                            : "");
        return -1;
    }
    return 0;
}

static int set_cpu(long cpu, char *err, size_t errlen)
{
    cpu_set_t set;
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
        snprintf(err, errlen, "--cpu %ld: not a CPU number (0 to %d)", cpu, CPU_SETSIZE - 1);
        return -1;
    }
    CPU_ZERO(&set);
    CPU_SET((size_t)cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0) {
        snprintf(err, errlen, "--cpu %ld: cannot run on that CPU: %s (this process may use "
                              "CPUs 0 to %ld, less any the cpuset excludes)",
                 cpu, strerror(errno), sysconf(_SC_NPROCESSORS_ONLN) - 1);
        return -1;
    }
    return 0;
}

int rt_realtime_setup(rt_realtime_t *rt, double period, long priority, long cpu, char *err,
                      size_t errlen)
{
    memset(rt, 0, sizeof *rt);
    rt->clock.now_ns = monotonic_now;
    rt->clock.sleep_until_ns = monotonic_sleep_until;
    rt->period_ns = (long long)(period * 1e9 + 0.5);
    if (rt->period_ns <= 0) {
        snprintf(err, errlen, "--realtime: the period %g s is under a nanosecond", period);
        return -1;
    }
    if (cpu >= 0 && set_cpu(cpu, err, errlen) < 0)
        return -1;
    if (priority >= 0 && set_priority(priority, err, errlen) < 0)
        return -1;
    rt->hist = calloc(RT_RT_HIST_US + 1, sizeof *rt->hist);
    if (rt->hist == NULL) {
        snprintf(err, errlen, "--realtime: out of memory");
        return -1;
    }
    rt->deadline = -1; /* the first wait starts the clock */
    return 0;
}

int rt_realtime_wait(rt_realtime_t *rt, char *err, size_t errlen)
{
    long long due, late;
    int rc;
    if (rt->deadline < 0) {
        rt->start_ns = now_ns(rt);
        rt->deadline = 0;
    }
    due = rt->start_ns + rt->deadline * rt->period_ns;
    rc = rt->clock.sleep_until_ns(rt->clock.ctx, due);
    if (rc != 0) {
        snprintf(err, errlen, "--realtime: clock_nanosleep: %s", strerror(rc));
        return -1;
    }
    late = now_ns(rt) - due;
    if (late < 0)
        late = 0;
    if (late > rt->max_late_ns)
        rt->max_late_ns = late;
    rt->hist[late / 1000 < RT_RT_HIST_US ? late / 1000 : RT_RT_HIST_US]++;
    rt->periods++;
    return 0;
}

int rt_realtime_end_period(rt_realtime_t *rt)
{
    long long now = now_ns(rt), next;
    rt->deadline++;
    if (now <= rt->start_ns + rt->deadline * rt->period_ns)
        return 0;
    /* Overrun: no catch-up burst; the next deadline is the first one after now. */
    rt->overruns++;
    next = (now - rt->start_ns) / rt->period_ns + 1;
    rt->skipped += (long)(next - rt->deadline);
    rt->deadline = next;
    return 1;
}

#else /* not Linux */

int rt_realtime_setup(rt_realtime_t *rt, double period, long priority, long cpu, char *err,
                      size_t errlen)
{
    (void)period;
    (void)priority;
    (void)cpu;
    memset(rt, 0, sizeof *rt);
    snprintf(err, errlen, "--realtime (and --priority, --cpu) is not supported on this "
                          "platform: it needs Linux (clock_nanosleep, SCHED_FIFO, affinity)");
    return -1;
}

int rt_realtime_wait(rt_realtime_t *rt, char *err, size_t errlen)
{
    (void)rt;
    snprintf(err, errlen, "--realtime is not supported on this platform");
    return -1;
}

int rt_realtime_end_period(rt_realtime_t *rt)
{
    (void)rt;
    return 0;
}

#endif

/* The bin (in us) holding the sample of rank `rank` (0-based) of the n recorded. */
static double bin_of_rank(const rt_realtime_t *rt, unsigned long rank)
{
    unsigned long seen = 0;
    size_t i;
    for (i = 0; i <= RT_RT_HIST_US; i++) {
        seen += rt->hist[i];
        if (seen > rank)
            return i == RT_RT_HIST_US ? (double)rt->max_late_ns / 1000.0 : (double)i;
    }
    return (double)rt->max_late_ns / 1000.0;
}

void rt_realtime_stats(const rt_realtime_t *rt, rt_realtime_stats_t *out)
{
    unsigned long n = (unsigned long)rt->periods;
    memset(out, 0, sizeof *out);
    out->periods = rt->periods;
    out->overruns = rt->overruns;
    out->skipped = rt->skipped;
    if (n == 0 || rt->hist == NULL)
        return;
    out->median_us = bin_of_rank(rt, (n - 1) / 2);
    out->p99_us = bin_of_rank(rt, (unsigned long)((double)(n - 1) * 0.99));
    out->max_us = (double)rt->max_late_ns / 1000.0;
    if (out->p99_us > out->max_us)
        out->p99_us = out->max_us;
    if (out->median_us > out->max_us)
        out->median_us = out->max_us;
}

void rt_realtime_free(rt_realtime_t *rt)
{
    free(rt->hist);
    rt->hist = NULL;
}
