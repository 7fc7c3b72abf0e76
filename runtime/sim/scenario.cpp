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
const double kPi = 3.14159265358979323846;
const double kMaxStream = 100000;

// What the scenario reader takes of TOML, said in its errors (and runtime/sim/README.md).
const char* const kNumberSubset =
    "the sim's TOML subset takes decimal numbers: 2, -0.5, 1_000, 6.02e23, inf";
const char* const kStringSubset =
    "the sim's TOML subset takes one-line strings: \"...\" with TOML's escapes, or '...'";

ParamSpec global(const char* key, ParamKind kind, double def, double lo, double hi,
                 const char* unit, const char* meaning, double Scenario::*field)
{
    return ParamSpec{key, kind, def, lo, hi, unit, meaning, field, -1, nullptr, nullptr};
}

ParamSpec string_key(const char* key, const char* meaning, std::string Scenario::*field)
{
    return ParamSpec{key, ParamKind::String, 0, 0, 0, "-", meaning, nullptr, -1, nullptr, field};
}

// Cylinder k (0-based) is `cylinder.*` for k == 0, else `cylinder<k+1>.*`.
void add_cylinder_keys(std::vector<ParamSpec>& table, int k)
{
    static const double x0_default[kMaxCylinders] = {0.15, -0.35, -0.85, -1.35};
    const std::string prefix = k == 0 ? "cylinder." : "cylinder" + std::to_string(k + 1) + ".";
    table.push_back({prefix + "diameter", ParamKind::Real, 0.04, 1e-4, 1.0, "m",
                     "diameter", nullptr, k, &CylinderSpec::diameter, nullptr});
    table.push_back({prefix + "height", ParamKind::Real, 0.06, 1e-4, 1.0, "m",
                     "height above the belt", nullptr, k, &CylinderSpec::height, nullptr});
    table.push_back({prefix + "x0", ParamKind::Real, x0_default[k], -kInf, kInf, "m",
                     "center x when the belt is at 0 (x = x0 + belt position)", nullptr, k,
                     &CylinderSpec::x0, nullptr});
    table.push_back({prefix + "y", ParamKind::Real, 0.06, -kInf, kInf, "m",
                     "lateral center y (distance from the belt edge)", nullptr, k,
                     &CylinderSpec::y, nullptr});
}

std::vector<ParamSpec> build_table()
{
    using K = ParamKind;
    std::vector<ParamSpec> t;
    t.push_back(string_key("sim.name", "a label copied to the report", &Scenario::name));
    t.push_back(global("sim.seed", K::Int, 1, 0, 9007199254740992.0, "-",
                       "seed of every random draw (noise, dropouts)", &Scenario::seed));
    t.push_back(global("sim.max_time", K::Real, 30, 0, kInf, "s",
                       "simulated time after which read returns RT_END (exit 4)",
                       &Scenario::max_time));
    t.push_back(global("sim.settle", K::Bool, 1, 0, 1, "bool",
                       "after a halt, run the world on the last command (at most 1 s) "
                       "before judging the lift",
                       &Scenario::settle));
    t.push_back(string_key("sim.world_trace",
                           "write the world's ground truth, one CSV row per period, to this "
                           "path (\"\": none; not in a --batch)",
                           &Scenario::world_trace));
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
    t.push_back(global("stream.count", K::Int, 0, 0, kMaxStream, "-",
                       "cylinders in a stream of cylinder.* copies, the first at cylinder.x0 "
                       "(0: no stream, cylinder.count rides)",
                       &Scenario::stream_count));
    t.push_back(global("stream.spacing", K::Real, 0.3, 1e-4, kInf, "m",
                       "distance from each stream cylinder's center to the next one's, "
                       "behind it (at least cylinder.diameter)",
                       &Scenario::stream_spacing));
    t.push_back(global("stream.jitter", K::Real, 0, 0, kInf, "m",
                       "each spacing is longer by a uniform draw from [0, jitter), "
                       "fixed by sim.seed",
                       &Scenario::stream_jitter));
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
    t.push_back(global("gripper.sensor_dropout", K::Real, 0, 0, 1, "1/period",
                       "probability that a G3/G4 reading that sees the cylinder reads false",
                       &Scenario::sensor_dropout));
    t.push_back(global("gripper.distance_range", K::Real, 0.03, 0, kInf, "m",
                       "D3/D4 read the distance along the line of sight, saturated at this",
                       &Scenario::distance_range));
    t.push_back(global("gripper.distance_noise", K::Real, 0, 0, kInf, "m",
                       "standard deviation of the Gaussian noise on a D3/D4 reading",
                       &Scenario::distance_noise));
    t.push_back(global("gripper.distance_dropout", K::Real, 0, 0, 1, "1/period",
                       "probability that a D3/D4 reading is lost (reads the range)",
                       &Scenario::distance_dropout));
    t.push_back(global("grasp.tolerance", K::Real, 0.002, 0, kInf, "m",
                       "jaws commanded to <= diameter + this close around a cylinder",
                       &Scenario::grasp_tolerance));
    t.push_back(global("grasp.lift", K::Real, 0.05, 0, kInf, "m",
                       "lift threshold: grasped once raised by half of it while held",
                       &Scenario::grasp_lift));
    t.push_back(global("place.x", K::Real, 0.5, -kInf, kInf, "m",
                       "where a held cylinder's base center is put down: x", &Scenario::place_x));
    t.push_back(global("place.y", K::Real, -0.15, -kInf, kInf, "m", "y", &Scenario::place_y));
    t.push_back(global("place.z", K::Real, 0, -kInf, kInf, "m",
                       "z: the height of the surface it stands on", &Scenario::place_z));
    t.push_back(global("place.tolerance", K::Real, 0.01, 0, kInf, "m",
                       "a release with the base within this of the place (in x-y and in z) "
                       "is a pick",
                       &Scenario::place_tolerance));
    t.push_back(global("place.tilt", K::Real, 0.05, 0, kPi, "rad",
                       "upright: the cylinder's axis within this of vertical at the release",
                       &Scenario::place_tilt));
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

bool is_digit(char c)
{
    return c >= '0' && c <= '9';
}

// TOML's digit run at i: digits with single '_' between two digits; its end, or npos.
std::size_t toml_digits(const std::string& t, std::size_t i)
{
    if (i >= t.size() || !is_digit(t[i]))
        return std::string::npos;
    while (i < t.size() &&
           (is_digit(t[i]) || (t[i] == '_' && i + 1 < t.size() && is_digit(t[i + 1]))))
        i++;
    return i;
}

// A TOML decimal integer or float (1, +2, 1_000, 0.5, -3e-2, 6.02E23, inf, -inf, nan):
// no leading zeros, a digit on both sides of '.', '_' only between digits.
bool toml_number_syntax(const std::string& t)
{
    std::size_t i = (!t.empty() && (t[0] == '+' || t[0] == '-')) ? 1 : 0;
    if (t.compare(i, std::string::npos, "inf") == 0 || t.compare(i, std::string::npos, "nan") == 0)
        return true;
    const std::size_t start = i;
    i = toml_digits(t, i);
    if (i == std::string::npos || (t[start] == '0' && i - start > 1))
        return false;
    if (i < t.size() && t[i] == '.')
        i = toml_digits(t, i + 1);
    if (i != std::string::npos && i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
        i++;
        if (i < t.size() && (t[i] == '+' || t[i] == '-'))
            i++;
        i = toml_digits(t, i);
    }
    return i == t.size();
}

// A number as TOML reads it (a double: integers too); a decimal past the double range is
// rounded to +-inf or 0, as Python's tomllib does.
bool parse_number(const std::string& text, double& out)
{
    if (!toml_number_syntax(text))
        return false;
    std::string plain;
    for (char c : text)
        if (c != '_')
            plain += c;
    out = std::strtod(plain.c_str(), nullptr);
    return true;
}

// Append code point cp as UTF-8; false if it is not a Unicode scalar value.
bool append_utf8(std::string& out, unsigned long cp)
{
    if (cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
        return false;
    if (cp < 0x80) {
        out += static_cast<char>(cp);
    } else if (cp < 0x800) {
        out += static_cast<char>(0xC0 | (cp >> 6));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += static_cast<char>(0xE0 | (cp >> 12));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
        out += static_cast<char>(0xF0 | (cp >> 18));
        out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
        out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
        out += static_cast<char>(0x80 | (cp & 0x3F));
    }
    return true;
}

// TOML forbids control characters other than tab inside a string.
bool toml_control(char c)
{
    const unsigned char u = static_cast<unsigned char>(c);
    return (u < 0x20 && u != '\t') || u == 0x7F;
}

// The escape after a backslash at text[i] (\b \t \n \f \r \" \\ \uXXXX \UXXXXXXXX); advances i.
bool parse_escape(const std::string& text, std::size_t& i, std::string& out)
{
    static const char from[] = "btnfr\"\\", to[] = "\b\t\n\f\r\"\\";
    const char c = text[++i];
    if (const char* hit = c != '\0' ? std::strchr(from, c) : nullptr) {
        out += to[hit - from];
        return true;
    }
    const std::size_t n = c == 'u' ? 4 : c == 'U' ? 8 : 0;
    if (n == 0 || i + n >= text.size())
        return false;
    unsigned long cp = 0;
    for (std::size_t k = 1; k <= n; k++) {
        const char h = text[i + k];
        if (!std::isxdigit(static_cast<unsigned char>(h)))
            return false;
        cp = cp * 16 + static_cast<unsigned long>(std::isdigit(static_cast<unsigned char>(h))
                                                      ? h - '0'
                                                      : (h | 0x20) - 'a' + 10);
    }
    i += n;
    return append_utf8(out, cp);
}

// A TOML one-line string, nothing after its closing quote: basic ("...", with TOML's
// escapes) or literal ('...', taken as written).
bool parse_quoted(const std::string& text, std::string& out)
{
    if (text.size() < 2 || (text[0] != '"' && text[0] != '\''))
        return false;
    const char quote = text[0];
    if (text.compare(0, 3, std::string(3, quote)) == 0)
        return false;  // a multi-line string: not part of the subset
    out.clear();
    for (std::size_t i = 1; i < text.size(); i++) {
        const char c = text[i];
        if (c == quote)
            return i + 1 == text.size();
        if (toml_control(c))
            return false;
        if (c == '\\' && quote == '"') {
            if (!parse_escape(text, i, out))
                return false;
        } else {
            out += c;
        }
    }
    return false;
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

// The line without its `#` comment (a `#` inside a "basic" or 'literal' string does not count).
std::string strip_comment(const std::string& line)
{
    char quote = 0;
    for (std::size_t i = 0; i < line.size(); i++) {
        if (quote == '"' && line[i] == '\\')
            i++;
        else if (quote == 0 && (line[i] == '"' || line[i] == '\''))
            quote = line[i];
        else if (line[i] == quote)
            quote = 0;
        else if (line[i] == '#' && quote == 0)
            return line.substr(0, i);
    }
    return line;
}

// A dotted TOML key of bare parts ([A-Za-z0-9_-]+, space allowed around the dots) as the
// table spells it ("robot . init.x" is robot.init.x); false for anything else (quoted keys).
bool normalize_key(const std::string& key, std::string& out)
{
    out.clear();
    std::size_t start = 0;
    for (;;) {
        const std::size_t dot = key.find('.', start);
        const std::size_t len = dot == std::string::npos ? dot : dot - start;
        const std::string part = trim(key.substr(start, len));
        if (part.empty())
            return false;
        for (char c : part)
            if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
                return false;
        out += part;
        if (dot == std::string::npos)
            return true;
        out += '.';
        start = dot + 1;
    }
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
        std::string& slot = s.*p->text;
        if (!parse_quoted(text, slot)) {
            if (!text.empty() && (text[0] == '"' || text[0] == '\'')) {
                err = "bad string for " + key + ": " + text + " (" + kStringSubset + ")";
                return false;
            }
            slot = text;  // --set sim.name=label needs no quotes (a file does: load_scenario)
        }
        return true;
    }
    double v = 0;
    if (p->kind == ParamKind::Bool && (text == "true" || text == "false")) {
        v = text == "true" ? 1 : 0;
    } else if (!parse_number(text, v)) {
        const bool radix =
            text.size() > 1 && text[0] == '0' && text[1] != '\0' && std::strchr("xob", text[1]);
        err = key + " needs " + (p->kind == ParamKind::Bool ? "true, false or " : "") +
              "a number, not '" + text + "' (" +
              (radix ? "no hex, octal or binary integers: " : "") +
              kNumberSubset + ")";
        return false;
    }
    if ((p->kind == ParamKind::Int || p->kind == ParamKind::Bool) && v != std::floor(v)) {
        err = key + " needs an integer, not '" + text + "'";
        return false;
    }
    if (std::isnan(v) || v < p->min || v > p->max) {
        err = key + " = " + text + " is out of range [" + shortest(p->min) + ", " +
              shortest(p->max) + "]";
        return false;
    }
    *locate(s, *p) = v;
    if (is_line_key(key))
        s.line_given = true;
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
            err = where + "tables are not in the sim's TOML subset; write flat dotted keys "
                          "(cylinder.y = 0.06)";
            return false;
        }
        const std::size_t eq = line.find('=');
        if (eq == std::string::npos) {
            err = where + "expected KEY = VALUE, got '" + line + "'";
            return false;
        }
        std::string key;
        const std::string value = trim(line.substr(eq + 1));
        if (!normalize_key(trim(line.substr(0, eq)), key)) {
            err = where + "bad key '" + trim(line.substr(0, eq)) +
                  "' (the sim's TOML subset takes dotted bare keys: letters, digits, _ and -)";
            return false;
        }
        if (value.empty()) {
            err = where + "missing value for " + key;
            return false;
        }
        const ParamSpec* spec = find(key);
        if (spec != nullptr && spec->kind == ParamKind::String && value[0] != '"' &&
            value[0] != '\'') {
            err = where + key + " needs a quoted string, not '" + value + "' (" + kStringSubset +
                  ")";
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

bool is_line_key(const std::string& key)
{
    return key.compare(0, 7, "stream.") == 0 || key.compare(0, 6, "place.") == 0;
}

bool line_in_use(const Scenario& s)
{
    return s.line_given;
}

std::string check_scenario(const Scenario& s)
{
    if (s.stream_count > 1 && s.stream_spacing < s.cylinders[0].diameter)
        return "stream.spacing = " + shortest(s.stream_spacing) +
               " is less than cylinder.diameter = " + shortest(s.cylinders[0].diameter) +
               ": the stream's cylinders would overlap";
    return "";
}

void write_scenario_json(std::FILE* f, const Scenario& s, const char* indent)
{
    bool first = true;
    const bool line = line_in_use(s);
    for (const ParamSpec& p : param_table()) {
        if (!line && is_line_key(p.key))
            continue;
        std::fprintf(f, "%s\n%s\"%s\": ", first ? "" : ",", indent, p.key.c_str());
        first = false;
        if (p.kind == ParamKind::String)
            rt_report_json_string(f, (s.*p.text).c_str());
        else if (p.kind == ParamKind::Bool)
            std::fputs(value_of(s, p) != 0 ? "true" : "false", f);
        else
            rt_report_json_number(f, value_of(s, p));
    }
    std::fputc('\n', f);
}

void write_settings_json(std::FILE* f, const Scenario& s)
{
    static const char* const kinds[] = {"real", "int", "bool", "string"};
    const char* sep = "";
    std::fputc('[', f);
    for (const ParamSpec& p : param_table()) {
        std::fprintf(f, "%s\n  {\"key\": ", sep);
        rt_report_json_string(f, p.key.c_str());
        std::fprintf(f, ", \"kind\": \"%s\", \"value\": ", kinds[static_cast<int>(p.kind)]);
        if (p.kind == ParamKind::String)
            rt_report_json_string(f, s.name.c_str());
        else if (p.kind == ParamKind::Bool)
            std::fputs(value_of(s, p) != 0 ? "true" : "false", f);
        else
            rt_report_json_number(f, value_of(s, p));
        if (p.kind != ParamKind::String) {
            std::fputs(", \"default\": ", f);
            rt_report_json_number(f, p.default_value);
            std::fputs(", \"min\": ", f);
            rt_report_json_number(f, p.min);
            std::fputs(", \"max\": ", f);
            rt_report_json_number(f, p.max);
        }
        std::fputs(", \"unit\": ", f);
        rt_report_json_string(f, p.unit);
        std::fputs(", \"meaning\": ", f);
        rt_report_json_string(f, p.meaning);
        std::fputc('}', f);
        sep = ",";
    }
    std::fputs("\n]", f);
}

}  // namespace reactc_sim
