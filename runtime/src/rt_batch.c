/* rt_batch.c - read a --batch CSV: a header of --set keys, then one row of values per episode. */
#include "rt_batch.h"

#include "rt.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The whole of f as a NUL-terminated string; NULL when out of memory or on a read error. */
static char *slurp(FILE *f, size_t *len)
{
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap);
    while (buf != NULL) {
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0)
            break;
        if (cap - n - 1 == 0) {
            char *bigger = realloc(buf, cap * 2);
            if (bigger == NULL) {
                free(buf);
                return NULL;
            }
            buf = bigger;
            cap *= 2;
        }
    }
    if (buf == NULL || ferror(f)) {
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    *len = n;
    return buf;
}

/* Fields of one line (split in place at the commas). */
static size_t count_fields(const char *line)
{
    size_t n = 1;
    for (; *line != '\0'; line++)
        n += *line == ',';
    return n;
}

static void split_into(char *line, const char **out)
{
    size_t i = 0;
    out[i++] = line;
    for (; *line != '\0'; line++)
        if (*line == ',') {
            *line = '\0';
            out[i++] = line + 1;
        }
}

/* A line that holds nothing to read: empty, or a # comment. */
static int skipped(const char *line)
{
    return line[0] == '\0' || line[0] == '#';
}

static int check_header(const rt_batch_t *b, long line, char *err, size_t errlen)
{
    size_t i, j;
    for (i = 0; i < b->n_keys; i++) {
        const char *k = b->keys[i];
        if (k[0] == '\0' || strchr(k, '=') != NULL || strpbrk(k, " \t") != NULL) {
            snprintf(err, errlen, "%s:%ld: column %lu of the header is '%s': expected a --set name "
                     "(a param or a backend setting such as calib.dx)", b->path, line,
                     (unsigned long)(i + 1), k);
            return RT_ERR_INPUT;
        }
        for (j = 0; j < i; j++)
            if (strcmp(b->keys[j], k) == 0) {
                snprintf(err, errlen, "%s:%ld: the header names '%s' twice", b->path, line, k);
                return RT_ERR_INPUT;
            }
    }
    return RT_OK;
}

static int check_row(const rt_batch_t *b, const char *const *fields, size_t n, long line,
                     char *err, size_t errlen)
{
    size_t i;
    if (n != b->n_keys) {
        snprintf(err, errlen, "%s:%ld: %lu value%s for %lu column%s", b->path, line,
                 (unsigned long)n, n == 1 ? "" : "s", (unsigned long)b->n_keys,
                 b->n_keys == 1 ? "" : "s");
        return RT_ERR_INPUT;
    }
    for (i = 0; i < n; i++)
        if (fields[i][0] == '\0') {
            snprintf(err, errlen, "%s:%ld: no value for '%s' (column %lu)", b->path, line,
                     b->keys[i], (unsigned long)(i + 1));
            return RT_ERR_INPUT;
        }
    return RT_OK;
}

/* Count the lines (an upper bound on the rows) and cut the text into lines in place:
 * each '\n' becomes NUL. */
static size_t cut_lines(char *text, size_t len)
{
    size_t i, n = 1;
    for (i = 0; i < len; i++)
        if (text[i] == '\n') {
            text[i] = '\0';
            n++;
        }
    return n;
}

static int parse(rt_batch_t *b, size_t len, char *err, size_t errlen)
{
    size_t max_lines = cut_lines(b->text, len), row = 0;
    char *p = b->text, *end = b->text + len, *next;
    long line = 0;
    int have_header = 0;
    for (; p <= end; p = next) {
        size_t n = strlen(p);
        next = p + n + 1;
        int rc;
        line++;
        if (n > 0 && p[n - 1] == '\r') /* a CRLF line end */
            p[n - 1] = '\0';
        if (skipped(p))
            continue;
        n = count_fields(p);
        if (!have_header) {
            b->n_keys = n;
            b->keys = malloc(n * sizeof *b->keys);
            b->values = malloc(max_lines * n * sizeof *b->values);
            b->lines = malloc(max_lines * sizeof *b->lines);
            if (b->keys == NULL || b->values == NULL || b->lines == NULL) {
                snprintf(err, errlen, "%s: out of memory", b->path);
                return RT_ERR_USAGE;
            }
            split_into(p, b->keys);
            have_header = 1;
            if ((rc = check_header(b, line, err, errlen)) < 0)
                return rc;
            continue;
        }
        if (n != b->n_keys)
            return check_row(b, NULL, n, line, err, errlen);
        split_into(p, b->values + row * n);
        if ((rc = check_row(b, b->values + row * n, n, line, err, errlen)) < 0)
            return rc;
        b->lines[row++] = line;
    }
    if (!have_header) {
        snprintf(err, errlen, "%s:1: empty: expected a header of --set names, then one row per "
                 "episode", b->path);
        return RT_ERR_INPUT;
    }
    b->n_rows = row;
    return RT_OK;
}

int rt_batch_read(rt_batch_t *b, const char *path, char *err, size_t errlen)
{
    FILE *f;
    size_t len = 0;
    memset(b, 0, sizeof *b);
    b->path = path;
    f = strcmp(path, "-") == 0 ? stdin : fopen(path, "rb");
    if (f == NULL) {
        snprintf(err, errlen, "cannot read '%s': %s", path, strerror(errno));
        return RT_ERR_USAGE;
    }
    b->text = slurp(f, &len);
    if (f != stdin)
        fclose(f);
    if (b->text == NULL) {
        snprintf(err, errlen, "cannot read '%s' (out of memory or a read error)", path);
        return RT_ERR_USAGE;
    }
    if (strlen(b->text) != len) {
        snprintf(err, errlen, "%s: holds a NUL byte: expected a CSV text file", path);
        return RT_ERR_INPUT;
    }
    return parse(b, len, err, errlen);
}

const char *rt_batch_value(const rt_batch_t *b, size_t row, size_t key)
{
    return b->values[row * b->n_keys + key];
}

void rt_batch_free(rt_batch_t *b)
{
    free(b->text);
    free((void *)b->keys);
    free((void *)b->values);
    free(b->lines);
    memset(b, 0, sizeof *b);
}
