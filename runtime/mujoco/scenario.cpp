// scenario.cpp - the MuJoCo backend's keys: their values from --set and the scenario file, checked
// against the model (the keys it fixes, the names it has for the sim's keys).
#include "backend.hpp"

namespace reactc_mujoco {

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

// "" or why text is not a number in [lo, hi] (lo excluded when open_lo).
std::string parse_in(const std::string& text, double lo, double hi, bool open_lo, double& out)
{
    double v = 0;
    if (!parse_number(text, v)) return "'" + text + "' is not a finite number";
    const bool low_ok = open_lo ? v > lo : v >= lo;
    if (!low_ok || !(v <= hi)) {
        std::string range;
        if (hi == kInf) range = std::string(open_lo ? "> " : ">= ") + reactc_world::number_text(lo);
        else range = std::string("in ") + (open_lo ? "(" : "[") + reactc_world::number_text(lo) + ", " + reactc_world::number_text(hi) + "]";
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
                    const std::string& model_path, bool* unknown)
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
        else if (why.empty()) why = reactc_world::inexact_integer(text, v);
        if (why.empty()) s.seed = v;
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
    } else if (!numeric(m, "scenario:" + key, v)) {
        if (unknown != nullptr) *unknown = true;
        why = check_fixed(m, model_path, key, 0);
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

// The scenario file, read by the worlds' one TOML reader: a string's value is its text, a
// number's is the shortest text of the double TOML reads (1_000 is 1000), true and false as
// written.
std::string load_scenario(Scenario& s, const char* path, const mjModel* m, const std::string& model_path)
{
    return reactc_world::read_toml(path, [&](const std::string& key, const std::string& value) {
        std::string text = value;
        double v = 0;
        const bool string_key = key == "sim.name" || key.compare(0, 8, "outcome.") == 0;
        if (string_key && !reactc_world::toml_quoted(value))
            return key + " needs a quoted string, not '" + value + "' (" + reactc_world::kTomlStrings + ")";
        if (reactc_world::toml_quoted(value)) {
            if (!reactc_world::toml_string(value, text))
                return "bad string: " + value + " (" + reactc_world::kTomlStrings + ")";
        } else if (value != "true" && value != "false") {
            if (!reactc_world::toml_number(value, v))
                return key + " needs a number, not '" + value + "' (" + reactc_world::kTomlNumbers + ")";
            text = reactc_world::number_text(v);
        }
        const std::string why = set_key(s, key, text, m, model_path);
        return why.empty() ? why : key + ": " + why;
    });
}


}  // namespace reactc_mujoco
