/* rt_file.c - output files that appear whole or not at all (temp file + rename), or that
 * stream: "-" (stdout), and paths that are not regular files (a symlink, a FIFO, a device),
 * which are written through rather than replaced. */
#define _POSIX_C_SOURCE 200809L /* open's O_NOFOLLOW, lstat, fdopen, getpid */

#include "rt_file.h"

#include "rt.h"

#include <errno.h>
#include <fcntl.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#ifndef O_CLOEXEC
#define O_CLOEXEC 0
#endif

/* Tries at a fresh temp name before giving up: a name is taken only by another file there. */
#define TMP_TRIES 100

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

/* Create the temp file beside the target exclusively: O_EXCL makes the open fail where any
 * file is at the name, a symlink planted there included (which is never followed), so a
 * predictable name cannot be turned into a write elsewhere, by another user in a shared
 * directory or against a controller running as root. A name that is taken is not used;
 * the next one is tried. The mode is 0666 less the umask, as fopen's. */
static FILE *create_temp(rt_afile_t *af, size_t n)
{
    unsigned long salt = (unsigned long)time(NULL) ^ ((unsigned long)getpid() << 16);
    int i;
    for (i = 0; i < TMP_TRIES; i++) {
        int fd;
        FILE *f;
        snprintf(af->tmp, n, "%s.tmp%ld.%lx", af->path, (long)getpid(), (salt + (unsigned long)i * 40503UL) & 0xfffffUL);
        fd = open(af->tmp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (fd < 0 && errno == EEXIST)
            continue;
        if (fd < 0)
            return NULL;
        f = fdopen(fd, "w");
        if (f == NULL) {
            int saved = errno;
            close(fd);
            remove(af->tmp);
            errno = saved;
        }
        return f;
    }
    errno = EEXIST;
    return NULL;
}

int rt_afile_open(rt_afile_t *af, const char *path, char *err, size_t errlen)
{
    size_t n = strlen(path) + 40;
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
    af->f = af->mode == RT_AFILE_THROUGH ? fopen(af->path, "w") : create_temp(af, n);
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

/* The directory part of path ("." for a bare name) into dir[len]; the name after it. */
static const char *split_dir(const char *path, char *dir, size_t len)
{
    const char *slash = strrchr(path, '/');
    if (slash == NULL) {
        snprintf(dir, len, ".");
        return path;
    }
    snprintf(dir, len, "%.*s", (int)(slash == path ? 1 : slash - path), path);
    return slash + 1;
}

/* path with its symlinks followed by name (up to 8), into out[len]: what a write to path
 * reaches, also where that file does not exist yet (a dangling link). */
static void follow_links(const char *path, char *out, size_t len)
{
    int i;
    snprintf(out, len, "%s", path);
    for (i = 0; i < 8; i++) {
        struct stat st;
        char target[4096], dir[4096];
        ssize_t n;
        if (lstat(out, &st) != 0 || !S_ISLNK(st.st_mode))
            return;
        n = readlink(out, target, sizeof target - 1);
        if (n < 0)
            return;
        target[n] = '\0';
        split_dir(out, dir, sizeof dir);
        if (target[0] == '/') {
            snprintf(out, len, "%s", target);
        } else { /* dir/target, if it fits */
            size_t nd = strlen(dir), nt = (size_t)n;
            if (nd + 1 + nt + 1 > len)
                return;
            memcpy(out, dir, nd);
            out[nd] = '/';
            memcpy(out + nd + 1, target, nt + 1);
        }
    }
}

int rt_afile_same(const char *a0, const char *b0)
{
    struct stat sa, sb;
    char a[4096], b[4096], da[4096], db[4096];
    const char *na, *nb;
    if (strcmp(a0, b0) == 0)
        return 1;
    if (strcmp(a0, "-") == 0 || strcmp(b0, "-") == 0)
        return 0;
    follow_links(a0, a, sizeof a);
    follow_links(b0, b, sizeof b);
    if (stat(a, &sa) == 0 && stat(b, &sb) == 0) /* both there: one file, by any name or link */
        return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
    na = split_dir(a, da, sizeof da);
    nb = split_dir(b, db, sizeof db);
    /* not there yet: the same name in the same directory ("F" and "./F", "d/F" and "d//F") */
    return strcmp(na, nb) == 0 && stat(da, &sa) == 0 && stat(db, &sb) == 0 && sa.st_dev == sb.st_dev &&
           sa.st_ino == sb.st_ino;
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
