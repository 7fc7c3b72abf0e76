/* handwritten_hx.c - examples/conveyor/handwritten.c bound to the bare-metal replay harness
 * (runtime/embedded/hx.h), so that bench/footprint.py counts its instructions per step on
 * QEMU exactly as it counts the generated controller's. The controller is included whole,
 * without its main(); this file only adapts its rt.h-style functions to the harness's. */
#define HANDWRITTEN_NO_MAIN
#include "handwritten.c"

#include "hx.h"

#include <string.h>

typedef struct bound {
    conveyor_state_t s;
    rt_step_info_t info; /* what the last step did, for the trace row */
} bound_t;

static void hw_reset(void *state, const double *initial)
{
    conveyor_reset(&((bound_t *)state)->s, initial);
}

static int hw_set_param(void *state, const char *name, double value)
{
    size_t i;
    for (i = 0; i < N_PARAMS; i++)
        if (strcmp(params[i].name, name) == 0)
            return conveyor_set_param(&((bound_t *)state)->s, i, value) == RT_OK ? 0 : -1;
    return -1;
}

static int hw_step(void *state, const double *inputs, double *outputs, double *virt)
{
    bound_t *b = state;
    return (int)conveyor_step(&b->s, inputs, outputs, virt, &b->info);
}

static void hw_info(const void *state, hx_step_info *info)
{
    const bound_t *b = state;
    info->task = b->info.task;
    info->subspace = b->info.subspace;
    info->reaction = b->info.reaction;
    info->step = b->info.step;
}

static const char *hw_message(const void *state)
{
    return ((const bound_t *)state)->info.message;
}

static int hw_fault_receptor(const void *state)
{
    (void)state;
    return -1; /* its fault message names no receptor */
}

int main(void)
{
    static const char *const receptor_names[] = {"G1", "G2", "G3", "G4", 0};
    static const char *const virtual_names[] = {"x_t", "v", 0};
    static const unsigned char virtual_kinds[] = {RT_REAL, RT_INT, 0};
    static const char *const output_names[] = {"conveyor", "robot.x", "robot.y", "robot.z", "robot.a",
                                               "robot.b", "robot.c", "gripper", 0};
    static bound_t state;
    hx_controller ctl;
    ctl.period = DT;
    ctl.n_receptors = N_INPUTS;
    ctl.receptor_channels = receptor_names;
    ctl.n_virtuals = 2;
    ctl.virtual_names = virtual_names;
    ctl.virtual_kinds = virtual_kinds;
    ctl.n_outputs = N_OUTPUTS;
    ctl.output_names = output_names;
    ctl.state = &state;
    ctl.reset = hw_reset;
    ctl.set_param = hw_set_param;
    ctl.step = hw_step;
    ctl.info = hw_info;
    ctl.message = hw_message;
    ctl.fault_receptor = hw_fault_receptor;
    ctl.name = "conveyor_grasp";
    return hx_main(&ctl);
}
