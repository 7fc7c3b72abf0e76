"""The period counter saturates at INT64_MAX in the C and in the interpreter alike: no
signed overflow, and `time` stays at (2^63 - 1) * dt from then on."""

from __future__ import annotations

import subprocess
from pathlib import Path

from reactc import interp
from reactc.driver import front_end
from reactc.lower import lower

SPEC = """controller clock
period 1 s
effector t_out
task go until t_out < 0 { main reaction r { repeat { t_out = time } } }
"""
DRIVER = r"""#include <stdio.h>
#include "clock.h"
int main(void)
{
    clock_state s;
    clock_outputs init = {0}, out;
    clock_inputs in;
    int k;
    clock_reset(&s, &init);
    s.cycle = INT64_MAX - 1;
    for (k = 0; k < 3; k++) {
        clock_step(&s, &in, &out);
        printf("%lld %.17g\n", (long long)s.cycle, out.t_out);
    }
    return 0;
}
"""
LAST = 2**63 - 1


def test_c_counter_saturates(tmp_path: Path, reactc) -> None:
    (tmp_path / "clock.react").write_text(SPEC)
    out = tmp_path / "c"
    done = reactc("compile", str(tmp_path / "clock.react"), "-o", str(out))
    assert done.returncode == 0, done.stderr
    (out / "drive.c").write_text(DRIVER)
    cc = subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", "-fsanitize=undefined", "-fno-sanitize-recover",
                         f"-I{out}", str(out / "clock.c"), str(out / "drive.c"), "-lm", "-o", str(out / "drive")],
                        capture_output=True, text=True)
    assert cc.returncode == 0, cc.stderr
    run = subprocess.run([str(out / "drive")], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    cycles = [int(line.split()[0]) for line in run.stdout.splitlines()]
    times = [float(line.split()[1]) for line in run.stdout.splitlines()]
    assert cycles == [LAST, LAST, LAST]
    assert times == [float(LAST - 1), float(LAST), float(LAST)]


def test_interpreter_counter_saturates(tmp_path: Path) -> None:
    (tmp_path / "clock.react").write_text(SPEC)
    fe = front_end(str(tmp_path / "clock.react"))
    it = interp.Interpreter(lower(fe.model, str(tmp_path / "clock.react"), fe.source.text))
    it.cycle = LAST - 1
    for _ in range(3):
        it.step({})
    assert it.cycle == LAST == interp.CYCLE_MAX
    assert it.E["t_out"] == float(LAST)
