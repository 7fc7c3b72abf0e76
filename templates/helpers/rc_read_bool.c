
/* 1.0 reads true, 0.0 and -0.0 read false, anything else is a fault reading. The test is
 * on the bits, the same as x == 1.0 and x != 0.0 but with no floating-point compare, which
 * a target without a double-precision FPU would make a library call. */
static inline bool rc_read_bool(rc_state *s, int receptor, rc_real x)
{
    rc_real_bits bits;
    memcpy(&bits, &x, sizeof bits);
    if (bits == RC_REAL_ONE)
        return true;
    if ((bits << 1) != 0u)
        rc_reading_fault(s, RC_FAULT_READING_0 + receptor);
    return false;
}
