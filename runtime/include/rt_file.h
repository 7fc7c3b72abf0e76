/* rt_file.h - output files that appear whole or not at all (temp file + rename). */
#ifndef REACTC_RT_FILE_H
#define REACTC_RT_FILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* An output file being written: `f` writes to `tmp`, which commit renames to `path`. */
typedef struct rt_afile {
    FILE *f;
    char *path;
    char *tmp;
} rt_afile_t;

/* Create the temp file beside path; 0 or RT_ERR_USAGE (with the OS reason in err). */
int rt_afile_open(rt_afile_t *af, const char *path, char *err, size_t errlen);

/* Flush, close and rename the temp file over path; 0 or RT_ERR_USAGE. Always releases af. */
int rt_afile_commit(rt_afile_t *af, char *err, size_t errlen);

/* Close and remove the temp file, leaving path as it was; safe on a zeroed or released af. */
void rt_afile_abort(rt_afile_t *af);

#ifdef __cplusplus
}
#endif
#endif
