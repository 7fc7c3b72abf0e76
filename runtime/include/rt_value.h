/* rt_value.h - channel values as text: the trace's number format and --set parsing. */
#ifndef REACTC_RT_VALUE_H
#define REACTC_RT_VALUE_H

#include "rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Longest text rt_value_format writes, with its terminating NUL ("%.17g" needs 25). */
#define RT_VALUE_TEXT_MAX 32

/* Write v as the trace does: "%.17g", with NaN as "nan" and infinities as "inf"/"-inf". */
void rt_value_format_real(char buf[RT_VALUE_TEXT_MAX], double v);

/* Write v as the shortest of "%.15g" and "%.17g" that reads back as v (nan, inf, -inf as the
 * trace writes them): the number a message or a report shows. */
void rt_value_format_short(char buf[RT_VALUE_TEXT_MAX], double v);

/* Write v by kind: bool 0/1, int as a decimal integer (truncated), real as above. */
void rt_value_format(char buf[RT_VALUE_TEXT_MAX], rt_kind_t kind, double v);

/* The last value a column printed and its text: a value that repeats is not formatted again. */
typedef struct rt_value_cell {
    double value;
    char text[RT_VALUE_TEXT_MAX];
    unsigned char len; /* the text's length; 0: the cell is empty */
} rt_value_cell_t;

/* v by kind as rt_value_format writes it, through cell (zeroed at first): formatted only
 * when v is not the cell's value bit for bit (-0 is not 0); the text, its length in *len. */
const char *rt_value_format_cell(rt_value_cell_t *cell, rt_kind_t kind, double v, size_t *len);

/* Parse the text of a --set value of kind: bool true/false/0/1, int a decimal integer that
 * int64 holds, real a finite number in the replay's syntax; 0 or RT_ERR_USAGE. reactc.facts'
 * parse_value reads it the same (tests/runtime/test_facts.py). */
int rt_value_parse(rt_kind_t kind, const char *text, double *out);

/* Whether text is a replay number (docs/replay-input.md): [+-]?(D+(.D+)?|.D+)([eE][+-]?D+)?
 * with D a digit 0-9, or [+-]?nan or [+-]?inf exactly: what the trace writer prints, and
 * not the spaces, hex, "infinity", "nan(...)" or "5." that strtod would also take. */
int rt_value_is_number(const char *text);

/* The kind's name as the language spells it ("bool", "int", "real"). */
const char *rt_kind_name(rt_kind_t kind);

/* What rt_value_parse takes for kind, in words ("true, false, 0 or 1", "an integer", ...). */
const char *rt_kind_takes(rt_kind_t kind);

#ifdef __cplusplus
}
#endif
#endif
