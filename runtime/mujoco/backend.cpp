// backend.cpp - a MuJoCo world as an rt_backend_ops_t (docs/mujoco.md): channels bound by
// name to the model's sensors, actuators, joints and mocap bodies; substeps; outcomes.
#include "rt_mujoco.h"

#include "rt_report.h"
#include "rt_value.h"

#include <mujoco/mujoco.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace reactc_mujoco {

namespace {

// ---------------------------------------------------------------------------------------
// Scenario: every key with its text as given (for the report), and the parsed values.

struct Condition {  // LHS OP VALUE, e.g. "gripper <= 0.042" or "cylinder.z > 0.055"
    std::string lhs;
    std::string op;
    double value = 0;
    bool holds(double x) const
    {
        if (op == "<") return x < value;
        if (op == "<=") return x <= value;
        if (op == ">") return x > value;
        return x >= value;
    }
};

struct ImpactRule {  // GEOMS with GEOMS above F [until CONDITION]
    bool declared = false;
    std::vector<std::string> a, b;
    double force = 0;
    bool has_until = false;
    Condition until;
};

struct Scenario {
    std::string name;
    double seed = 1;
    double max_time = 30;
    double settle = 0.5;      // s run on after a halt with the last command
    double timestep = 0;      // 0: the model's
    double vmax = 1, amax = 50;
    double calib_yaw = 0;
    std::map<std::string, double> init, offset, lo, hi;  // by effector channel component
    std::map<std::string, double> body;                  // "NAME.x" -> initial coordinate
    std::map<std::string, double> fixed;                 // keys the model fixes: checked
    std::string impact_text, success_text;               // "" : the model's <text>
    std::vector<std::pair<std::string, std::string>> given;  // key, value text, in order
};

// A reason is one line: MuJoCo's XML errors come over several, which are joined with "; ".
int fail(char* err, std::size_t errlen, int code, const std::string& why)
{
    std::string line;
    for (char c : why) {
        if (c == '\n' || c == '\r') {
            if (!line.empty() && line.back() == ':') line += ' ';
            else if (!line.empty() && line.back() != ' ') line += "; ";
        } else {
            line += c;
        }
    }
    while (!line.empty() && (line.back() == ' ' || line.back() == ';')) line.pop_back();
    if (errlen > 0)
        std::snprintf(err, errlen, "%s", line.c_str());
    return code;
}

bool parse_number(const std::string& text, double& out)
{
    if (text == "true") { out = 1; return true; }
    if (text == "false") { out = 0; return true; }
    if (text.empty()) return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text.c_str(), &end);
    return end != nullptr && *end == '\0' && !std::isnan(out);
}

std::vector<std::string> words(const std::string& text)
{
    std::istringstream in(text);
    std::vector<std::string> out;
    std::string w;
    while (in >> w)
        out.push_back(w);
    return out;
}

bool parse_condition(const std::vector<std::string>& w, std::size_t at, Condition& c)
{
    if (w.size() != at + 3) return false;
    const std::string& op = w[at + 1];
    if (op != "<" && op != "<=" && op != ">" && op != ">=") return false;
    c.lhs = w[at];
    c.op = op;
    return parse_number(w[at + 2], c.value);
}

// "finger_rear finger_front with cylinder above 0.5 until gripper <= 0.042"
std::string parse_impact(const std::string& text, ImpactRule& r)
{
    const std::vector<std::string> w = words(text);
    std::size_t i = 0;
    r = ImpactRule();
    for (; i < w.size() && w[i] != "with"; i++) r.a.push_back(w[i]);
    for (i++; i < w.size() && w[i] != "above"; i++) r.b.push_back(w[i]);
    if (r.a.empty() || r.b.empty() || i + 1 >= w.size() || !parse_number(w[i + 1], r.force) ||
        r.force < 0)
        return "expected 'GEOM... with GEOM... above FORCE [until CHANNEL OP VALUE]'";
    i += 2;
    if (i < w.size()) {
        if (w[i] != "until" || !parse_condition(w, i + 1, r.until))
            return "expected 'until CHANNEL OP VALUE' (OP one of < <= > >=) after the force";
        r.has_until = true;
    }
    r.declared = true;
    return "";
}

std::string parse_success(const std::string& text, Condition& c)
{
    const std::vector<std::string> w = words(text);
    if (!parse_condition(w, 0, c) || c.lhs.size() < 3 || c.lhs[c.lhs.size() - 2] != '.' ||
        std::strchr("xyz", c.lhs.back()) == nullptr)
        return "expected 'BODY.x|y|z OP VALUE' (OP one of < <= > >=)";
    return "";
}

bool starts(const std::string& s, const char* prefix, std::string& rest)
{
    const std::size_t n = std::strlen(prefix);
    if (s.compare(0, n, prefix) != 0 || s.size() == n) return false;
    rest = s.substr(n);
    return true;
}

// One key = value. The sim's conveyor keys that the cell maps are taken under their own names.
std::string set_key(Scenario& s, const std::string& key, const std::string& text)
{
    double v = 0;
    std::string rest;
    auto number = [&](double& slot, double min, bool open_min) -> std::string {
        if (!parse_number(text, v)) return "'" + text + "' is not a number";
        if (open_min ? !(v > min) : !(v >= min)) return "out of range";
        slot = v;
        return "";
    };
    std::string why;
    if (key == "sim.name") s.name = text;
    else if (key == "sim.seed") why = number(s.seed, 0, false);
    else if (key == "sim.max_time") why = number(s.max_time, 0, true);
    else if (key == "sim.settle") why = number(s.settle, 0, false);
    else if (key == "mujoco.timestep") why = number(s.timestep, 0, true);
    else if (key == "drive.vmax") why = number(s.vmax, 0, true);
    else if (key == "drive.amax") why = number(s.amax, 0, true);
    else if (key == "outcome.impact") {  // "none": no impact rule, whatever the model says
        ImpactRule r;
        why = text == "none" ? "" : parse_impact(text, r);
        s.impact_text = text;
    } else if (key == "outcome.success") {
        Condition c;
        why = text == "none" ? "" : parse_success(text, c);
        s.success_text = text;
    }
    else if (starts(key, "init.", rest)) why = number(s.init[rest], -INFINITY, false);
    else if (starts(key, "offset.", rest)) why = number(s.offset[rest], -INFINITY, false);
    else if (starts(key, "min.", rest)) why = number(s.lo[rest], -INFINITY, false);
    else if (starts(key, "max.", rest)) why = number(s.hi[rest], -INFINITY, false);
    else if (starts(key, "body.", rest)) {
        if (rest.size() < 3 || rest[rest.size() - 2] != '.' || !std::strchr("xyz", rest.back()))
            return "expected body.NAME.x, .y or .z";
        why = number(s.body[rest], -INFINITY, false);
    }
    // The sim's names for what the cell can set (runtime/sim/README.md).
    else if (key == "cylinder.x0") why = number(s.body["cylinder.x"], -INFINITY, false);
    else if (key == "cylinder.y") why = number(s.body["cylinder.y"], -INFINITY, false);
    else if (starts(key, "robot.init.", rest)) why = number(s.init["robot." + rest], -INFINITY, false);
    else if (key == "gripper.init") why = number(s.init["gripper"], 0, false);
    else if (key == "gripper.max_opening") why = number(s.hi["gripper"], 0, true);
    else if (key == "calib.dx") why = number(s.offset["robot.x"], -INFINITY, false);
    else if (key == "calib.dy") why = number(s.offset["robot.y"], -INFINITY, false);
    else if (key == "calib.dz") why = number(s.offset["robot.z"], -INFINITY, false);
    else if (key == "calib.yaw") why = number(s.calib_yaw, -INFINITY, false);
    else  // anything else must be one the model fixes: <numeric name="scenario:KEY">
        why = number(s.fixed[key], -INFINITY, false);
    if (!why.empty()) return why;
    for (auto& g : s.given)
        if (g.first == key) { g.second = text; return ""; }
    s.given.emplace_back(key, text);
    return "";
}

std::string trim(const std::string& s)
{
    const std::size_t a = s.find_first_not_of(" \t\r");
    if (a == std::string::npos) return "";
    return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

// The TOML subset the sim reads: key = number | true | false | "string" | 'string', # comments.
std::string load_scenario(Scenario& s, const char* path)
{
    std::ifstream in(path);
    if (!in) return std::string("cannot read scenario ") + path + ": " + std::strerror(errno);
    std::string line;
    std::map<std::string, int> seen;
    for (int n = 1; std::getline(in, line); n++) {
        std::string value, text;
        bool quoted = false;
        const std::size_t eq = line.find('=');
        const std::string where = std::string(path) + ":" + std::to_string(n) + ": ";
        std::string head = trim(line.substr(0, line.find('#')));
        if (head.empty()) continue;
        if (eq == std::string::npos) return where + "expected KEY = VALUE";
        std::string key = trim(line.substr(0, eq));
        std::string rhs = trim(line.substr(eq + 1));
        if (!rhs.empty() && (rhs[0] == '"' || rhs[0] == '\'')) {
            const std::size_t close = rhs.find(rhs[0], 1);
            if (close == std::string::npos) return where + "unterminated string";
            text = rhs.substr(1, close - 1);
            rhs = trim(rhs.substr(close + 1));
            if (!rhs.empty() && rhs[0] != '#') return where + "text after the string";
            quoted = true;
        } else {
            text = trim(rhs.substr(0, rhs.find('#')));
        }
        (void)quoted;
        std::string compact;
        for (char c : key) if (c != ' ' && c != '\t') compact += c;
        if (compact.empty()) return where + "expected KEY = VALUE";
        if (seen[compact]++) return where + "key '" + compact + "' given twice";
        std::string clean;
        for (char c : text) if (c != '_' || quoted) clean += c;
        const std::string why = set_key(s, compact, quoted ? text : clean);
        if (!why.empty()) return where + compact + ": " + why;
    }
    return "";
}

// ---------------------------------------------------------------------------------------
// The backend.

enum class Sink { Actuator, Joint, Mocap };

struct Receptor {
    std::string channel;
    std::size_t slot;
    rt_kind_t kind;
    int adr;           // into sensordata
    double threshold;  // bool: 0 <= v < threshold (a numeric threshold:NAME), else v >= 0.5
    bool has_threshold;
};

struct Effector {
    std::string channel;  // "robot.x" or "gripper"
    std::size_t slot;
    Sink sink;
    int id;         // actuator, joint or mocap body id
    int component;  // mocap: 0..5 (x y z a b c)
    double cmd;     // commanded (after offset and clamps)
    double q, v;    // a joint's or mocap component's driven position and speed
    double from;    // q at the start of the period
};

struct Backend {
    std::string model_path;
    mjSpec* spec = nullptr;
    mjModel* m = nullptr;
    mjData* d = nullptr;
    Scenario sc;
    double period = 0;
    int substeps = 0;
    long max_cycles = 0;
    std::vector<Receptor> receptors;
    std::vector<Effector> effectors;
    ImpactRule impact_rule;
    std::vector<char> in_a, in_b;  // per geom: in the impact rule's first / second set
    Condition success;
    bool has_success = false;
    bool closed = false;     // the impact rule's until condition has held
    bool impact = false;
    double impact_time = 0;
    long impact_cycle = -1;
    double max_force = 0;    // largest contact force between the sets seen before the close
    bool judged = false;
    long settled = 0;
    ~Backend()
    {
        if (d) mj_deleteData(d);
        if (m) mj_deleteModel(m);
        if (spec) mj_deleteSpec(spec);
    }
};

Backend* backend(void* impl) { return static_cast<Backend*>(impl); }

// MuJoCo's errors would exit the process: report them and exit 2 like any usage error.
void on_error(const char* msg)
{
    std::fprintf(stderr, "mujoco: error: %s\n", msg);
    std::exit(RT_EXIT_USAGE);
}
void on_warning(const char*) {}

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

bool numeric(const mjModel* m, const std::string& name, double& out)
{
    const int id = mj_name2id(m, mjOBJ_NUMERIC, name.c_str());
    if (id < 0 || m->numeric_size[id] < 1) return false;
    out = m->numeric_data[m->numeric_adr[id]];
    return true;
}

std::string text_field(const mjModel* m, const char* name)
{
    const int id = mj_name2id(m, mjOBJ_TEXT, name);
    return id < 0 ? "" : std::string(m->text_data + m->text_adr[id]);
}

std::string check_substeps(Backend* b)
{
    const double h = b->m->opt.timestep;
    const double ratio = b->period / h;
    const double n = std::round(ratio);
    if (n < 1 || std::fabs(ratio - n) > 1e-9 * n) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "the controller's period %g s is not a whole number of the model's "
                      "timestep %g s (%.6g substeps); use a timestep that divides it "
                      "(<option timestep=...> or --set mujoco.timestep=...)",
                      b->period, h, ratio);
        return text;
    }
    b->substeps = static_cast<int>(n);
    return "";
}

// Compile the spec into a model and data; "" or why not.
std::string compile(Backend* b)
{
    mjModel* m = mj_compile(b->spec, nullptr);
    if (m == nullptr) {
        const char* why = mjs_getError(b->spec);
        return std::string("model ") + b->model_path + ": " + (why && *why ? why : "does not compile");
    }
    if (b->d) mj_deleteData(b->d);
    if (b->m) mj_deleteModel(b->m);
    b->m = m;
    b->d = mj_makeData(m);
    if (b->d == nullptr) return "out of memory";
    if (b->sc.timestep > 0) b->m->opt.timestep = b->sc.timestep;
    return check_substeps(b);
}

int mj_open(void** impl, const rt_options_t* opt, char* err, std::size_t errlen)
try {
    *impl = nullptr;
    mju_user_error = on_error;
    mju_user_warning = on_warning;
    if (opt->model == nullptr)
        return fail(err, errlen, RT_ERR_USAGE,
                    "the mujoco backend needs --model F.xml (an MJCF model, e.g. "
                    "examples/conveyor/cell.xml)");
    if (opt->batch)
        return fail(err, errlen, RT_ERR_USAGE, "the mujoco backend does not run --batch yet");
    std::unique_ptr<Backend> b(new Backend());
    b->model_path = opt->model;
    b->period = opt->period;
    std::FILE* probe = std::fopen(opt->model, "r");
    if (probe == nullptr)
        return fail(err, errlen, RT_ERR_USAGE,
                    std::string("cannot read model ") + opt->model + ": " + std::strerror(errno));
    std::fclose(probe);
    char why[1024] = "";
    b->spec = mj_parseXML(opt->model, nullptr, why, sizeof why);
    if (b->spec == nullptr)
        return fail(err, errlen, RT_ERR_USAGE, std::string("model ") + opt->model + ": " +
                                                   (*why ? why : "not a valid MJCF file"));
    if (opt->scenario != nullptr) {
        const std::string bad = load_scenario(b->sc, opt->scenario);
        if (!bad.empty()) return fail(err, errlen, RT_ERR_INPUT, bad);
    }
    const std::string bad = compile(b.get());
    if (!bad.empty()) return fail(err, errlen, RT_ERR_USAGE, bad);
    *impl = b.release();
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
}

int mj_set(void* impl, const char* key, const char* value, char* err, std::size_t errlen)
try {
    Backend* b = backend(impl);
    const std::string why = set_key(b->sc, key, value);
    if (!why.empty()) return fail(err, errlen, RT_ERR_USAGE, std::string(key) + ": " + why);
    if (std::strcmp(key, "mujoco.timestep") == 0) {
        b->m->opt.timestep = b->sc.timestep;
        const std::string bad = check_substeps(b);
        if (!bad.empty()) return fail(err, errlen, RT_ERR_USAGE, bad);
    }
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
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
    b->receptors.push_back(r);
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_BIND, "out of memory");
}

const char* const kPose[6] = {"x", "y", "z", "a", "b", "c"};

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
    // Keys the model must fix (<numeric name="scenario:KEY">) and keys of channels unbound.
    for (const auto& f : b->sc.fixed) {
        double v;
        if (!numeric(m, "scenario:" + f.first, v))
            return ("unknown scenario key '" + f.first + "' (not a key of the mujoco backend, "
                       "and the model declares no <numeric name=\"scenario:" + f.first + "\">)");
        if (std::fabs(v - f.second) > 1e-12 * std::fmax(1.0, std::fabs(v))) {
            char text[512];
            std::snprintf(text, sizeof text, "scenario key %s = %.17g, but the model %s fixes it "
                          "at %.17g (edit the model to change it)", f.first.c_str(), f.second,
                          b->model_path.c_str(), v);
            return text;
        }
    }
    for (const auto* table : {&b->sc.init, &b->sc.offset, &b->sc.lo, &b->sc.hi})
        for (const auto& kv : *table) {
            bool found = false;
            for (const Effector& e : b->effectors) found = found || e.channel == kv.first;
            if (!found) return "scenario key names channel '" + kv.first + "', which no effector binds";
        }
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
        if (e.sink == Sink::Actuator) d->ctrl[e.id] = v;
        initial_outputs[e.slot] = v;
    }
    mj_forward(m, d);
    b->max_cycles = static_cast<long>(std::ceil(b->sc.max_time / b->period - 1e-9));
    b->closed = b->impact = b->judged = false;
    b->impact_cycle = -1;
    b->max_force = 0;
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
}

int mj_read(void* impl, long cycle, double, double* inputs, char*, std::size_t)
{
    Backend* b = backend(impl);
    if (cycle >= b->max_cycles) return RT_END;
    const mjtNum* s = b->d->sensordata;
    for (const Receptor& r : b->receptors) {
        const double v = s[r.adr];
        if (r.kind == RT_BOOL)
            inputs[r.slot] = (r.has_threshold ? (v >= 0 && v < r.threshold) : v >= 0.5) ? 1.0 : 0.0;
        else if (r.kind == RT_INT)
            inputs[r.slot] = std::round(v);
        else
            inputs[r.slot] = v;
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
        if (cycle >= 0) check_impact(b, cycle, t);
    }
    mj_forward(m, d);  // sensors of the state the next period reads
}

int mj_write(void* impl, long cycle, double t, const double* outputs, char*, std::size_t)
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
    return RT_OK;
}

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
        if (std::strcmp(halt, "none") != 0 && b->sc.settle > 0) {
            const long n = static_cast<long>(std::ceil(b->sc.settle / b->period - 1e-9));
            for (long i = 0; i < n; i++) advance(b, -1, 0);
            b->settled = n;
        }
    }
    const bool grasped = b->has_success && b->success.holds(body_coordinate(b, b->success.lhs));
    if (b->impact) *outcome = "impact";
    else if (std::strcmp(halt, "error") == 0) *outcome = "halted_error";
    else if (std::strcmp(halt, "fault") == 0) *outcome = "fault";
    else if (std::strcmp(halt, "ok") != 0) *outcome = "timeout";
    else *outcome = !b->has_success ? "halted_ok" : grasped ? "grasped" : "missed";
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
    if (b->has_success)
        std::fprintf(f, "  \"grasped\": %s,\n", grasped ? "true" : "false");
    std::fprintf(f, "  \"halt\": \"%s\",\n  \"cycles\": %ld,\n", halt, cycles);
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

void mj_close(void* impl) { delete backend(impl); }

constexpr rt_backend_ops_t make_ops()
{
    rt_backend_ops_t ops{};
    ops.name = "mujoco";
    ops.open = mj_open;
    ops.set = mj_set;
    ops.bind_receptor = mj_bind_receptor;
    ops.bind_effector = mj_bind_effector;
    ops.start = mj_start;
    ops.read = mj_read;
    ops.write = mj_write;
    ops.report = mj_report;
    ops.result = mj_result;
    ops.settings = nullptr;
    ops.close = mj_close;
    ops.finish = nullptr;
    return ops;
}

}  // namespace

}  // namespace reactc_mujoco

extern "C" const rt_backend_ops_t rt_backend_mujoco = reactc_mujoco::make_ops();
