static inline rc_real rc_fmin(rc_real a, rc_real b) { return b < a ? b : a; }
