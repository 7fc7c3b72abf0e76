/* handwritten.c - the paper's conveyor controller (sec. 2) written by hand against rt.h.
 *
 * It implements examples/conveyor/conveyor.react exactly, period by period, under the
 * one-period semantics of docs/semantics.md, so its trace can be compared with the generated
 * controller's. Expressions are evaluated in the order the spec writes them.
 *
 * Tasks: measure (belt runs until both barriers have been passed), approach (reach the
 * initial state e^0 of reaction (7)), grasp (the paper's switch on v, reactions B00..B11).
 */
#include "rt.h"
#include "rt_replay.h"
#include "rt_sim.h"

#include <math.h>
#include <stddef.h>

#define DT 0.002   /* period 2 ms */
#define I_T 60     /* steps of the main reaction (7) */
#define TOL 1e-6   /* how close counts as arrived [m] */

/* Output slots: the effectors' components in declaration order. */
enum { OUT_CONVEYOR, OUT_X, OUT_Y, OUT_Z, OUT_A, OUT_B, OUT_C, OUT_GRIPPER, N_OUTPUTS };
enum { IN_G1, IN_G2, IN_G3, IN_G4, N_INPUTS };
enum { P_X_G1, P_L, P_THETA, P_W, P_H_G, P_H_L, P_EPS, P_DELTA_FAST, P_DELTA_SLOW, P_V_A,
       N_PARAMS };

typedef enum { TASK_MEASURE, TASK_APPROACH, TASK_GRASP } task_t;

typedef struct conveyor_state {
    double param[N_PARAMS];
    /* memory: the instants of Fig. 2 and what eq. (5) makes of them */
    double t_p1, t_k1, t_p2, t_k2, d, y;
    /* effector state e = <e_C, e_R, e_G>, absolute values last sent */
    double e_C, e_R[6], e_G;
    int prev[N_INPUTS]; /* previous receptor readings, for rise/fall */
    int first;          /* no edge fires in the first period */
    long cycle;
    task_t task;
    long repeat_steps; /* steps the current repeat instance has executed */
    int b00_next;      /* B00's next step, 1 .. I_T; kept while a corrective runs */
} conveyor_state_t;

/* What one period's step did, for the trace row. */
typedef struct step_result {
    const char *reaction;
    long step;
    rt_status_t status;
    const char *message;
} step_result_t;

static const rt_receptor_desc_t receptors[N_INPUTS] = {
    {"G1", "G1", RT_BOOL}, {"G2", "G2", RT_BOOL}, {"G3", "G3", RT_BOOL}, {"G4", "G4", RT_BOOL}};
static const rt_column_desc_t virtuals[2] = {{"x_t", RT_REAL}, {"v", RT_INT}};
static const char *const robot_components[6] = {"x", "y", "z", "a", "b", "c"};
static const rt_effector_desc_t effectors[3] = {{"conveyor", "conveyor", 0, NULL},
                                                {"robot", "robot", 6, robot_components},
                                                {"gripper", "gripper", 0, NULL}};
static const rt_param_desc_t params[N_PARAMS] = {
    {"x_G1", RT_REAL, 0.2},        {"l", RT_REAL, 0.1},
    {"theta", RT_REAL, 0.7853981633974483}, {"w", RT_REAL, 0.05},
    {"h_g", RT_REAL, 0.03},        {"h_l", RT_REAL, 0.05},
    {"eps", RT_REAL, 0.01},        {"delta_fast", RT_REAL, 1.1},
    {"delta_slow", RT_REAL, 0.9},  {"v_a", RT_REAL, 0.2}};
static const char *const subspace_names[4] = {"V00", "V01", "V10", "V11"};
static const char *const task_names[3] = {"measure", "approach", "grasp"};

static double clamp(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

static step_result_t ran(const char *reaction, long step)
{
    step_result_t r;
    r.reaction = reaction;
    r.step = step;
    r.status = RT_RUNNING;
    r.message = NULL;
    return r;
}

/* --- on-handlers (Fig. 2, eq. 5), in source order -------------------------------- */
static void run_handlers(conveyor_state_t *s, const int *g, double time)
{
    const double *p = s->param;
    int rise_g1 = g[IN_G1] && !s->prev[IN_G1], fall_g1 = !g[IN_G1] && s->prev[IN_G1];
    int rise_g2 = g[IN_G2] && !s->prev[IN_G2], fall_g2 = !g[IN_G2] && s->prev[IN_G2];
    if (rise_g1)
        s->t_p1 = time;
    if (fall_g1) {
        s->t_k1 = time;
        s->d = p[P_W] * (s->t_k1 - s->t_p1);
    }
    if (rise_g2) {
        s->t_p2 = time;
        s->y = (p[P_W] * (s->t_p2 - s->t_p1) - p[P_L]) * tan(p[P_THETA]);
    }
    if (fall_g2)
        s->t_k2 = time;
}

/* --- task measure: run the belt ------------------------------------------------------ */
static step_result_t wait_step(conveyor_state_t *s)
{
    s->e_C += s->param[P_W] * DT;
    return ran("wait", ++s->repeat_steps);
}

/* --- task approach: reach e^0 of (7); Y only once X is aligned ----------------------- */
static int approach_arrived(const conveyor_state_t *s, double x_t)
{
    const double *p = s->param;
    return fabs(s->e_R[0] + p[P_W] * DT - x_t) < TOL &&
           fabs(s->e_R[1] - (s->y - s->d / 2)) < TOL && fabs(s->e_R[2] - p[P_H_G]) < TOL;
}

static step_result_t move_step(conveyor_state_t *s, double x_t)
{
    const double *p = s->param;
    s->e_C += p[P_W] * DT;
    s->e_R[0] += clamp(x_t - s->e_R[0], -p[P_V_A] * DT, p[P_V_A] * DT);
    s->e_R[1] += fabs(s->e_R[0] - x_t) < 0.001
                     ? clamp(s->y - s->d / 2 - s->e_R[1], -p[P_V_A] * DT, p[P_V_A] * DT)
                     : 0;
    s->e_R[2] += clamp(p[P_H_G] - s->e_R[2], -p[P_V_A] * DT, p[P_V_A] * DT);
    s->e_G = s->d + p[P_EPS];
    return ran("move", ++s->repeat_steps);
}

/* --- task grasp: reactions (7)-(9) ------------------------------------------------- */

/* (7): steps 1 .. i_T-2 track the belt and close in along Y; i_T-1 closes the jaws;
 * i_T lifts (the last two are atomic). Resumes at b00_next after a corrective. */
static step_result_t B00(conveyor_state_t *s)
{
    const double w = s->param[P_W];
    int step = s->b00_next++;
    step_result_t r = ran("B00", step);
    if (step <= I_T - 2) {
        s->e_C += w * DT;
        s->e_R[0] += w * DT;
        s->e_R[1] += s->d / (I_T - 2);
    } else if (step == I_T - 1) {
        s->e_C += w * DT;
        s->e_R[0] += w * DT;
        s->e_G = s->d;
    } else {
        s->e_R[2] += s->param[P_H_L];
        r.status = RT_HALT_OK; /* } then halt ok */
    }
    return r;
}

/* (8): one step faster than the belt. */
static step_result_t B01(conveyor_state_t *s)
{
    const double w = s->param[P_W];
    s->e_C += w * DT;
    s->e_R[0] += s->param[P_DELTA_FAST] * w * DT;
    return ran("B01", 1);
}

/* (8) with delta < 1: one step slower than the belt. */
static step_result_t B10(conveyor_state_t *s)
{
    const double w = s->param[P_W];
    s->e_C += w * DT;
    s->e_R[0] += s->param[P_DELTA_SLOW] * w * DT;
    return ran("B10", 1);
}

/* (9): the belt stops (e_C held), the gripper rises, the system halts. */
static step_result_t B11(conveyor_state_t *s)
{
    step_result_t r = ran("B11", 1);
    s->e_R[2] += s->param[P_H_L];
    r.status = RT_HALT_ERROR;
    r.message = "object too large";
    return r;
}

/* The paper's switch (v). Corrective reactions have one step, so each ends in the period
 * it starts and the main reaction resumes at its saved step as soon as v is 00 again.
 * Where B00's next step is atomic, v is classified (traced) but not acted on. */
static step_result_t grasp_step(conveyor_state_t *s, int v)
{
    if (s->b00_next > I_T - 2)
        return B00(s);
    switch (v) {
    case 0: /* V00: continue */
        return B00(s);
    case 1: /* V01: the front jaw sees the cylinder: accelerate */
        return B01(s);
    case 2: /* V10: the rear jaw sees the cylinder: slow down */
        return B10(s);
    default: /* V11: both see it: too large to embrace */
        return B11(s);
    }
}

/* A bool receptor reads 0 or 1; anything else (NaN included) is a fault reading. */
static int fault_reading(const double *inputs)
{
    int i;
    for (i = 0; i < N_INPUTS; i++)
        if (!(inputs[i] == 0.0 || inputs[i] == 1.0))
            return 1;
    return 0;
}

/* --- the controller as the runtime sees it ------------------------------------------- */
static void conveyor_reset(void *state, const double *initial)
{
    conveyor_state_t *s = state;
    size_t i;
    for (i = 0; i < N_PARAMS; i++)
        s->param[i] = params[i].default_value;
    s->t_p1 = s->t_k1 = s->t_p2 = s->t_k2 = -1;
    s->d = 0;
    s->y = 0;
    s->e_C = initial[OUT_CONVEYOR];
    for (i = 0; i < 6; i++)
        s->e_R[i] = initial[OUT_X + i];
    s->e_G = initial[OUT_GRIPPER];
    for (i = 0; i < N_INPUTS; i++)
        s->prev[i] = 0;
    s->first = 1;
    s->cycle = 0;
    s->task = TASK_MEASURE;
    s->repeat_steps = 0;
    s->b00_next = 1;
}

static int conveyor_set_param(void *state, size_t index, double value)
{
    conveyor_state_t *s = state;
    if (index >= N_PARAMS)
        return RT_ERR_USAGE;
    s->param[index] = value;
    return RT_OK;
}

static rt_status_t conveyor_step(void *state, const double *inputs, double *outputs,
                                 double *virt, rt_step_info_t *info)
{
    conveyor_state_t *s = state;
    const double *p = s->param;
    const double time = (double)s->cycle * DT;
    int g[N_INPUTS], i, v;
    double x_t;
    step_result_t r;

    /* 1-2: read, fire the on-handlers, compute the virtual readings */
    for (i = 0; i < N_INPUTS; i++)
        g[i] = inputs[i] != 0.0;
    if (s->first) {
        for (i = 0; i < N_INPUTS; i++)
            s->prev[i] = g[i];
        s->first = 0;
    }
    run_handlers(s, g, time);
    for (i = 0; i < N_INPUTS; i++)
        s->prev[i] = g[i];
    x_t = p[P_X_G1] + p[P_W] * (time - s->t_p1) - s->d / 2;
    v = g[IN_G3] * 2 + g[IN_G4];
    virt[0] = x_t;
    virt[1] = v;

    /* 3: at most one task change per period, on the current task's `until` */
    if (s->task == TASK_MEASURE && s->t_k2 >= 0) {
        s->task = TASK_APPROACH;
        s->repeat_steps = 0;
    } else if (s->task == TASK_APPROACH && approach_arrived(s, x_t)) {
        s->task = TASK_GRASP;
        s->b00_next = 1;
    }

    /* 4-6: classify and run one step; a fault is acted on in every task, and the spec
     * has no `fault ->` reaction, so it halts with status fault */
    info->task = task_names[s->task];
    if (fault_reading(inputs)) {
        info->subspace = "fault";
        r = ran("", 0);
        r.status = RT_FAULT;
        r.message = "a receptor reading is not a bool";
    } else if (s->task == TASK_MEASURE) {
        info->subspace = "";
        r = wait_step(s);
    } else if (s->task == TASK_APPROACH) {
        info->subspace = "";
        r = move_step(s, x_t);
    } else {
        info->subspace = subspace_names[v];
        r = grasp_step(s, v);
    }

    outputs[OUT_CONVEYOR] = s->e_C;
    for (i = 0; i < 6; i++)
        outputs[OUT_X + i] = s->e_R[i];
    outputs[OUT_GRIPPER] = s->e_G;
    info->reaction = r.reaction;
    info->step = r.step;
    info->message = r.message;
    s->cycle++;
    return r.status;
}

#ifndef HANDWRITTEN_NO_MAIN /* bench/handwritten_hx.c binds it to the bare-metal harness instead */
static const rt_controller_t controller = {
    "conveyor_grasp", DT,  N_INPUTS, receptors, 2, virtuals, 3, effectors, N_OUTPUTS,
    N_PARAMS,         params, conveyor_reset, conveyor_set_param, conveyor_step,
    0,                NULL,   NULL,           NULL}; /* no requirements */

int main(int argc, char **argv)
{
    conveyor_state_t state;
    const rt_backend_ops_t *const backends[2] = {&rt_backend_sim, &rt_backend_replay};
    return rt_main(&controller, &state, backends, 2, argc, argv);
}
#endif
