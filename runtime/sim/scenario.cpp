// scenario.cpp - the parameter table, value parsing and the scenario file reader.
#include "scenario.hpp"

#include "../world/guards.hpp"
#include "../world/settings.hpp"
#include "../world/toml.hpp"

#include "rt_report.h"
#include "rt_value.h"

#include <cmath>
#include <cstring>

namespace reactc_sim {

namespace {

const double kInf = HUGE_VAL;
const double kPi = 3.14159265358979323846;
const double kMaxStream = 100000;

using reactc_world::kTomlNumbers;
using reactc_world::kTomlStrings;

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
        if (!reactc_world::toml_string(text, slot)) {
            if (!text.empty() && (text[0] == '"' || text[0] == '\'')) {
                err = "bad string for " + key + ": " + text + " (" + kTomlStrings + ")";
                return false;
            }
            slot = text;  // --set sim.name=label needs no quotes (a file does: load_scenario)
        }
        return true;
    }
    double v = 0;
    if (p->kind == ParamKind::Bool && (text == "true" || text == "false")) {
        v = text == "true" ? 1 : 0;
    } else if (!reactc_world::toml_number(text, v)) {
        const bool radix =
            text.size() > 1 && text[0] == '0' && text[1] != '\0' && std::strchr("xob", text[1]);
        err = key + " needs " + (p->kind == ParamKind::Bool ? "true, false or " : "") +
              "a number, not '" + text + "' (" +
              (radix ? "no hex, octal or binary integers: " : "") +
              kTomlNumbers + ")";
        return false;
    }
    if ((p->kind == ParamKind::Int || p->kind == ParamKind::Bool) && v != std::floor(v)) {
        err = key + " needs an integer, not '" + text + "'";
        return false;
    }
    if (p->kind == ParamKind::Int && !(err = reactc_world::inexact_integer(text, v)).empty()) {
        err = key + ": " + err;
        return false;
    }
    if (std::isnan(v) || v < p->min || v > p->max) {
        err = key + " = " + text + " is out of range [" + reactc_world::number_text(p->min) + ", " +
              reactc_world::number_text(p->max) + "]";
        return false;
    }
    *locate(s, *p) = v;
    if (is_line_key(key))
        s.line_given = true;
    return true;
}

bool load_scenario(Scenario& s, const char* path, std::string& err)
{
    err = reactc_world::read_toml(path, [&s](const std::string& key, const std::string& value) {
        const ParamSpec* spec = find(key);
        if (spec != nullptr && spec->kind == ParamKind::String && !reactc_world::toml_quoted(value))
            return key + " needs a quoted string, not '" + value + "' (" + reactc_world::kTomlStrings + ")";
        std::string why;
        bool unknown = false;
        set_param(s, key, value, why, unknown);
        return why;
    });
    return err.empty();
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
        return "stream.spacing = " + reactc_world::number_text(s.stream_spacing) +
               " is less than cylinder.diameter = " + reactc_world::number_text(s.cylinders[0].diameter) +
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
    reactc_world::SettingsWriter w(f);
    for (const ParamSpec& p : param_table()) {
        if (p.kind == ParamKind::String)
            w.text(p.key, s.*p.text, p.unit, p.meaning);
        else if (p.kind == ParamKind::Bool)
            w.flag(p.key, value_of(s, p) != 0, p.default_value, p.unit, p.meaning);
        else
            w.number(p.key, kinds[static_cast<int>(p.kind)], value_of(s, p), p.default_value, p.min, p.max,
                     p.unit, p.meaning);
    }
    w.close();
}

}  // namespace reactc_sim
