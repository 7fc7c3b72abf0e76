static inline int64_t rc_imin(int64_t a, int64_t b) { return b < a ? b : a; }
