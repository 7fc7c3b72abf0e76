
static inline int64_t rc_imul(rc_state *s, int64_t a, int64_t b)
{
    if (a > 0 ? (b > 0 ? a > INT64_MAX / b : b < INT64_MIN / a)
              : (b > 0 ? a < INT64_MIN / b : (a != 0 && b < INT64_MAX / a)))
        return rc_ifault(s, RC_FAULT_OVERFLOW_0);
    return a * b;
}
