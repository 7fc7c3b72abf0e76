
/* A fault reading or virtual: the partition's fault rule handles it, or it halts. */
static void rc_reading_fault(rc_state *s, int cause)
{
    if (s->fault_cause == 0)
        s->fault_cause = (rc_cause)cause;
}
