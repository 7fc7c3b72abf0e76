// judging.cpp - how a MuJoCo run ended: its outcome, the --report JSON, --results, and the
// --settings table of every key the backend takes for the model.
#include "backend.hpp"

namespace reactc_mujoco {

double body_coordinate(const Backend* b, const std::string& lhs)
{
    const std::string body = lhs.substr(0, lhs.size() - 2);
    const int id = mj_name2id(b->m, mjOBJ_BODY, body.c_str());
    return b->d->xpos[3 * id + (lhs.back() - 'x')];
}

const char* judge(Backend* b, rt_status_t status, int ran_out, const char** outcome)
{
    const char* halt = rt_report_halt(ran_out ? RT_RUNNING : status);
    if (!b->judged) {
        b->judged = true;
        b->settled = 0;
        if (std::strcmp(halt, RT_HALT_WORD_NONE) != 0 && b->sc.settle > 0) {
            const long n = reactc_world::periods_in(b->sc.settle, b->period);
            long i = 0;
            for (; i < n && b->fault.empty(); i++) advance(b, -1, 0);
            b->settled = i;
        }
    }
    const bool grasped = b->has_success && b->success.holds(body_coordinate(b, b->success.lhs));
    if (!b->fault.empty()) *outcome = RT_OUTCOME_BACKEND_FAULT;
    else if (b->impact) *outcome = RT_OUTCOME_IMPACT;
    else if (std::strcmp(halt, RT_HALT_WORD_HALT_ERROR) == 0) *outcome = RT_OUTCOME_HALT_ERROR;
    else if (std::strcmp(halt, RT_HALT_WORD_FAULT) == 0) *outcome = RT_OUTCOME_FAULT;
    else if (std::strcmp(halt, RT_HALT_WORD_HALT_OK) != 0) *outcome = RT_OUTCOME_TIMEOUT;
    else *outcome = !b->has_success ? RT_OUTCOME_HALT_OK : grasped ? b->success_name.c_str() : b->failure_name.c_str();
    return halt;
}

int mj_result(void* impl, rt_status_t status, int ran_out, long, rt_result_t* out)
{
    Backend* b = backend(impl);
    judge(b, status, ran_out, &out->outcome);
    out->impact = b->impact_rule.declared ? (b->impact ? 1 : 0) : -1;
    out->impact_time = b->impact ? b->impact_time : std::nan("");
    out->settle_periods = b->settled;
    return RT_OK;
}

int mj_report(void* impl, FILE* f, rt_status_t status, int ran_out, long cycles)
{
    Backend* b = backend(impl);
    const char* outcome = nullptr;
    const char* halt = judge(b, status, ran_out, &outcome);
    const bool grasped = b->has_success && b->success.holds(body_coordinate(b, b->success.lhs));
    std::fprintf(f, "{\n  \"backend\": \"mujoco\",\n  \"outcome\": \"%s\",\n", outcome);
    if (b->impact_rule.declared)
        std::fprintf(f, "  \"impact\": %s,\n", b->impact ? "true" : "false");
    if (b->has_success) {  // named after the success outcome: grasped: true, reached: true
        std::fputs("  ", f);
        rt_report_json_string(f, b->success_name.c_str());
        std::fprintf(f, ": %s,\n", grasped ? "true" : "false");
    }
    std::fprintf(f, "  \"halt\": \"%s\",\n  \"cycles\": %ld,\n", halt, cycles);
    if (!b->fault.empty()) {  // the warning that ended the run, in MuJoCo's words
        std::fputs("  \"backend_fault\": ", f);
        rt_report_json_string(f, b->fault.c_str());
        std::fputs(",\n", f);
    }
    if (b->impact) {
        std::fputs("  \"impact_time\": ", f);
        rt_report_json_number(f, b->impact_time);
        std::fprintf(f, ",\n  \"impact_cycle\": %ld,\n", b->impact_cycle);
    } else {
        std::fputs("  \"impact_time\": null,\n  \"impact_cycle\": null,\n", f);
    }
    std::fprintf(f, "  \"settle_periods\": %ld,\n  \"model\": ", b->settled);
    rt_report_json_string(f, b->model_path.c_str());
    std::fputs(",\n  \"timestep\": ", f);
    rt_report_json_number(f, b->m->opt.timestep);
    std::fprintf(f, ",\n  \"substeps\": %d,\n  \"max_contact_force\": ", b->substeps);
    rt_report_json_number(f, b->max_force);
    std::fputs(",\n  \"final\": {", f);
    const char* sep = "";
    if (b->has_success) {
        const std::string body = b->success.lhs.substr(0, b->success.lhs.size() - 2);
        std::fputs("\"", f);
        std::fputs(body.c_str(), f);
        std::fputs("\": ", f);
        for (int k = 0; k < 3; k++) {
            std::fputs(k ? ", " : "[", f);
            rt_report_json_number(f, body_coordinate(b, body + "." + static_cast<char>('x' + k)));
        }
        std::fputs("]", f);
        sep = ", ";
    }
    for (const Effector& e : b->effectors) {
        std::fprintf(f, "%s", sep);
        rt_report_json_string(f, e.channel.c_str());
        std::fputs(": ", f);
        rt_report_json_number(f, e.sink == Sink::Actuator ? b->d->ctrl[e.id] : e.q);
        sep = ", ";
    }
    std::fputs("},\n  \"scenario\": {", f);
    sep = "";
    for (const auto& g : b->sc.given) {
        std::fprintf(f, "%s\n    ", sep);
        rt_report_json_string(f, g.first.c_str());
        std::fputs(": ", f);
        rt_report_json_string(f, g.second.c_str());
        sep = ",";
    }
    std::fputs(b->sc.given.empty() ? "}\n}\n" : "\n  }\n}\n", f);
    return std::ferror(f) ? RT_ERR_USAGE : RT_OK;
}

// What the model lets an effector component bind to, by channel name, with its initial value
// (as bind_one looks: an actuator, else a slide or hinge joint, else a mocap body's x .. c).
std::vector<std::pair<std::string, double>> effector_targets(Backend* b)
{
    const mjModel* m = b->m;
    std::vector<std::pair<std::string, double>> out;
    std::set<std::string> seen;
    auto add = [&](const std::string& name, double v) {
        if (!name.empty() && seen.insert(name).second) out.emplace_back(name, v);
    };
    for (int i = 0; i < m->nu; i++) {
        const char* name = mj_id2name(m, mjOBJ_ACTUATOR, i);
        if (name != nullptr) add(name, initial_control(m, b->d, i));
    }
    for (int j = 0; j < m->njnt; j++) {
        const char* name = mj_id2name(m, mjOBJ_JOINT, j);
        if (name != nullptr && driven_joint(m, j)) add(name, m->qpos0[m->jnt_qposadr[j]]);
    }
    for (int i = 0; i < m->nbody; i++) {
        const char* name = mj_id2name(m, mjOBJ_BODY, i);
        if (name == nullptr || !mocap_body(m, i)) continue;
        for (int k = 0; k < 6; k++)
            add(std::string(name) + "." + kPose[k], k < 3 ? m->body_pos[3 * i + k] : 0.0);
    }
    return out;
}

// The receptor channels the model's sensors offer ("name", or "name[i]" of a sensor with
// several components), each with the sensor's MJCF noise.
std::vector<std::pair<std::string, double>> receptor_targets(const mjModel* m)
{
    std::vector<std::pair<std::string, double>> out;
    for (int i = 0; i < m->nsensor; i++) {
        const char* name = mj_id2name(m, mjOBJ_SENSOR, i);
        if (name == nullptr || !*name) continue;
        if (m->sensor_dim[i] == 1) out.emplace_back(name, m->sensor_noise[i]);
        else
            for (int k = 0; k < m->sensor_dim[i]; k++)
                out.emplace_back(std::string(name) + "[" + std::to_string(k) + "]", m->sensor_noise[i]);
    }
    return out;
}

// The free bodies' initial coordinates: "NAME.x" -> value.
std::vector<std::pair<std::string, double>> body_targets(const mjModel* m)
{
    std::vector<std::pair<std::string, double>> out;
    for (int i = 0; i < m->nbody; i++) {
        const char* name = mj_id2name(m, mjOBJ_BODY, i);
        const int j = m->body_jntadr[i];
        if (name == nullptr || !*name || j < 0 || m->jnt_type[j] != mjJNT_FREE) continue;
        for (int k = 0; k < 3; k++)
            out.emplace_back(std::string(name) + "." + static_cast<char>('x' + k), m->qpos0[m->jnt_qposadr[j] + k]);
    }
    return out;
}

double channel_default(const ChannelKeys& t, double initial)
{
    if (t.table == &Scenario::init || t.table == &Scenario::noise) return initial;
    if (t.table == &Scenario::lo) return -kInf;
    if (t.table == &Scenario::hi) return kInf;
    if (t.table == &Scenario::ripple_freq) return 1;
    return 0;
}

double lookup(const Table& t, const std::string& key, double otherwise)
{
    const auto it = t.find(key);
    return it == t.end() ? otherwise : it->second;
}

// Every key the backend takes for this model, with its value once --scenario and --set are
// applied: its own keys, the sim's keys the model has the names for, the keys the model fixes,
// then the keys of each effector component, receptor channel and free body it could bind.
int mj_settings(void* impl, std::FILE* f)
try {
    Backend* b = backend(impl);
    const mjModel* m = b->m;
    const Scenario& s = b->sc;
    const auto effectors = effector_targets(b);
    const auto receptors = receptor_targets(m);
    const auto bodies = body_targets(m);
    auto has = [](const std::vector<std::pair<std::string, double>>& v, const std::string& name,
                  double* value) {
        for (const auto& kv : v)
            if (kv.first == name) { if (value) *value = kv.second; return true; }
        return false;
    };
    reactc_world::SettingsWriter w(f);
    w.text("sim.name", s.name, "-", "a label copied to the report");
    w.number("sim.seed", "int", s.seed, 1, 0, kSeedLimit, "-", "seed of the sensor noise's streams");
    w.number("sim.max_time", "real", s.max_time, 30, 0, 1e9, "s",
             "simulated time after which read returns RT_END (exit 4)");
    w.number("sim.settle", "real", s.settle, 0.5, 0, 1e9, "s",
             "run on after a halt with the last command, before the outcome is judged");
    w.number("mujoco.timestep", "real", m->opt.timestep, b->model_timestep, 0, kInf, "s", "MuJoCo's timestep; it must divide the controller's period");
    w.number("drive.vmax", "real", s.vmax, 1, 0, kInf, "m/s", "speed limit of driven joints and mocap bodies");
    w.number("drive.amax", "real", s.amax, 50, 0, kInf, "m/s^2",
             "acceleration limit of driven joints and mocap bodies");
    const std::pair<const char*, const std::string*> texts[] = {
        {"outcome.impact", &s.impact_text}, {"outcome.success", &s.success_text},
        {"outcome.success_name", &s.success_name}, {"outcome.failure_name", &s.failure_name}};
    for (const auto& t : texts) {
        std::string value = !t.second->empty() ? *t.second : text_field(m, t.first);
        if (value.empty() && t.second == &s.success_name) value = RT_OUTCOME_SUCCESS;
        if (value.empty() && t.second == &s.failure_name) value = RT_OUTCOME_FAILURE;
        w.text(t.first, value, "-", "docs/mujoco.md, Outcomes (default: the model's <text name=\"" +
                                   std::string(t.first) + "\">)");
    }
    for (const Alias& a : kAliases) {
        double initial = 0;
        if (a.target == Target::Body) {
            if (!has(bodies, a.names[0], &initial)) continue;
            w.number(a.key, "real", lookup(s.body, a.names[0], initial), initial, a.lo, a.hi, a.unit,
                     std::string("the sim's key: ") + a.meaning);
            continue;
        }
        if (a.target == Target::Yaw) {
            if (!has(effectors, a.names[0], nullptr) || !has(effectors, a.names[1], nullptr)) continue;
            w.number(a.key, "real", s.calib_yaw, 0, a.lo, a.hi, a.unit, std::string("the sim's key: ") + a.meaning);
            continue;
        }
        const ChannelKeys* t = nullptr;
        for (const ChannelKeys& c : kChannelKeys)
            if (c.table == a.table) t = &c;
        const bool of_receptor = t->receptor;
        int present = -1;  // the first of its channels that the model has
        for (int k = 0; k < 2 && present < 0; k++)
            if (a.names[k] != nullptr && has(of_receptor ? receptors : effectors, a.names[k], &initial))
                present = k;
        if (present < 0) continue;
        const double def = channel_default(*t, initial);
        w.number(a.key, "real", lookup(s.*(a.table), a.names[present], def), def, a.lo, a.hi, a.unit,
                 std::string("the sim's key: ") + a.meaning);
    }
    for (const char* key : kGeometryKeys) {
        double fixed = 0;
        if (mj_name2id(m, mjOBJ_GEOM, "cylinder") < 0 || !numeric(m, std::string("scenario:") + key, fixed))
            continue;
        w.number(key, "real", lookup(s.fixed, key, fixed), fixed, 1e-4, 1, "m",
                 "the sim's key: the cylinder geom's size, set in the model before it compiles");
    }
    for (int i = 0; i < m->nnumeric; i++) {  // the keys the model fixes: one value each
        const char* name = mj_id2name(m, mjOBJ_NUMERIC, i);
        std::string key;
        if (name == nullptr || !starts(name, "scenario:", key) || m->numeric_size[i] < 1) continue;
        if (key == kGeometryKeys[0] || key == kGeometryKeys[1] || alias_of(key) != nullptr) continue;
        const double v = m->numeric_data[m->numeric_adr[i]];
        w.number(key, "real", v, v, v, v, "-", "fixed by the model (<numeric name=\"scenario:" + key + "\">)");
    }
    for (const ChannelKeys& t : kChannelKeys)
        for (const auto& target : t.receptor ? receptors : effectors) {
            const double def = channel_default(t, target.second);
            w.number(t.prefix + target.first, "real", lookup(s.*(t.table), target.first, def), def, t.lo,
                     t.hi, t.unit, t.meaning);
        }
    for (const auto& body : bodies)
        w.number("body." + body.first, "real", lookup(s.body, body.first, body.second), body.second, -kInf,
                 kInf, "m", "initial coordinate of the free body");
    return w.close();
} catch (const std::bad_alloc&) {
    return RT_ERR_USAGE;
}


}  // namespace reactc_mujoco
