/* rt_file.c - output files that appear whole or not at all (temp file + rename), or that
 * stream: "-" (stdout), and paths that are not regular files (a symlink, a FIFO, a device),
 * which are written through rather than replaced. */
#define _POSIX_C_SOURCE 200809L /* getpid, lstat: the temp name must not clash with a parallel run */

#include "rt_file.h"

#include "rt.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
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
    af->mode = RT_AFILE_ATOMIC;
}

/* How path is written: a symlink is followed (its target is written into, the link stays),
 * and an existing file that is not regular (a FIFO, /dev/null) cannot be renamed over. */
static rt_afile_mode_t mode_of(const char *path)
{
    struct stat st;
    if (strcmp(path, "-") == 0)
        return RT_AFILE_STDOUT;
    if (lstat(path, &st) == 0 && (S_ISLNK(st.st_mode) || !S_ISREG(st.st_mode)))
        return RT_AFILE_THROUGH;
    return RT_AFILE_ATOMIC;
}

int rt_afile_open(rt_afile_t *af, const char *path, char *err, size_t errlen)
{
    size_t n = strlen(path) + 32;
    af->f = NULL;
    af->mode = mode_of(path);
    af->path = copy_string(path);
    af->tmp = malloc(n);
    if (af->path == NULL || af->tmp == NULL) {
        release(af);
        snprintf(err, errlen, "cannot write '%s': out of memory", path);
        return RT_ERR_USAGE;
    }
    if (af->mode == RT_AFILE_STDOUT) {
        af->f = stdout;
        return RT_OK;
    }
    snprintf(af->tmp, n, "%s.tmp%ld", path, (long)getpid());
    af->f = fopen(af->mode == RT_AFILE_THROUGH ? af->path : af->tmp, "w");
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
    if (af->mode != RT_AFILE_STDOUT && fclose(af->f) != 0 && !failed) {
        failed = 1;
        saved = errno;
    }
    af->f = NULL;
    if (!failed && af->mode == RT_AFILE_ATOMIC && rename(af->tmp, af->path) != 0) {
        failed = 1;
        saved = errno;
    }
    if (failed) {
        snprintf(err, errlen, "cannot write '%s': %s", af->path, strerror(saved));
        if (af->mode == RT_AFILE_ATOMIC)
            remove(af->tmp);
    }
    release(af);
    return failed ? RT_ERR_USAGE : RT_OK;
}

void rt_afile_abort(rt_afile_t *af)
{
    if (af->f != NULL) {
        if (af->mode == RT_AFILE_STDOUT) {
            fflush(af->f);
        } else {
            fclose(af->f);
            if (af->mode == RT_AFILE_ATOMIC)
                remove(af->tmp);
        }
    }
    release(af);
}
