
/* Task `task` starts: no reaction current, the main reaction at its first step. */
static void rc_enter(rc_state *s, int task)
{
    s->task = (rc_index)task;
    s->reaction = RC_NONE;
    memset(&s->main, 0, sizeof s->main);
    memset(&s->corr, 0, sizeof s->corr);
}
