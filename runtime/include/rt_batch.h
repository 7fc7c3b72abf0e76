/* rt_batch.h - the --batch file: episodes to run in one process, one row of --set values each. */
#ifndef REACTC_RT_BATCH_H
#define REACTC_RT_BATCH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A batch CSV as read: the header's keys, then one row of values per episode. The text of
 * the file is held in `text`; keys and values point into it. */
typedef struct rt_batch {
    const char *path;
    char *text;
    size_t n_keys;
    const char **keys;   /* n_keys; each a --set NAME (a param or a backend setting) */
    size_t n_rows;
    const char **values; /* n_rows * n_keys, row-major */
    long *lines;         /* n_rows: the file line of each row, for errors */
} rt_batch_t;

/* Read path ("-" for stdin): a header line of keys, then rows with one value per key,
 * comma separated, no quoting. 0, or RT_ERR_INPUT / RT_ERR_USAGE with "path:line: why"
 * in err. */
int rt_batch_read(rt_batch_t *b, const char *path, char *err, size_t errlen);

/* The value of key k in row i. */
const char *rt_batch_value(const rt_batch_t *b, size_t row, size_t key);

/* Release what rt_batch_read allocated; safe on a zeroed batch. */
void rt_batch_free(rt_batch_t *b);

#ifdef __cplusplus
}
#endif
#endif
