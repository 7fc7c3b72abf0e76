
static inline int64_t rc_ineg(rc_state *s, int64_t a)
{
    if (a == INT64_MIN)
        return rc_ifault(s, RC_FAULT_OVERFLOW_0);
    return -a;
}
