/* models.c - libm functions that Frama-C's libc specifies too loosely for Eva, replaced for
 * the analysis only (tests/analysis/eva.py; never linked into a controller).
 *
 * tan: Frama-C 25's contract bounds nothing for x != 0, so Eva takes tan of any angle to
 * be possibly infinite. But no double is a pole of tan: the largest |tan x| over finite
 * doubles is at the double nearest pi/2, 1.633123935319537e16. So for finite x the result
 * lies in [-1.7e16, 1.7e16] (and is x itself at 0, as the contract says). */
#include "__fc_builtin.h"
#include <math.h>

double tan(double x)
{
    //@ assert finite_argument: \is_finite(x);
    if (x == 0.0)
        return x;
    return Frama_C_double_interval(-1.7e16, 1.7e16);
}
