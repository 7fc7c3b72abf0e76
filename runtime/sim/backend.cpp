// backend.cpp - the world as an rt_backend_ops_t: channels, scenario, period I/O, report.
#include "rt_sim.h"

#include "rt_file.h"
#include "rt_report.h"
#include "rt_value.h"

#include "../world/guards.hpp"
#include "../world/rng.hpp"
#include "scenario.hpp"
#include "world.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace reactc_sim {

using reactc_world::Rng;

namespace {

enum Sensor { kG1, kG2, kG3, kG4, kD3, kD4, kSensors };
const char* const kSensorNames[kSensors] = {"G1", "G2", "G3", "G4", "D3", "D4"};
// D3/D4 noise has its own stream, drawn only when one of them is bound, so the G1..G4
// draws (and every trace of a controller that reads only them) stay as they were.
const std::uint64_t kDistanceStream = 0x6A09E667F3BCC909ull;

// Command slots: conveyor, robot x y z a b c, gripper.
const int kConveyorSlot = 0, kRobotSlot = 1, kGripperSlot = 1 + kRobotAxes, kCommandSlots = 8;
const char* const kRobotComponents[kRobotAxes] = {"x", "y", "z", "a", "b", "c"};

struct ReceptorBinding {
    std::size_t slot;  // controller input slot
    Sensor sensor;
};

struct EffectorBinding {
    std::size_t slot;  // controller output slot
    int command;       // index into the command slots above
};

struct SimBackend {
    Scenario scenario;
    double period;
    std::vector<ReceptorBinding> receptors;
    std::vector<EffectorBinding> effectors;
    std::unique_ptr<World> world;
    Rng rng;
    Rng distance_rng;      // D3/D4 noise and dropout
    bool distances_bound;  // D3 or D4 is bound: compute and draw them
    double command[kCommandSlots];
    long max_cycles;
    bool judged;           // the run's end was judged (the world settled) once already
    long settled;          // periods the world ran on after the halt
    bool in_batch;         // opened by a --batch run: no world trace
    bool world_tracing;    // world_file is open (sim.world_trace), committed by finish
    rt_afile_t world_file;
    rt_value_cell_t world_cells[32];  // the world trace's last value and text, per number column
};

// The world trace (sim.world_trace): the ground truth of each period, as its sensors read it.
const char kWorldHeader[] =
    "t,belt,cylinder_x,cylinder_y,cylinder_z,cylinder_r,held,tip_x,tip_y,tip_z,opening,"
    "rear_tip_x,rear_tip_y,rear_root_x,rear_root_y,front_tip_x,front_tip_y,front_root_x,"
    "front_root_y,G1,G2,G3,G4,impact\n";

int fail(char* err, std::size_t errlen, int code, const std::string& why)
{
    if (errlen > 0)
        std::snprintf(err, errlen, "%s", why.c_str());
    return code;
}

SimBackend* backend(void* impl)
{
    return static_cast<SimBackend*>(impl);
}

// A world trace is one run's: a batch would open (and drop) one per episode, so it refuses.
int refuse_world_trace_in_batch(const SimBackend* b, char* err, std::size_t errlen)
{
    if (b->in_batch && !b->scenario.world_trace.empty())
        return fail(err, errlen, RT_ERR_USAGE,
                    "sim.world_trace is written by a single run, not by a --batch; "
                    "run the episode alone to trace its world");
    return RT_OK;
}

Command to_command(const double* slots)
{
    Command c;
    c.conveyor = slots[kConveyorSlot];
    for (int i = 0; i < kRobotAxes; i++)
        c.robot[i] = slots[kRobotSlot + i];
    c.gripper = slots[kGripperSlot];
    return c;
}

int sim_open(void** impl, const rt_options_t* opt, char* err, std::size_t errlen)
{
    *impl = nullptr;
    try {
        std::unique_ptr<SimBackend> b(new SimBackend());
        b->scenario = default_scenario();
        b->period = opt->period;
        b->max_cycles = 0;
        b->in_batch = opt->batch != 0;
        std::string why;
        if (opt->scenario != nullptr && !load_scenario(b->scenario, opt->scenario, why))
            return fail(err, errlen, RT_ERR_INPUT, why);
        if (const int rc = refuse_world_trace_in_batch(b.get(), err, errlen))
            return rc;
        *impl = b.release();
        return RT_OK;
    } catch (const std::bad_alloc&) {
        return fail(err, errlen, RT_ERR_USAGE, "out of memory");
    }
}

int sim_set(void* impl, const char* key, const char* value, char* err, std::size_t errlen)
{
    try {
        std::string why;
        bool unknown = false;
        if (!set_param(backend(impl)->scenario, key, value, why, unknown))
            return fail(err, errlen, unknown ? RT_ERR_UNKNOWN : RT_ERR_USAGE, why);
        return refuse_world_trace_in_batch(backend(impl), err, errlen);
    } catch (const std::bad_alloc&) {
        return fail(err, errlen, RT_ERR_USAGE, "out of memory");
    }
}

int sim_bind_receptor(void* impl, const char* channel, rt_kind_t kind, std::size_t slot, char* err,
                      std::size_t errlen)
try {
    for (int s = 0; s < kSensors; s++)
        if (std::strcmp(channel, kSensorNames[s]) == 0) {
            const bool distance = s == kD3 || s == kD4;
            if (distance && kind != RT_REAL)
                return fail(err, errlen, RT_ERR_BIND,
                            std::string("receptor channel '") + channel +
                                "' is a distance in m: declare it real");
            backend(impl)->receptors.push_back(ReceptorBinding{slot, static_cast<Sensor>(s)});
            backend(impl)->distances_bound = backend(impl)->distances_bound || distance;
            return RT_OK;
        }
    return fail(err, errlen, RT_ERR_BIND,
                std::string("the sim has no receptor channel '") + channel +
                    "' (available: G1 G2 G3 G4 D3 D4)");
} catch (const std::bad_alloc&) {  // no exception may cross into the C runtime
    return fail(err, errlen, RT_ERR_BIND, "out of memory");
}

int bind_robot(SimBackend* b, std::size_t n, const char* const* components,
               std::size_t first_slot, char* err, std::size_t errlen)
{
    if (n == 0)
        return fail(err, errlen, RT_ERR_BIND,
                    "effector channel 'robot' has components x y z a b c; bind it with them");
    for (std::size_t k = 0; k < n; k++) {
        int found = -1;
        for (int i = 0; i < kRobotAxes; i++)
            if (std::strcmp(components[k], kRobotComponents[i]) == 0)
                found = i;
        if (found < 0)
            return fail(err, errlen, RT_ERR_BIND,
                        std::string("effector channel 'robot' has no component '") +
                            components[k] + "' (available: x y z a b c)");
        b->effectors.push_back(EffectorBinding{first_slot + k, kRobotSlot + found});
    }
    return RT_OK;
}

int sim_bind_effector(void* impl, const char* channel, std::size_t n,
                      const char* const* components, std::size_t first_slot, char* err,
                      std::size_t errlen)
try {
    SimBackend* b = backend(impl);
    if (std::strcmp(channel, "robot") == 0)
        return bind_robot(b, n, components, first_slot, err, errlen);
    const bool conveyor = std::strcmp(channel, "conveyor") == 0;
    if (!conveyor && std::strcmp(channel, "gripper") != 0)
        return fail(err, errlen, RT_ERR_BIND,
                    std::string("the sim has no effector channel '") + channel +
                        "' (available: conveyor robot gripper)");
    if (n != 0)
        return fail(err, errlen, RT_ERR_BIND,
                    std::string("effector channel '") + channel + "' is a scalar (no components)");
    b->effectors.push_back(EffectorBinding{first_slot, conveyor ? kConveyorSlot : kGripperSlot});
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_BIND, "out of memory");
}

// Create the world trace's temp file (committed by finish, dropped by close) and its header.
int open_world_trace(SimBackend* b, char* err, std::size_t errlen)
{
    char why[1024] = "";
    if (rt_afile_open(&b->world_file, b->scenario.world_trace.c_str(), why, sizeof why) < 0)
        return fail(err, errlen, RT_ERR_USAGE, std::string("world trace: ") + why);
    b->world_tracing = true;
    if (b->world_file.mode != RT_AFILE_STDOUT)  // rows go out in 64 KiB writes
        std::setvbuf(b->world_file.f, nullptr, _IOFBF, 1 << 16);
    std::fputs(kWorldHeader, b->world_file.f);
    return RT_OK;
}

int sim_start(void* impl, double* initial_outputs, char* err, std::size_t errlen)
{
    SimBackend* b = backend(impl);
    const std::string invalid = check_scenario(b->scenario);
    if (!invalid.empty())
        return fail(err, errlen, RT_ERR_USAGE, invalid);
    try {
        b->world.reset(new World(b->scenario, b->period));
        b->judged = false;
    } catch (const std::bad_alloc&) {
        return fail(err, errlen, RT_ERR_USAGE, "out of memory");
    }
    if (!b->world_tracing && !b->scenario.world_trace.empty())
        if (const int rc = open_world_trace(b, err, errlen))
            return rc;
    b->rng = Rng(reactc_world::seed_bits(b->scenario.seed));
    b->distance_rng = Rng(reactc_world::seed_bits(b->scenario.seed) ^ kDistanceStream);
    b->max_cycles = reactc_world::periods_in(b->scenario.max_time, b->period);
    const Command& init = b->world->initial_command();
    b->command[kConveyorSlot] = init.conveyor;
    for (int i = 0; i < kRobotAxes; i++)
        b->command[kRobotSlot + i] = init.robot[i];
    b->command[kGripperSlot] = init.gripper;
    for (const EffectorBinding& e : b->effectors)
        initial_outputs[e.slot] = b->command[e.command];
    return RT_OK;
}

// D3 then D4: truth saturated at the range; a dropout reads the range, else Gaussian noise is
// added and the reading clamped to [0, range]. Draws from distance_rng, in that order.
void read_distances(SimBackend& b, double* out)
{
    const Scenario& s = b.scenario;
    const double range = s.distance_range;
    b.world->distances(range, out[0], out[1]);
    for (int i = 0; i < 2; i++) {
        if (b.distance_rng.chance(s.distance_dropout)) {
            out[i] = range;
            continue;
        }
        if (s.distance_noise > 0.0)
            out[i] = std::clamp(out[i] + s.distance_noise * b.distance_rng.gaussian(), 0.0, range);
    }
}

// Noise in a fixed order (G1 dropout, G1 flip, G2 ..., G3 dropout, G3 flip, G4 ...): a seed
// fixes it. A probability of 0 draws nothing, so a key left at 0 leaves the others' draws.
int sim_read(void* impl, long cycle, double, double* inputs, char*, std::size_t)
{
    SimBackend* b = backend(impl);
    if (cycle >= b->max_cycles)
        return RT_END;
    const SensorTruth& truth = b->world->truth();
    const Scenario& s = b->scenario;
    bool reading[kSensors] = {truth.g1, truth.g2, truth.g3, truth.g4};
    for (int i = kG1; i <= kG2; i++) {
        if (reading[i] && b->rng.chance(s.beam_dropout))
            reading[i] = false;
        if (b->rng.chance(s.beam_noise))
            reading[i] = !reading[i];
    }
    for (int i = kG3; i <= kG4; i++) {
        if (reading[i] && b->rng.chance(s.sensor_dropout))
            reading[i] = false;
        if (b->rng.chance(s.sensor_noise))
            reading[i] = !reading[i];
    }
    double distance[2] = {0.0, 0.0};
    if (b->distances_bound)
        read_distances(*b, distance);
    for (const ReceptorBinding& r : b->receptors)
        inputs[r.slot] = r.sensor >= kD3 ? distance[r.sensor - kD3] : reading[r.sensor] ? 1.0 : 0.0;
    return RT_OK;
}

// One world trace row, gathered in a buffer and written in one call: each value through
// its column's cell (a value that repeats the row before is not formatted again).
struct WorldRow {
    char text[64 * (RT_VALUE_TEXT_MAX + 1)];
    std::size_t n = 0;
    rt_value_cell_t* cells;
    std::size_t column = 0;
    explicit WorldRow(rt_value_cell_t* c) : cells(c) {}
    void put(const char* s, std::size_t len)
    {
        std::memcpy(text + n, s, len);
        n += len;
    }
    void number(double v)
    {
        std::size_t len = 0;
        const char* s = rt_value_format_cell(&cells[column++], RT_REAL, v, &len);
        put(",", 1);
        put(s, len);
    }
    void flag(bool v) { put(v ? ",1" : ",0", 2); }
};

// The world trace's row of period t up to its impact column: the world as the period's
// sensors read it, before its command moves anything.
void put_world_state(WorldRow& row, const World& w, double t)
{
    char text[RT_VALUE_TEXT_MAX];
    const Cylinder cyl = w.cylinder(0);
    const Eigen::Vector3d tip = w.gripper_pose().translation();
    const Fingers fingers = w.fingers();
    const SensorTruth& truth = w.truth();
    rt_value_format_real(text, t);
    row.put(text, std::strlen(text));
    for (double v : {w.belt_position(), cyl.base.x(), cyl.base.y(), cyl.base.z(), cyl.radius})
        row.number(v);
    row.flag(cyl.held);
    for (double v : {tip.x(), tip.y(), tip.z(), w.opening()})
        row.number(v);
    for (const Segment& bar : {fingers.rear_bar, fingers.front_bar})
        for (double v : {bar.from.x(), bar.from.y(), bar.to.x(), bar.to.y()})
            row.number(v);
    for (bool g : {truth.g1, truth.g2, truth.g3, truth.g4})
        row.flag(g);
}

int sim_write(void* impl, long cycle, double t, const double* outputs, char*, std::size_t)
{
    SimBackend* b = backend(impl);
    for (const EffectorBinding& e : b->effectors)
        b->command[e.command] = outputs[e.slot];
    if (!b->world_tracing) {
        b->world->advance(to_command(b->command), cycle, t);
        return RT_OK;
    }
    WorldRow row(b->world_cells);
    put_world_state(row, *b->world, t);
    b->world->advance(to_command(b->command), cycle, t);
    const bool impact_now = b->world->impact() && b->world->impact_cycle() == cycle;
    row.put(impact_now ? ",1\n" : ",0\n", 3);
    std::fwrite(row.text, 1, row.n, b->world_file.f);
    return RT_OK;
}

const char* outcome_name(const World& w, const char* halt)
{
    if (w.impact())
        return RT_OUTCOME_IMPACT;
    if (std::strcmp(halt, RT_HALT_WORD_HALT_ERROR) == 0)
        return RT_OUTCOME_HALT_ERROR;
    if (std::strcmp(halt, RT_HALT_WORD_FAULT) == 0)
        return RT_OUTCOME_FAULT;
    if (std::strcmp(halt, RT_HALT_WORD_HALT_OK) != 0)
        return RT_OUTCOME_TIMEOUT;
    if (w.line())  // a production line is judged by its picks
        return w.picks() == w.cylinder_count() ? "all_picked"
               : w.picks() > 0                 ? "picked_some"
                                               : RT_OUTCOME_FAILURE;
    return w.grasped() ? RT_OUTCOME_SUCCESS : RT_OUTCOME_FAILURE;
}

// A line run's counts (only when the line's keys are in use): picks at the place, drops
// elsewhere, cylinders hit, and picks per minute of the controller's simulated time.
void write_line(FILE* f, const World& w, long cycles, double period)
{
    const double minutes = static_cast<double>(cycles) * period / 60.0;
    std::fprintf(f, "  \"cylinders\": %d,\n  \"picks\": %ld,\n", w.cylinder_count(), w.picks());
    std::fprintf(f, "  \"drops\": %ld,\n  \"impacts\": %ld,\n", w.drops(), w.impacts());
    std::fprintf(f, "  \"picks_per_minute\": ");
    if (minutes > 0)
        rt_report_json_number(f, static_cast<double>(w.picks()) / minutes);
    else
        std::fputs("null", f);
    std::fputs(",\n  \"pick_times\": [", f);
    const char* sep = "";
    for (double t : w.pick_times()) {
        std::fputs(sep, f);
        rt_report_json_number(f, t);
        sep = ", ";
    }
    std::fputs("],\n", f);
}

// `label` then [a, b, c], each a JSON number (or "inf"/"nan": a controller can command those).
void write_numbers(FILE* f, const char* label, std::initializer_list<double> values)
{
    std::fputs(label, f);
    const char* sep = "[";
    for (double v : values) {
        std::fputs(sep, f);
        rt_report_json_number(f, v);
        sep = ", ";
    }
    std::fputc(']', f);
}

// After the last period: let the world settle after a halt (once, however often asked),
// so that the report and a --results row judge the same world.
const char* judge(SimBackend* b, rt_status_t status, int ran_out)
{
    World& w = *b->world;
    const char* halt = rt_report_halt(ran_out ? RT_RUNNING : status);  // ran out: no halt
    if (!b->judged) {
        b->judged = true;
        b->settled = 0;
        if (std::strcmp(halt, RT_HALT_WORD_NONE) != 0 && b->scenario.settle != 0)
            b->settled = w.settle(1.0);
    }
    return halt;
}

int sim_result(void* impl, rt_status_t status, int ran_out, long, rt_result_t* out)
{
    SimBackend* b = backend(impl);
    if (!b->world)
        return RT_ERR_USAGE;
    const char* halt = judge(b, status, ran_out);
    const World& w = *b->world;
    out->outcome = outcome_name(w, halt);
    out->impact = w.impact() ? 1 : 0;
    out->impact_time = w.impact() ? w.impact_time() : std::nan("");
    out->settle_periods = b->settled;
    return RT_OK;
}

int sim_report(void* impl, FILE* f, rt_status_t status, int ran_out, long cycles)
{
    SimBackend* b = backend(impl);
    if (!b->world)
        return RT_ERR_USAGE;
    World& w = *b->world;
    const char* halt = judge(b, status, ran_out);
    const long settled = b->settled;
    const Eigen::Vector3d tip = w.gripper_pose().translation();
    const Cylinder first = w.cylinder(0);
    std::fprintf(f, "{\n  \"backend\": \"sim\",\n  \"outcome\": \"%s\",\n", outcome_name(w, halt));
    std::fprintf(f, "  \"impact\": %s,\n  \"grasped\": %s,\n  \"halt\": \"%s\",\n",
                 w.impact() ? "true" : "false", w.grasped() ? "true" : "false", halt);
    std::fprintf(f, "  \"cycles\": %ld,\n", cycles);
    if (w.impact()) {
        std::fprintf(f, "  \"impact_time\": ");
        rt_report_json_number(f, w.impact_time());
        std::fprintf(f, ",\n  \"impact_cycle\": %ld,\n", w.impact_cycle());
    } else {
        std::fprintf(f, "  \"impact_time\": null,\n  \"impact_cycle\": null,\n");
    }
    std::fprintf(f, "  \"settle_periods\": %ld,\n", settled);
    if (w.line())
        write_line(f, w, cycles, b->period);
    std::fprintf(f, "  \"final\": {\"belt\": ");
    rt_report_json_number(f, w.belt_position());
    write_numbers(f, ", \"gripper\": ", {tip.x(), tip.y(), tip.z()});
    std::fprintf(f, ", \"opening\": ");
    rt_report_json_number(f, w.opening());
    write_numbers(f, ", \"cylinder\": ", {first.base.x(), first.base.y(), first.base.z()});
    std::fprintf(f, ", \"held\": %s},\n", first.held ? "true" : "false");
    std::fprintf(f, "  \"scenario\": {");
    write_scenario_json(f, b->scenario, "    ");
    std::fprintf(f, "  }\n}\n");
    return std::ferror(f) ? RT_ERR_USAGE : RT_OK;
}

int sim_settings(void* impl, FILE* f)
{
    write_settings_json(f, backend(impl)->scenario);
    return std::ferror(f) ? RT_ERR_USAGE : RT_OK;
}

// The run ended as a run ends: the world trace goes into place.
int sim_finish(void* impl, char* err, std::size_t errlen)
{
    SimBackend* b = backend(impl);
    if (!b->world_tracing)
        return RT_OK;
    b->world_tracing = false;
    char why[1024] = "";
    if (rt_afile_commit(&b->world_file, why, sizeof why) < 0)
        return fail(err, errlen, RT_ERR_USAGE, std::string("world trace: ") + why);
    return RT_OK;
}

// Anything not committed (an error, a stop signal) is dropped: no world trace, no temp file.
void sim_close(void* impl)
{
    SimBackend* b = backend(impl);
    if (b->world_tracing)
        rt_afile_abort(&b->world_file);
    delete b;
}

// C++17 has no designated initialisers (C++20 does), so the table is filled field by field:
// each entry is still named, a field added to rt_backend_ops_t cannot shift the rest, and
// constexpr keeps it a constant (static) initialisation, done before any code runs.
constexpr rt_backend_ops_t make_ops()
{
    rt_backend_ops_t ops{};
    ops.name = "sim";
    ops.open = sim_open;
    ops.set = sim_set;
    ops.bind_receptor = sim_bind_receptor;
    ops.bind_effector = sim_bind_effector;
    ops.start = sim_start;
    ops.read = sim_read;
    ops.write = sim_write;
    ops.report = sim_report;
    ops.result = sim_result;
    ops.settings = sim_settings;
    ops.close = sim_close;
    ops.finish = sim_finish;
    return ops;
}

}  // namespace

}  // namespace reactc_sim

extern "C" const rt_backend_ops_t rt_backend_sim = reactc_sim::make_ops();
