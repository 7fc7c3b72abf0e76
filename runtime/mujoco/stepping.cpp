// stepping.cpp - one period of the MuJoCo world: the readings with their noise, dropouts and
// flips, the drives toward the commands, the substeps, the contacts of the impact rule.
#include "backend.hpp"

namespace reactc_mujoco {

// Each receptor in binding order, from its own stream: Gaussian noise on the sensor value
// (not on a rangefinder's -1, which says it saw nothing; a noisy distance stays within
// [0, cutoff]), then the threshold of a bool, then a dropout (a true bool reads false, a
// number -1; a bool that reads false draws none, as the sim's barriers), then a flip.
int mj_read(void* impl, long cycle, double, double* inputs, char*, std::size_t)
{
    Backend* b = backend(impl);
    if (cycle >= b->max_cycles) return RT_END;
    const mjtNum* s = b->d->sensordata;
    for (Receptor& r : b->receptors) {
        double v = s[r.adr];
        if (r.sigma > 0 && !(r.rangefinder && v < 0)) {
            v += r.sigma * r.rng.gaussian();
            if (r.rangefinder) v = std::min(std::max(v, 0.0), r.cutoff > 0 ? r.cutoff : kInf);
        }
        if (r.kind == RT_BOOL) {
            bool on = r.has_threshold ? (v >= 0 && v < r.threshold) : v >= 0.5;
            if (on && r.rng.chance(r.dropout)) on = false;
            if (r.rng.chance(r.flip)) on = !on;
            inputs[r.slot] = on ? 1.0 : 0.0;
        } else {
            if (r.rng.chance(r.dropout)) v = -1;
            inputs[r.slot] = r.kind == RT_INT ? std::round(v) : v;
        }
    }
    return RT_OK;
}

// Drive a joint or mocap component toward its command: along the straight line from where
// it stood at the period's start (`from`) to the command, reached at the period's end (so a
// belt commanded w * dt a period moves at w), within vmax and amax, braking so as not to
// overshoot the command; a command within reach is reached exactly.
void drive(Effector& e, double from, double frac, double h, double vmax, double amax)
{
    const double target = from + (e.cmd - from) * frac;
    const double to_go = e.cmd - e.q;
    double v = (target - e.q) / h;
    const double brake = std::sqrt(2 * amax * std::fabs(to_go)) + amax * h;
    const double limit = std::fmin(vmax, brake);
    if (v > limit) v = limit;
    if (v < -limit) v = -limit;
    if (v > e.v + amax * h) v = e.v + amax * h;
    if (v < e.v - amax * h) v = e.v - amax * h;
    if ((to_go > 0 && e.q + v * h > e.cmd) || (to_go < 0 && e.q + v * h < e.cmd) || to_go == 0)
        v = to_go / h;
    e.v = v;
    e.q += v * h;
}

void check_impact(Backend* b, long cycle, double t)
{
    if (!b->impact_rule.declared || b->closed) return;
    const mjModel* m = b->m;
    const mjData* d = b->d;
    for (int i = 0; i < d->ncon; i++) {
        const mjContact& c = d->contact[i];
        const int g0 = c.geom[0], g1 = c.geom[1];
        if (g0 < 0 || g1 < 0 || c.efc_address < 0) continue;
        if (!((b->in_a[g0] && b->in_b[g1]) || (b->in_a[g1] && b->in_b[g0]))) continue;
        mjtNum f[6];
        mj_contactForce(m, d, i, f);
        b->max_force = std::fmax(b->max_force, std::fabs(f[0]));
        if (!b->impact && std::fabs(f[0]) > b->impact_rule.force) {
            b->impact = true;
            b->impact_time = t;
            b->impact_cycle = cycle;
        }
    }
}

// Run one period with the current commands (cycle < 0: settling after the halt).
// A warning after which MuJoCo has reset the state (a NaN, an infinity or a huge value in
// qpos, qvel or qacc): what the world reads from then on is not the run's, so the run ends.
bool invalidates(int warning)
{
    return warning == mjWARN_BADQPOS || warning == mjWARN_BADQVEL || warning == mjWARN_BADQACC;
}

// The warnings the last step raised: one that invalidates the state becomes the backend's
// fault (its text the reason); any other is said on stderr, once a run.
void check_warnings(Backend* b)
{
    for (int i = 0; i < mjNWARNING; i++) {
        const int n = b->d->warning[i].number;
        if (n == b->warnings[i]) continue;
        b->warnings[i] = n;
        const std::string text = *last_warning() ? last_warning() : "warning " + std::to_string(i);
        if (invalidates(i)) {
            if (b->fault.empty()) b->fault = "MuJoCo: " + text;
        } else if (!b->warned[i]) {
            b->warned[i] = true;
            std::fprintf(stderr, "mujoco: warning: %s\n", text.c_str());
        }
    }
}

void advance(Backend* b, long cycle, double t)
{
    mjModel* m = b->m;
    mjData* d = b->d;
    const double h = m->opt.timestep;
    for (Effector& e : b->effectors) e.from = e.q;
    for (int k = 0; k < b->substeps; k++) {
        const double frac = static_cast<double>(k + 1) / b->substeps;
        double angles[64][3];
        int angle_ids[64], n_angles = 0;
        for (Effector& e : b->effectors) {
            if (e.sink == Sink::Actuator) { d->ctrl[e.id] = e.cmd; continue; }
            drive(e, e.from, frac, h, b->sc.vmax, b->sc.amax);
            if (e.sink == Sink::Joint) {
                d->qpos[m->jnt_qposadr[e.id]] = e.q;
                d->qvel[m->jnt_dofadr[e.id]] = e.v;
            } else if (e.component < 3) {
                mocap_value(b, e.id, e.component) = e.q;
            } else {
                int at = 0;
                while (at < n_angles && angle_ids[at] != e.id) at++;
                if (at == n_angles && n_angles < 64) {
                    angle_ids[n_angles] = e.id;
                    angles[n_angles][0] = angles[n_angles][1] = angles[n_angles][2] = 0;
                    n_angles++;
                }
                if (at < 64) angles[at][e.component - 3] = e.q;
            }
        }
        for (int i = 0; i < n_angles; i++) mocap_set_angles(b, angle_ids[i], angles[i]);
        mj_step(m, d);
        check_warnings(b);
        if (!b->fault.empty()) return;  // the state was reset: nothing after is the run's
        if (cycle >= 0) check_impact(b, cycle, t);
    }
    mj_forward(m, d);  // sensors of the state the next period reads
}

int mj_write(void* impl, long cycle, double t, const double* outputs, char* err, std::size_t errlen)
{
    Backend* b = backend(impl);
    double raw[2] = {0, 0};
    Effector* xy[2] = {nullptr, nullptr};
    Effector* yaw = nullptr;
    for (Effector& e : b->effectors) {
        double v = outputs[e.slot];
        if (b->impact_rule.has_until && e.channel == b->impact_rule.until.lhs &&
            b->impact_rule.until.holds(v))
            b->closed = true;  // from this period on, contacts are the grasp, not impacts
        auto lo = b->sc.lo.find(e.channel), hi = b->sc.hi.find(e.channel);
        if (lo != b->sc.lo.end() && v < lo->second) v = lo->second;
        if (hi != b->sc.hi.end() && v > hi->second) v = hi->second;
        if (e.modulated) {  // as the sim's belt: each increment less slip, times the ripple
            const double increment = v - e.last;
            e.last = v;
            if (increment != 0) {
                double factor = 1 - e.slip;
                if (e.ripple != 0) factor *= 1 + e.ripple * std::sin(kTwoPi * e.ripple_freq * t);
                e.acc += increment * factor;
            }
            v = e.acc;
        }
        if (e.channel == "robot.x") { xy[0] = &e; raw[0] = v; }
        if (e.channel == "robot.y") { xy[1] = &e; raw[1] = v; }
        if (e.channel == "robot.a") yaw = &e;
        auto off = b->sc.offset.find(e.channel);
        e.cmd = v + (off != b->sc.offset.end() ? off->second : 0);
    }
    if (b->sc.calib_yaw != 0 && xy[0] && xy[1]) {  // calib.yaw: about Z through the origin
        const double c = std::cos(b->sc.calib_yaw), s = std::sin(b->sc.calib_yaw);
        xy[0]->cmd += c * raw[0] - s * raw[1] - raw[0];
        xy[1]->cmd += s * raw[0] + c * raw[1] - raw[1];
        if (yaw != nullptr) yaw->cmd += b->sc.calib_yaw;  // the gripper turns with the frame
    }
    advance(b, cycle, t);
    if (!b->fault.empty()) return fail(err, errlen, RT_ERR_WORLD, b->fault);
    return RT_OK;
}


}  // namespace reactc_mujoco
