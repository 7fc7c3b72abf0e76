
/* rc_single: a double as the nearest float, an infinity beyond the float range, said
 * outright rather than left to a cast (out of range, C99 leaves it undefined). The test is
 * on the bits: on a float-only FPU a double compare would be a library call per reading. */
static float rc_single(double x)
{
    uint64_t bits, magnitude;
    memcpy(&bits, &x, sizeof bits);
    magnitude = bits & UINT64_C(0x7fffffffffffffff);
    /* from FLT_MAX and half its last place (0x1.ffffffp127) up, but not a NaN: it rounds to
       an infinity */
    if (magnitude >= UINT64_C(0x47effffff0000000) && magnitude <= UINT64_C(0x7ff0000000000000))
        return (bits >> 63) != 0u ? -HUGE_VALF : HUGE_VALF;
    return (float)x;
}
