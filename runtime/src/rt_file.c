/* rt_file.c - output files that appear whole or not at all (temp file + rename). */
#define _POSIX_C_SOURCE 200809L /* getpid: the temp name must not clash with a parallel run */

#include "rt_file.h"

#include "rt.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static char *copy_string(const char *s)
{
    size_t n = strlen(s) + 1;
    char *p = malloc(n);
    if (p != NULL)
        memcpy(p, s, n);
    return p;
}

static void release(rt_afile_t *af)
{
    free(af->path);
    free(af->tmp);
    af->f = NULL;
    af->path = NULL;
    af->tmp = NULL;
}

int rt_afile_open(rt_afile_t *af, const char *path, char *err, size_t errlen)
{
    size_t n = strlen(path) + 32;
    af->f = NULL;
    af->path = copy_string(path);
    af->tmp = malloc(n);
    if (af->path == NULL || af->tmp == NULL) {
        release(af);
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        return RT_ERR_USAGE;
    }
    snprintf(af->tmp, n, "%s.tmp%ld", path, (long)getpid());
    af->f = fopen(af->tmp, "w");
    if (af->f == NULL) {
        snprintf(err, errlen, "cannot write '%s': %s", path, strerror(errno));
        release(af);
        return RT_ERR_USAGE;
    }
    return RT_OK;
}

int rt_afile_commit(rt_afile_t *af, char *err, size_t errlen)
{
    int failed = fflush(af->f) != 0 || ferror(af->f);
    int saved = errno;
    if (fclose(af->f) != 0 && !failed) {
        failed = 1;
        saved = errno;
    }
    af->f = NULL;
    if (!failed && rename(af->tmp, af->path) != 0) {
        failed = 1;
        saved = errno;
    }
    if (failed) {
        snprintf(err, errlen, "cannot write '%s': %s", af->path, strerror(saved));
        remove(af->tmp);
    }
    release(af);
    return failed ? RT_ERR_USAGE : RT_OK;
}

void rt_afile_abort(rt_afile_t *af)
{
    if (af->f != NULL) {
        fclose(af->f);
        remove(af->tmp);
    }
    release(af);
}
