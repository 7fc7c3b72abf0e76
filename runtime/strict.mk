# strict.mk - the strict flags every build of reactc's C and C++ is held to: the runtime's
# Makefile, every generated Makefile, the cross-compiled targets, the tests and the benches
# (Python reads these lines through reactc.facts.strict_flags). The one place they are written.
#
# -ffp-contract=off: no multiply and add fused into one rounding. The checker's proofs are
# about IEEE arithmetic with every operation rounded (docs/semantics.md), and clang, unlike
# gcc in ISO mode, would fuse `a * b + c` wherever the target has an FMA. No -ffast-math,
# -Ofast or -ffinite-math-only anywhere: they break NaN tests and the proofs alike.
RC_STRICT_CFLAGS := -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror -ffp-contract=off
RC_STRICT_CXXFLAGS := -std=c++17 -Wall -Wextra -Wpedantic -Werror -ffp-contract=off
