// scenario.cpp - the parameter table, value parsing and the scenario file reader.
#include "scenario.hpp"

#include "rt_report.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

namespace reactc_sim {

namespace {

const double kInf = HUGE_VAL;

ParamSpec global(const char* key, ParamKind kind, double def, double lo, double hi,
                 const char* unit, const char* meaning, double Scenario::*field)
{
    return ParamSpec{key, kind, def, lo, hi, unit, meaning, field, -1, nullptr};
}

// Cylinder k (0-based) is `cylinder.*` for k == 0, else `cylinder<k+1>.*`.
void add_cylinder_keys(std::vector<ParamSpec>& table, int k)
{
    static const double x0_default[kMaxCylinders] = {0.15, -0.35, -0.85, -1.35};
    const std::string prefix = k == 0 ? "cylinder." : "cylinder" + std::to_string(k + 1) + ".";
    table.push_back({prefix + "diameter", ParamKind::Real, 0.04, 1e-4, 1.0, "m",
                     "diameter", nullptr, k, &CylinderSpec::diameter});
    table.push_back({prefix + "height", ParamKind::Real, 0.06, 1e-4, 1.0, "m",
                     "height above the belt", nullptr, k, &CylinderSpec::height});
    table.push_back({prefix + "x0", ParamKind::Real, x0_default[k], -kInf, kInf, "m",
                     "center x when the belt is at 0 (x = x0 + belt position)", nullptr, k,
                     &CylinderSpec::x0});
    table.push_back({prefix + "y", ParamKind::Real, 0.06, -kInf, kInf, "m",
                     "lateral center y (distance from the belt edge)", nullptr, k,
                     &CylinderSpec::y});
}

std::vector<ParamSpec> build_table()
{
    using K = ParamKind;
    std::vector<ParamSpec> t;
    t.push_back({"sim.name", K::String, 0, 0, 0, "-", "a label copied to the report", nullptr,
                 -1, nullptr});
    t.push_back(global("sim.seed", K::Int, 1, 0, 9007199254740992.0, "-",
                       "seed of every random draw (noise, dropouts)", &Scenario::seed));
    t.push_back(global("sim.max_time", K::Real, 30, 0, kInf, "s",
                       "simulated time after which read returns RT_END (exit 4)",
                       &Scenario::max_time));
    t.push_back(global("sim.settle", K::Bool, 1, 0, 1, "bool",
                       "after a halt, run the world on the last command (at most 1 s) "
                       "before judging the lift",
                       &Scenario::settle));
    t.push_back(global("barrier.x_g1", K::Real, 0.2, -kInf, kInf, "m",
                       "x of barrier G1 (a beam across the belt)", &Scenario::x_g1));
    t.push_back(global("barrier.l", K::Real, 0.1, -kInf, kInf, "m",
                       "G2 crosses the belt edge y = 0 at x = x_g1 + l", &Scenario::l));
    t.push_back(global("barrier.theta", K::Real, 0.7853981633974483, 1e-3, 3.14, "rad",
                       "angle between G2 and +X", &Scenario::theta));
    t.push_back(global("barrier.height", K::Real, 0.01, 0, kInf, "m",
                       "beam height: a cylinder lifted above it no longer blocks",
                       &Scenario::beam_height));
    t.push_back(global("barrier.noise", K::Real, 0, 0, 1, "1/period",
                       "probability that a barrier reading flips", &Scenario::beam_noise));
    t.push_back(global("barrier.dropout", K::Real, 0, 0, 1, "1/period",
                       "probability that a blocked beam reads false", &Scenario::beam_dropout));
    t.push_back(global("conveyor.slip", K::Real, 0, 0, 1, "-",
                       "fraction of each commanded belt increment lost", &Scenario::slip));
    t.push_back(global("conveyor.ripple", K::Real, 0, 0, 1, "-",
                       "relative belt speed ripple amplitude", &Scenario::ripple));
    t.push_back(global("conveyor.ripple_freq", K::Real, 1, 0, kInf, "Hz",
                       "ripple frequency f: increment x (1 + ripple sin(2 pi f t))",
                       &Scenario::ripple_freq));
    t.push_back(global("cylinder.count", K::Int, 1, 1, kMaxCylinders, "-",
                       "how many cylinders ride the belt (cylinder.*, cylinder2.* ...)",
                       &Scenario::cylinder_count));
    for (int k = 0; k < kMaxCylinders; k++)
        add_cylinder_keys(t, k);
    t.push_back(global("gripper.init", K::Real, 0.06, 0, kInf, "m",
                       "initial jaw opening (the gripper effector's initial value)",
                       &Scenario::gripper_init));
    t.push_back(global("gripper.max_opening", K::Real, 0.1, 0, kInf, "m",
                       "widest the jaws open; a larger command is clamped",
                       &Scenario::max_opening));
    t.push_back(global("gripper.finger_length", K::Real, 0.05, 0, kInf, "m",
                       "finger bars reach back from the tips by this much",
                       &Scenario::finger_length));
    t.push_back(global("gripper.sensor_range", K::Real, 0.005, 0, kInf, "m",
                       "G3/G4 see this far ahead of their finger tip",
                       &Scenario::sensor_range));
    t.push_back(global("gripper.sensor_noise", K::Real, 0, 0, 1, "1/period",
                       "probability that a G3/G4 reading flips", &Scenario::sensor_noise));
    t.push_back(global("grasp.tolerance", K::Real, 0.002, 0, kInf, "m",
                       "jaws commanded to <= diameter + this close around a cylinder",
                       &Scenario::grasp_tolerance));
    t.push_back(global("grasp.lift", K::Real, 0.05, 0, kInf, "m",
                       "lift threshold: grasped once raised by half of it while held",
                       &Scenario::grasp_lift));
    t.push_back(global("robot.init.x", K::Real, 0.3, -kInf, kInf, "m",
                       "initial commanded pose (believed conveyor frame)", &Scenario::init_x));
    t.push_back(global("robot.init.y", K::Real, -0.05, -kInf, kInf, "m", "finger tip y",
                       &Scenario::init_y));
    t.push_back(global("robot.init.z", K::Real, 0.1, -kInf, kInf, "m", "finger tip height",
                       &Scenario::init_z));
    t.push_back(global("robot.init.a", K::Real, 0, -kInf, kInf, "rad", "rotation about Z",
                       &Scenario::init_a));
    t.push_back(global("robot.init.b", K::Real, 0, -kInf, kInf, "rad", "rotation about Y",
                       &Scenario::init_b));
    t.push_back(global("robot.init.c", K::Real, 0, -kInf, kInf, "rad", "rotation about X",
                       &Scenario::init_c));
    t.push_back(global("robot.vmax", K::Real, 1, 1e-9, kInf, "m/s, rad/s",
                       "per-axis speed limit", &Scenario::vmax));
    t.push_back(global("robot.amax", K::Real, 50, 1e-9, kInf, "m/s^2, rad/s^2",
                       "per-axis acceleration limit", &Scenario::amax));
    t.push_back(global("calib.dx", K::Real, 0, -kInf, kInf, "m",
                       "true robot/conveyor transform: translation x", &Scenario::calib_dx));
    t.push_back(global("calib.dy", K::Real, 0, -kInf, kInf, "m", "translation y",
                       &Scenario::calib_dy));
    t.push_back(global("calib.dz", K::Real, 0, -kInf, kInf, "m", "translation z",
                       &Scenario::calib_dz));
    t.push_back(global("calib.yaw", K::Real, 0, -kInf, kInf, "rad",
                       "rotation about the conveyor frame's Z axis through its origin",
                       &Scenario::calib_yaw));
    return t;
}

double* locate(Scenario& s, const ParamSpec& p)
{
    if (p.field != nullptr)
        return &(s.*p.field);
    if (p.cylinder_field != nullptr)
        return &(s.cylinders[p.cylinder].*p.cylinder_field);
    return nullptr;
}

double value_of(const Scenario& s, const ParamSpec& p)
{
    if (p.field != nullptr)
        return s.*p.field;
    if (p.cylinder_field != nullptr)
        return s.cylinders[p.cylinder].*p.cylinder_field;
    return 0.0;
}

const ParamSpec* find(const std::string& key)
{
    for (const ParamSpec& p : param_table())
        if (p.key == key)
            return &p;
    return nullptr;
}

// A double-quoted string with \" and \\ escapes, nothing after the closing quote.
bool parse_quoted(const std::string& text, std::string& out)
{
    if (text.size() < 2 || text[0] != '"')
        return false;
    out.clear();
    for (std::size_t i = 1; i < text.size(); i++) {
        char c = text[i];
        if (c == '"')
            return i + 1 == text.size();
        if (c == '\\') {
            if (i + 1 >= text.size() || (text[i + 1] != '"' && text[i + 1] != '\\'))
                return false;
            c = text[++i];
        }
        out += c;
    }
    return false;
}

bool parse_number(const std::string& text, double& out)
{
    if (text.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    out = std::strtod(text.c_str(), &end);
    return end == text.c_str() + text.size() && errno == 0 && std::isfinite(out);
}

std::string shortest(double v)
{
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.15g", v);
    if (std::strtod(buf, nullptr) != v)
        std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
}

std::string trim(const std::string& s)
{
    const char* space = " \t\r\n";
    const std::size_t a = s.find_first_not_of(space);
    if (a == std::string::npos)
        return "";
    const std::size_t b = s.find_last_not_of(space);
    return s.substr(a, b - a + 1);
}

// The line without its `#` comment (a `#` inside a quoted string does not count).
std::string strip_comment(const std::string& line)
{
    bool quoted = false;
    for (std::size_t i = 0; i < line.size(); i++) {
        if (quoted && line[i] == '\\')
            i++;
        else if (line[i] == '"')
            quoted = !quoted;
        else if (line[i] == '#' && !quoted)
            return line.substr(0, i);
    }
    return line;
}

bool valid_key(const std::string& key)
{
    if (key.empty() || key.front() == '.' || key.back() == '.')
        return false;
    for (char c : key)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.'))
            return false;
    return key.find("..") == std::string::npos;
}

}  // namespace

const std::vector<ParamSpec>& param_table()
{
    static const std::vector<ParamSpec> table = build_table();
    return table;
}

Scenario default_scenario()
{
    Scenario s{};
    for (const ParamSpec& p : param_table())
        if (double* slot = locate(s, p))
            *slot = p.default_value;
    return s;
}

bool set_param(Scenario& s, const std::string& key, const std::string& text, std::string& err,
               bool& unknown)
{
    const ParamSpec* p = find(key);
    unknown = p == nullptr;
    if (unknown) {
        err = "unknown scenario key '" + key + "' (the keys are listed in runtime/sim/README.md)";
        return false;
    }
    if (p->kind == ParamKind::String) {
        if (!parse_quoted(text, s.name)) {
            if (!text.empty() && text[0] == '"') {
                err = "bad string for " + key + ": " + text;
                return false;
            }
            s.name = text;  // --set sim.name=label needs no quotes
        }
        return true;
    }
    double v = 0;
    if (p->kind == ParamKind::Bool && (text == "true" || text == "false")) {
        v = text == "true" ? 1 : 0;
    } else if (!parse_number(text, v)) {
        err = key + " needs " +
              (p->kind == ParamKind::Bool ? "true or false" : std::string("a finite number")) +
              ", not '" + text + "'";
        return false;
    }
    if ((p->kind == ParamKind::Int || p->kind == ParamKind::Bool) && v != std::floor(v)) {
        err = key + " needs an integer, not '" + text + "'";
        return false;
    }
    if (v < p->min || v > p->max) {
        err = key + " = " + text + " is out of range [" + shortest(p->min) + ", " +
              shortest(p->max) + "]";
        return false;
    }
    *locate(s, *p) = v;
    return true;
}

bool load_scenario(Scenario& s, const char* path, std::string& err)
{
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) {  // ifstream would read it as empty
        err = std::string(path) + ": cannot read scenario: is a directory";
        return false;
    }
    std::ifstream in(path);
    if (!in) {
        err = std::string(path) + ": cannot read scenario: " + std::strerror(errno);
        return false;
    }
    std::vector<std::string> seen;
    std::vector<int> seen_line;
    std::string raw;
    int line_no = 0;
    while (std::getline(in, raw)) {
        line_no++;
        const std::string where = std::string(path) + ":" + std::to_string(line_no) + ": ";
        const std::string line = trim(strip_comment(raw));
        if (line.empty())
            continue;
        if (line[0] == '[') {
            err = where + "tables are not supported; write flat dotted keys (cylinder.y = 0.06)";
            return false;
        }
        const std::size_t eq = line.find('=');
        if (eq == std::string::npos) {
            err = where + "expected KEY = VALUE, got '" + line + "'";
            return false;
        }
        const std::string key = trim(line.substr(0, eq));
        const std::string value = trim(line.substr(eq + 1));
        if (!valid_key(key)) {
            err = where + "bad key '" + key + "' (letters, digits, _ and dots)";
            return false;
        }
        if (value.empty()) {
            err = where + "missing value for " + key;
            return false;
        }
        for (std::size_t i = 0; i < seen.size(); i++)
            if (seen[i] == key) {
                err = where + key + " is set twice (first on line " +
                      std::to_string(seen_line[i]) + ")";
                return false;
            }
        seen.push_back(key);
        seen_line.push_back(line_no);
        std::string why;
        bool unknown = false;
        if (!set_param(s, key, value, why, unknown)) {
            err = where + why;
            return false;
        }
    }
    return true;
}

void write_scenario_json(std::FILE* f, const Scenario& s, const char* indent)
{
    bool first = true;
    for (const ParamSpec& p : param_table()) {
        std::fprintf(f, "%s\n%s\"%s\": ", first ? "" : ",", indent, p.key.c_str());
        first = false;
        if (p.kind == ParamKind::String)
            rt_report_json_string(f, s.name.c_str());
        else if (p.kind == ParamKind::Bool)
            std::fputs(value_of(s, p) != 0 ? "true" : "false", f);
        else
            rt_report_json_number(f, value_of(s, p));
    }
    std::fputc('\n', f);
}

}  // namespace reactc_sim
