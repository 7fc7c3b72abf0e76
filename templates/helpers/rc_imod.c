
static inline int64_t rc_imod(rc_state *s, int64_t a, int64_t b)
{
    if (b == 0)
        return rc_ifault(s, RC_FAULT_DIVISION_0);
    if (b == -1 && a == INT64_MIN)
        return rc_ifault(s, RC_FAULT_OVERFLOW_0);
    return a % b;
}
