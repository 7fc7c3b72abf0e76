/* rt_args.c - the controller binary's command line (docs/generated-code.md, "main.c, the runtime and backends"). */
#include "rt_args.h"

#include "rt_value.h"

#include <stdlib.h>
#include <string.h>

/* The flag named by `flag` (without "--", possibly followed by "=value"), or NULL. */
static const char **flag_slot(rt_args_t *args, const char *flag, size_t len)
{
    static const char *const names[] = {"backend", "scenario", "input",  "trace",
                                        "report",  "batch",    "results", "model"};
    const char **slots[sizeof names / sizeof names[0]];
    size_t i;
    slots[0] = &args->backend;
    slots[1] = &args->scenario;
    slots[2] = &args->input;
    slots[3] = &args->trace;
    slots[4] = &args->report;
    slots[5] = &args->batch;
    slots[6] = &args->results;
    slots[7] = &args->model;
    for (i = 0; i < sizeof names / sizeof names[0]; i++)
        if (strlen(names[i]) == len && strncmp(names[i], flag, len) == 0)
            return slots[i];
    return NULL;
}

/* The value of the flag at argv[*i]: after '=' or the next argument (consumed). */
static const char *flag_value(int argc, char **argv, int *i, const char *eq, char *err,
                              size_t errlen)
{
    const char *value = eq != NULL ? eq + 1 : (*i + 1 < argc ? argv[++*i] : NULL);
    if (value == NULL || value[0] == '\0') {
        int len = eq != NULL ? (int)(eq - argv[*i]) : (int)strlen(argv[*i]);
        snprintf(err, errlen, "missing value for %.*s", len, argv[*i]);
        return NULL;
    }
    return value;
}

static int add_set(rt_args_t *args, const char *value, char *err, size_t errlen)
{
    const char *eq = strchr(value, '=');
    if (eq == NULL || eq == value) {
        snprintf(err, errlen, "bad --set '%s': expected NAME=VALUE", value);
        return RT_ERR_USAGE;
    }
    args->sets[args->n_sets++] = value;
    return RT_OK;
}

/* --priority N, --cpu K or --max-overruns N (len: the flag's length without "--"). */
static int parse_count(rt_args_t *args, int argc, char **argv, int *i, const char *eq,
                       size_t len, char *err, size_t errlen)
{
    const char *flag = argv[*i];
    const char *value = flag_value(argc, argv, i, eq, err, errlen);
    long *slot = len == 3 ? &args->cpu : len == 8 ? &args->priority : &args->max_overruns;
    char *end = NULL;
    long n;
    if (value == NULL)
        return RT_ERR_USAGE;
    n = strtol(value, &end, 10);
    if (end == value || *end != '\0' || n < (len == 12 ? 1 : 0)) {
        snprintf(err, errlen, "bad --%.*s '%s': expected %s", (int)len, flag + 2, value,
                 len == 12 ? "a count of at least 1" : "a number from 0");
        return RT_ERR_USAGE;
    }
    *slot = n;
    return RT_OK;
}

/* One "--..." argument at argv[*i]. */
static int parse_flag(rt_args_t *args, int argc, char **argv, int *i, char *err, size_t errlen)
{
    const char *arg = argv[*i];
    const char *eq = strchr(arg, '=');
    size_t len = eq != NULL ? (size_t)(eq - arg) - 2 : strlen(arg) - 2;
    const char **slot = flag_slot(args, arg + 2, len);
    const char *value;
    if (len == 4 && strncmp(arg + 2, "help", 4) == 0 && eq == NULL) {
        args->help = 1;
        return RT_OK;
    }
    if (len == 8 && strncmp(arg + 2, "settings", 8) == 0 && eq == NULL) {
        args->settings = 1;
        return RT_OK;
    }
    if (len == 8 && strncmp(arg + 2, "realtime", 8) == 0 && eq == NULL) {
        args->realtime = 1;
        return RT_OK;
    }
    if ((len == 8 && strncmp(arg + 2, "priority", 8) == 0) ||
        (len == 3 && strncmp(arg + 2, "cpu", 3) == 0) ||
        (len == 12 && strncmp(arg + 2, "max-overruns", 12) == 0))
        return parse_count(args, argc, argv, i, eq, len, err, errlen);
    if (slot == NULL && !(len == 3 && strncmp(arg + 2, "set", 3) == 0)) {
        snprintf(err, errlen, "unknown option '%.*s' (see --help)", (int)(len + 2), arg);
        return RT_ERR_USAGE;
    }
    value = flag_value(argc, argv, i, eq, err, errlen);
    if (value == NULL)
        return RT_ERR_USAGE;
    if (slot == NULL)
        return add_set(args, value, err, errlen);
    *slot = value;
    return RT_OK;
}

/* A batch writes --results, one row per episode; a trace or report is of one run. */
static int check_combination(const rt_args_t *args, char *err, size_t errlen)
{
    if (args->help || args->settings)
        return RT_OK;
    if ((args->batch == NULL) != (args->results == NULL)) {
        snprintf(err, errlen, args->batch != NULL
                                  ? "--batch needs --results F (one row per episode; - for stdout)"
                                  : "--results is written by a --batch run; give --batch F too");
        return RT_ERR_USAGE;
    }
    if (args->batch != NULL && (args->trace != NULL || args->report != NULL)) {
        snprintf(err, errlen, "--%s is of one run; a --batch run writes --results only",
                 args->trace != NULL ? "trace" : "report");
        return RT_ERR_USAGE;
    }
    if (!args->realtime && (args->priority >= 0 || args->cpu >= 0 || args->max_overruns >= 0)) {
        snprintf(err, errlen, "--%s is of a --realtime run; give --realtime too",
                 args->priority >= 0 ? "priority" : args->cpu >= 0 ? "cpu" : "max-overruns");
        return RT_ERR_USAGE;
    }
    if (args->realtime && args->batch != NULL) {
        snprintf(err, errlen, "--realtime is of one run, not of a --batch");
        return RT_ERR_USAGE;
    }
    return RT_OK;
}

int rt_args_parse(rt_args_t *args, int argc, char **argv, char *err, size_t errlen)
{
    int i;
    memset(args, 0, sizeof *args);
    args->priority = args->cpu = args->max_overruns = -1;
    args->sets = malloc(sizeof *args->sets * (size_t)(argc > 0 ? argc : 1));
    if (args->sets == NULL) {
        snprintf(err, errlen, "out of memory");
        return RT_ERR_USAGE;
    }
    for (i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "-h") == 0) {
            args->help = 1;
        } else if (strncmp(arg, "--", 2) == 0 && arg[2] != '\0') {
            if (parse_flag(args, argc, argv, &i, err, errlen) != RT_OK)
                return RT_ERR_USAGE;
        } else {
            snprintf(err, errlen, "unexpected argument '%s' (see --help)", arg);
            return RT_ERR_USAGE;
        }
    }
    return check_combination(args, err, errlen);
}

void rt_args_free(rt_args_t *args)
{
    free(args->sets);
    args->sets = NULL;
    args->n_sets = 0;
}

static void usage_params(FILE *f, const rt_controller_t *ctl)
{
    char text[RT_VALUE_TEXT_MAX];
    size_t i;
    if (ctl->n_params == 0)
        return;
    fputs("\nparams (--set NAME=VALUE):\n", f);
    for (i = 0; i < ctl->n_params; i++) {
        const rt_param_desc_t *p = &ctl->params[i];
        rt_value_format(text, p->kind, p->default_value);
        fprintf(f, "  %-20s %-4s default %s\n", p->name, rt_kind_name(p->kind), text);
    }
}

void rt_args_usage(FILE *f, const rt_controller_t *ctl, const rt_backend_ops_t *const *backends,
                   size_t n_backends)
{
    size_t i;
    fprintf(f, "usage: %s [--backend NAME] [--model F] [--scenario F] [--input F] [--trace F]\n", ctl->name);
    fprintf(f, "       %*s [--report F] [--set NAME=VALUE]... [--help]\n", (int)strlen(ctl->name),
            "");
    fprintf(f, "       %*s [--realtime [--priority N] [--cpu K] [--max-overruns N]]\n",
            (int)strlen(ctl->name), "");
    fprintf(f, "       %s [--backend NAME] [--scenario F] [--set NAME=VALUE]... --batch F "
               "--results F\n\n", ctl->name);
    fputs("backends:", f);
    for (i = 0; i < n_backends; i++)
        fprintf(f, " %s%s", backends[i]->name, i == 0 ? " (default)" : "");
    fputs("\n\noptions:\n"
          "  --backend NAME    the world to run against\n"
          "  --model F         model file of the world (mujoco backend: an MJCF .xml)\n"
          "  --scenario F      scenario file (sim and mujoco backends)\n"
          "  --input F         trace CSV to replay (replay backend)\n"
          "  --trace F         write one CSV row per period to F (- for stdout)\n"
          "  --report F        write a JSON summary of the run to F (- for stdout)\n"
          "  --set NAME=VALUE  set a param, or a backend setting (e.g. a scenario key)\n"
          "  --batch F         run one episode per row of the CSV F (a header of --set names,\n"
          "                    then their values), each from a fresh world and controller\n"
          "  --results F       with --batch: one CSV row per episode (- for stdout)\n"
          "  --settings        print the params and the backend's settings (keys, kinds,\n"
          "                    defaults, ranges) as JSON and exit\n"
          "  --realtime        wake each period on its absolute deadline (CLOCK_MONOTONIC,\n"
          "                    Linux); an overrun skips to the next future deadline\n"
          "  --priority N      with --realtime: run SCHED_FIFO at priority N (needs the\n"
          "                    privilege: root, CAP_SYS_NICE or an rtprio limit)\n"
          "  --cpu K           with --realtime: run on CPU K only\n"
          "  --max-overruns N  with --realtime: halt after N overruns (exit 6)\n"
          "  --help            print this and exit\n"
          "\nexit status: 0 halt ok, 1 halt error, 2 usage or binding error, 3 fault,\n"
          "4 ran out of input or time, 5 stopped by SIGTERM or SIGINT, 6 too many\n"
          "overruns (--max-overruns)\n",
          f);
    usage_params(f, ctl);
}
