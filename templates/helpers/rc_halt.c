
/* Halt at the end of this period; `message` indexes the halt error messages (0 none). */
static void rc_halt(rc_state *s, rc_status status, int message)
{
    s->status = (uint8_t)status;
    s->halt = (rc_message)message;
}
