/* replay.c - the replay backend: receptor readings from a trace CSV, one row per period.
 * The input format (docs/replay-input.md) is read exactly so by reactc/replay.py too: a
 * row is split at every ',' (no CSV quoting), and a field is a number only in one syntax. */
#include "rt_replay.h"

#include "rt_value.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Input slot `slot` reads column `column` of every row. */
typedef struct binding {
    size_t slot;
    size_t column;
} binding_t;

/* --set init.NAME=VALUE: the initial value of effector output NAME ("robot.x", "gripper"). */
#define RT_REPLAY_MAX_INIT 64
#define RT_REPLAY_NAME_MAX 96
typedef struct initial {
    char name[RT_REPLAY_NAME_MAX];
    double value;
    long slot; /* the output slot it was bound to, -1 until bound */
} initial_t;

typedef struct replay {
    FILE *f;
    const char *path;
    char *line;       /* RT_REPLAY_LINE_MAX + 2 bytes, reused for every row */
    long line_no;     /* of the line in `line` */
    long blank_line;  /* first blank line seen, 0 if none: fine only at the end */
    char *header;     /* the header line, split into `names` */
    char **names;
    char **fields;    /* one row split in place; n_columns entries */
    size_t n_columns;
    binding_t *bindings;
    size_t n_bindings;
    size_t n_outputs;
    initial_t initial[RT_REPLAY_MAX_INIT];
    size_t n_initial;
    size_t t_column;  /* the header's `t` */
    double period;    /* the controller's, s: each row's t is checked against it */
    int warned;       /* a row's t disagreed with its period: said once, on stderr */
} replay_t;

/* Split line at commas in place; returns the field count, storing at most max of them. */
static size_t split(char *line, char **fields, size_t max)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        char *comma = strchr(p, ',');
        if (n < max)
            fields[n] = p;
        n++;
        if (comma == NULL)
            return n;
        *comma = '\0';
        p = comma + 1;
    }
}

static size_t count_fields(const char *line)
{
    size_t n = 1;
    for (; *line != '\0'; line++)
        if (*line == ',')
            n++;
    return n;
}

static int line_too_long(const replay_t *r, char *err, size_t errlen)
{
    snprintf(err, errlen, "%s:%ld: line longer than %d bytes", r->path, r->line_no,
             RT_REPLAY_LINE_MAX);
    return RT_ERR_INPUT;
}

/* Read the next line without its "\n" or "\r\n" (the last line may lack it); 1 read, 0 end
 * of file, or RT_ERR_INPUT. Byte by byte, so that a NUL byte is seen, not taken as the end. */
static int next_line(replay_t *r, char *err, size_t errlen)
{
    size_t len = 0;
    int c;
    r->line_no++;
    while ((c = getc(r->f)) != EOF && c != '\n') {
        if (len == RT_REPLAY_LINE_MAX + 1) /* room for the longest line and a '\r' */
            return line_too_long(r, err, errlen);
        r->line[len++] = (char)c;
    }
    if (c == EOF && ferror(r->f)) {
        snprintf(err, errlen, "%s:%ld: read error", r->path, r->line_no);
        return RT_ERR_INPUT;
    }
    if (c == EOF && len == 0) {
        r->line_no--;
        return 0;
    }
    if (c == '\n' && len > 0 && r->line[len - 1] == '\r')
        len--;
    if (len > RT_REPLAY_LINE_MAX)
        return line_too_long(r, err, errlen);
    if (memchr(r->line, '\0', len) != NULL) {
        snprintf(err, errlen, "%s:%ld: NUL byte in the line", r->path, r->line_no);
        return RT_ERR_INPUT;
    }
    r->line[len] = '\0';
    return 1;
}

static void replay_close(void *impl)
{
    replay_t *r = impl;
    if (r == NULL)
        return;
    if (r->f != NULL && r->f != stdin)
        fclose(r->f);
    free(r->line);
    free(r->header);
    free(r->names);
    free(r->fields);
    free(r->bindings);
    free(r);
}

static int find_column(const replay_t *r, const char *name, size_t *column)
{
    size_t i;
    for (i = 0; i < r->n_columns; i++)
        if (strcmp(r->names[i], name) == 0) {
            *column = i;
            return 1;
        }
    return 0;
}

/* Read and split the header; it must name a `t` column to look like a trace. */
static int read_header(replay_t *r, char *err, size_t errlen)
{
    size_t len, t_column;
    int rc = next_line(r, err, errlen);
    if (rc < 0)
        return rc;
    if (rc == 0 || r->line[0] == '\0') {
        snprintf(err, errlen, "%s:1: no header line; expected a trace CSV", r->path);
        return RT_ERR_INPUT;
    }
    len = strlen(r->line) + 1;
    r->header = malloc(len);
    if (r->header == NULL) {
        snprintf(err, errlen, "%s: out of memory", r->path);
        return RT_ERR_USAGE;
    }
    memcpy(r->header, r->line, len);
    r->n_columns = count_fields(r->header);
    r->names = malloc(r->n_columns * sizeof *r->names);
    r->fields = malloc(r->n_columns * sizeof *r->fields);
    if (r->names == NULL || r->fields == NULL) {
        snprintf(err, errlen, "%s: out of memory", r->path);
        return RT_ERR_USAGE;
    }
    split(r->header, r->names, r->n_columns);
    if (!find_column(r, "t", &t_column)) {
        snprintf(err, errlen, "%s:1: the header has no 't' column; expected a trace CSV",
                 r->path);
        return RT_ERR_INPUT;
    }
    r->t_column = t_column;
    return RT_OK;
}

static int replay_open(void **impl, const rt_options_t *opt, char *err, size_t errlen)
{
    replay_t *r;
    int rc;
    *impl = NULL;
    if (opt->input == NULL) {
        snprintf(err, errlen, "replay needs --input F, a trace CSV to read receptors from");
        return RT_ERR_USAGE;
    }
    r = calloc(1, sizeof *r);
    if (r == NULL || (r->line = malloc(RT_REPLAY_LINE_MAX + 2)) == NULL) {
        replay_close(r);
        snprintf(err, errlen, "out of memory");
        return RT_ERR_USAGE;
    }
    r->path = opt->input;
    r->period = opt->period;
    r->f = strcmp(opt->input, "-") == 0 ? stdin : fopen(opt->input, "r");
    if (r->f == NULL) {
        snprintf(err, errlen, "cannot read '%s': %s", opt->input, strerror(errno));
        replay_close(r);
        return RT_ERR_USAGE;
    }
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
        return RT_ERR_USAGE;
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
    if (!find_column(r, channel, &column)) {
        size_t i;
        for (i = 0; i < r->n_columns; i++) { /* ' ir_left': a space after a comma */
            const char *a = r->names[i], *z = a + strlen(a);
            while (*a == ' ' || *a == '\t')
                a++;
            while (z > a && (z[-1] == ' ' || z[-1] == '\t'))
                z--;
            if ((size_t)(z - a) == strlen(channel) && strncmp(a, channel, (size_t)(z - a)) == 0) {
                snprintf(err, errlen,
                         "replay input %s has no column '%s' (its header has '%s': the columns "
                         "are split at commas only, so no space may follow one)",
                         r->path, channel, r->names[i]);
                return RT_ERR_BIND;
            }
        }
        snprintf(err, errlen, "replay input %s has no column '%s'", r->path, channel);
        return RT_ERR_BIND;
    }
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

/* The next non-blank line; a blank one is only allowed where nothing but blanks follow. */
static int next_row(replay_t *r, char *err, size_t errlen)
{
    for (;;) {
        int rc = next_line(r, err, errlen);
        if (rc <= 0)
            return rc == 0 ? RT_END : rc;
        if (r->line[0] == '\0') {
            if (r->blank_line == 0)
                r->blank_line = r->line_no;
            continue;
        }
        if (r->blank_line != 0) {
            snprintf(err, errlen, "%s:%ld: blank line inside the trace", r->path, r->blank_line);
            return RT_ERR_INPUT;
        }
        return RT_OK;
    }
}

/* How a refused field is quoted in the error: its first RT_REPLAY_SHOWN_MAX bytes, then
 * "..." if there are more; printable ASCII as is except a backslash (doubled), any other
 * byte as \xHH. So the message is short, plain ASCII, and the same from reactc/replay.py. */
#define RT_REPLAY_SHOWN_MAX 40
static void show_field(char *out, size_t outlen, const char *text)
{
    size_t i, n = 0;
    for (i = 0; text[i] != '\0' && i < RT_REPLAY_SHOWN_MAX && n + 5 < outlen; i++) {
        unsigned char c = (unsigned char)text[i];
        if (c == '\\')
            n += (size_t)snprintf(out + n, outlen - n, "\\\\");
        else if (c >= 0x20 && c < 0x7f)
            out[n++] = (char)c;
        else
            n += (size_t)snprintf(out + n, outlen - n, "\\x%02x", c);
    }
    out[n] = '\0';
    if (text[i] != '\0')
        snprintf(out + n, outlen - n, "...");
}

static int parse_bound(replay_t *r, double *inputs, char *err, size_t errlen)
{
    size_t i;
    for (i = 0; i < r->n_bindings; i++) {
        const char *text = r->fields[r->bindings[i].column];
        char shown[4 * RT_REPLAY_SHOWN_MAX + 8];
        if (!rt_value_is_number(text)) {
            show_field(shown, sizeof shown, text);
            snprintf(err, errlen, "%s:%ld: column '%s': '%s' is not a number", r->path,
                     r->line_no, r->names[r->bindings[i].column], shown);
            return RT_ERR_INPUT;
        }
        /* out of range reads as IEEE rounding gives it, +-inf or 0, as Python's float() */
        inputs[r->bindings[i].slot] = strtod(text, NULL);
    }
    return RT_OK;
}

/* v as the shortest of %.15g and %.17g that reads back as v (as the report writes it). */
static void shortest(char *buf, size_t len, double v)
{
    snprintf(buf, len, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, len, "%.17g", v);
}

/* A row's t should be the period it is read for, within half a period: a log recorded at
 * another rate, or with rows missing, replays at the wrong times. The first row that is
 * off is named in a warning on stderr (once), and the replay goes on, one row per period. */
static int check_time(replay_t *r, long cycle, double t, char *err, size_t errlen)
{
    const char *text = r->fields[r->t_column];
    char shown[4 * RT_REPLAY_SHOWN_MAX + 8], expected[40], period[40];
    double row_t;
    (void)err;
    (void)errlen;
    if (r->warned)
        return RT_OK;
    row_t = rt_value_is_number(text) ? strtod(text, NULL) : NAN; /* a t that is no number is off too */
    if (fabs(row_t - t) <= r->period / 2)
        return RT_OK;
    r->warned = 1;
    show_field(shown, sizeof shown, text);
    shortest(expected, sizeof expected, t);
    shortest(period, sizeof period, r->period);
    fprintf(stderr,
            "replay: warning: %s:%ld: t = %s, but this row is period %ld, at t = %s (the "
            "controller's period is %s s): was the log recorded at another rate, or are rows "
            "missing? Replaying one row per period.\n",
            r->path, r->line_no, shown, cycle, expected, period);
    return RT_OK;
}

/* One row per period; its `t` is checked against the runtime's clock. */
static int replay_read(void *impl, long cycle, double t, double *inputs, char *err,
                       size_t errlen)
{
    replay_t *r = impl;
    size_t n;
    int rc = next_row(r, err, errlen);
    if (rc != RT_OK)
        return rc;
    n = split(r->line, r->fields, r->n_columns);
    if (n != r->n_columns) {
        snprintf(err, errlen, "%s:%ld: row has %lu fields, the header has %lu", r->path,
                 r->line_no, (unsigned long)n, (unsigned long)r->n_columns);
        return RT_ERR_INPUT;
    }
    if ((rc = check_time(r, cycle, t, err, errlen)) < 0)
        return rc;
    return parse_bound(r, inputs, err, errlen);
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
