/* rt_report.c - the --report JSON when the backend writes none, and JSON helpers for those that do. */
#include "rt_report.h"

#include "rt_value.h"

#include <float.h>
#include <math.h>

const char *rt_report_outcome(rt_status_t status, int ran_out)
{
    if (ran_out || status == RT_RUNNING)
        return RT_OUTCOME_END;
    if (status == RT_HALT_OK)
        return RT_OUTCOME_HALT_OK;
    if (status == RT_HALT_ERROR)
        return RT_OUTCOME_HALT_ERROR;
    return RT_OUTCOME_FAULT;
}

const char *rt_report_halt(rt_status_t status)
{
    switch (status) {
    case RT_HALT_OK:
        return RT_HALT_WORD_HALT_OK;
    case RT_HALT_ERROR:
        return RT_HALT_WORD_HALT_ERROR;
    case RT_FAULT:
        return RT_HALT_WORD_FAULT;
    case RT_RUNNING:
    default:
        return RT_HALT_WORD_NONE;
    }
}

/* Length of the valid UTF-8 sequence at s (2 to 4 bytes), or 0 if it is not one: no
 * overlong forms, no surrogates, nothing above U+10FFFF (RFC 3629). */
static size_t utf8_sequence(const unsigned char *s)
{
    size_t n, i;
    unsigned char lo = 0x80, hi = 0xBF; /* the allowed range of the second byte */
    if (s[0] >= 0xC2 && s[0] <= 0xDF)
        n = 2;
    else if (s[0] >= 0xE0 && s[0] <= 0xEF) {
        n = 3;
        if (s[0] == 0xE0)
            lo = 0xA0;
        else if (s[0] == 0xED)
            hi = 0x9F;
    } else if (s[0] >= 0xF0 && s[0] <= 0xF4) {
        n = 4;
        if (s[0] == 0xF0)
            lo = 0x90;
        else if (s[0] == 0xF4)
            hi = 0x8F;
    } else
        return 0;
    if (s[1] < lo || s[1] > hi)
        return 0;
    for (i = 2; i < n; i++)
        if (s[i] < 0x80 || s[i] > 0xBF)
            return 0;
    return n;
}

void rt_report_json_string(FILE *f, const char *s)
{
    const unsigned char *p = (const unsigned char *)s;
    if (s == NULL) {
        fputs("null", f);
        return;
    }
    fputc('"', f);
    while (*p != '\0') {
        size_t n;
        if (*p == '"' || *p == '\\') {
            fprintf(f, "\\%c", *p++);
        } else if (*p < 0x20) {
            fprintf(f, "\\u%04x", *p++);
        } else if (*p < 0x80) {
            fputc(*p++, f);
        } else if ((n = utf8_sequence(p)) > 0) {
            fwrite(p, 1, n, f);
            p += n;
        } else {
            fputs("\\ufffd", f); /* one replacement character per byte that is not UTF-8 */
            p++;
        }
    }
    fputc('"', f);
}

void rt_report_json_number(FILE *f, double v)
{
    char text[RT_VALUE_TEXT_MAX];
    rt_value_format_short(text, v);
    if (isnan(v) || isinf(v)) /* JSON has no such numbers: a string, as reactc reads them */
        fprintf(f, "\"%s\"", text);
    else
        fputs(text, f);
}

void rt_report_write_generic_fields(FILE *f, const char *outcome, const char *halt,
                                    long cycles, const char *message)
{
    fprintf(f, "{\"outcome\": \"%s\", \"halt\": \"%s\", \"cycles\": %ld, \"message\": ",
            outcome, halt, cycles);
    rt_report_json_string(f, message);
}

void rt_report_write_generic(FILE *f, rt_status_t status, int ran_out, long cycles,
                             const char *message)
{
    rt_report_write_generic_fields(f, rt_report_outcome(status, ran_out),
                                   rt_report_halt(ran_out ? RT_RUNNING : status), cycles,
                                   message);
    fputs("}\n", f);
}

/* A period as JSON: the number, or null for -1 (none). */
static void json_period(FILE *f, long period)
{
    if (period < 0)
        fputs("null", f);
    else
        fprintf(f, "%ld", period);
}

static void json_time(FILE *f, long period, double dt)
{
    if (period < 0)
        fputs("null", f);
    else
        rt_report_json_number(f, (double)period * dt);
}

void rt_report_requirements(FILE *f, const rt_controller_t *ctl, const rt_judgement_t *j)
{
    static const char *const verdicts[] = {RT_VERDICT_WORDS};
    size_t i;
    fputs(", \"requirements\": {", f);
    for (i = 0; i < ctl->n_requirements; i++) {
        const rt_requirement_desc_t *d = &ctl->requirements[i];
        int v = j[i].verdict >= 0 && j[i].verdict <= RT_VERDICT_FAULT ? j[i].verdict : RT_VERDICT_FAULT;
        fputs(i > 0 ? ", " : "", f);
        rt_report_json_string(f, d->name);
        fputs(": {\"verdict\": ", f);
        rt_report_json_string(f, verdicts[v]);
        fputs(", \"robustness\": ", f);
        rt_report_json_number(f, j[i].robustness);
        fputs(", \"first_violation_period\": ", f);
        json_period(f, j[i].first_violation);
        fputs(", \"first_violation_time\": ", f);
        json_time(f, j[i].first_violation, ctl->period);
        fputs(", \"first_fault_period\": ", f);
        json_period(f, j[i].first_fault);
        fprintf(f, ", \"periods\": %ld, \"horizon\": %ld, \"formula\": ", j[i].periods, d->horizon);
        rt_report_json_string(f, d->text);
        fputc('}', f);
    }
    fputc('}', f);
}

void rt_results_requirements_header(FILE *f, const rt_controller_t *ctl)
{
    size_t i;
    for (i = 0; i < ctl->n_requirements; i++)
        fprintf(f, "," RT_VERDICT_PREFIX "%s," RT_ROBUSTNESS_PREFIX "%s", ctl->requirements[i].name,
                ctl->requirements[i].name);
}

void rt_results_requirements(FILE *f, const rt_controller_t *ctl, const rt_judgement_t *j)
{
    static const char *const verdicts[] = {RT_VERDICT_WORDS};
    size_t i;
    for (i = 0; i < ctl->n_requirements; i++) {
        int v = j[i].verdict >= 0 && j[i].verdict <= RT_VERDICT_FAULT ? j[i].verdict : RT_VERDICT_FAULT;
        double x = j[i].robustness;
        fprintf(f, ",%s,", verdicts[v]);
        if (x != x)
            fputs("nan", f);
        else if (x > DBL_MAX || x < -DBL_MAX)
            fputs(x > 0 ? "inf" : "-inf", f);
        else
            rt_report_json_number(f, x); /* as the report writes it */
    }
}
