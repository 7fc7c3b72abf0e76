/* rt_trace_read.c - a trace CSV read back as replay input: a row is split at every ',' (no
 * CSV quoting), and a field is a number only in one syntax (rt_value_is_number); so
 * reactc/replay.py reads it too. */
#include "rt_trace_read.h"

#include "rt.h"
#include "rt_value.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void rt_trace_in_init(rt_trace_in_t *in, const rt_lines_t *lines, const char *path, double period,
                      char *header, rt_warn_fn warn, void *warn_ctx)
{
    in->lines = *lines;
    in->path = path;
    in->period = period;
    in->warn = warn;
    in->warn_ctx = warn_ctx;
    in->header = header;
    in->names = in->fields = NULL;
    in->n_columns = in->t_column = 0;
    in->blank_line = 0;
    in->warned = 0;
}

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

int rt_trace_in_read_header(rt_trace_in_t *in, char *err, size_t errlen)
{
    const char *p;
    int rc = rt_lines_next(&in->lines, in->path, err, errlen);
    if (rc < 0)
        return rc;
    if (rc == 0 || in->lines.line[0] == '\0') {
        snprintf(err, errlen, "%s:1: no header line; expected a trace CSV", in->path);
        return RT_ERR_INPUT;
    }
    strcpy(in->header, in->lines.line);
    in->n_columns = 1;
    for (p = in->header; *p != '\0'; p++)
        in->n_columns += *p == ',';
    return RT_OK;
}

static int find(const rt_trace_in_t *in, const char *name, size_t *column)
{
    size_t i;
    for (i = 0; i < in->n_columns; i++)
        if (strcmp(in->names[i], name) == 0) {
            *column = i;
            return 1;
        }
    return 0;
}

int rt_trace_in_split_header(rt_trace_in_t *in, char **names, char **fields, char *err, size_t errlen)
{
    in->names = names;
    in->fields = fields;
    split(in->header, names, in->n_columns);
    if (!find(in, "t", &in->t_column)) {
        snprintf(err, errlen, "%s:1: the header has no 't' column; expected a trace CSV", in->path);
        return RT_ERR_INPUT;
    }
    return RT_OK;
}

int rt_trace_in_column(const rt_trace_in_t *in, const char *name, size_t *column, char *err,
                       size_t errlen)
{
    size_t i;
    if (find(in, name, column))
        return 1;
    for (i = 0; i < in->n_columns; i++) { /* ' ir_left': a space after a comma */
        const char *a = in->names[i], *z = a + strlen(a);
        while (*a == ' ' || *a == '\t')
            a++;
        while (z > a && (z[-1] == ' ' || z[-1] == '\t'))
            z--;
        if ((size_t)(z - a) == strlen(name) && strncmp(a, name, (size_t)(z - a)) == 0) {
            snprintf(err, errlen,
                     "replay input %s has no column '%s' (its header has '%s': the columns "
                     "are split at commas only, so no space may follow one)",
                     in->path, name, in->names[i]);
            return 0;
        }
    }
    snprintf(err, errlen, "replay input %s has no column '%s'", in->path, name);
    return 0;
}

/* The next non-blank line; a blank one is only allowed where nothing but blanks follow. */
static int next_row(rt_trace_in_t *in, char *err, size_t errlen)
{
    for (;;) {
        int rc = rt_lines_next(&in->lines, in->path, err, errlen);
        if (rc <= 0)
            return rc == 0 ? RT_END : rc;
        if (in->lines.line[0] == '\0') {
            if (in->blank_line == 0)
                in->blank_line = in->lines.line_no;
            continue;
        }
        if (in->blank_line != 0) {
            snprintf(err, errlen, "%s:%ld: blank line inside the trace", in->path, in->blank_line);
            return RT_ERR_INPUT;
        }
        return RT_OK;
    }
}

/* How a refused field is quoted in a message: its first SHOWN_MAX bytes, then "..." if there
 * are more; printable ASCII as is except a backslash (doubled), any other byte as \xHH. So
 * the message is short, plain ASCII, and the same from reactc/replay.py. */
#define SHOWN_MAX 40
#define SHOWN_LEN (4 * SHOWN_MAX + 8)
static void show_field(char *out, size_t outlen, const char *text)
{
    size_t i, n = 0;
    for (i = 0; text[i] != '\0' && i < SHOWN_MAX && n + 5 < outlen; i++) {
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

/* A row's t should be the period it is read for, within half a period: a log recorded at
 * another rate, or with rows missing, replays at the wrong times. The first row that is off
 * is named in a warning (once), and the replay goes on, one row per period. */
static void check_time(rt_trace_in_t *in, long cycle, double t)
{
    const char *text = in->fields[in->t_column];
    char shown[SHOWN_LEN], expected[RT_VALUE_TEXT_MAX], period[RT_VALUE_TEXT_MAX], line[512];
    double row_t;
    if (in->warned || in->warn == NULL)
        return;
    row_t = rt_value_is_number(text) ? strtod(text, NULL) : (double)NAN; /* a t that is no number is off too */
    if (fabs(row_t - t) <= in->period / 2)
        return;
    in->warned = 1;
    show_field(shown, sizeof shown, text);
    rt_value_format_short(expected, t);
    rt_value_format_short(period, in->period);
    snprintf(line, sizeof line,
             "replay: warning: %s:%ld: t = %s, but this row is period %ld, at t = %s (the "
             "controller's period is %s s): was the log recorded at another rate, or are rows "
             "missing? Replaying one row per period.",
             in->path, in->lines.line_no, shown, cycle, expected, period);
    in->warn(in->warn_ctx, line);
}

int rt_trace_in_row(rt_trace_in_t *in, long cycle, double t, char *err, size_t errlen)
{
    size_t n;
    int rc = next_row(in, err, errlen);
    if (rc != RT_OK)
        return rc;
    n = split(in->lines.line, in->fields, in->n_columns);
    if (n != in->n_columns) {
        snprintf(err, errlen, "%s:%ld: row has %lu fields, the header has %lu", in->path,
                 in->lines.line_no, (unsigned long)n, (unsigned long)in->n_columns);
        return RT_ERR_INPUT;
    }
    check_time(in, cycle, t);
    return RT_OK;
}

int rt_trace_in_number(const rt_trace_in_t *in, size_t column, double *out, char *err, size_t errlen)
{
    const char *text = in->fields[column];
    char shown[SHOWN_LEN];
    if (!rt_value_is_number(text)) {
        show_field(shown, sizeof shown, text);
        snprintf(err, errlen, "%s:%ld: column '%s': '%s' is not a number", in->path,
                 in->lines.line_no, in->names[column], shown);
        return RT_ERR_INPUT;
    }
    /* out of range reads as IEEE rounding gives it, +-inf or 0, as Python's float() */
    *out = strtod(text, NULL);
    return RT_OK;
}
