"""The language's arithmetic, once: what each operator and built-in computes.

`arith` holds the values' rules (C99's truncating division, 64-bit ints whose overflow
is a fault, floor/ceil keeping the sign of zero, NaN-aware min/max); `literals` prints
values as C and as the trace does; `consteval` folds constant expressions with those
rules; `pyexpr` prints an expression as Python over them. The checker, the lowering and
the interpreter all use this package, so a constant and the same expression at run time
mean one thing."""
