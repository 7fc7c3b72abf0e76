/* Subspace j names reaction r: it continues if it is already running, else the main
 * reaction is suspended (its position kept) or the corrective one aborted, and a new
 * instance of r starts at its first step. */
static void rc_trigger(rc_state *s, int r)
{
    if (s->reaction == r)
        return;
    s->reaction = (rc_index)r;
    memset(&s->corr, 0, sizeof s->corr);
}

