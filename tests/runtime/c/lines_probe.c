/* lines_probe.c - the runtime's line reader (rt_io.h) over a source that hands out at most
 * CHUNK bytes per call: prints each line as "LINE_NO:TEXT", then "end" or "error: WHY".
 * Usage: lines_probe FILE CHUNK LINE_MAX */
#include "rt.h"
#include "rt_io.h"

#include <stdio.h>
#include <stdlib.h>

typedef struct chunked {
    FILE *f;
    size_t chunk;
} chunked_t;

static long source(void *ctx, char *buf, size_t n)
{
    chunked_t *c = ctx;
    size_t got = fread(buf, 1, n < c->chunk ? n : c->chunk, c->f);
    return got == 0 && ferror(c->f) ? -1 : (long)got;
}

int main(int argc, char **argv)
{
    static char buf[1 << 16], line[1 << 16];
    chunked_t c;
    rt_lines_t l;
    char err[256];
    size_t line_max;
    int rc;
    if (argc != 4)
        return 2;
    c.f = fopen(argv[1], "rb");
    c.chunk = (size_t)strtoul(argv[2], NULL, 10);
    line_max = (size_t)strtoul(argv[3], NULL, 10);
    if (c.f == NULL || c.chunk == 0 || line_max + 2 > sizeof line)
        return 2;
    rt_lines_init(&l, source, &c, buf, sizeof buf, line, line_max);
    while ((rc = rt_lines_next(&l, "in", err, sizeof err)) == 1)
        printf("%ld:%s\n", l.line_no, l.line);
    if (rc < 0)
        printf("error: %s\n", err);
    else
        printf("end\n");
    fclose(c.f);
    return 0;
}
