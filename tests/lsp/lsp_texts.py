"""The spec the language server tests read: every kind of name, declared and used."""

from __future__ import annotations

import re

KINDS = """\
controller every_kind
period 10 ms

const near = 0.4
param gain : real [0 .. 10] = 2.0
effector robot { x y }
effector belt
receptor dist : real [0 .. 4] from "range"
memory seen : int [0 .. 100] = 0
virtual close = dist < near

on dist > 3.5 { seen = 0 }

task approach until seen >= 3 {
  partition {
    far_off: not close -> continue
    near_by: otherwise -> slow
  }
  main reaction go {
    steps 10 as i { robot.x += gain * dt; belt = i }
  } then hold
  reaction slow { step { robot.y -= 0.1 } }
}

task hold {
  main reaction stay { step { belt = 0 } } then halt ok
}
"""


def at(text: str, needle: str, nth: int = 0, into: int = 0) -> tuple[int, int]:
    """1-based line and column of the nth occurrence of needle, plus into characters."""
    starts = [m.start() for m in re.finditer(re.escape(needle), text)]
    offset = starts[nth] + into
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1
