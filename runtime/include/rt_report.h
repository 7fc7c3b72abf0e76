/* rt_report.h - the --report JSON when the backend writes none, and JSON helpers for those that do. */
#ifndef REACTC_RT_REPORT_H
#define REACTC_RT_REPORT_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The run's outcome word: halted_ok, halted_error, fault or input_end (ran_out). */
const char *rt_report_outcome(rt_status_t status, int ran_out);

/* The halt word: ok, error, fault, or none (still running when the run stopped). */
const char *rt_report_halt(rt_status_t status);

/* Write s as a JSON string literal, or null when s is NULL. Valid JSON whatever the bytes:
 * control characters as \u00XX, each byte that is not part of valid UTF-8 as \ufffd. */
void rt_report_json_string(FILE *f, const char *s);

/* Write v as a JSON number (the shortest %.15g/%.17g text that reads back as v); JSON has
 * no infinity or NaN, so those are the strings "inf", "-inf" and "nan", as in the trace. */
void rt_report_json_number(FILE *f, double v);

/* Write {"outcome", "halt", "cycles", "message"} and a newline to f. */
void rt_report_write_generic(FILE *f, rt_status_t status, int ran_out, long cycles,
                             const char *message);

/* The same object without its closing "}\n", for the runtime to add fields (a --realtime
 * run's "realtime"); outcome and halt are written as given. */
void rt_report_write_generic_fields(FILE *f, const char *outcome, const char *halt,
                                    long cycles, const char *message);

/* Write `, "requirements": {NAME: {"verdict", "robustness", "first_violation_period",
 * "first_violation_time", "first_fault_period", "periods", "horizon", "formula"}, ...}`: the
 * controller's requirements as the run left them (j[n_requirements]), to end a report's object. */
void rt_report_requirements(FILE *f, const rt_controller_t *ctl, const rt_judgement_t *j);

/* A --results file's columns of the requirements: `,req.NAME,rob.NAME` for each (the header),
 * and a row's `,VERDICT,ROBUSTNESS` (satisfied, violated or fault; the run's robustness as
 * the report writes a number, inf, -inf or nan), no line end. */
void rt_results_requirements_header(FILE *f, const rt_controller_t *ctl);
void rt_results_requirements(FILE *f, const rt_controller_t *ctl, const rt_judgement_t *j);

#ifdef __cplusplus
}
#endif
#endif
