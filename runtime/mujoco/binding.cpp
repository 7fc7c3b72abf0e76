// binding.cpp - channels bound by name to the model's sensors, actuators, joints and mocap
// bodies; the start: geometry, initial commands, noise streams, the impact and success rules.
#include "backend.hpp"

namespace reactc_mujoco {

std::string names_of(const mjModel* m, int type, int n, bool (*keep)(const mjModel*, int) = nullptr)
{
    std::string out;
    for (int i = 0; i < n; i++) {
        const char* name = mj_id2name(m, type, i);
        if (name == nullptr || !*name || (keep && !keep(m, i))) continue;
        out += out.empty() ? "" : " ";
        out += name;
    }
    return out.empty() ? "none" : out;
}

bool driven_joint(const mjModel* m, int j)
{
    return m->jnt_type[j] == mjJNT_SLIDE || m->jnt_type[j] == mjJNT_HINGE;
}
bool mocap_body(const mjModel* m, int b) { return m->body_mocapid[b] >= 0; }

std::string text_field(const mjModel* m, const char* name)
{
    const int id = mj_name2id(m, mjOBJ_TEXT, name);
    return id < 0 ? "" : std::string(m->text_data + m->text_adr[id]);
}

// "name" or "name[i]": a sensor's whole (scalar) value or one component.
int mj_bind_receptor(void* impl, const char* channel, rt_kind_t kind, std::size_t slot,
                     char* err, std::size_t errlen)
try {
    Backend* b = backend(impl);
    const mjModel* m = b->m;
    std::string name = channel;
    int component = -1;
    const std::size_t open = name.find('[');
    if (open != std::string::npos && name.back() == ']') {
        char* end = nullptr;
        const long k = std::strtol(name.c_str() + open + 1, &end, 10);
        if (end == name.c_str() + open + 1 || *end != ']' || k < 0)
            return fail(err, errlen, RT_ERR_BIND, std::string("bad sensor component '") + channel + "'");
        component = static_cast<int>(k);
        name = name.substr(0, open);
    }
    const int id = mj_name2id(m, mjOBJ_SENSOR, name.c_str());
    if (id < 0)
        return fail(err, errlen, RT_ERR_BIND,
                    "the model " + b->model_path + " has no sensor '" + name +
                        "' (sensors: " + names_of(m, mjOBJ_SENSOR, m->nsensor) + ")");
    const int dim = m->sensor_dim[id];
    if (component < 0 && dim != 1)
        return fail(err, errlen, RT_ERR_BIND,
                    "sensor '" + name + "' has " + std::to_string(dim) +
                        " components; bind one as " + name + "[0] .. " + name + "[" +
                        std::to_string(dim - 1) + "]");
    if (component >= dim)
        return fail(err, errlen, RT_ERR_BIND,
                    "sensor '" + name + "' has " + std::to_string(dim) + " component" +
                        (dim == 1 ? "" : "s") + "; '" + channel + "' is past them");
    Receptor r;
    r.channel = channel;
    r.slot = slot;
    r.kind = kind;
    r.adr = m->sensor_adr[id] + (component < 0 ? 0 : component);
    r.has_threshold = numeric(m, "threshold:" + std::string(channel), r.threshold);
    r.sensor = id;
    r.rangefinder = m->sensor_type[id] == mjSENS_RANGEFINDER;
    r.cutoff = m->sensor_cutoff[id];
    r.sigma = r.flip = r.dropout = 0;
    b->receptors.push_back(r);
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_BIND, "out of memory");
}


// One effector channel component: an actuator or joint of that name, or a mocap body's.
int bind_one(Backend* b, const std::string& full, const std::string& body,
             const char* component, std::size_t slot, std::string& why)
{
    const mjModel* m = b->m;
    Effector e{};
    e.channel = full;
    e.slot = slot;
    e.component = -1;
    if ((e.id = mj_name2id(m, mjOBJ_ACTUATOR, full.c_str())) >= 0) {
        e.sink = Sink::Actuator;
    } else if ((e.id = mj_name2id(m, mjOBJ_JOINT, full.c_str())) >= 0 && driven_joint(m, e.id)) {
        e.sink = Sink::Joint;
    } else {
        const int body_id = mj_name2id(m, mjOBJ_BODY, body.c_str());
        if (body_id >= 0 && m->body_mocapid[body_id] >= 0 && component != nullptr) {
            for (int k = 0; k < 6; k++)
                if (std::strcmp(component, kPose[k]) == 0) e.component = k;
            if (e.component < 0) {
                why = "mocap body '" + body + "' has components x y z a b c, not '" + component + "'";
                return RT_ERR_BIND;
            }
            e.sink = Sink::Mocap;
            e.id = m->body_mocapid[body_id];
        } else {
            why = "the model " + b->model_path + " has no actuator, slide or hinge joint named '" +
                  full + "'" + (component ? " nor a mocap body '" + body + "'" : "") +
                  " (actuators: " + names_of(m, mjOBJ_ACTUATOR, m->nu) +
                  "; joints: " + names_of(m, mjOBJ_JOINT, m->njnt, driven_joint) +
                  "; mocap bodies: " + names_of(m, mjOBJ_BODY, m->nbody, mocap_body) + ")";
            return RT_ERR_BIND;
        }
    }
    b->effectors.push_back(e);
    return RT_OK;
}

int mj_bind_effector(void* impl, const char* channel, std::size_t n, const char* const* components,
                     std::size_t first_slot, char* err, std::size_t errlen)
try {
    Backend* b = backend(impl);
    std::string why;
    if (n == 0) {
        if (bind_one(b, channel, channel, nullptr, first_slot, why) < 0)
            return fail(err, errlen, RT_ERR_BIND, why);
        return RT_OK;
    }
    for (std::size_t k = 0; k < n; k++)
        if (bind_one(b, std::string(channel) + "." + components[k], channel, components[k],
                     first_slot + k, why) < 0)
            return fail(err, errlen, RT_ERR_BIND, why);
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_BIND, "out of memory");
}

// Set geometry the scenario changes (the sim's cylinder.diameter/height) in the spec.
std::string apply_geometry(Backend* b, bool& changed)
{
    changed = false;
    for (const char* key : {"cylinder.diameter", "cylinder.height"}) {
        auto it = b->sc.fixed.find(key);
        if (it == b->sc.fixed.end()) continue;
        double model_value;
        if (numeric(b->m, std::string("scenario:") + key, model_value) &&
            std::fabs(model_value - it->second) < 1e-12)
            continue;
        mjsElement* el = mjs_findElement(b->spec, mjOBJ_GEOM, "cylinder");
        mjsBody* body = mjs_findBody(b->spec, "cylinder");
        if (el == nullptr || body == nullptr)
            return std::string(key) + ": the model has no geom and body named 'cylinder'";
        mjsGeom* g = mjs_asGeom(el);
        if (std::strcmp(key, "cylinder.diameter") == 0) g->size[0] = it->second / 2;
        else { g->size[1] = it->second / 2; body->pos[2] = it->second / 2; }
        b->sc.fixed.erase(it);
        changed = true;
    }
    return "";
}

double& mocap_value(Backend* b, int id, int k) { return b->d->mocap_pos[3 * id + k]; }

void mocap_set_angles(Backend* b, int id, const double abc[3])
{  // Z-Y-X Euler (a about Z, then b about Y, then c about X)
    double qa[4], qb[4], qc[4], t[4];
    const double z[3] = {0, 0, 1}, y[3] = {0, 1, 0}, x[3] = {1, 0, 0};
    mju_axisAngle2Quat(qa, z, abc[0]);
    mju_axisAngle2Quat(qb, y, abc[1]);
    mju_axisAngle2Quat(qc, x, abc[2]);
    mju_mulQuat(t, qa, qb);
    mju_mulQuat(b->d->mocap_quat + 4 * id, t, qc);
}

// What an actuator is commanded before the controller says: a position servo (affine bias,
// -kp) holds where it stands (its length, within its control range); any other, 0.
double initial_control(const mjModel* m, mjData* d, int id)
{
    if (m->actuator_biastype[id] != mjBIAS_AFFINE || m->actuator_biasprm[id * mjNBIAS + 1] == 0)
        return 0;
    mj_forward(m, d);
    double v = d->actuator_length[id];
    if (m->actuator_ctrllimited[id]) {
        v = std::fmax(v, m->actuator_ctrlrange[2 * id]);
        v = std::fmin(v, m->actuator_ctrlrange[2 * id + 1]);
    }
    return v;
}

std::string resolve(Backend* b)
{
    const mjModel* m = b->m;
    // Keys of channels unbound: every effector key, and the receptor keys given by name.
    for (const ChannelKeys& t : kChannelKeys) {
        for (const auto& kv : b->sc.*(t.table)) {
            bool found = false;
            if (t.receptor) {
                if (!b->sc.named.count(t.prefix + kv.first)) continue;  // the sim's: where bound
                for (const Receptor& r : b->receptors) found = found || r.channel == kv.first;
                if (!found)
                    return "scenario key " + std::string(t.prefix) + kv.first + " names channel '" +
                           kv.first + "', which no receptor binds";
            } else {
                for (const Effector& e : b->effectors) found = found || e.channel == kv.first;
                if (!found)
                    return "scenario key " + std::string(t.prefix) + kv.first + " names channel '" +
                           kv.first + "', which no effector binds";
            }
        }
    }
    auto value = [](const Table& t, const std::string& key, double otherwise) {
        const auto it = t.find(key);
        return it == t.end() ? otherwise : it->second;
    };
    for (Receptor& r : b->receptors) {
        r.sigma = value(b->sc.noise, r.channel, m->sensor_noise[r.sensor]);
        r.flip = value(b->sc.flip, r.channel, 0);
        r.dropout = value(b->sc.dropout, r.channel, 0);
        if (r.kind != RT_BOOL && r.flip > 0) {
            if (b->sc.named.count("flip." + r.channel))
                return "scenario key flip." + r.channel + ": receptor channel '" + r.channel +
                       "' is not bool (noise." + r.channel + " perturbs a number)";
            r.flip = 0;
        }
        std::uint64_t h = 1469598103934665603ull;  // FNV-1a of the channel: its own stream
        for (unsigned char c : r.channel) h = (h ^ c) * 1099511628211ull;
        r.rng = Rng(static_cast<std::uint64_t>(b->sc.seed) ^ h);
    }
    for (Effector& e : b->effectors) {
        e.slip = value(b->sc.slip, e.channel, 0);
        e.ripple = value(b->sc.ripple, e.channel, 0);
        e.ripple_freq = value(b->sc.ripple_freq, e.channel, 1);
        e.modulated = e.slip != 0 || e.ripple != 0;
    }
    // The outcome names: the scenario's, else the model's <text>, else grasped and missed.
    b->success_name = !b->sc.success_name.empty() ? b->sc.success_name : text_field(m, "outcome.success_name");
    b->failure_name = !b->sc.failure_name.empty() ? b->sc.failure_name : text_field(m, "outcome.failure_name");
    if (b->success_name.empty()) b->success_name = RT_OUTCOME_SUCCESS;
    if (b->failure_name.empty()) b->failure_name = RT_OUTCOME_FAILURE;
    for (const std::string* name : {&b->success_name, &b->failure_name}) {
        const std::string why = check_outcome_name(*name);
        if (!why.empty())
            return std::string(name == &b->success_name ? "outcome.success_name" : "outcome.failure_name") +
                   ": " + why;
    }
    if (b->success_name == b->failure_name)
        return "outcome.success_name and outcome.failure_name are both '" + b->success_name + "'";
    // Outcomes: the scenario's, else the model's <text name="outcome.impact|success">.
    const std::string impact = !b->sc.impact_text.empty() ? b->sc.impact_text : text_field(m, "outcome.impact");
    const std::string success = !b->sc.success_text.empty() ? b->sc.success_text : text_field(m, "outcome.success");
    b->impact_rule = ImpactRule();
    if (!impact.empty() && impact != "none") {
        std::string why = parse_impact(impact, b->impact_rule);
        if (!why.empty()) return "outcome.impact '" + impact + "': " + why;
        b->in_a.assign(m->ngeom, 0);
        b->in_b.assign(m->ngeom, 0);
        for (int pass = 0; pass < 2; pass++)
            for (const std::string& g : pass ? b->impact_rule.b : b->impact_rule.a) {
                const int id = mj_name2id(m, mjOBJ_GEOM, g.c_str());
                if (id < 0)
                    return "outcome.impact: the model has no geom '" + g + "' (geoms: " +
                           names_of(m, mjOBJ_GEOM, m->ngeom) + ")";
                (pass ? b->in_b : b->in_a)[id] = 1;
            }
        if (b->impact_rule.has_until) {
            bool found = false;
            for (const Effector& e : b->effectors) found = found || e.channel == b->impact_rule.until.lhs;
            if (!found) return "outcome.impact: 'until " + b->impact_rule.until.lhs + "' names no bound effector channel";
        }
    }
    b->has_success = false;
    if (!success.empty() && success != "none") {
        std::string why = parse_success(success, b->success);
        if (!why.empty()) return "outcome.success '" + success + "': " + why;
        const std::string body = b->success.lhs.substr(0, b->success.lhs.size() - 2);
        if (mj_name2id(m, mjOBJ_BODY, body.c_str()) < 0)
            return "outcome.success: the model has no body '" + body + "' (bodies: " +
                   names_of(m, mjOBJ_BODY, m->nbody) + ")";
        b->has_success = true;
    }
    return "";
}

int mj_start(void* impl, double* initial_outputs, char* err, std::size_t errlen)
try {
    Backend* b = backend(impl);
    bool changed = false;
    std::string why = apply_geometry(b, changed);
    if (why.empty() && changed) why = compile(b);
    if (why.empty()) why = check_substeps(b);
    if (why.empty()) why = resolve(b);
    if (!why.empty()) return fail(err, errlen, RT_ERR_USAGE, why);
    mjModel* m = b->m;
    mjData* d = b->d;
    mj_resetData(m, d);
    // Initial body positions (free joints): body.NAME.x|y|z, cylinder.x0/y.
    for (const auto& kv : b->sc.body) {
        const std::string name = kv.first.substr(0, kv.first.size() - 2);
        const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
        const int j = id < 0 ? -1 : m->body_jntadr[id];
        if (j < 0 || m->jnt_type[j] != mjJNT_FREE)
            return fail(err, errlen, RT_ERR_USAGE,
                        "body." + kv.first + ": the model has no free body '" + name + "'");
        d->qpos[m->jnt_qposadr[j] + (kv.first.back() - 'x')] = kv.second;
    }
    // Re-resolve ids (a recompile keeps names, not necessarily ids) and the initial values.
    for (Effector& e : b->effectors) {
        const std::string body = e.channel.substr(0, e.channel.rfind('.'));
        if (e.sink == Sink::Actuator) e.id = mj_name2id(m, mjOBJ_ACTUATOR, e.channel.c_str());
        else if (e.sink == Sink::Joint) e.id = mj_name2id(m, mjOBJ_JOINT, e.channel.c_str());
        else e.id = m->body_mocapid[mj_name2id(m, mjOBJ_BODY, body.c_str())];
        auto init = b->sc.init.find(e.channel);
        auto off = b->sc.offset.find(e.channel);
        const double offset = off != b->sc.offset.end() ? off->second : 0;
        double v = 0;
        if (e.sink == Sink::Actuator)
            v = init != b->sc.init.end() ? init->second : initial_control(m, d, e.id);
        else if (e.sink == Sink::Joint) {  // the true joint stands at the command + offset
            double& q = d->qpos[m->jnt_qposadr[e.id]];
            if (init != b->sc.init.end()) q = init->second + offset;
            v = q - offset;
            e.q = q;
        } else if (e.component < 3) {
            if (init != b->sc.init.end()) mocap_value(b, e.id, e.component) = init->second;
            v = mocap_value(b, e.id, e.component);
        } else {
            v = init != b->sc.init.end() ? init->second : 0;  // angles: from the identity
        }
        if (e.sink != Sink::Joint) e.q = v;
        e.v = 0;
        e.cmd = e.q;
        e.last = e.acc = v;
        if (e.sink == Sink::Actuator) d->ctrl[e.id] = v;
        initial_outputs[e.slot] = v;
    }
    mj_forward(m, d);
    b->max_cycles = reactc_world::periods_in(b->sc.max_time, b->period);
    b->closed = b->impact = b->judged = false;
    b->impact_cycle = -1;
    b->max_force = 0;
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
}


}  // namespace reactc_mujoco
