// backend.cpp - a MuJoCo world as an rt_backend_ops_t (docs/mujoco.md): open (the model read
// and compiled afresh), --set, close, and the ops table; the rest is in the files backend.hpp
// names.
#include "backend.hpp"

namespace reactc_mujoco {

// MuJoCo's errors would exit the process: report them and exit 2 like any usage error.
void on_error(const char* msg)
{
    std::fprintf(stderr, "mujoco: error: %s\n", msg);
    std::exit(RT_EXIT_USAGE);
}
// MuJoCo's warnings come through this hook with their text; which one it was, the counts in
// mjData say after the step (stepping.cpp's check_warnings). The text is kept for that.
char warning_text[512];
void on_warning(const char* msg)
{
    std::snprintf(warning_text, sizeof warning_text, "%s", msg);
}

const char* last_warning() { return warning_text; }

std::string check_substeps(Backend* b)
{
    const double h = b->m->opt.timestep;
    const double ratio = b->period / h;
    char text[320];
    if (!(std::isfinite(h) && h > 0)) {
        std::snprintf(text, sizeof text, "mujoco.timestep = %g: MuJoCo's timestep must be a finite number above 0 "
                      "(the model's <option timestep=...> or --set mujoco.timestep=...)", h);
        return text;
    }
    if (!(ratio <= kMaxSubsteps)) {
        std::snprintf(text, sizeof text, "mujoco.timestep = %g s makes %.6g substeps of the controller's period %g s, "
                      "more than the limit of %.0f: use a larger timestep", h, ratio, b->period, kMaxSubsteps);
        return text;
    }
    const double n = std::round(ratio);
    if (n < 1 || std::fabs(ratio - n) > 1e-9 * n) {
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
    bool unknown = false;
    const std::string why = set_key(b->sc, key, value, b->m, b->model_path, &unknown);
    if (!why.empty()) return fail(err, errlen, unknown ? RT_ERR_UNKNOWN : RT_ERR_USAGE, std::string(key) + ": " + why);
    if (std::strcmp(key, "mujoco.timestep") == 0) {
        b->m->opt.timestep = b->sc.timestep;
        const std::string bad = check_substeps(b);
        if (!bad.empty()) return fail(err, errlen, RT_ERR_USAGE, bad);
    }
    return RT_OK;
} catch (const std::bad_alloc&) {
    return fail(err, errlen, RT_ERR_USAGE, "out of memory");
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


}  // namespace reactc_mujoco

extern "C" const rt_backend_ops_t rt_backend_mujoco = reactc_mujoco::make_ops();
