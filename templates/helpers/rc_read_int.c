
static inline int64_t rc_read_int(rc_state *s, int receptor, rc_real x, rc_real lo, rc_real hi)
{
    if (!(x >= lo && x <= hi) || x != RC_REAL_FLOOR(x)) {
        rc_reading_fault(s, RC_FAULT_READING_0 + receptor);
        return 0;
    }
    return (int64_t)x;
}
