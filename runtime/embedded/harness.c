/* harness.c - replay a trace CSV through a controller's step on a bare-metal Cortex-M and
 * write the trace back, in the format of the host binary's --trace (runtime/src/rt_trace.c),
 * reading the input as runtime/replay/replay.c does (docs/replay-input.md). The command line
 * (semihosting) is: hx in=IN.csv [trace=OUT.csv] [steps=STEPS.txt] [init.NAME=VALUE]...
 * [set.PARAM=VALUE]...
 *
 * STEPS.txt gets a calibration line and then the SysTick ticks of every step. Under QEMU
 * with -icount, ticks are a fixed multiple of instructions; the calibration line measures it:
 * "# empty E loop N L" is an empty measurement (E ticks) and a loop of N instructions (L). */
#include "hx.h"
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
#ifndef HX_MAX_INIT
#define HX_MAX_INIT 64
#endif
#ifndef HX_IO_BUF
#define HX_IO_BUF 4096 /* bytes buffered per semihosting read or write */
#endif
#define HX_TEXT RT_VALUE_TEXT_MAX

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

/* ---- buffered output to a host file ------------------------------------------------- */

typedef struct out {
    int handle;
    size_t n;
    int failed;
    char buf[HX_IO_BUF];
} out_t;

static void out_flush(out_t *o)
{
    if (o->handle >= 0 && o->n > 0 && sh_write(o->handle, o->buf, o->n) != 0)
        o->failed = 1;
    o->n = 0;
}

static void out_put(out_t *o, const char *s)
{
    size_t len = strlen(s);
    if (o->handle < 0)
        return;
    if (o->n + len > sizeof o->buf)
        out_flush(o);
    if (len > sizeof o->buf) {
        if (sh_write(o->handle, s, len) != 0)
            o->failed = 1;
        return;
    }
    memcpy(o->buf + o->n, s, len);
    o->n += len;
}

static out_t trace_out, steps_out;

static void say_error(const char *fmt, const char *a, const char *b)
{
    char text[512];
    int h = sh_open(":tt", 8); /* stderr */
    int n = snprintf(text, sizeof text, "hx: error: ");
    snprintf(text + n, sizeof text - (size_t)n, fmt, a, b);
    strncat(text, "\n", sizeof text - strlen(text) - 1);
    if (h >= 0)
        sh_write(h, text, strlen(text));
}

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

/* ---- the trace's number format: the host runtime's own (rt_value.c, linked in) ------- */

static void format_value(char *buf, int kind, double v)
{
    rt_value_format(buf, (rt_kind_t)kind, v);
}

static void put_value(out_t *o, int kind, double v)
{
    char text[HX_TEXT + 1];
    text[0] = ',';
    format_value(text + 1, kind, v);
    out_put(o, text);
}

static void put_field(out_t *o, const char *s)
{
    out_put(o, ",");
    out_put(o, s != NULL ? s : "");
}

static void write_header(out_t *o, const hx_controller *c)
{
    size_t i;
    out_put(o, RT_TRACE_FIXED_COLUMNS);
    for (i = 0; i < c->n_receptors; i++)
        put_field(o, c->receptor_channels[i]);
    for (i = 0; i < c->n_virtuals; i++)
        put_field(o, c->virtual_names[i]);
    for (i = 0; i < c->n_outputs; i++)
        put_field(o, c->output_names[i]);
    out_put(o, "\n");
}

static void write_row(out_t *o, const hx_controller *c, double t, const hx_step_info *info,
                      const double *in, const double *virt, const double *outs)
{
    char text[HX_TEXT + 8];
    size_t i;
    format_value(text, RT_REAL, t);
    out_put(o, text);
    put_field(o, info->task);
    put_field(o, info->subspace);
    put_field(o, info->reaction);
    snprintf(text, sizeof text, ",%ld", info->step);
    out_put(o, text);
    for (i = 0; i < c->n_receptors; i++)
        put_value(o, RT_REAL, in[i]);
    for (i = 0; i < c->n_virtuals; i++)
        put_value(o, c->virtual_kinds[i], virt[i]);
    for (i = 0; i < c->n_outputs; i++)
        put_value(o, RT_REAL, outs[i]);
    out_put(o, "\n");
}

/* ---- the replay input (replay.c) ---------------------------------------------------- */

typedef struct in {
    int handle;
    size_t pos, len;
    int eof;
    long line_no;
    long blank_line;
    char buf[HX_IO_BUF];
    char line[HX_LINE_MAX + 2];
} in_t;

static in_t input;
static char header[HX_LINE_MAX + 1];
static char *names[HX_MAX_COLUMNS];
static char *fields[HX_MAX_COLUMNS];

static int next_byte(in_t *r)
{
    if (r->pos == r->len) {
        long n = r->eof ? 0 : sh_read(r->handle, r->buf, sizeof r->buf);
        if (n <= 0) {
            r->eof = 1;
            return -1;
        }
        r->pos = 0;
        r->len = (size_t)n;
    }
    return (unsigned char)r->buf[r->pos++];
}

/* 1 a line, 0 the end, -1 an error (said). */
static int next_line(in_t *r, const char *path)
{
    size_t len = 0;
    int c;
    char where[32];
    r->line_no++;
    snprintf(where, sizeof where, "%ld", r->line_no);
    while ((c = next_byte(r)) >= 0 && c != '\n') {
        if (len == HX_LINE_MAX + 1) {
            say_error("%s:%s: line longer than 65536 bytes", path, where);
            return -1;
        }
        if (c == 0) {
            say_error("%s:%s: NUL byte in the line", path, where);
            return -1;
        }
        r->line[len++] = (char)c;
    }
    if (c < 0 && len == 0) {
        r->line_no--;
        return 0;
    }
    if (c == '\n' && len > 0 && r->line[len - 1] == '\r')
        len--;
    if (len > HX_LINE_MAX) {
        say_error("%s:%s: line longer than 65536 bytes", path, where);
        return -1;
    }
    r->line[len] = '\0';
    return 1;
}

static size_t split(char *line, char **out, size_t max)
{
    size_t n = 0;
    char *p = line;
    for (;;) {
        char *comma = strchr(p, ',');
        if (n < max)
            out[n] = p;
        n++;
        if (comma == NULL)
            return n;
        *comma = '\0';
        p = comma + 1;
    }
}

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
    out_put(&steps_out, text);
}

int hx_main(const hx_controller *c)
{
    static double inputs[HX_MAX_SLOTS], outputs[HX_MAX_SLOTS], virtuals[HX_MAX_SLOTS];
    static size_t column_of[HX_MAX_SLOTS];
    static init_t inits[HX_MAX_INIT];
    const char *in_path = NULL, *trace_path = NULL, *steps_path = NULL;
    size_t n_init = 0, n_columns, i, k;
    char *tok, *rest;
    long cycle;
    int status = HX_RUNNING, rc, code;
    char where[32];

    if (c->n_receptors > HX_MAX_SLOTS || c->n_outputs > HX_MAX_SLOTS || c->n_virtuals > HX_MAX_SLOTS) {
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
    input.handle = sh_open(in_path, SH_MODE_READ);
    if (input.handle < 0) {
        say_error("cannot read '%s'%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    rc = next_line(&input, in_path);
    if (rc < 0)
        return RT_EXIT_USAGE;
    if (rc == 0 || input.line[0] == '\0') {
        say_error("%s:1: no header line; expected a trace CSV%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    strcpy(header, input.line);
    n_columns = split(header, names, HX_MAX_COLUMNS);
    if (n_columns > HX_MAX_COLUMNS) {
        say_error("%s:1: more than 512 columns%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    for (k = 0; k < n_columns && strcmp(names[k], "t") != 0; k++) {
    }
    if (k == n_columns) {
        say_error("%s:1: the header has no 't' column; expected a trace CSV%s", in_path, "");
        return RT_EXIT_USAGE;
    }
    for (i = 0; i < c->n_receptors; i++) {
        for (k = 0; k < n_columns && strcmp(names[k], c->receptor_channels[i]) != 0; k++) {
        }
        if (k == n_columns) {
            say_error("replay input %s has no column '%s'", in_path, c->receptor_channels[i]);
            return RT_EXIT_USAGE;
        }
        column_of[i] = k;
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
    trace_out.handle = trace_path != NULL ? sh_open(trace_path, SH_MODE_WRITE) : -1;
    steps_out.handle = steps_path != NULL ? sh_open(steps_path, SH_MODE_WRITE) : -1;
    if ((trace_path != NULL && trace_out.handle < 0) || (steps_path != NULL && steps_out.handle < 0)) {
        say_error("cannot write '%s'%s", trace_path != NULL && trace_out.handle < 0 ? trace_path : steps_path, "");
        return RT_EXIT_USAGE;
    }
    write_header(&trace_out, c);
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
        hx_step_info info;
        uint32_t t0, t1;
        char text[24];
        for (;;) { /* the next non-blank line; blank ones only at the end */
            rc = next_line(&input, in_path);
            if (rc <= 0 || input.line[0] != '\0')
                break;
            if (input.blank_line == 0)
                input.blank_line = input.line_no;
        }
        if (rc < 0)
            return RT_EXIT_USAGE;
        if (rc == 0)
            break;
        if (input.blank_line != 0) {
            snprintf(where, sizeof where, "%ld", input.blank_line);
            say_error("%s:%s: blank line inside the trace", in_path, where);
            return RT_EXIT_USAGE;
        }
        snprintf(where, sizeof where, "%ld", input.line_no);
        if (split(input.line, fields, HX_MAX_COLUMNS) != n_columns) {
            say_error("%s:%s: row has the wrong number of fields", in_path, where);
            return RT_EXIT_USAGE;
        }
        for (i = 0; i < c->n_receptors; i++) {
            const char *text_in = fields[column_of[i]];
            if (!rt_value_is_number(text_in)) {
                say_error("%s:%s: a receptor field is not a number", in_path, where);
                return RT_EXIT_USAGE;
            }
            inputs[i] = strtod(text_in, NULL);
        }
        t0 = counter_read();
        status = c->step(c->state, inputs, outputs, virtuals);
        t1 = counter_read();
        c->info(c->state, &info);
        snprintf(text, sizeof text, "%lu\n", (unsigned long)ticks_between(t0, t1));
        out_put(&steps_out, text);
        write_row(&trace_out, c, (double)cycle * c->period, &info, inputs, virtuals, outputs);
        if (status != HX_RUNNING) {
            code = status == HX_HALT_OK ? RT_EXIT_HALT_OK : status == HX_HALT_ERROR ? RT_EXIT_HALT_ERROR : RT_EXIT_FAULT;
            cycle++; /* this period ran */
            break;
        }
    }
    out_flush(&trace_out);
    out_flush(&steps_out);
    if (trace_out.failed || steps_out.failed) {
        say_error("writing the trace failed%s%s", "", "");
        return RT_EXIT_USAGE;
    }
    if (trace_out.handle >= 0)
        sh_close(trace_out.handle);
    if (steps_out.handle >= 0)
        sh_close(steps_out.handle);
    sh_close(input.handle);
    say_end(c, code, cycle, inputs);
    return code;
}
