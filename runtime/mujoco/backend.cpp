// backend.cpp - a MuJoCo world as an rt_backend_ops_t (docs/mujoco.md): channels bound by
// name to the model's sensors, actuators, joints and mocap bodies; substeps; sensor noise
// from a seeded source; outcomes; the --settings table for --batch and reactc sweep.
#include "rt_mujoco.h"

#include "rt_report.h"
#include "rt_value.h"

#include "../sim/rng.hpp"  // the sim's seeded source (splitmix64), one stream per receptor

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <new>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace reactc_mujoco {

namespace {

using reactc_sim::Rng;

const double kInf = INFINITY;
const double kTwoPi = 6.28318530717958647692;
const double kSeedLimit = 9007199254740992.0;  // 2^53: every integer seed is exact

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

using Table = std::map<std::string, double>;

struct Scenario {
    std::string name;
    double seed = 1;
    double max_time = 30;
    double settle = 0.5;      // s run on after a halt with the last command
    double timestep = 0;      // 0: the model's
    double vmax = 1, amax = 50;
    double calib_yaw = 0;
    Table init, offset, lo, hi, slip, ripple, ripple_freq;  // by effector channel component
    Table noise, flip, dropout;                             // by receptor channel
    std::set<std::string> named;  // receptor keys given by their own name: the channel must be bound
    Table body;                   // "NAME.x" -> initial coordinate
    Table fixed;                  // keys the model fixes (checked when set) and the cylinder's size
    std::string impact_text, success_text;    // "": the model's <text>
    std::string success_name, failure_name;   // "": the model's <text>, else grasped / missed
    std::vector<std::pair<std::string, std::string>> given;  // key, value text, in order
};

// The keys of one effector component or receptor channel CH: PREFIX + CH.
struct ChannelKeys {
    const char* prefix;
    Table Scenario::*table;
    bool receptor;  // of a receptor channel (else of an effector component)
    double lo, hi;  // the range a value must lie in
    const char* unit;
    const char* meaning;
};

const ChannelKeys kChannelKeys[] = {
    {"init.", &Scenario::init, false, -kInf, kInf, "-",
     "initial value of the effector component (default: the model's)"},
    {"offset.", &Scenario::offset, false, -kInf, kInf, "-",
     "added to the command: the true pose is command + offset (a calibration error)"},
    {"min.", &Scenario::lo, false, -kInf, kInf, "-", "the command is clamped to at least this"},
    {"max.", &Scenario::hi, false, -kInf, kInf, "-", "the command is clamped to at most this"},
    {"slip.", &Scenario::slip, false, 0, 1, "-", "fraction of each commanded increment lost"},
    {"ripple.", &Scenario::ripple, false, 0, 1, "-",
     "relative ripple of each increment: x (1 + ripple sin(2 pi f t))"},
    {"ripple_freq.", &Scenario::ripple_freq, false, 0, kInf, "Hz", "the ripple's frequency f"},
    {"noise.", &Scenario::noise, true, 0, kInf, "sensor unit",
     "standard deviation of Gaussian noise on the sensor value (default: the MJCF noise attribute)"},
    {"flip.", &Scenario::flip, true, 0, 1, "1/period", "probability that a bool reading flips"},
    {"dropout.", &Scenario::dropout, true, 0, 1, "1/period",
     "probability that a reading is lost: a true bool reads false, a number reads -1"},
};

// The sim's keys (runtime/sim/README.md) that a model with the cell's names takes, and the
// backend's keys each one sets. A `soft` one sets receptors only where they are bound (the
// sim draws noise only for what the controller reads); the others name effector channels,
// which must be bound.
enum class Target { Body, Channel, Yaw };
struct Alias {
    const char* key;
    Target target;
    Table Scenario::*table;
    const char* names[2];  // channels (Body: "NAME.x"); the second may be nullptr
    bool soft;
    double lo, hi;
    const char* unit;
    const char* meaning;
};

const Alias kAliases[] = {
    {"cylinder.x0", Target::Body, &Scenario::body, {"cylinder.x", nullptr}, false, -kInf, kInf, "m",
     "initial x of the free body cylinder (body.cylinder.x)"},
    {"cylinder.y", Target::Body, &Scenario::body, {"cylinder.y", nullptr}, false, -kInf, kInf, "m",
     "initial y of the free body cylinder (body.cylinder.y)"},
    {"robot.init.x", Target::Channel, &Scenario::init, {"robot.x", nullptr}, false, -kInf, kInf, "m", "init.robot.x"},
    {"robot.init.y", Target::Channel, &Scenario::init, {"robot.y", nullptr}, false, -kInf, kInf, "m", "init.robot.y"},
    {"robot.init.z", Target::Channel, &Scenario::init, {"robot.z", nullptr}, false, -kInf, kInf, "m", "init.robot.z"},
    {"robot.init.a", Target::Channel, &Scenario::init, {"robot.a", nullptr}, false, -kInf, kInf, "rad", "init.robot.a"},
    {"robot.init.b", Target::Channel, &Scenario::init, {"robot.b", nullptr}, false, -kInf, kInf, "rad", "init.robot.b"},
    {"robot.init.c", Target::Channel, &Scenario::init, {"robot.c", nullptr}, false, -kInf, kInf, "rad", "init.robot.c"},
    {"gripper.init", Target::Channel, &Scenario::init, {"gripper", nullptr}, false, 0, kInf, "m", "init.gripper"},
    {"gripper.max_opening", Target::Channel, &Scenario::hi, {"gripper", nullptr}, false, 0, kInf, "m", "max.gripper"},
    {"calib.dx", Target::Channel, &Scenario::offset, {"robot.x", nullptr}, false, -kInf, kInf, "m", "offset.robot.x"},
    {"calib.dy", Target::Channel, &Scenario::offset, {"robot.y", nullptr}, false, -kInf, kInf, "m", "offset.robot.y"},
    {"calib.dz", Target::Channel, &Scenario::offset, {"robot.z", nullptr}, false, -kInf, kInf, "m", "offset.robot.z"},
    {"calib.yaw", Target::Yaw, nullptr, {"robot.x", "robot.y"}, false, -kInf, kInf, "rad",
     "the commanded (x, y) is turned by this about Z through the origin, and robot.a by it"},
    {"barrier.noise", Target::Channel, &Scenario::flip, {"G1", "G2"}, true, 0, 1, "1/period", "flip.G1 and flip.G2"},
    {"barrier.dropout", Target::Channel, &Scenario::dropout, {"G1", "G2"}, true, 0, 1, "1/period",
     "dropout.G1 and dropout.G2"},
    {"gripper.sensor_noise", Target::Channel, &Scenario::flip, {"G3", "G4"}, true, 0, 1, "1/period",
     "flip.G3 and flip.G4"},
    {"gripper.sensor_dropout", Target::Channel, &Scenario::dropout, {"G3", "G4"}, true, 0, 1, "1/period",
     "dropout.G3 and dropout.G4"},
    {"gripper.distance_noise", Target::Channel, &Scenario::noise, {"D3", "D4"}, true, 0, kInf, "m",
     "noise.D3 and noise.D4"},
    {"gripper.distance_dropout", Target::Channel, &Scenario::dropout, {"D3", "D4"}, true, 0, 1, "1/period",
     "dropout.D3 and dropout.D4"},
    {"conveyor.slip", Target::Channel, &Scenario::slip, {"conveyor", nullptr}, false, 0, 1, "-", "slip.conveyor"},
    {"conveyor.ripple", Target::Channel, &Scenario::ripple, {"conveyor", nullptr}, false, 0, 1, "-",
     "ripple.conveyor"},
    {"conveyor.ripple_freq", Target::Channel, &Scenario::ripple_freq, {"conveyor", nullptr}, false, 0, kInf,
     "Hz", "ripple_freq.conveyor"},
};

// The sim's cylinder size: resized in the model's spec before it compiles (apply_geometry).
const char* const kGeometryKeys[] = {"cylinder.diameter", "cylinder.height"};

// Outcomes the backend reports whatever the model: a success or failure name may not be one.
const char* const kReservedOutcomes[] = {RT_RESERVED_OUTCOMES};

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

// A finite number, or true (1) / false (0).
bool parse_number(const std::string& text, double& out)
{
    if (text == "true") { out = 1; return true; }
    if (text == "false") { out = 0; return true; }
    if (text.empty()) return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text.c_str(), &end);
    return end != nullptr && *end == '\0' && std::isfinite(out);
}

std::string number_text(double v)
{
    char text[64];
    std::snprintf(text, sizeof text, "%.17g", v);
    for (int digits = 1; digits < 17; digits++) {  // the shortest text that reads back as v
        char shorter[64];
        std::snprintf(shorter, sizeof shorter, "%.*g", digits, v);
        if (std::strtod(shorter, nullptr) == v) return shorter;
    }
    return text;
}

// "" or why text is not a number in [lo, hi] (lo excluded when open_lo).
std::string parse_in(const std::string& text, double lo, double hi, bool open_lo, double& out)
{
    double v = 0;
    if (!parse_number(text, v)) return "'" + text + "' is not a finite number";
    const bool low_ok = open_lo ? v > lo : v >= lo;
    if (!low_ok || !(v <= hi)) {
        std::string range;
        if (hi == kInf) range = std::string(open_lo ? "> " : ">= ") + number_text(lo);
        else range = std::string("in ") + (open_lo ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
        return text + " is out of range: it must be " + range;
    }
    out = v;
    return "";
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

// "" or why `name` cannot name the success or failure outcome.
std::string check_outcome_name(const std::string& name)
{
    bool word = !name.empty() && name[0] >= 'a' && name[0] <= 'z';
    for (char c : name)
        word = word && ((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_');
    if (!word)
        return "'" + name + "' is not an outcome name (lower-case letters, digits and _, from a letter)";
    for (const char* reserved : kReservedOutcomes)
        if (name == reserved) return "'" + name + "' is an outcome the backend reports on its own";
    return "";
}

bool starts(const std::string& s, const char* prefix, std::string& rest)
{
    const std::size_t n = std::strlen(prefix);
    if (s.compare(0, n, prefix) != 0 || s.size() == n) return false;
    rest = s.substr(n);
    return true;
}

const ChannelKeys* channel_keys(const std::string& key, std::string& channel)
{
    for (const ChannelKeys& t : kChannelKeys)
        if (starts(key, t.prefix, channel)) return &t;
    return nullptr;
}

const Alias* alias_of(const std::string& key)
{
    for (const Alias& a : kAliases)
        if (key == a.key) return &a;
    return nullptr;
}

bool numeric(const mjModel* m, const std::string& name, double& out)
{
    const int id = mj_name2id(m, mjOBJ_NUMERIC, name.c_str());
    if (id < 0 || m->numeric_size[id] < 1) return false;
    out = m->numeric_data[m->numeric_adr[id]];
    return true;
}

// Any other key must be one the model fixes, <numeric name="scenario:KEY" data="V"/>, given V.
std::string check_fixed(const mjModel* m, const std::string& model_path, const std::string& key, double v)
{
    double fixed = 0;
    if (!numeric(m, "scenario:" + key, fixed))
        return "unknown scenario key '" + key + "' (not a key of the mujoco backend, and the model " +
               model_path + " declares no <numeric name=\"scenario:" + key + "\">)";
    if (std::fabs(v - fixed) > 1e-12 * std::fmax(1.0, std::fabs(fixed))) {
        char text[512];
        std::snprintf(text, sizeof text, "scenario key %s = %.17g, but the model %s fixes it at %.17g "
                      "(edit the model to change it)", key.c_str(), v, model_path.c_str(), fixed);
        return text;
    }
    return "";
}

// One key = value, checked against the model m. The sim's conveyor keys that a model with the
// cell's names takes are set under their own names too (kAliases).
std::string set_key(Scenario& s, const std::string& key, const std::string& text, const mjModel* m,
                    const std::string& model_path)
{
    std::string why, rest;
    double v = 0;
    auto number = [&](double lo, double hi, bool open_lo) {
        why = parse_in(text, lo, hi, open_lo, v);
        return why.empty();
    };
    const ChannelKeys* table = channel_keys(key, rest);
    const Alias* alias = alias_of(key);
    if (key == "sim.name") s.name = text;
    else if (key == "sim.seed") {
        if (number(0, kSeedLimit, false) && v != std::floor(v)) why = text + " is not an integer";
        else if (why.empty()) s.seed = v;
    }
    else if (key == "sim.max_time") { if (number(0, 1e9, true)) s.max_time = v; }
    else if (key == "sim.settle") { if (number(0, 1e9, false)) s.settle = v; }
    else if (key == "mujoco.timestep") { if (number(0, kInf, true)) s.timestep = v; }
    else if (key == "drive.vmax") { if (number(0, kInf, true)) s.vmax = v; }
    else if (key == "drive.amax") { if (number(0, kInf, true)) s.amax = v; }
    else if (key == "outcome.impact") {  // "none": no impact rule, whatever the model says
        ImpactRule r;
        why = text == "none" ? "" : parse_impact(text, r);
        s.impact_text = text;
    } else if (key == "outcome.success") {
        Condition c;
        why = text == "none" ? "" : parse_success(text, c);
        s.success_text = text;
    } else if (key == "outcome.success_name" || key == "outcome.failure_name") {
        why = check_outcome_name(text);
        (key == "outcome.success_name" ? s.success_name : s.failure_name) = text;
    } else if (table != nullptr) {
        if (number(table->lo, table->hi, false)) {
            (s.*(table->table))[rest] = v;
            if (table->receptor) s.named.insert(key);
        }
    } else if (starts(key, "body.", rest)) {
        if (rest.size() < 3 || rest[rest.size() - 2] != '.' || !std::strchr("xyz", rest.back()))
            return "expected body.NAME.x, .y or .z";
        if (number(-kInf, kInf, false)) s.body[rest] = v;
    } else if (alias != nullptr) {
        if (number(alias->lo, alias->hi, false)) {
            if (alias->target == Target::Yaw) s.calib_yaw = v;
            else
                for (const char* name : alias->names)
                    if (name != nullptr) (s.*(alias->table))[name] = v;
        }
    } else if (key == kGeometryKeys[0] || key == kGeometryKeys[1]) {
        if (number(1e-4, 1, false)) s.fixed[key] = v;
    } else if (number(-kInf, kInf, false)) {
        why = check_fixed(m, model_path, key, v);
        if (why.empty()) s.fixed[key] = v;
    }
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
std::string load_scenario(Scenario& s, const char* path, const mjModel* m, const std::string& model_path)
{
    std::ifstream in(path);
    if (!in) return std::string("cannot read scenario ") + path + ": " + std::strerror(errno);
    std::string line;
    std::map<std::string, int> seen;
    for (int n = 1; std::getline(in, line); n++) {
        std::string text;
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
        std::string compact;
        for (char c : key) if (c != ' ' && c != '\t') compact += c;
        if (compact.empty()) return where + "expected KEY = VALUE";
        if (seen[compact]++) return where + "key '" + compact + "' given twice";
        std::string clean;
        for (char c : text) if (c != '_' || quoted) clean += c;
        const std::string why = set_key(s, compact, quoted ? text : clean, m, model_path);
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
    int sensor;        // the sensor's id
    bool rangefinder;  // reads -1 when its ray hits nothing: no noise is added to that
    double cutoff;     // a rangefinder's reach (0: none); a noisy reading stays within it
    double sigma;      // Gaussian noise, flip and dropout (resolved at start)
    double flip, dropout;
    Rng rng;           // this channel's own stream: seeded by sim.seed and the channel's name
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
    bool modulated; // slip or ripple: the command moves by its increments, scaled
    double slip, ripple, ripple_freq;
    double last;    // the last command (after clamps), before the offset
    double acc;     // the commands' scaled increments, summed from the initial value
};

struct Backend {
    std::string model_path;
    mjSpec* spec = nullptr;
    mjModel* m = nullptr;
    mjData* d = nullptr;
    Scenario sc;
    double period = 0;
    double model_timestep = 0;  // the model's own, before mujoco.timestep
    int substeps = 0;
    long max_cycles = 0;
    std::vector<Receptor> receptors;
    std::vector<Effector> effectors;
    ImpactRule impact_rule;
    std::vector<char> in_a, in_b;  // per geom: in the impact rule's first / second set
    Condition success;
    bool has_success = false;
    std::string success_name, failure_name;  // the outcomes after a halt ok, with a success rule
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

// Compile the spec into a model and data (the scenario's timestep, if any); "" or why not.
// The substeps are checked at start, so that --set mujoco.timestep can still fix them.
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
    b->model_timestep = m->opt.timestep;
    if (b->sc.timestep > 0) b->m->opt.timestep = b->sc.timestep;
    return "";
}

// Every open reads and compiles the model afresh (about 1.4 ms for the cell), so each episode
// of a --batch starts from a new mjModel and mjData and none can see another's state.
int mj_open(void** impl, const rt_options_t* opt, char* err, std::size_t errlen)
try {
    *impl = nullptr;
    mju_user_error = on_error;
    mju_user_warning = on_warning;
    if (opt->model == nullptr)
        return fail(err, errlen, RT_ERR_USAGE,
                    "the mujoco backend needs --model F.xml (an MJCF model, e.g. "
                    "examples/conveyor/cell.xml)");
    std::unique_ptr<Backend> b(new Backend());
    b->model_path = opt->model;
    b->period = opt->period;
    std::FILE* probe = std::fopen(opt->model, "r");
    if (probe == nullptr)
        return fail(err, errlen, RT_ERR_USAGE,
                    std::string("cannot read model ") + opt->model + ": " + std::strerror(errno));
    char first = 0;  // a directory opens, but does not read
    const bool readable = std::fread(&first, 1, 1, probe) == 1 || !std::ferror(probe);
    const int read_errno = errno;
    std::fclose(probe);
    if (!readable)
        return fail(err, errlen, RT_ERR_USAGE,
                    std::string("cannot read model ") + opt->model + ": " + std::strerror(read_errno));
    char why[1024] = "";
    b->spec = mj_parseXML(opt->model, nullptr, why, sizeof why);
    if (b->spec == nullptr)
        return fail(err, errlen, RT_ERR_USAGE, std::string("model ") + opt->model + ": " +
                                                   (*why ? why : "not a valid MJCF file"));
    const std::string bad = compile(b.get());
    if (!bad.empty()) return fail(err, errlen, RT_ERR_USAGE, bad);
    if (opt->scenario != nullptr) {  // after the model: keys it fixes are checked where they stand
        const std::string wrong = load_scenario(b->sc, opt->scenario, b->m, b->model_path);
        if (!wrong.empty()) return fail(err, errlen, RT_ERR_INPUT, wrong);
        if (b->sc.timestep > 0) b->m->opt.timestep = b->sc.timestep;
    }
    *impl = b.release();
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
}

int mj_set(void* impl, const char* key, const char* value, char* err, std::size_t errlen)
try {
    Backend* b = backend(impl);
    const std::string why = set_key(b->sc, key, value, b->m, b->model_path);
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
    r.sensor = id;
    r.rangefinder = m->sensor_type[id] == mjSENS_RANGEFINDER;
    r.cutoff = m->sensor_cutoff[id];
    r.sigma = r.flip = r.dropout = 0;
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
    b->max_cycles = static_cast<long>(std::ceil(b->sc.max_time / b->period - 1e-9));
    b->closed = b->impact = b->judged = false;
    b->impact_cycle = -1;
    b->max_force = 0;
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
}

// Standard normal draw (Box-Muller, one of the pair): two uniforms, always two.
double gaussian(Rng& rng)
{
    const double u1 = rng.uniform(), u2 = rng.uniform();
    return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(kTwoPi * u2);
}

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
            v += r.sigma * gaussian(r.rng);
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
        if (std::strcmp(halt, RT_HALT_WORD_NONE) != 0 && b->sc.settle > 0) {
            const long n = static_cast<long>(std::ceil(b->sc.settle / b->period - 1e-9));
            for (long i = 0; i < n; i++) advance(b, -1, 0);
            b->settled = n;
        }
    }
    const bool grasped = b->has_success && b->success.holds(body_coordinate(b, b->success.lhs));
    if (b->impact) *outcome = RT_OUTCOME_IMPACT;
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

// --settings: one {"key", "kind", "value", "default", "min", "max", "unit", "meaning"} per key.
struct SettingsWriter {
    std::FILE* f;
    const char* sep = "";
    void head(const std::string& key, const char* kind)
    {
        std::fprintf(f, "%s\n  {\"key\": ", sep);
        rt_report_json_string(f, key.c_str());
        std::fprintf(f, ", \"kind\": \"%s\", \"value\": ", kind);
        sep = ",";
    }
    void tail(const char* unit, const std::string& meaning)
    {
        std::fputs(", \"unit\": ", f);
        rt_report_json_string(f, unit);
        std::fputs(", \"meaning\": ", f);
        rt_report_json_string(f, meaning.c_str());
        std::fputc('}', f);
    }
    void number(const std::string& key, const char* kind, double value, double def, double lo,
                double hi, const char* unit, const std::string& meaning)
    {
        head(key, kind);
        rt_report_json_number(f, value);
        std::fputs(", \"default\": ", f);
        rt_report_json_number(f, def);
        std::fputs(", \"min\": ", f);
        rt_report_json_number(f, lo);
        std::fputs(", \"max\": ", f);
        rt_report_json_number(f, hi);
        tail(unit, meaning);
    }
    void text(const std::string& key, const std::string& value, const std::string& meaning)
    {
        head(key, "string");
        rt_report_json_string(f, value.c_str());
        tail("-", meaning);
    }
};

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
    SettingsWriter w{f};
    std::fputc('[', f);
    w.text("sim.name", s.name, "a label copied to the report");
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
        w.text(t.first, value, "docs/mujoco.md, Outcomes (default: the model's <text name=\"" +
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
    std::fputs("\n]", f);
    return std::ferror(f) ? RT_ERR_USAGE : RT_OK;
} catch (const std::bad_alloc&) {
    return RT_ERR_USAGE;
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
    ops.settings = mj_settings;
    ops.close = mj_close;
    ops.finish = nullptr;  // the backend writes no file of its own to commit
    return ops;
}

}  // namespace

}  // namespace reactc_mujoco

extern "C" const rt_backend_ops_t rt_backend_mujoco = reactc_mujoco::make_ops();
