
/* A run-time fault: the period ends with status fault, and this is why (the first one
 * of the period; it outranks a fault reading that a fault rule took care of). */
static void rc_runtime_fault(rc_state *s, int cause)
{
    if (!s->fault)
        s->fault_cause = (rc_cause)cause;
    s->fault = true;
}
