/* rt_mujoco.h - the MuJoCo backend (runtime/mujoco, docs/mujoco.md): built only where the
 * reactc[mujoco] extra is installed, and linked with its libmujoco. */
#ifndef REACTC_RT_MUJOCO_H
#define REACTC_RT_MUJOCO_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* --backend mujoco --model F.xml [--scenario F.toml]: channels bound by name to the
 * model's sensors, actuators, joints and mocap bodies. */
extern const rt_backend_ops_t rt_backend_mujoco;

#ifdef __cplusplus
}
#endif
#endif
