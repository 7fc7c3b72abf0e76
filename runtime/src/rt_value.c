/* rt_value.c - channel values as text: the trace's number format and --set parsing. */
#include "rt_value.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* glibc prints "-nan" for a negative NaN; the trace (and the Python reference) want "nan". */
static int format_special(char buf[RT_VALUE_TEXT_MAX], double v)
{
    if (isnan(v)) {
        strcpy(buf, "nan");
        return 1;
    }
    if (isinf(v)) {
        strcpy(buf, v > 0 ? "inf" : "-inf");
        return 1;
    }
    return 0;
}

void rt_value_format_real(char buf[RT_VALUE_TEXT_MAX], double v)
{
    if (!format_special(buf, v))
        snprintf(buf, RT_VALUE_TEXT_MAX, "%.17g", v);
}

void rt_value_format_short(char buf[RT_VALUE_TEXT_MAX], double v)
{
    if (format_special(buf, v))
        return;
    snprintf(buf, RT_VALUE_TEXT_MAX, "%.15g", v);
    if (strtod(buf, NULL) != v)
        snprintf(buf, RT_VALUE_TEXT_MAX, "%.17g", v);
}

/* "%.0f" of an already truncated value is exact at any magnitude, like Python's str(int(v));
 * adding 0.0 turns -0.0 into 0 so that no "-0" appears. */
static void format_int(char buf[RT_VALUE_TEXT_MAX], double v)
{
    double whole = trunc(v) + 0.0;
    if (fabs(whole) < 1e18)
        snprintf(buf, RT_VALUE_TEXT_MAX, "%.0f", whole);
    else
        snprintf(buf, RT_VALUE_TEXT_MAX, "%.17g", whole);  /* no int channel gets here */
}

void rt_value_format(char buf[RT_VALUE_TEXT_MAX], rt_kind_t kind, double v)
{
    if (format_special(buf, v))
        return;
    switch (kind) {
    case RT_BOOL:
        strcpy(buf, v != 0.0 ? "1" : "0");
        break;
    case RT_INT:
        format_int(buf, v);
        break;
    case RT_REAL:
    default:
        snprintf(buf, RT_VALUE_TEXT_MAX, "%.17g", v);
        break;
    }
}

static int parse_bool(const char *text, double *out)
{
    if (strcmp(text, "true") == 0 || strcmp(text, "1") == 0) {
        *out = 1.0;
        return RT_OK;
    }
    if (strcmp(text, "false") == 0 || strcmp(text, "0") == 0) {
        *out = 0.0;
        return RT_OK;
    }
    return RT_ERR_USAGE;
}

static int is_digit(char c);

/* A decimal integer, [+-]?D+, that int64 holds. */
static int parse_int(const char *text, double *out)
{
    const char *p = text + (text[0] == '+' || text[0] == '-');
    long long n;
    if (*p == '\0')
        return RT_ERR_USAGE;
    for (; *p != '\0'; p++)
        if (!is_digit(*p))
            return RT_ERR_USAGE;
    errno = 0;
    n = strtoll(text, NULL, 10);
    if (errno == ERANGE)
        return RT_ERR_USAGE;
    *out = (double)n;
    return RT_OK;
}

/* A finite number in the replay's syntax (no hex, no "infinity"); an underflow reads as the
 * nearest double, as Python's float() reads it. */
static int parse_real(const char *text, double *out)
{
    double x;
    if (!rt_value_is_number(text))
        return RT_ERR_USAGE;
    x = strtod(text, NULL);
    if (!isfinite(x))
        return RT_ERR_USAGE;
    *out = x;
    return RT_OK;
}

int rt_value_parse(rt_kind_t kind, const char *text, double *out)
{
    switch (kind) {
    case RT_BOOL:
        return parse_bool(text, out);
    case RT_INT:
        return parse_int(text, out);
    case RT_REAL:
    default:
        return parse_real(text, out);
    }
}

const char *rt_kind_name(rt_kind_t kind)
{
    static const char *const names[] = {RT_KIND_NAMES};
    return (size_t)kind < sizeof names / sizeof names[0] ? names[kind] : names[RT_REAL];
}

const char *rt_kind_takes(rt_kind_t kind)
{
    static const char *const takes[] = {RT_KIND_TAKES};
    return (size_t)kind < sizeof takes / sizeof takes[0] ? takes[kind] : takes[RT_REAL];
}

static int is_digit(char c)
{
    return c >= '0' && c <= '9';
}

static const char *skip_digits(const char *p)
{
    while (is_digit(*p))
        p++;
    return p;
}

int rt_value_is_number(const char *text)
{
    const char *p = text;
    if (*p == '+' || *p == '-')
        p++;
    if (strcmp(p, "nan") == 0 || strcmp(p, "inf") == 0)
        return 1;
    if (is_digit(*p)) {
        p = skip_digits(p);
        if (*p == '.') {
            if (!is_digit(p[1]))
                return 0;
            p = skip_digits(p + 1);
        }
    } else if (*p == '.' && is_digit(p[1])) {
        p = skip_digits(p + 1);
    } else {
        return 0;
    }
    if (*p == 'e' || *p == 'E') {
        p++;
        if (*p == '+' || *p == '-')
            p++;
        if (!is_digit(*p))
            return 0;
        p = skip_digits(p);
    }
    return *p == '\0';
}
