/* replay.c - the replay backend: receptor readings from a trace CSV, one row per period,
 * read by the runtime's one trace reader (rt_trace_read.h), as the bare-metal harness reads
 * them too. */
#define _POSIX_C_SOURCE 200809L /* read, fileno: a row is taken as soon as it arrives */

#include "rt_replay.h"

#include "rt_trace_read.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* Input slot `slot` reads column `column` of every row. */
typedef struct binding {
    size_t slot;
    size_t column;
} binding_t;

/* --set init.NAME=VALUE: the initial value of effector output NAME ("robot.x", "gripper"). */
#define RT_REPLAY_MAX_INIT 64
#define RT_REPLAY_NAME_MAX 96
#define RT_REPLAY_READ_BUF 65536
typedef struct initial {
    char name[RT_REPLAY_NAME_MAX];
    double value;
    long slot; /* the output slot it was bound to, -1 until bound */
} initial_t;

typedef struct replay {
    FILE *f;
    rt_trace_in_t in;
    char *storage;    /* the read buffer, the line and the header */
    char **names;     /* the header's names and one row's fields: n_columns entries each */
    char **fields;
    binding_t *bindings;
    size_t n_bindings;
    size_t n_outputs;
    initial_t initial[RT_REPLAY_MAX_INIT];
    size_t n_initial;
} replay_t;

/* What the file has now, up to n bytes: read(2), not fread, which would wait for all n from
 * a pipe that a live log is written into, where the replay must take each row as it comes. */
static long read_file(void *ctx, char *buf, size_t n)
{
    ssize_t got;
    do
        got = read(fileno((FILE *)ctx), buf, n);
    while (got < 0 && errno == EINTR);
    return (long)got;
}

static void warn_stderr(void *ctx, const char *text)
{
    (void)ctx;
    fprintf(stderr, "%s\n", text);
}

static void replay_close(void *impl)
{
    replay_t *r = impl;
    if (r == NULL)
        return;
    if (r->f != NULL && r->f != stdin)
        fclose(r->f);
    free(r->storage);
    free(r->names);
    free(r->fields);
    free(r->bindings);
    free(r);
}

/* Read the header and split it; it must name a `t` column to look like a trace. */
static int read_header(replay_t *r, char *err, size_t errlen)
{
    int rc = rt_trace_in_read_header(&r->in, err, errlen);
    if (rc < 0)
        return rc;
    r->names = malloc(r->in.n_columns * sizeof *r->names);
    r->fields = malloc(r->in.n_columns * sizeof *r->fields);
    if (r->names == NULL || r->fields == NULL) {
        snprintf(err, errlen, "%s: out of memory", r->in.path);
        return RT_ERR_USAGE;
    }
    return rt_trace_in_split_header(&r->in, r->names, r->fields, err, errlen);
}

static int replay_open(void **impl, const rt_options_t *opt, char *err, size_t errlen)
{
    replay_t *r;
    rt_lines_t lines;
    int rc;
    *impl = NULL;
    if (opt->input == NULL) {
        snprintf(err, errlen, "replay needs --input F, a trace CSV to read receptors from");
        return RT_ERR_USAGE;
    }
    r = calloc(1, sizeof *r);
    if (r == NULL || (r->storage = malloc(RT_REPLAY_READ_BUF + 2 * (RT_REPLAY_LINE_MAX + 2))) == NULL) {
        replay_close(r);
        snprintf(err, errlen, "out of memory");
        return RT_ERR_USAGE;
    }
    r->f = strcmp(opt->input, "-") == 0 ? stdin : fopen(opt->input, "r");
    if (r->f == NULL) {
        snprintf(err, errlen, "cannot read '%s': %s", opt->input, strerror(errno));
        replay_close(r);
        return RT_ERR_USAGE;
    }
    rt_lines_init(&lines, read_file, r->f, r->storage, RT_REPLAY_READ_BUF, r->storage + RT_REPLAY_READ_BUF,
                  RT_REPLAY_LINE_MAX);
    rt_trace_in_init(&r->in, &lines, opt->input, opt->period,
                     r->storage + RT_REPLAY_READ_BUF + RT_REPLAY_LINE_MAX + 2, warn_stderr, NULL);
    rc = read_header(r, err, errlen);
    if (rc < 0) {
        replay_close(r);
        return rc;
    }
    *impl = r;
    return RT_OK;
}

/* The one setting: init.NAME=VALUE, an effector's value before the first period (the
 * recorded run's starting pose, so that replaying its trace reproduces it). */
static int replay_set(void *impl, const char *key, const char *value, char *err, size_t errlen)
{
    replay_t *r = impl;
    initial_t *init;
    char *end;
    double x;
    if (strncmp(key, "init.", 5) != 0) {
        snprintf(err, errlen, "replay has no setting '%s' (it takes init.EFFECTOR=VALUE)", key);
        return RT_ERR_UNKNOWN;
    }
    if (strlen(key + 5) == 0 || strlen(key + 5) >= RT_REPLAY_NAME_MAX || r->n_initial >= RT_REPLAY_MAX_INIT) {
        snprintf(err, errlen, "replay: cannot take '%s' (name too long or too many init values)", key);
        return RT_ERR_USAGE;
    }
    errno = 0;
    x = strtod(value, &end);
    if (end == value || *end != '\0' || errno == ERANGE) {
        snprintf(err, errlen, "replay: %s=%s: not a number", key, value);
        return RT_ERR_USAGE;
    }
    init = &r->initial[r->n_initial++];
    strcpy(init->name, key + 5);
    init->value = x;
    init->slot = -1;
    return RT_OK;
}

/* Bind the init values named `name` to output `slot`. */
static void bind_initial(replay_t *r, const char *name, size_t slot)
{
    size_t i;
    for (i = 0; i < r->n_initial; i++)
        if (strcmp(r->initial[i].name, name) == 0)
            r->initial[i].slot = (long)slot;
}

static int replay_bind_receptor(void *impl, const char *channel, rt_kind_t kind, size_t slot,
                                char *err, size_t errlen)
{
    replay_t *r = impl;
    binding_t *grown;
    size_t column;
    (void)kind; /* every column is read as a double; the trace wrote it as one */
    if (!rt_trace_in_column(&r->in, channel, &column, err, errlen))
        return RT_ERR_BIND;
    grown = realloc(r->bindings, (r->n_bindings + 1) * sizeof *grown);
    if (grown == NULL) {
        snprintf(err, errlen, "out of memory");
        return RT_ERR_BIND;
    }
    r->bindings = grown;
    r->bindings[r->n_bindings].slot = slot;
    r->bindings[r->n_bindings].column = column;
    r->n_bindings++;
    return RT_OK;
}

/* Outputs go nowhere; only their count matters, for the initial values. */
static int replay_bind_effector(void *impl, const char *channel, size_t n_components,
                                const char *const *components, size_t first_slot, char *err,
                                size_t errlen)
{
    replay_t *r = impl;
    size_t end = first_slot + (n_components == 0 ? 1 : n_components);
    size_t i;
    char name[RT_REPLAY_NAME_MAX];
    (void)err;
    (void)errlen;
    if (n_components == 0)
        bind_initial(r, channel, first_slot);
    for (i = 0; i < n_components; i++) {
        snprintf(name, sizeof name, "%s.%s", channel, components[i]);
        bind_initial(r, name, first_slot + i);
    }
    if (end > r->n_outputs)
        r->n_outputs = end;
    return RT_OK;
}

static int replay_start(void *impl, double *initial_outputs, char *err, size_t errlen)
{
    replay_t *r = impl;
    size_t i;
    for (i = 0; i < r->n_outputs; i++)
        initial_outputs[i] = 0.0;
    for (i = 0; i < r->n_initial; i++) {
        if (r->initial[i].slot < 0) {
            snprintf(err, errlen, "replay: --set init.%s names no effector output", r->initial[i].name);
            return RT_ERR_USAGE;
        }
        initial_outputs[r->initial[i].slot] = r->initial[i].value;
    }
    return RT_OK;
}

/* One row per period; its `t` is checked against the runtime's clock. */
static int replay_read(void *impl, long cycle, double t, double *inputs, char *err,
                       size_t errlen)
{
    replay_t *r = impl;
    size_t i;
    int rc = rt_trace_in_row(&r->in, cycle, t, err, errlen);
    for (i = 0; i < r->n_bindings && rc == RT_OK; i++)
        rc = rt_trace_in_number(&r->in, r->bindings[i].column, &inputs[r->bindings[i].slot], err, errlen);
    return rc;
}

static int replay_write(void *impl, long cycle, double t, const double *outputs, char *err,
                        size_t errlen)
{
    (void)impl;
    (void)cycle;
    (void)t;
    (void)outputs;
    (void)err;
    (void)errlen;
    return RT_OK;
}

const rt_backend_ops_t rt_backend_replay = {
    .name = "replay",
    .open = replay_open,
    .set = replay_set,
    .bind_receptor = replay_bind_receptor,
    .bind_effector = replay_bind_effector,
    .start = replay_start,
    .read = replay_read,
    .write = replay_write,
    .report = NULL, /* no report of its own: the runtime writes the generic one */
    .result = NULL,   /* nor a judgement: the generic outcome */
    .settings = NULL, /* its one setting, init.EFFECTOR, is a pattern, not a table */
    .close = replay_close,
    .finish = NULL, /* it writes nothing of its own */
};
