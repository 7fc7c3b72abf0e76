/* rt_replay.h - the replay backend: receptor readings from a trace CSV, one row per period. */
#ifndef REACTC_RT_REPLAY_H
#define REACTC_RT_REPLAY_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Longest replay line accepted, in bytes without the line end. */
#define RT_REPLAY_LINE_MAX 65536

/* `--backend replay --input F`: F's receptor columns (by channel name) feed the controller;
 * outputs are ignored; initial outputs are all zero. */
extern const rt_backend_ops_t rt_backend_replay;

#ifdef __cplusplus
}
#endif
#endif
