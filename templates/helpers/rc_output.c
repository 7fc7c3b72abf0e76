
static rc_real *rc_output(rc_outputs *e, size_t i)
{
    return (rc_real *)(void *)((char *)e + rc_output_at[i]);
}

/* isfinite(x), on the bits (an exponent of all ones is an infinity or a NaN): every period
 * tests every component, and a target without a double-precision FPU would make
 * isfinite two library calls. */
static bool rc_finite(rc_real x)
{
    rc_real_bits bits;
    memcpy(&bits, &x, sizeof bits);
    return (bits & RC_REAL_EXPONENT) != RC_REAL_EXPONENT;
}
