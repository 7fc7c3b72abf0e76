
static inline rc_real rc_read_real(rc_state *s, int receptor, rc_real x, rc_real lo, rc_real hi)
{
    if (!(x >= lo && x <= hi))
        rc_reading_fault(s, RC_FAULT_READING_0 + receptor);
    return x;
}
