
static inline int64_t rc_isub(rc_state *s, int64_t a, int64_t b)
{
    if ((b < 0 && a > INT64_MAX + b) || (b > 0 && a < INT64_MIN + b))
        return rc_ifault(s, RC_FAULT_OVERFLOW_0);
    return a - b;
}
