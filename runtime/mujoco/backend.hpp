// backend.hpp - the MuJoCo backend's parts (docs/mujoco.md), one concern per file:
// scenario.cpp (the keys, their values, the scenario file), binding.cpp (channels bound by
// name to the model's sensors, actuators, joints and mocap bodies; the start), stepping.cpp
// (the readings with their noise, the drives, the substeps, contacts), judging.cpp (the
// outcome, the report, the --settings table) and backend.cpp (open, --set, the ops table).
// Internal to runtime/mujoco: rt_mujoco.h is the public side.
#ifndef REACTC_MUJOCO_BACKEND_HPP
#define REACTC_MUJOCO_BACKEND_HPP

#include "rt_mujoco.h"

#include "rt_report.h"
#include "rt_value.h"

#include "../world/guards.hpp"
#include "../world/rng.hpp"
#include "../world/settings.hpp"
#include "../world/toml.hpp"  // the worlds' seeded source (splitmix64), one stream per receptor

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

using reactc_world::Rng;

const double kInf = INFINITY;
const double kTwoPi = 6.28318530717958647692;
using reactc_world::kSeedLimit;

// The most MuJoCo steps one controller period may take (docs/mujoco.md): a timestep that
// needs more (1e-12 s in a 2 ms period is 2e9 steps) is refused, not run for hours.
const double kMaxSubsteps = 100000;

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
    std::string fault;          // a MuJoCo warning that invalidated the state: the run's end
    int warnings[mjNWARNING] = {};   // each warning's count, as last seen
    bool warned[mjNWARNING] = {};    // said on stderr (once each)
    ~Backend()
    {
        if (d) mj_deleteData(d);
        if (m) mj_deleteModel(m);
        if (spec) mj_deleteSpec(spec);
    }
};

inline Backend* backend(void* impl) { return static_cast<Backend*>(impl); }

// ---- what the files give each other ----------------------------------------------------

// A mocap body's pose components, in the order of its slots.
const char* const kPose[6] = {"x", "y", "z", "a", "b", "c"};

// scenario.cpp: the keys
int fail(char* err, std::size_t errlen, int code, const std::string& why);
bool starts(const std::string& s, const char* prefix, std::string& rest);
const Alias* alias_of(const std::string& key);
bool numeric(const mjModel* m, const std::string& name, double& out);
std::string parse_impact(const std::string& text, ImpactRule& r);
std::string parse_success(const std::string& text, Condition& c);
std::string check_outcome_name(const std::string& name);
std::string set_key(Scenario& s, const std::string& key, const std::string& text, const mjModel* m,
                    const std::string& model_path, bool* unknown = nullptr);
std::string load_scenario(Scenario& s, const char* path, const mjModel* m, const std::string& model_path);

// backend.cpp: the model
std::string check_substeps(Backend* b);
const char* last_warning();
std::string compile(Backend* b);

// binding.cpp: channels and the start
std::string text_field(const mjModel* m, const char* name);
bool driven_joint(const mjModel* m, int j);
bool mocap_body(const mjModel* m, int b);
double initial_control(const mjModel* m, mjData* d, int id);
double& mocap_value(Backend* b, int id, int k);
void mocap_set_angles(Backend* b, int id, const double abc[3]);
int mj_bind_receptor(void* impl, const char* channel, rt_kind_t kind, std::size_t slot, char* err,
                     std::size_t errlen);
int mj_bind_effector(void* impl, const char* channel, std::size_t n, const char* const* components,
                     std::size_t first_slot, char* err, std::size_t errlen);
int mj_start(void* impl, double* initial_outputs, char* err, std::size_t errlen);

// stepping.cpp: one period
void advance(Backend* b, long cycle, double t);
int mj_read(void* impl, long cycle, double t, double* inputs, char* err, std::size_t errlen);
int mj_write(void* impl, long cycle, double t, const double* outputs, char* err, std::size_t errlen);

// judging.cpp: the end
int mj_result(void* impl, rt_status_t status, int ran_out, long cycles, rt_result_t* out);
int mj_report(void* impl, FILE* f, rt_status_t status, int ran_out, long cycles);
int mj_settings(void* impl, std::FILE* f);

}  // namespace reactc_mujoco

#endif
