
/* time: seconds since the start, computed (never accumulated) from the period count. */
static inline rc_real rc_now(const rc_state *s) { return (rc_real)s->cycle * RC_DT; }
