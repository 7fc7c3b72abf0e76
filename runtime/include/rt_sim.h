/* rt_sim.h - the simulated conveyor/robot world as a backend (runtime/sim, C++17 + Eigen). */
#ifndef REACTC_RT_SIM_H
#define REACTC_RT_SIM_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* `--backend sim [--scenario F] [--set KEY=VALUE]`: receptors G1 G2 G3 G4, effectors
 * conveyor, robot {x y z a b c}, gripper; scenario keys in runtime/sim/README.md. */
extern const rt_backend_ops_t rt_backend_sim;

#ifdef __cplusplus
}
#endif
#endif
