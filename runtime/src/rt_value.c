/* rt_value.c - channel values as text: the trace's number format and --set parsing. */
#include "rt_value.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- "%.17g", fast: the trace's numbers ------------------------------------------------
 * The trace prints every real as "%.17g" (17 significant digits, correctly rounded from the
 * double's exact value), which the interpreter's trace matches byte for byte. snprintf takes
 * ~400 ns a number; this takes ~40: for |v| in [1e-6, 1e17) it computes the 17 digits with
 * integer arithmetic that is exact (the double's significand times a power of ten, in 128
 * bits, then shifted with its dropped bits compared to a half: round to nearest, ties to
 * even, as printf rounds), and lays them out as %g does. Anywhere else (zero, subnormals,
 * the very small and the very large) it leaves v to snprintf. tests/runtime/test_printer.py
 * compares it with snprintf on millions of doubles. Not a library's: the ones that print
 * shortest round trips (Ryu, Dragonbox) do not print a fixed 17 digits, and double-conversion,
 * which does, is C++ and would make every C controller link libstdc++ and one more library. */

typedef struct u128 {
    uint64_t hi, lo;
} u128_t;

/* a * b, exactly, in 128 bits (the compiler's 128-bit integers where it has them, else four
 * 32-bit partial products). */
#if defined(__SIZEOF_INT128__)
__extension__ typedef unsigned __int128 rt_u128;
static u128_t mul64(uint64_t a, uint64_t b)
{
    rt_u128 p = (rt_u128)a * b;
    u128_t r;
    r.hi = (uint64_t)(p >> 64);
    r.lo = (uint64_t)p;
    return r;
}
#else
static u128_t mul64(uint64_t a, uint64_t b)
{
    uint64_t a0 = a & 0xffffffffu, a1 = a >> 32, b0 = b & 0xffffffffu, b1 = b >> 32;
    uint64_t p00 = a0 * b0, p01 = a0 * b1, p10 = a1 * b0, p11 = a1 * b1;
    uint64_t mid = (p00 >> 32) + (p01 & 0xffffffffu) + (p10 & 0xffffffffu);
    u128_t r;
    r.lo = (mid << 32) | (p00 & 0xffffffffu);
    r.hi = p11 + (p01 >> 32) + (p10 >> 32) + (mid >> 32);
    return r;
}
#endif

/* x * b for a 128-bit x whose product fits in 128 bits. */
static u128_t mul128_64(u128_t x, uint64_t b)
{
    u128_t lo = mul64(x.lo, b);
    lo.hi += x.hi * b;
    return lo;
}

static const uint64_t POW10[20] = {
    1ull, 10ull, 100ull, 1000ull, 10000ull, 100000ull, 1000000ull, 10000000ull, 100000000ull,
    1000000000ull, 10000000000ull, 100000000000ull, 1000000000000ull, 10000000000000ull,
    100000000000000ull, 1000000000000000ull, 10000000000000000ull, 100000000000000000ull,
    1000000000000000000ull, 10000000000000000000ull};

/* floor(m * 2^q * 10^k), and in *up whether rounding it to nearest, ties to even, adds one,
 * for 0 <= k <= 22: the product m * 10^k fits in 128 bits (m < 2^53, 10^22 < 2^74), then
 * the shift is exact, its dropped bits compared to a half. *ok is 0 where the result would
 * not fit in 64 bits. */
static uint64_t scaled(uint64_t m, int q, int k, int *ok, int *up)
{
    u128_t x = k <= 19 ? mul64(m, POW10[k]) : mul128_64(mul64(m, POW10[19]), POW10[k - 19]);
    uint64_t n, rest_hi, rest_lo, half_hi, half_lo;
    int s = -q;
    *ok = 1;
    *up = 0;
    if (q > 0) {
        if (x.hi != 0 || (x.lo >> (64 - q)) != 0) {
            *ok = 0;
            return 0;
        }
        return x.lo << q;
    }
    if (s == 0) {
        *ok = x.hi == 0;
        return x.lo;
    }
    if (s >= 128) {
        *ok = 0;
        return 0;
    }
    /* n = x >> s; rest = x mod 2^s; half = 2^(s-1) */
    if (s < 64) {
        if ((x.hi >> s) != 0) {
            *ok = 0;
            return 0;
        }
        n = (x.lo >> s) | (x.hi << (64 - s));
        rest_hi = 0;
        rest_lo = x.lo & ((1ull << s) - 1);
        half_hi = 0;
        half_lo = 1ull << (s - 1);
    } else if (s == 64) {
        n = x.hi;
        rest_hi = 0;
        rest_lo = x.lo;
        half_hi = 0;
        half_lo = 1ull << 63;
    } else {
        n = x.hi >> (s - 64);
        rest_hi = x.hi & ((1ull << (s - 64)) - 1);
        rest_lo = x.lo;
        half_hi = 1ull << (s - 65);
        half_lo = 0;
    }
    *up = rest_hi > half_hi || (rest_hi == half_hi && rest_lo > half_lo) ||
          (rest_hi == half_hi && rest_lo == half_lo && (n & 1));
    return n;
}

/* The decimal exponent E of v in [2^e2, 2^(e2+1)), 10^E <= v < 10^(E+1), is floor(e2 log10 2)
 * or one more (78913 / 2^18 is log10 2 to within 2e-7, exact enough for |e2| < 1100): the
 * larger, so that a first try never scales by more than the truth needs. */
static int guess_exponent(int e2)
{
    long scaled_e = (long)e2 * 78913L; /* floor(scaled_e / 2^18), without shifting a negative */
    return (int)(scaled_e >= 0 ? scaled_e >> 18 : -((-scaled_e + 262143L) >> 18)) + 1;
}

static char *put_exponent(char *p, int x)
{
    *p++ = 'e';
    *p++ = x < 0 ? '-' : '+';
    if (x < 0)
        x = -x;
    if (x >= 100) {
        *p++ = (char)('0' + x / 100);
        x %= 100;
        *p++ = (char)('0' + x / 10);
    } else {
        *p++ = (char)('0' + x / 10);
    }
    *p++ = (char)('0' + x % 10);
    return p;
}

/* The length of the text written to buf, or 0 where the exact path does not cover v (the
 * caller uses snprintf). */
static int fast17(char *buf, double v)
{
    uint64_t bits, m, n = 0;
    int e2, q, E, k, ok = 0, up = 0, tries, len, i;
    char digits[17], *p = buf;
    memcpy(&bits, &v, sizeof bits);
    e2 = (int)((bits >> 52) & 0x7ff);
    if (e2 == 0 || e2 == 0x7ff)
        return 0; /* zero, subnormal, inf, nan: not here */
    m = (bits & ((1ull << 52) - 1)) | (1ull << 52);
    q = e2 - 1075; /* v = m * 2^q */
    E = guess_exponent(e2 - 1023);
    for (tries = 0; tries < 3; tries++) {
        k = 16 - E;
        if (k < 0 || k > 22)
            return 0;
        n = scaled(m, q, k, &ok, &up);
        if (!ok)
            return 0;
        if (n >= POW10[17]) /* the exact value decides the exponent, before rounding */
            E++;
        else if (n < POW10[16])
            E--;
        else
            break;
    }
    if (tries == 3)
        return 0;
    n += (uint64_t)up;
    if (n == POW10[17]) { /* 99999999999999999.5 rounds to 1 followed by zeros, one place up */
        n = POW10[16];
        E++;
    }
    for (i = 15; i >= 1; i -= 2) { /* two digits a division */
        unsigned pair = (unsigned)(n % 100);
        n /= 100;
        digits[i] = (char)('0' + pair / 10);
        digits[i + 1] = (char)('0' + pair % 10);
    }
    digits[0] = (char)('0' + n);
    for (len = 17; len > 1 && digits[len - 1] == '0'; len--) {
    }
    if (bits >> 63)
        *p++ = '-';
    if (E < -4 || E >= 17) {
        *p++ = digits[0];
        if (len > 1) {
            *p++ = '.';
            memcpy(p, digits + 1, (size_t)(len - 1));
            p += len - 1;
        }
        p = put_exponent(p, E);
    } else if (E >= 0) {
        int whole = E + 1;
        if (len <= whole) {
            memcpy(p, digits, (size_t)whole); /* its trailing digits are zeros */
            p += whole;
        } else {
            memcpy(p, digits, (size_t)whole);
            p += whole;
            *p++ = '.';
            memcpy(p, digits + whole, (size_t)(len - whole));
            p += len - whole;
        }
    } else {
        *p++ = '0';
        *p++ = '.';
        for (i = 0; i < -E - 1; i++)
            *p++ = '0';
        memcpy(p, digits, (size_t)len);
        p += len;
    }
    *p = '\0';
    return (int)(p - buf);
}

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

/* An integer-valued double below 10^15 in magnitude: its digits, as %.17g and %.0f print it;
 * the text's length, or 0 for any other v. */
static int format_small_integer(char buf[RT_VALUE_TEXT_MAX], double v)
{
    char digits[24], *start = buf;
    int n = 0;
    uint64_t u;
    if (!(v > -1e15 && v < 1e15) || v != (double)(int64_t)v)
        return 0;
    if (v == 0.0) { /* -0.0 prints as "-0" */
        strcpy(buf, signbit(v) ? "-0" : "0");
        return signbit(v) ? 2 : 1;
    }
    u = (uint64_t)(v < 0 ? -v : v);
    do {
        digits[n++] = (char)('0' + u % 10);
        u /= 10;
    } while (u != 0);
    if (v < 0)
        *buf++ = '-';
    while (n > 0)
        *buf++ = digits[--n];
    *buf = '\0';
    return (int)(buf - start);
}

/* rt_value_format_real, giving the text's length. */
static size_t real_text(char buf[RT_VALUE_TEXT_MAX], double v)
{
    int n;
    if (format_special(buf, v))
        return strlen(buf);
    if ((n = format_small_integer(buf, v)) > 0 || (n = fast17(buf, v)) > 0)
        return (size_t)n;
    return (size_t)snprintf(buf, RT_VALUE_TEXT_MAX, "%.17g", v);
}

void rt_value_format_real(char buf[RT_VALUE_TEXT_MAX], double v)
{
    real_text(buf, v);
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
    if (format_small_integer(buf, whole))
        return;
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
        rt_value_format_real(buf, v);
        break;
    }
}

const char *rt_value_format_cell(rt_value_cell_t *cell, rt_kind_t kind, double v, size_t *len)
{
    if (cell->len == 0 || memcmp(&cell->value, &v, sizeof v) != 0) {
        size_t n;
        if (kind == RT_REAL) {
            n = real_text(cell->text, v);
        } else {
            rt_value_format(cell->text, kind, v);
            n = strlen(cell->text);
        }
        memcpy(&cell->value, &v, sizeof v);
        cell->len = (unsigned char)n;
    }
    *len = cell->len;
    return cell->text;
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
