// scenario.hpp - the world's parameters: one table of keys, a TOML-subset reader, --set.
#ifndef REACTC_SIM_SCENARIO_HPP
#define REACTC_SIM_SCENARIO_HPP

#include <cstdio>
#include <string>
#include <vector>

namespace reactc_sim {

constexpr int kMaxCylinders = 4;

struct CylinderSpec {
    double diameter;
    double height;
    double x0;  // center x at belt position 0 [m]
    double y;   // lateral center [m]
};

// Every parameter of a run; the table in scenario.cpp gives each one's key and default.
struct Scenario {
    std::string name;
    std::string world_trace;  // path of the world trace CSV, or "" for none
    double seed, max_time, settle;
    double x_g1, l, theta, beam_height, beam_noise, beam_dropout;
    double slip, ripple, ripple_freq;
    double cylinder_count;
    CylinderSpec cylinders[kMaxCylinders];
    double stream_count, stream_spacing, stream_jitter;  // a stream of cylinder.* copies
    double gripper_init, max_opening, finger_length, sensor_range, sensor_noise;
    double sensor_dropout;  // G3/G4: a reading that sees the cylinder reads false
    double distance_range, distance_noise, distance_dropout;  // D3/D4
    double grasp_tolerance, grasp_lift;
    double place_x, place_y, place_z, place_tolerance, place_tilt;
    bool line_given;  // a stream.* or place.* key was given (file or --set)
    double init_x, init_y, init_z, init_a, init_b, init_c;
    double vmax, amax;
    double calib_dx, calib_dy, calib_dz, calib_yaw;
};

enum class ParamKind { Real, Int, Bool, String };

// One documented key. Exactly one of `field` (global), `cylinder_field` (with `cylinder`
// its index) or, for a String key, `text` locates the value.
struct ParamSpec {
    std::string key;
    ParamKind kind;
    double default_value;
    double min, max;  // inclusive range a value must lie in
    const char* unit;
    const char* meaning;
    double Scenario::*field;
    int cylinder;
    double CylinderSpec::*cylinder_field;
    std::string Scenario::*text;
};

// The keys in documentation order.
const std::vector<ParamSpec>& param_table();

// A scenario with every key at its default.
Scenario default_scenario();

// Set `key` from its text (a TOML value: quoted string, number, true/false); on failure
// returns false with a reason in `err`. `unknown` is set when the key does not exist.
bool set_param(Scenario& s, const std::string& key, const std::string& text, std::string& err,
               bool& unknown);

// Read a scenario file of `key = value` lines over s; errors are "file:line: reason".
bool load_scenario(Scenario& s, const char* path, std::string& err);

// The production line's keys (stream.*, place.*): a world uses them when any of them is
// given, in the scenario file or by --set. Then the world counts picks at the place, and the report says so; otherwise
// the report is what it was before these keys existed (they are left out of it).
bool is_line_key(const std::string& key);
bool line_in_use(const Scenario& s);

// A reason the world cannot be built from s ("" if it can): stream cylinders that overlap.
std::string check_scenario(const Scenario& s);

// Write `"key": value` pairs of every parameter, one per line, comma separated (the line's
// keys only when line_in_use).
void write_scenario_json(std::FILE* f, const Scenario& s, const char* indent);

// Write every key as a JSON array of {"key", "kind", "value" (its value in s), "default",
// "min", "max", "unit", "meaning"} (a string key has no default or range).
void write_settings_json(std::FILE* f, const Scenario& s);

}  // namespace reactc_sim

#endif
