/* rt_file.h - output files that appear whole or not at all (temp file + rename). */
#ifndef REACTC_RT_FILE_H
#define REACTC_RT_FILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* How an output file is written: whole or not at all, or streamed (what was written stays). */
typedef enum rt_afile_mode {
    RT_AFILE_ATOMIC = 0,  /* a temp file beside path, renamed over it by commit */
    RT_AFILE_THROUGH = 1, /* path is a symlink or not a regular file: written into directly */
    RT_AFILE_STDOUT = 2   /* path "-": stdout, flushed but never closed */
} rt_afile_mode_t;

/* An output file being written: `f` writes to `tmp`, which commit renames to `path`
 * (or, in the streaming modes, straight to `path` or stdout). */
typedef struct rt_afile {
    FILE *f;
    char *path;
    char *tmp;
    rt_afile_mode_t mode;
} rt_afile_t;

/* Create the temp file beside path, exclusively (never through a file or symlink already at
 * its name), or open the stream; 0 or RT_ERR_USAGE (with the OS reason in err). */
int rt_afile_open(rt_afile_t *af, const char *path, char *err, size_t errlen);

/* Flush, close and rename the temp file over path; 0 or RT_ERR_USAGE. Always releases af. */
int rt_afile_commit(rt_afile_t *af, char *err, size_t errlen);

/* Whether the output paths a and b name one file: the same text, one existing file (by
 * another name, ./F, a symlink), or where they do not exist yet, one name in one directory. */
int rt_afile_same(const char *a, const char *b);

/* Close and remove the temp file, leaving path as it was (a stream keeps what it was sent);
 * safe on a zeroed or released af. */
void rt_afile_abort(rt_afile_t *af);

#ifdef __cplusplus
}
#endif
#endif
