/* rt_io.c - bytes in and out through a callback: a buffered writer and a line reader. */
#include "rt_io.h"

#include "rt.h"

#include <stdio.h>
#include <string.h>

void rt_out_init(rt_out_t *o, char *buf, size_t cap, rt_sink_fn sink, void *ctx)
{
    o->buf = buf;
    o->cap = cap;
    o->n = 0;
    o->sink = sink;
    o->ctx = ctx;
    o->failed = 0;
}

static void drain(rt_out_t *o)
{
    if (o->n > 0 && !o->failed && o->sink(o->ctx, o->buf, o->n) < 0)
        o->failed = 1;
    o->n = 0;
}

void rt_out_write(rt_out_t *o, const char *data, size_t n)
{
    if (o->n + n > o->cap)
        drain(o);
    if (n > o->cap) {
        if (!o->failed && o->sink(o->ctx, data, n) < 0)
            o->failed = 1;
        return;
    }
    memcpy(o->buf + o->n, data, n);
    o->n += n;
}

void rt_out_puts(rt_out_t *o, const char *s)
{
    rt_out_write(o, s, strlen(s));
}

char *rt_out_reserve(rt_out_t *o, size_t n)
{
    if (n > o->cap)
        return NULL;
    if (o->n + n > o->cap)
        drain(o);
    return o->buf + o->n;
}

void rt_out_advance(rt_out_t *o, size_t n)
{
    o->n += n;
}

int rt_out_flush(rt_out_t *o)
{
    drain(o);
    return o->failed ? RT_ERR_USAGE : RT_OK;
}

void rt_lines_init(rt_lines_t *l, rt_source_fn source, void *ctx, char *buf, size_t cap, char *line,
                   size_t line_max)
{
    l->source = source;
    l->ctx = ctx;
    l->buf = buf;
    l->cap = cap;
    l->pos = l->len = 0;
    l->eof = 0;
    l->line = line;
    l->line_max = line_max;
    l->line_no = 0;
}

/* Refill the buffer: 1 bytes are there, 0 the end, -1 a read error. */
static int refill(rt_lines_t *l)
{
    long n;
    if (l->eof)
        return 0;
    n = l->source(l->ctx, l->buf, l->cap);
    if (n <= 0) {
        l->eof = 1;
        return n < 0 ? -1 : 0;
    }
    l->pos = 0;
    l->len = (size_t)n;
    return 1;
}

static int too_long(const rt_lines_t *l, const char *path, char *err, size_t errlen)
{
    snprintf(err, errlen, "%s:%ld: line longer than %lu bytes", path, l->line_no,
             (unsigned long)l->line_max);
    return RT_ERR_INPUT;
}

int rt_lines_next(rt_lines_t *l, const char *path, char *err, size_t errlen)
{
    size_t len = 0;
    int ended = 0, rc = 1;
    l->line_no++;
    while (!ended) {
        const char *start, *nl;
        size_t take;
        if (l->pos == l->len && (rc = refill(l)) <= 0)
            break;
        start = l->buf + l->pos;
        nl = memchr(start, '\n', l->len - l->pos);
        take = nl != NULL ? (size_t)(nl - start) : l->len - l->pos;
        if (len + take > l->line_max + 1) /* room for the longest line and a '\r' */
            return too_long(l, path, err, errlen);
        memcpy(l->line + len, start, take);
        len += take;
        l->pos += take + (nl != NULL);
        ended = nl != NULL;
    }
    if (rc < 0) {
        snprintf(err, errlen, "%s:%ld: read error", path, l->line_no);
        return RT_ERR_INPUT;
    }
    if (!ended && len == 0) {
        l->line_no--;
        return 0;
    }
    if (ended && len > 0 && l->line[len - 1] == '\r')
        len--;
    if (len > l->line_max)
        return too_long(l, path, err, errlen);
    if (memchr(l->line, '\0', len) != NULL) {
        snprintf(err, errlen, "%s:%ld: NUL byte in the line", path, l->line_no);
        return RT_ERR_INPUT;
    }
    l->line[len] = '\0';
    return 1;
}
