/* rt_main.c - a controller binary's life: arguments, backend, binding, the period loop, outputs. */
#define _POSIX_C_SOURCE 200809L /* sigaction */

#include "rt.h"

#include "rt_args.h"
#include "rt_batch.h"
#include "rt_file.h"
#include "rt_realtime.h"
#include "rt_report.h"
#include "rt_trace.h"
#include "rt_value.h"

#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define ERR_LEN 1024

/* The signal (SIGTERM, SIGINT) that asked the run to stop, or 0. The handler only sets it;
 * the loop reads it between periods. */
static volatile sig_atomic_t stop_signal = 0;

static void on_stop_signal(int signo)
{
    stop_signal = signo;
}

/* The stop signals, with the dispositions they had before rt_main, to put back after it. */
static const int stop_signals[] = {SIGTERM, SIGINT};
#define N_STOP_SIGNALS (sizeof stop_signals / sizeof stop_signals[0])
typedef struct saved_signals {
    struct sigaction old[N_STOP_SIGNALS];
} saved_signals_t;

/* SA_RESTART: a signal never breaks a write of the trace or a backend's read; SA_RESETHAND:
 * a second signal, while the period in hand has not finished, kills as it would have. */
static void catch_stop_signals(saved_signals_t *saved)
{
    struct sigaction sa;
    size_t i;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = (int)(SA_RESTART | SA_RESETHAND); /* glibc: SA_RESETHAND is 1u << 31 */
    stop_signal = 0;
    for (i = 0; i < N_STOP_SIGNALS; i++)
        sigaction(stop_signals[i], &sa, &saved->old[i]);
}

static void restore_stop_signals(const saved_signals_t *saved)
{
    size_t i;
    for (i = 0; i < N_STOP_SIGNALS; i++)
        sigaction(stop_signals[i], &saved->old[i], NULL);
}

/* Everything one run owns; all of it is allocated before the first period. */
typedef struct run {
    const rt_controller_t *ctl;
    void *state;
    const rt_backend_ops_t *const *backends;
    size_t n_backends;
    const rt_backend_ops_t *be;
    void *impl;
    int opened;
    rt_args_t args;
    double *inputs, *outputs, *virtuals, *initial;
    rt_judgement_t *judgements; /* the requirements', when the trace or the end of a run asks */
    double *param_values;
    unsigned char *param_given;
    rt_trace_t trace;
    int tracing;
    rt_afile_t report;
    int reporting;
    long cycles;
    rt_status_t status;
    int ran_out;
    int stopped; /* the signal that stopped the run between two periods, or 0 */
    rt_step_info_t last;
    rt_realtime_t rt;     /* --realtime: deadlines, lateness, overruns */
    int realtime;         /* rt is set up */
    int overrun_halt;     /* --max-overruns: the last period was the Nth overrun */
    int backend_fault;    /* the backend's world could not go on (RT_ERR_WORLD); why in fault_text */
    char fault_text[ERR_LEN];
    rt_batch_t batch;     /* --batch: the episodes */
    rt_afile_t results;   /* --batch: their --results */
    int writing_results;
    int batch_done;       /* every episode of the batch ran and --results is written */
    const char *where;    /* "file:line" that errors are about, or NULL */
    char where_text[ERR_LEN];
    char err[ERR_LEN];
} run_t;

/* Print "<ctl>: error: ..." and give back rc (a negative RT_ERR_*), so callers can
 * `return fail(r, RT_ERR_..., ...)`. */
static int fail(const run_t *r, int rc, const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: error: ", r->ctl->name);
    if (r->where != NULL)
        fprintf(stderr, "%s: ", r->where);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return rc;
}

static int choose_backend(run_t *r)
{
    size_t i;
    if (r->n_backends == 0)
        return fail(r, RT_ERR_USAGE, "no backend was linked into this controller");
    if (r->args.backend == NULL) {
        r->be = r->backends[0];
        return RT_OK;
    }
    for (i = 0; i < r->n_backends; i++)
        if (strcmp(r->backends[i]->name, r->args.backend) == 0) {
            r->be = r->backends[i];
            return RT_OK;
        }
    fprintf(stderr, "%s: error: unknown backend '%s' (available:", r->ctl->name, r->args.backend);
    for (i = 0; i < r->n_backends; i++)
        fprintf(stderr, " %s", r->backends[i]->name);
    fputs(")\n", stderr);
    if (strcmp(r->args.backend, "mujoco") == 0) /* optional: linked only where it was found */
        fprintf(stderr, "%s: note: this controller was built without the MuJoCo backend; "
                        "pip install 'reactc[mujoco]' and rebuild it (reactc build, or reactc run, "
                        "which rebuilds)\n", r->ctl->name);
    return RT_ERR_USAGE;
}

/* Output slots of effector e: its components, or one for a scalar. */
static size_t effector_slots(const rt_effector_desc_t *e)
{
    return e->n_components == 0 ? 1 : e->n_components;
}

/* A generated controller cannot get this wrong; a hand-written one can. */
static int check_controller(run_t *r)
{
    size_t i, slots = 0;
    for (i = 0; i < r->ctl->n_effectors; i++)
        slots += effector_slots(&r->ctl->effectors[i]);
    if (slots != r->ctl->n_outputs)
        return fail(r, RT_ERR_USAGE,
                    "controller describes %lu effector components but %lu outputs",
                    (unsigned long)slots, (unsigned long)r->ctl->n_outputs);
    if (!(r->ctl->period > 0))
        return fail(r, RT_ERR_USAGE, "controller period must be positive");
    if (r->ctl->n_params > 0 && r->ctl->set_param == NULL)
        return fail(r, RT_ERR_USAGE, "controller has params but no set_param");
    if (r->ctl->n_requirements > 0 && (r->ctl->judge == NULL || r->ctl->finish == NULL))
        return fail(r, RT_ERR_USAGE, "controller has requirements but no judge or finish");
    return RT_OK;
}

static double *new_array(size_t n)
{
    return calloc(n > 0 ? n : 1, sizeof(double));
}

static int allocate(run_t *r)
{
    const rt_controller_t *c = r->ctl;
    r->inputs = new_array(c->n_receptors);
    r->outputs = new_array(c->n_outputs);
    r->initial = new_array(c->n_outputs);
    r->virtuals = new_array(c->n_virtuals);
    r->param_values = new_array(c->n_params);
    r->param_given = calloc(c->n_params > 0 ? c->n_params : 1, 1);
    r->judgements = calloc(c->n_requirements > 0 ? c->n_requirements : 1, sizeof(rt_judgement_t));
    if (!r->inputs || !r->outputs || !r->initial || !r->virtuals || !r->param_values ||
        !r->param_given || !r->judgements)
        return fail(r, RT_ERR_USAGE, "out of memory");
    return RT_OK;
}

static int open_backend(run_t *r)
{
    rt_options_t opt;
    int rc;
    opt.scenario = r->args.scenario;
    opt.input = r->args.input;
    opt.period = r->ctl->period;
    opt.batch = r->args.batch != NULL;
    opt.model = r->args.model;
    r->err[0] = '\0';
    rc = r->be->open(&r->impl, &opt, r->err, sizeof r->err);
    if (rc < 0)
        return fail(r, rc, "cannot open backend '%s': %s", r->be->name, r->err);
    r->opened = 1;
    return RT_OK;
}

static long find_param(const rt_controller_t *c, const char *name, size_t len)
{
    size_t i;
    for (i = 0; i < c->n_params; i++)
        if (strlen(c->params[i].name) == len && strncmp(c->params[i].name, name, len) == 0)
            return (long)i;
    return -1;
}

/* Set key (a param of the controller, else a backend setting) to the text value; `shown`
 * is how the setting is named in an error ("--set k=v", or "k=v" of a batch row). */
static int apply_kv(run_t *r, const char *key, const char *value, const char *shown)
{
    long p = find_param(r->ctl, key, strlen(key));
    int rc;
    if (p >= 0) {
        const rt_param_desc_t *d = &r->ctl->params[p];
        if (rt_value_parse(d->kind, value, &r->param_values[p]) < 0)
            return fail(r, RT_ERR_USAGE, "bad %s: param '%s' is %s, '%s' is not %s", shown,
                        d->name, rt_kind_name(d->kind), value, rt_kind_takes(d->kind));
        r->param_given[p] = 1;
        return RT_OK;
    }
    r->err[0] = '\0';
    rc = r->be->set == NULL ? RT_ERR_UNKNOWN : r->be->set(r->impl, key, value, r->err, sizeof r->err);
    if (rc == RT_ERR_UNKNOWN)
        return fail(r, RT_ERR_USAGE,
                    "bad %s: '%s' is not a param of %s nor a setting of backend '%s'%s%s",
                    shown, key, r->ctl->name, r->be->name, r->err[0] ? ": " : "", r->err);
    if (rc < 0) /* the backend has the key: what is wrong is the value, which it says */
        return fail(r, RT_ERR_USAGE, "bad %s: %s", shown, r->err[0] ? r->err : "the backend refuses the value");
    return RT_OK;
}

static int apply_set(run_t *r, const char *set)
{
    const char *eq = strchr(set, '=');
    size_t len = (size_t)(eq - set);
    char key[256], shown[ERR_LEN];
    if (len >= sizeof key)
        return fail(r, RT_ERR_USAGE, "bad --set %s: name too long", set);
    memcpy(key, set, len);
    key[len] = '\0';
    snprintf(shown, sizeof shown, "--set %s", set);
    return apply_kv(r, key, eq + 1, shown);
}

static int apply_sets(run_t *r)
{
    size_t i;
    for (i = 0; i < r->args.n_sets; i++) {
        int rc = apply_set(r, r->args.sets[i]);
        if (rc < 0)
            return rc;
    }
    return RT_OK;
}

static int bind_all(run_t *r)
{
    const rt_controller_t *c = r->ctl;
    size_t i, slot = 0;
    for (i = 0; i < c->n_receptors; i++) {
        const rt_receptor_desc_t *d = &c->receptors[i];
        int rc;
        r->err[0] = '\0';
        rc = r->be->bind_receptor(r->impl, d->channel, d->kind, i, r->err, sizeof r->err);
        if (rc < 0)
            return fail(r, rc, "receptor '%s': cannot bind channel '%s' on backend '%s': %s",
                        d->name, d->channel, r->be->name, r->err);
    }
    for (i = 0; i < c->n_effectors; i++) {
        const rt_effector_desc_t *e = &c->effectors[i];
        int rc;
        r->err[0] = '\0';
        rc = r->be->bind_effector(r->impl, e->channel, e->n_components, e->components, slot,
                                  r->err, sizeof r->err);
        if (rc < 0)
            return fail(r, rc, "effector '%s': cannot bind channel '%s' on backend '%s': %s",
                        e->name, e->channel, r->be->name, r->err);
        slot += effector_slots(e);
    }
    return RT_OK;
}

/* Start the world, reset the controller to it, then override params from --set. */
static int start(run_t *r)
{
    size_t i;
    int rc;
    r->err[0] = '\0';
    rc = r->be->start(r->impl, r->initial, r->err, sizeof r->err);
    if (rc < 0)
        return fail(r, rc, "backend '%s' cannot start: %s", r->be->name, r->err);
    r->ctl->reset(r->state, r->initial);
    for (i = 0; i < r->ctl->n_params; i++)
        if (r->param_given[i] && r->ctl->set_param(r->state, i, r->param_values[i]) < 0)
            return fail(r, RT_ERR_USAGE,
                        "bad --set: %s rejects %s=%.17g (outside the param's declared range?)",
                        r->ctl->name, r->ctl->params[i].name, r->param_values[i]);
    return RT_OK;
}

/* Both output files are created before the loop, so a bad path costs no run; one file
 * named twice (the same path, ./F, a symlink to it) is refused, since one would overwrite the
 * other. */
static int open_outputs(run_t *r)
{
    if (r->args.trace != NULL && r->args.report != NULL && rt_afile_same(r->args.trace, r->args.report))
        return fail(r, RT_ERR_USAGE, "--trace %s and --report %s name the same file: the report would "
                    "replace the trace; give each its own", r->args.trace, r->args.report);
    if (r->args.trace != NULL) {
        if (rt_trace_open(&r->trace, r->args.trace, r->ctl, r->err, sizeof r->err) < 0)
            return fail(r, RT_ERR_USAGE, "trace: %s", r->err);
        r->tracing = 1;
    }
    if (r->args.report != NULL) {
        if (rt_afile_open(&r->report, r->args.report, r->err, sizeof r->err) < 0)
            return fail(r, RT_ERR_USAGE, "report: %s", r->err);
        r->reporting = 1;
    }
    return RT_OK;
}

/* Last of the stages, so the scheduling class and affinity apply to the loop only. */
static int setup_realtime(run_t *r)
{
    if (!r->args.realtime)
        return RT_OK;
    r->err[0] = '\0';
    if (rt_realtime_setup(&r->rt, r->ctl->period, r->args.priority, r->args.cpu, r->err,
                          sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "%s", r->err);
    r->realtime = 1;
    return RT_OK;
}

static int read_batch(run_t *r)
{
    int rc = rt_batch_read(&r->batch, r->args.batch, r->err, sizeof r->err);
    return rc < 0 ? fail(r, rc, "%s", r->err) : RT_OK;
}

/* Point errors at row i of the batch: "F:line". */
static void at_row(run_t *r, size_t i)
{
    snprintf(r->where_text, sizeof r->where_text, "%s:%ld", r->batch.path, r->batch.lines[i]);
    r->where = r->where_text;
}

/* Apply row i's values over what --set gave (apply_sets first). */
static int apply_row(run_t *r, size_t i)
{
    size_t k;
    char shown[ERR_LEN];
    for (k = 0; k < r->batch.n_keys; k++) {
        const char *key = r->batch.keys[k], *value = rt_batch_value(&r->batch, i, k);
        int rc;
        snprintf(shown, sizeof shown, "%s=%s", key, value);
        if ((rc = apply_kv(r, key, value, shown)) < 0)
            return rc;
    }
    return RT_OK;
}

/* Every row is checked before the first episode runs, so a bad row at the end of a long
 * batch costs nothing: each value is set on one open backend (a setting is checked where
 * it is set), and each param value given is offered to a reset controller. */
static int check_rows(run_t *r)
{
    size_t i, p;
    int rc = open_backend(r);
    if (rc < 0)
        return rc;
    for (i = 0; i < r->batch.n_rows && rc == RT_OK; i++) {
        memset(r->param_given, 0, r->ctl->n_params > 0 ? r->ctl->n_params : 1);
        r->where = NULL;
        if ((rc = apply_sets(r)) < 0)
            break;
        at_row(r, i);
        if ((rc = apply_row(r, i)) < 0)
            break;
        r->ctl->reset(r->state, r->initial); /* all zero: only the params' ranges matter */
        for (p = 0; p < r->ctl->n_params && rc == RT_OK; p++)
            if (r->param_given[p] && r->ctl->set_param(r->state, p, r->param_values[p]) < 0)
                rc = fail(r, RT_ERR_USAGE, "%s rejects %s=%.17g (outside the param's declared range?)",
                          r->ctl->name, r->ctl->params[p].name, r->param_values[p]);
    }
    r->where = NULL;
    r->be->close(r->impl);
    r->opened = 0;
    return rc;
}

static const char results_header[] = RT_RESULTS_HEADER;

static int open_results(run_t *r)
{
    if (rt_afile_open(&r->results, r->args.results, r->err, sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "results: %s", r->err);
    r->writing_results = 1;
    fputs(results_header, r->results.f);
    rt_results_requirements_header(r->results.f, r->ctl);
    fputc('\n', r->results.f);
    return RT_OK;
}

/* The start-up stages in DESIGN order; each returns RT_OK or the negative RT_ERR_* to stop
 * with (exit_code() maps it to the process exit code). A batch opens the backend once per
 * episode, in run_batch. */
static int (*const stages[])(run_t *) = {
    choose_backend, check_controller, allocate, open_backend,
    apply_sets,     bind_all,         start,    open_outputs, setup_realtime,
};
static int (*const batch_stages[])(run_t *) = {
    choose_backend, check_controller, allocate, read_batch, check_rows, open_results,
};

/* The --set values given to params, offered to a reset controller (initial outputs all zero:
 * only the params' own ranges matter); RT_OK or RT_ERR_USAGE. */
static int check_params(run_t *r)
{
    size_t p;
    r->ctl->reset(r->state, r->initial);
    for (p = 0; p < r->ctl->n_params; p++)
        if (r->param_given[p] && r->ctl->set_param(r->state, p, r->param_values[p]) < 0)
            return fail(r, RT_ERR_USAGE, "%s rejects %s=%.17g (outside the param's declared range?)",
                        r->ctl->name, r->ctl->params[p].name, r->param_values[p]);
    return RT_OK;
}

/* The --set values of params alone, for a backend that is not opened. */
static int apply_param_sets(run_t *r)
{
    size_t i;
    for (i = 0; i < r->args.n_sets; i++) {
        const char *set = r->args.sets[i], *eq = strchr(set, '=');
        if (find_param(r->ctl, set, (size_t)(eq - set)) >= 0 && apply_set(r, set) < 0)
            return RT_ERR_USAGE;
    }
    return RT_OK;
}

/* --settings: what --set (and a --batch header) can name, as JSON on stdout, each with its
 * value once --scenario and --set are applied. */
static int print_settings(run_t *r)
{
    const rt_controller_t *c = r->ctl;
    size_t i;
    int rc;
    if ((rc = choose_backend(r)) < 0 || (rc = check_controller(r)) < 0 || (rc = allocate(r)) < 0)
        return rc;
    /* A backend without a table is not opened (replay would need its --input for nothing),
     * so its params show their defaults. */
    if (r->be->settings != NULL && ((rc = open_backend(r)) < 0 || (rc = apply_sets(r)) < 0))
        return rc;
    if (r->be->settings == NULL && (rc = apply_param_sets(r)) < 0)
        return rc;
    if ((rc = check_params(r)) < 0)
        return rc;
    fputs("{\n  \"controller\": ", stdout);
    rt_report_json_string(stdout, c->name);
    fputs(",\n  \"backend\": ", stdout);
    rt_report_json_string(stdout, r->be->name);
    fputs(",\n  \"params\": [", stdout);
    for (i = 0; i < c->n_params; i++) {
        const rt_param_desc_t *p = &c->params[i];
        fputs(i == 0 ? "\n    {\"key\": " : ",\n    {\"key\": ", stdout);
        rt_report_json_string(stdout, p->name);
        fprintf(stdout, ", \"kind\": \"%s\", \"value\": ", rt_kind_name(p->kind));
        rt_report_json_number(stdout, r->param_given[i] ? r->param_values[i] : p->default_value);
        fputs(", \"default\": ", stdout);
        rt_report_json_number(stdout, p->default_value);
        fputc('}', stdout);
    }
    fputs(c->n_params > 0 ? "\n  ],\n  \"settings\": " : "],\n  \"settings\": ", stdout);
    if (r->be->settings == NULL)
        fputs("[]", stdout);
    else if (r->be->settings(r->impl, stdout) < 0)
        return fail(r, RT_ERR_USAGE, "backend '%s' could not list its settings", r->be->name);
    fputs("\n}\n", stdout);
    return RT_OK;
}

/* Everything up to the first period (or the --help text); RT_OK or a negative RT_ERR_*. */
static int prepare(run_t *r, int argc, char **argv)
{
    size_t i;
    int rc = rt_args_parse(&r->args, argc, argv, r->err, sizeof r->err);
    if (rc < 0)
        return fail(r, rc, "%s", r->err);
    if (r->args.help) {
        rt_args_usage(stdout, r->ctl, r->backends, r->n_backends);
        return RT_OK;
    }
    if (r->args.settings)
        return print_settings(r);
    if (r->args.batch != NULL) {
        for (i = 0; i < sizeof batch_stages / sizeof batch_stages[0]; i++)
            if ((rc = batch_stages[i](r)) < 0)
                return rc;
        return RT_OK;
    }
    for (i = 0; i < sizeof stages / sizeof stages[0]; i++)
        if ((rc = stages[i](r)) < 0)
            return rc;
    return RT_OK;
}

/* The step info a controller that fills in nothing reports. */
static const rt_step_info_t no_step = {"", "", "", 0, NULL, NULL};

/* The backend's world cannot go on: the run is over, as a backend fault, why kept for the
 * report and the summary. */
static int backend_fault(run_t *r)
{
    r->backend_fault = 1;
    snprintf(r->fault_text, sizeof r->fault_text, "%s", r->err[0] ? r->err : "the world's state is invalid");
    return 0;
}

/* One period; 1 to go on, 0 when the run is over, or a negative RT_ERR_* after a backend error. */
static int period(run_t *r, long cycle)
{
    const rt_controller_t *c = r->ctl;
    double t = (double)cycle * c->period; /* computed, never accumulated: no drift */
    int rc;
    if (r->realtime && rt_realtime_wait(&r->rt, r->err, sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "%s", r->err);
    rc = r->be->read(r->impl, cycle, t, r->inputs, r->err, sizeof r->err);
    if (rc == RT_END) {
        r->ran_out = 1;
        return 0;
    }
    if (rc == RT_ERR_WORLD)
        return backend_fault(r);
    if (rc < 0)
        return fail(r, rc, "%s", r->err);
    r->last = no_step;
    r->status = c->step(r->state, r->inputs, r->outputs, r->virtuals, &r->last);
    r->cycles = cycle + 1;
    rc = r->be->write(r->impl, cycle, t, r->outputs, r->err, sizeof r->err);
    if (rc < 0 && rc != RT_END && rc != RT_ERR_WORLD)
        return fail(r, rc, "%s", r->err);
    if (r->tracing && c->n_requirements > 0) { /* the trace's rob.NAME columns */
        c->judge(r->state, r->judgements);
        r->last.judgements = r->judgements;
    }
    if (r->tracing)
        rt_trace_row(&r->trace, t, &r->last, r->inputs, r->virtuals, r->outputs);
    if (rc == RT_ERR_WORLD) /* the period ran, and its row says what the controller did */
        return backend_fault(r);
    if (r->realtime && rt_realtime_end_period(&r->rt) && r->args.max_overruns > 0 &&
        r->rt.overruns >= r->args.max_overruns && r->status == RT_RUNNING && rc != RT_END) {
        r->overrun_halt = 1;
        return 0;
    }
    if (r->status != RT_RUNNING)
        return 0;
    if (rc == RT_END) /* the backend's time is up after applying this period's outputs */
        r->ran_out = 1;
    return rc == RT_END ? 0 : 1;
}

/* The one place a run becomes a process exit code: any error (rc < 0) is a usage or binding
 * exit, --help is 0, else the way the loop ended decides. */
static int exit_code(const run_t *r, int rc)
{
    if (r->stopped)
        return RT_EXIT_STOPPED;
    if (rc < 0)
        return RT_EXIT_USAGE;
    if (r->args.help || r->args.settings || r->batch_done)
        return RT_EXIT_HALT_OK;
    if (r->overrun_halt)
        return RT_EXIT_OVERRUN;
    if (r->backend_fault)
        return RT_EXIT_BACKEND_FAULT;
    if (r->ran_out)
        return RT_EXIT_END;
    switch (r->status) {
    case RT_HALT_OK:
        return RT_EXIT_HALT_OK;
    case RT_HALT_ERROR:
        return RT_EXIT_HALT_ERROR;
    case RT_FAULT:
        return RT_EXIT_FAULT;
    case RT_RUNNING:
    default:
        return RT_EXIT_END;
    }
}

/* A backend's report, its object closed with the requirements' member: written to memory
 * first, then copied up to its last '}'. */
static int write_backend_report_with_requirements(run_t *r, FILE *f)
{
    char *text = NULL, *end;
    size_t len = 0;
    FILE *m = open_memstream(&text, &len);
    int rc = m == NULL ? -1 : r->be->report(r->impl, m, r->status, r->ran_out, r->cycles);
    if (m != NULL)
        fclose(m);
    end = text != NULL ? strrchr(text, '}') : NULL;
    if (rc < 0 || end == NULL) {
        free(text);
        return -1;
    }
    fwrite(text, 1, (size_t)(end - text), f);
    free(text);
    rt_report_requirements(f, r->ctl, r->judgements);
    fputs("}\n", f);
    return 0;
}

static int write_report(run_t *r)
{
    FILE *f = r->report.f;
    int requirements = r->ctl->n_requirements > 0;
    if (r->be->report != NULL) {
        if ((requirements ? write_backend_report_with_requirements(r, f)
                          : r->be->report(r->impl, f, r->status, r->ran_out, r->cycles)) < 0)
            return fail(r, RT_ERR_USAGE, "report: backend '%s' could not write it", r->be->name);
    } else if (r->backend_fault) {
        rt_report_write_generic_fields(f, RT_OUTCOME_BACKEND_FAULT, RT_HALT_WORD_NONE, r->cycles, r->fault_text);
        if (requirements)
            rt_report_requirements(f, r->ctl, r->judgements);
        fputs("}\n", f);
    } else if (!r->realtime && requirements) {
        rt_report_write_generic_fields(f, rt_report_outcome(r->status, r->ran_out),
                                       rt_report_halt(r->ran_out ? RT_RUNNING : r->status), r->cycles,
                                       r->last.message);
        rt_report_requirements(f, r->ctl, r->judgements);
        fputs("}\n", f);
    } else if (!r->realtime) {
        rt_report_write_generic(f, r->status, r->ran_out, r->cycles, r->last.message);
    } else {
        rt_realtime_stats_t st;
        rt_realtime_stats(&r->rt, &st);
        rt_report_write_generic_fields(
            f, r->overrun_halt ? RT_OUTCOME_OVERRUN : rt_report_outcome(r->status, r->ran_out),
            rt_report_halt(r->ran_out || r->overrun_halt ? RT_RUNNING : r->status), r->cycles,
            r->last.message);
        fprintf(f, ", \"realtime\": {\"period_us\": ");
        rt_report_json_number(f, r->ctl->period * 1e6);
        fprintf(f, ", \"periods\": %ld, \"jitter_us\": {\"median\": ", st.periods);
        rt_report_json_number(f, st.median_us);
        fputs(", \"p99\": ", f);
        rt_report_json_number(f, st.p99_us);
        fputs(", \"max\": ", f);
        rt_report_json_number(f, st.max_us);
        fprintf(f, "}, \"overruns\": %ld, \"skipped_deadlines\": %ld, \"max_overruns\": ",
                st.overruns, st.skipped);
        if (r->args.max_overruns > 0)
            fprintf(f, "%ld", r->args.max_overruns);
        else
            fputs("null", f);
        fputc('}', f);
        if (requirements)
            rt_report_requirements(f, r->ctl, r->judgements);
        fputs("}\n", f);
    }
    r->reporting = 0;
    if (rt_afile_commit(&r->report, r->err, sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "report: %s", r->err);
    return RT_OK;
}

static void summarize(const run_t *r)
{
    const char *name = r->ctl->name;
    const char *what = r->backend_fault            ? RT_SAYS_BACKEND_FAULT
                       : r->overrun_halt           ? RT_SAYS_OVERRUN
                       : r->ran_out                ? RT_SAYS_END
                       : r->status == RT_HALT_OK    ? RT_SAYS_HALT_OK
                       : r->status == RT_HALT_ERROR ? RT_SAYS_HALT_ERROR
                                                    : RT_SAYS_FAULT;
    if (r->backend_fault)
        fprintf(stderr, "%s: %s: %s\n", name, RT_SAYS_BACKEND_FAULT, r->fault_text);
    else if (!r->ran_out && r->status == RT_HALT_ERROR)
        fprintf(stderr, "%s: halt error: %s\n", name,
                r->last.message != NULL ? r->last.message : "(no message)");
    else if (!r->ran_out && r->status == RT_FAULT && r->last.message != NULL)
        fprintf(stderr, "%s: fault: %s\n", name, r->last.message);
    fprintf(stderr, "%s: %s after %ld period%s (%g s)\n", name, what, r->cycles,
            r->cycles == 1 ? "" : "s", (double)r->cycles * r->ctl->period);
    if (r->realtime) {
        rt_realtime_stats_t st;
        rt_realtime_stats(&r->rt, &st);
        fprintf(stderr, "%s: realtime: wake-up lateness median %g us, p99 %g us, max %g us; "
                        "%ld overrun%s (%ld deadline%s skipped)\n",
                name, st.median_us, st.p99_us, st.max_us, st.overruns,
                st.overruns == 1 ? "" : "s", st.skipped, st.skipped == 1 ? "" : "s");
    }
}

/* The run has ended (a halt, or no more input or time): the requirements' pending periods
 * are judged (a halt has judged them already), and their judgements kept for the report. */
static void judge_run(run_t *r)
{
    const rt_controller_t *c = r->ctl;
    if (c->n_requirements == 0)
        return;
    c->finish(r->state);
    c->judge(r->state, r->judgements);
}

/* Periods until the run ends; RT_OK or a negative RT_ERR_*. A stop signal lets the period in
 * hand finish, then ends the run, unfinished (r->stopped). */
static int run_periods(run_t *r)
{
    long cycle;
    int more = 1;
    r->status = RT_RUNNING;
    r->ran_out = 0;
    r->backend_fault = 0;
    r->cycles = 0;
    r->last = no_step;
    for (cycle = 0; more == 1; cycle++) {
        if (stop_signal != 0) {
            r->stopped = stop_signal;
            return RT_OK;
        }
        more = period(r, cycle);
    }
    if (more < 0)
        return more;
    judge_run(r);
    return RT_OK;
}

static void say_stopped(const run_t *r, const char *what)
{
    fprintf(stderr, "%s: stopped by signal %d after %ld period%s (%g s)%s\n", r->ctl->name,
            r->stopped, r->cycles, r->cycles == 1 ? "" : "s", (double)r->cycles * r->ctl->period,
            what);
}

/* The period loop and what follows it; RT_OK or a negative RT_ERR_*. An input error mid-run
 * is an error like any other, so it too leaves the --trace and --report files as they were.
 * So does a stop signal. */
static int run_loop(run_t *r)
{
    int rc = run_periods(r);
    if (rc < 0)
        return rc;
    if (r->stopped) {
        say_stopped(r, "");
        return RT_OK;
    }
    if (r->tracing) {
        r->tracing = 0;
        if (rt_trace_commit(&r->trace, r->err, sizeof r->err) < 0)
            return fail(r, RT_ERR_USAGE, "trace: %s", r->err);
    }
    r->err[0] = '\0';
    if (r->be->finish != NULL && r->be->finish(r->impl, r->err, sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "backend '%s': %s", r->be->name, r->err);
    if (r->reporting && (rc = write_report(r)) < 0)
        return rc;
    summarize(r);
    return RT_OK;
}

/* s as one CSV field: quoted (with "" for ") when it holds a comma, a quote or a line end. */
static void csv_field(FILE *f, const char *s)
{
    if (strpbrk(s, ",\"\r\n") == NULL) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (; *s != '\0'; s++) {
        if (*s == '"')
            fputc('"', f);
        fputc(*s, f);
    }
    fputc('"', f);
}

/* The --results row of the episode just run (row is 1-based). Numbers are written as the
 * report writes them, so a row and the report of the same run agree to the byte. */
static int write_result(run_t *r, size_t row)
{
    FILE *f = r->results.f;
    rt_status_t status = r->ran_out ? RT_RUNNING : r->status;
    rt_result_t res;
    res.outcome = r->backend_fault ? RT_OUTCOME_BACKEND_FAULT : rt_report_outcome(r->status, r->ran_out);
    res.impact = -1;
    res.impact_time = NAN;
    res.settle_periods = -1;
    if (r->be->result != NULL && r->be->result(r->impl, r->status, r->ran_out, r->cycles, &res) < 0)
        return fail(r, RT_ERR_USAGE, "results: backend '%s' could not judge the run", r->be->name);
    fprintf(f, "%lu,%d,", (unsigned long)row, exit_code(r, RT_OK));
    csv_field(f, res.outcome);
    fprintf(f, ",%s,%s,", rt_report_halt(status),
            res.impact < 0 ? "" : res.impact ? "true" : "false");
    if (!isnan(res.impact_time))
        rt_report_json_number(f, res.impact_time);
    fprintf(f, ",%ld,", r->cycles);
    if (res.settle_periods >= 0)
        fprintf(f, "%ld", res.settle_periods);
    fputc(',', f);
    if (r->backend_fault)
        csv_field(f, r->fault_text);
    else if (status != RT_RUNNING && r->last.message != NULL)
        csv_field(f, r->last.message);
    rt_results_requirements(f, r->ctl, r->judgements);
    fputc('\n', f);
    return RT_OK;
}

/* One row of the batch, from a freshly opened backend and a reset controller: the row's
 * values over the --set ones, then the periods, then its --results row. */
static int episode(run_t *r, size_t i)
{
    int rc;
    memset(r->param_given, 0, r->ctl->n_params > 0 ? r->ctl->n_params : 1);
    r->where = NULL;
    if ((rc = open_backend(r)) < 0 || (rc = apply_sets(r)) < 0)
        return rc;
    at_row(r, i);
    if ((rc = apply_row(r, i)) < 0 || (rc = bind_all(r)) < 0 || (rc = start(r)) < 0 ||
        (rc = run_periods(r)) < 0)
        return rc;
    if (!r->stopped && (rc = write_result(r, i + 1)) < 0)
        return rc;
    r->where = NULL;
    r->be->close(r->impl);
    r->opened = 0;
    return RT_OK;
}

/* Every episode, then the --results file, whole; a stop signal or an error leaves it as it
 * was (the caller's teardown removes the temp file). */
static int run_batch(run_t *r)
{
    size_t i;
    int rc;
    for (i = 0; i < r->batch.n_rows; i++) {
        if ((rc = episode(r, i)) < 0)
            return rc;
        if (r->stopped) {
            char what[128];
            snprintf(what, sizeof what, " in episode %lu of %lu; no results written",
                     (unsigned long)(i + 1), (unsigned long)r->batch.n_rows);
            say_stopped(r, what);
            return RT_OK;
        }
    }
    r->writing_results = 0;
    if (rt_afile_commit(&r->results, r->err, sizeof r->err) < 0)
        return fail(r, RT_ERR_USAGE, "results: %s", r->err);
    r->batch_done = 1;
    fprintf(stderr, "%s: %lu episode%s run\n", r->ctl->name, (unsigned long)r->batch.n_rows,
            r->batch.n_rows == 1 ? "" : "s");
    return RT_OK;
}

/* Whatever the run got to, leave no temp files and no open backend behind. */
static void teardown(run_t *r)
{
    if (r->tracing)
        rt_trace_abort(&r->trace);
    if (r->reporting)
        rt_afile_abort(&r->report);
    if (r->writing_results)
        rt_afile_abort(&r->results);
    rt_batch_free(&r->batch);
    if (r->opened)
        r->be->close(r->impl);
    free(r->inputs);
    free(r->outputs);
    free(r->initial);
    free(r->virtuals);
    free(r->param_values);
    free(r->param_given);
    free(r->judgements);
    rt_realtime_free(&r->rt);
    rt_args_free(&r->args);
}

int rt_main(const rt_controller_t *ctl, void *state, const rt_backend_ops_t *const *backends,
            size_t n_backends, int argc, char **argv)
{
    run_t r;
    saved_signals_t saved;
    int rc;
    memset(&r, 0, sizeof r);
    catch_stop_signals(&saved); /* before any output file exists */
    r.ctl = ctl;
    r.state = state;
    r.backends = backends;
    r.n_backends = n_backends;
    rc = prepare(&r, argc, argv);
    if (rc == RT_OK && !r.args.help && !r.args.settings)
        rc = r.args.batch != NULL ? run_batch(&r) : run_loop(&r);
    teardown(&r);
    fflush(stdout);
    restore_stop_signals(&saved);
    return exit_code(&r, rc);
}
