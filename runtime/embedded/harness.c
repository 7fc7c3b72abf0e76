/* harness.c - replay a trace CSV through a controller's step on a bare-metal Cortex-M and
 * write the trace back: a platform of the runtime, whose trace reader (rt_trace_read.c) and
 * trace writer (rt_trace_write.c) it runs over semihosting files, as the host's replay
 * backend and --trace run them over stdio (docs/replay-input.md). The command line
 * (semihosting) is: hx in=IN.csv [trace=OUT.csv] [steps=STEPS.txt] [init.NAME=VALUE]...
 * [set.PARAM=VALUE]...
 *
 * STEPS.txt gets a calibration line and then the SysTick ticks of every step. Under QEMU
 * with -icount, ticks are a fixed multiple of instructions; the calibration line measures it:
 * "# empty E loop N L" is an empty measurement (E ticks) and a loop of N instructions (L). */
#include "hx.h"
#include "rt_io.h"
#include "rt_trace.h"
#include "rt_trace_read.h"
#include "rt_value.h"
#include "semihost.h"

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* The limits are the host replay's (a 64 KiB line, RT_REPLAY_LINE_MAX), for a board with
 * megabytes of RAM. A small one (the micro:bit's 16 KiB) is built with smaller ones:
 * -DHX_LINE_MAX=... and the rest; a longer input line is then an error naming its row. */
#ifndef HX_LINE_MAX
#define HX_LINE_MAX 65536
#endif
#ifndef HX_MAX_COLUMNS
#define HX_MAX_COLUMNS 512
#endif
#ifndef HX_MAX_SLOTS
#define HX_MAX_SLOTS 256
#endif
#ifndef HX_MAX_REQUIREMENTS /* the requirements a controller may monitor */
#define HX_MAX_REQUIREMENTS 64
#endif
#ifndef HX_MAX_INIT
#define HX_MAX_INIT 64
#endif
#ifndef HX_IO_BUF
#define HX_IO_BUF 4096 /* bytes buffered per semihosting read or write */
#endif

/* ---- the step counter: SysTick, counting down at the core clock, 24 bits ------------- */

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static void counter_start(void)
{
    SYST_RVR = 0xFFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 5u; /* enable, core clock, no interrupt */
}

static uint32_t counter_read(void)
{
    return SYST_CVR;
}

static uint32_t ticks_between(uint32_t start, uint32_t end)
{
    return (start - end) & 0xFFFFFFu; /* it counts down, and wraps every 2^24 ticks */
}

/* ---- the platform: semihosting files ------------------------------------------------ */

/* A host file through semihosting, as the runtime's writer and line reader take them; a
 * handle < 0 is no file: what is written to it goes nowhere. */
static int sh_sink(void *ctx, const char *data, size_t n)
{
    int handle = *(const int *)ctx;
    return handle < 0 ? 0 : sh_write(handle, data, n);
}

static long sh_source(void *ctx, char *buf, size_t n)
{
    return sh_read(*(const int *)ctx, buf, n);
}

static void say(const char *prefix, const char *text)
{
    int h = sh_open(":tt", 8); /* stderr */
    if (h >= 0) {
        sh_write(h, prefix, strlen(prefix));
        sh_write(h, text, strlen(text));
        sh_write(h, "\n", 1);
    }
}

static void say_warning(void *ctx, const char *text)
{
    (void)ctx;
    say("", text);
}

static void say_error(const char *fmt, const char *a, const char *b)
{
    char text[512];
    snprintf(text, sizeof text, fmt, a, b);
    say("hx: error: ", text);
}

static int trace_handle = -1, steps_handle = -1, input_handle = -1;
static char trace_buf[HX_IO_BUF], steps_buf[HX_IO_BUF];
static rt_out_t trace_out, steps_out;

/* How the run ended, on stderr, in the host runtime's words (rt_main.c's summarize). */
static void say_end(const hx_controller *c, int code, long periods, const double *inputs)
{
    char text[640], value[RT_VALUE_TEXT_MAX];
    const char *what = code == RT_EXIT_HALT_OK      ? RT_SAYS_HALT_OK
                       : code == RT_EXIT_HALT_ERROR ? RT_SAYS_HALT_ERROR
                       : code == RT_EXIT_FAULT      ? RT_SAYS_FAULT
                                                    : RT_SAYS_END;
    const char *message = code == RT_EXIT_HALT_ERROR || code == RT_EXIT_FAULT ? c->message(c->state) : NULL;
    int h = sh_open(":tt", 8), receptor;
    size_t n = 0;
    if (h < 0)
        return;
    text[0] = '\0';
    if (code == RT_EXIT_HALT_ERROR) {
        snprintf(text, sizeof text, "%s: halt error: %s\n", c->name, message != NULL ? message : "(no message)");
    } else if (code == RT_EXIT_FAULT && message != NULL) {
        receptor = c->fault_receptor(c->state);
        if (receptor >= 0 && (size_t)receptor < c->n_receptors) {
            rt_value_format_real(value, inputs[receptor]);
            snprintf(text, sizeof text, "%s: fault: %s (it read %s)\n", c->name, message, value);
        } else {
            snprintf(text, sizeof text, "%s: fault: %s\n", c->name, message);
        }
    }
    n = strlen(text);
    snprintf(text + n, sizeof text - n, "%s: %s after %ld period%s (%g s)\n", c->name, what, periods,
             periods == 1 ? "" : "s", (double)periods * c->period);
    sh_write(h, text, strlen(text));
}

/* ---- the replay input: the runtime's trace reader (rt_trace_read.c) -------------------- */

static char input_buf[HX_IO_BUF];
static char input_line[HX_LINE_MAX + 2];
static char header[HX_LINE_MAX + 1];
static char *names[HX_MAX_COLUMNS];
static char *fields[HX_MAX_COLUMNS];
static rt_trace_in_t input;
static char err[512];

/* ---- the command line ---------------------------------------------------------------- */

typedef struct init {
    const char *name;
    double value;
} init_t;

static char cmdline[2048];

/* The next space-separated word of *rest, NUL-terminated in place; NULL after the last. */
static char *next_word(char **rest)
{
    char *p = *rest, *word;
    while (*p == ' ')
        p++;
    if (*p == '\0')
        return NULL;
    word = p;
    while (*p != ' ' && *p != '\0')
        p++;
    if (*p == ' ')
        *p++ = '\0';
    *rest = p;
    return word;
}

/* ---- the replay ---------------------------------------------------------------------- */

static void calibrate(void)
{
    uint32_t a, b, c, d;
    char text[96];
    a = counter_read();
    b = counter_read();
    c = counter_read();
    /* 1 + 2 * 1000 instructions: mov, then 1000 times subs and bne */
    __asm__ volatile(".syntax unified\n\tmovs r0, #250\n\tlsls r0, r0, #2\n1:\tsubs r0, r0, #1\n\tbne 1b"
                     ::: "r0", "cc");
    d = counter_read();
    snprintf(text, sizeof text, "# empty %lu loop 2002 %lu\n", (unsigned long)ticks_between(a, b),
             (unsigned long)ticks_between(c, d));
    rt_out_puts(&steps_out, text);
}

int hx_main(const hx_controller *c)
{
    static double inputs[HX_MAX_SLOTS], outputs[HX_MAX_SLOTS], virtuals[HX_MAX_SLOTS];
    static size_t column_of[HX_MAX_SLOTS];
    static rt_judgement_t judgements[HX_MAX_REQUIREMENTS]; /* the requirements' robustness of each row */
    static init_t inits[HX_MAX_INIT];
    const char *in_path = NULL, *trace_path = NULL, *steps_path = NULL;
    size_t n_init = 0, i, k;
    char *tok, *rest;
    long cycle;
    int status = HX_RUNNING, rc, code;
    rt_lines_t lines;
    rt_trace_layout_t layout;

    if (c->n_receptors > HX_MAX_SLOTS || c->n_outputs > HX_MAX_SLOTS || c->n_virtuals > HX_MAX_SLOTS
        || c->n_requirements > HX_MAX_REQUIREMENTS) {
        say_error("%s%s: too many channels for this harness", "", "");
        return RT_EXIT_USAGE;
    }
    if (sh_cmdline(cmdline, sizeof cmdline) != 0) {
        say_error("%s%s: no semihosting command line", "", "");
        return RT_EXIT_USAGE;
    }
    rest = cmdline;
    next_word(&rest); /* the program's name */
    while ((tok = next_word(&rest)) != NULL) {
        if (strncmp(tok, "in=", 3) == 0) {
            in_path = tok + 3;
        } else if (strncmp(tok, "trace=", 6) == 0) {
            trace_path = tok + 6;
        } else if (strncmp(tok, "steps=", 6) == 0) {
            steps_path = tok + 6;
        } else if ((strncmp(tok, "init.", 5) == 0 || strncmp(tok, "set.", 4) == 0)
                   && strchr(tok, '=') != NULL && n_init < HX_MAX_INIT) {
            char *eq = strchr(tok, '='), *end;
            *eq = '\0';
            inits[n_init].name = tok;
            inits[n_init].value = strtod(eq + 1, &end);
            if (end == eq + 1 || *end != '\0') {
                say_error("%s=%s: not a number", tok, eq + 1);
                return RT_EXIT_USAGE;
            }
            n_init++;
        } else {
            say_error("unknown argument '%s'%s", tok, "");
            return RT_EXIT_USAGE;
        }
    }
    if (in_path == NULL) {
        say_error("replay needs in=F, a trace CSV to read receptors from%s%s", "", "");
        return RT_EXIT_USAGE;
    }
    input_handle = sh_open(in_path, SH_MODE_READ);
    if (input_handle < 0) {
        say_error("cannot read '%s'%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    rt_lines_init(&lines, sh_source, &input_handle, input_buf, sizeof input_buf, input_line, HX_LINE_MAX);
    rt_trace_in_init(&input, &lines, in_path, c->period, header, say_warning, NULL);
    if (rt_trace_in_read_header(&input, err, sizeof err) < 0) {
        say_error("%s%s", err, "");
        return RT_EXIT_USAGE;
    }
    if (input.n_columns > HX_MAX_COLUMNS) {
        say_error("%s:1: more columns than this harness takes (HX_MAX_COLUMNS)%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    if (rt_trace_in_split_header(&input, names, fields, err, sizeof err) < 0) {
        say_error("%s%s", err, "");
        return RT_EXIT_USAGE;
    }
    for (i = 0; i < c->n_receptors; i++) {
        if (!rt_trace_in_column(&input, c->receptor_channels[i], &column_of[i], err, sizeof err)) {
            say_error("%s%s", err, "");
            return RT_EXIT_USAGE;
        }
    }
    for (i = 0; i < c->n_outputs; i++)
        outputs[i] = 0.0;
    for (k = 0; k < n_init; k++) {
        const char *name = inits[k].name;
        if (name[0] == 's')
            continue; /* a param: set after the reset */
        for (i = 0; i < c->n_outputs && strcmp(c->output_names[i], name + 5) != 0; i++) {
        }
        if (i == c->n_outputs) {
            say_error("replay: --set %s names no effector output%s", name, "");
            return RT_EXIT_USAGE;
        }
        outputs[i] = inits[k].value;
    }
    trace_handle = trace_path != NULL ? sh_open(trace_path, SH_MODE_WRITE) : -1;
    steps_handle = steps_path != NULL ? sh_open(steps_path, SH_MODE_WRITE) : -1;
    if ((trace_path != NULL && trace_handle < 0) || (steps_path != NULL && steps_handle < 0)) {
        say_error("cannot write '%s'%s", trace_path != NULL && trace_handle < 0 ? trace_path : steps_path, "");
        return RT_EXIT_USAGE;
    }
    rt_out_init(&trace_out, trace_buf, sizeof trace_buf, sh_sink, &trace_handle);
    rt_out_init(&steps_out, steps_buf, sizeof steps_buf, sh_sink, &steps_handle);
    layout.n_receptors = c->n_receptors;
    layout.receptors = c->receptor_channels;
    layout.n_virtuals = c->n_virtuals;
    layout.virtuals = c->virtual_names;
    layout.virtual_kinds = c->virtual_kinds;
    layout.n_outputs = c->n_outputs;
    layout.outputs = c->output_names;
    layout.cells = NULL; /* no cells: a board has the RAM for the row alone */
    layout.n_requirements = c->n_requirements;
    layout.requirements = c->requirement_names;
    if (trace_handle >= 0)
        rt_trace_put_header(&trace_out, &layout);
    counter_start();
    calibrate();
    c->reset(c->state, outputs);
    for (k = 0; k < n_init; k++) {
        if (inits[k].name[0] == 's' && c->set_param(c->state, inits[k].name + 4, inits[k].value) != 0) {
            say_error("--set %s: no such param, or a value it refuses%s", inits[k].name + 4, "");
            return RT_EXIT_USAGE;
        }
    }

    code = RT_EXIT_END;
    for (cycle = 0;; cycle++) {
        hx_step_info hx;
        rt_step_info_t info;
        uint32_t t0, t1;
        char text[24];
        double t = (double)cycle * c->period;
        rc = rt_trace_in_row(&input, cycle, t, err, sizeof err);
        for (i = 0; i < c->n_receptors && rc == RT_OK; i++)
            rc = rt_trace_in_number(&input, column_of[i], &inputs[i], err, sizeof err);
        if (rc == RT_END)
            break;
        if (rc < 0) {
            say_error("%s%s", err, "");
            return RT_EXIT_USAGE;
        }
        t0 = counter_read();
        status = c->step(c->state, inputs, outputs, virtuals);
        t1 = counter_read();
        c->info(c->state, &hx);
        info.task = hx.task;
        info.subspace = hx.subspace;
        info.reaction = hx.reaction;
        info.step = hx.step;
        info.message = NULL;
        info.judgements = c->n_requirements > 0 ? judgements : NULL;
        for (i = 0; i < c->n_requirements; i++)
            judgements[i].judged = c->judged(c->state, i, &judgements[i].value);
        snprintf(text, sizeof text, "%lu\n", (unsigned long)ticks_between(t0, t1));
        rt_out_puts(&steps_out, text);
        if (trace_handle >= 0)
            rt_trace_put_row(&trace_out, &layout, t, &info, inputs, virtuals, outputs);
        if (status != HX_RUNNING) {
            code = status == HX_HALT_OK ? RT_EXIT_HALT_OK : status == HX_HALT_ERROR ? RT_EXIT_HALT_ERROR : RT_EXIT_FAULT;
            cycle++; /* this period ran */
            break;
        }
    }
    if (c->n_requirements > 0)
        c->finish(c->state); /* the pending periods; a step that halted did it already */
    if (rt_out_flush(&trace_out) < 0 || rt_out_flush(&steps_out) < 0) {
        say_error("writing the trace failed%s%s", "", "");
        return RT_EXIT_USAGE;
    }
    if (trace_handle >= 0)
        sh_close(trace_handle);
    if (steps_handle >= 0)
        sh_close(steps_handle);
    sh_close(input_handle);
    say_end(c, code, cycle, inputs);
    return code;
}
