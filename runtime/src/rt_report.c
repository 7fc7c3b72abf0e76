/* rt_report.c - the --report JSON when the backend writes none, and JSON helpers for those that do. */
#include "rt_report.h"

const char *rt_report_outcome(rt_status_t status, int ran_out)
{
    if (ran_out || status == RT_RUNNING)
        return "input_end";
    if (status == RT_HALT_OK)
        return "halted_ok";
    if (status == RT_HALT_ERROR)
        return "halted_error";
    return "fault";
}

const char *rt_report_halt(rt_status_t status)
{
    switch (status) {
    case RT_HALT_OK:
        return "ok";
    case RT_HALT_ERROR:
        return "error";
    case RT_FAULT:
        return "fault";
    case RT_RUNNING:
    default:
        return "none";
    }
}

void rt_report_json_string(FILE *f, const char *s)
{
    if (s == NULL) {
        fputs("null", f);
        return;
    }
    fputc('"', f);
    for (; *s != '\0'; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\')
            fprintf(f, "\\%c", c);
        else if (c == '\n')
            fputs("\\n", f);
        else if (c < 0x20)
            fprintf(f, "\\u%04x", c);
        else
            fputc(c, f);
    }
    fputc('"', f);
}

void rt_report_write_generic(FILE *f, rt_status_t status, int ran_out, long cycles,
                             const char *message)
{
    fprintf(f, "{\"outcome\": \"%s\", \"halt\": \"%s\", \"cycles\": %ld, \"message\": ",
            rt_report_outcome(status, ran_out), rt_report_halt(ran_out ? RT_RUNNING : status),
            cycles);
    rt_report_json_string(f, message);
    fputs("}\n", f);
}
