
static const rc_real *rc_bool_input(const rc_inputs *in, size_t i)
{
    return (const rc_real *)(const void *)((const char *)in + rc_bool_reads[i].in);
}

static bool *rc_bool_at(rc_state *s, size_t i)
{
    return (bool *)(void *)((char *)s + rc_bool_reads[i].at);
}
