
/* Int results outside int64, and int division by zero, are faults: the helper flags the
 * fault and gives 0, the step goes on, and the period ends with status fault. */
static inline int64_t rc_ifault(rc_state *s, int cause)
{
    rc_runtime_fault(s, cause);
    return 0;
}
