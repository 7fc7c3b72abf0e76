/* rt_io.h - bytes in and out through a callback: a buffered writer and a line reader, the
 * same on every platform (a host FILE, a bare-metal board's semihosting). */
#ifndef REACTC_RT_IO_H
#define REACTC_RT_IO_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Where written bytes go: 0, or negative when they could not all be written. */
typedef int (*rt_sink_fn)(void *ctx, const char *data, size_t n);

/* Where read bytes come from: how many were read into buf (0 at the end), or negative on a
 * read error. */
typedef long (*rt_source_fn)(void *ctx, char *buf, size_t n);

/* A buffered writer: bytes gather in buf and go to the sink when it is full, or on flush. */
typedef struct rt_out {
    char *buf;
    size_t cap;
    size_t n;
    rt_sink_fn sink;
    void *ctx;
    int failed; /* a write to the sink failed: what follows is dropped */
} rt_out_t;

/* Start a writer over buf[cap] (caller-owned; cap > 0) and sink. */
void rt_out_init(rt_out_t *o, char *buf, size_t cap, rt_sink_fn sink, void *ctx);

/* Write n bytes (through the buffer, or straight to the sink when they fill it). */
void rt_out_write(rt_out_t *o, const char *data, size_t n);

/* Write the NUL-terminated s. */
void rt_out_puts(rt_out_t *o, const char *s);

/* Room for n more bytes at o->buf + o->n, flushing first if need be: the pointer to write
 * them at (then rt_out_advance), or NULL when n is more than the buffer holds. */
char *rt_out_reserve(rt_out_t *o, size_t n);

/* Count n bytes written at the pointer rt_out_reserve gave. */
void rt_out_advance(rt_out_t *o, size_t n);

/* Send what is buffered to the sink; 0, or negative if any write so far failed. */
int rt_out_flush(rt_out_t *o);

/* A line reader: bytes from source through buf, lines into line (line_max + 2 bytes: the
 * longest line and a '\r', then the NUL). */
typedef struct rt_lines {
    rt_source_fn source;
    void *ctx;
    char *buf;
    size_t cap, pos, len;
    int eof;
    char *line;
    size_t line_max;
    long line_no; /* of the line in `line` */
} rt_lines_t;

/* Start a reader; buf[cap] and line[line_max + 2] are caller-owned. */
void rt_lines_init(rt_lines_t *l, rt_source_fn source, void *ctx, char *buf, size_t cap, char *line,
                   size_t line_max);

/* The next line without its "\n" or "\r\n" (the last one may lack it), NUL-terminated in
 * l->line: 1, 0 at the end, or RT_ERR_INPUT with "PATH:LINE: why" in err (a line longer
 * than line_max, a NUL byte, a read error). */
int rt_lines_next(rt_lines_t *l, const char *path, char *err, size_t errlen);

#ifdef __cplusplus
}
#endif
#endif
