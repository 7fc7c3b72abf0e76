"""The boards a controller's step is cross-compiled for (docs/embedded.md): each one's
compiler and flags, the QEMU machine that runs it and the harness's limits. Data only, so
that the command line can offer the names without importing what builds for them."""

from __future__ import annotations

from typing import NamedTuple

from .errors import UsageError


class Target(NamedTuple):
    name: str
    cc: str
    flags: tuple[str, ...]
    machine: str | None = None  # the QEMU board that runs it, if any
    prefix: str = ""  # of the binutils (nm, size, objdump)
    ld: str = "mps2.ld"  # the harness's linker script, in runtime/embedded
    hx_limits: tuple[str, ...] = ()  # the harness's buffer sizes, for a board with little RAM


TARGETS = {
    "host": Target("host", "cc", ()),
    "cortex-m4": Target("cortex-m4", "arm-none-eabi-gcc",
                        ("-mthumb", "-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard"),
                        "mps2-an386", "arm-none-eabi-"),
    "cortex-m3": Target("cortex-m3", "arm-none-eabi-gcc", ("-mthumb", "-mcpu=cortex-m3", "-mfloat-abi=soft"),
                        "mps2-an385", "arm-none-eabi-"),
    # The micro:bit: 16 KB of RAM, so input lines up to 2 KB and at most 64 columns.
    "cortex-m0": Target("cortex-m0", "arm-none-eabi-gcc", ("-mthumb", "-mcpu=cortex-m0", "-mfloat-abi=soft"),
                        "microbit", "arm-none-eabi-", "microbit.ld",
                        ("-DHX_LINE_MAX=2048", "-DHX_MAX_COLUMNS=64", "-DHX_MAX_SLOTS=32", "-DHX_MAX_INIT=16",
                         "-DHX_MAX_REQUIREMENTS=4",
                         "-DHX_IO_BUF=256")),
}


def target(name: str) -> Target:
    try:
        return TARGETS[name]
    except KeyError:
        raise UsageError(f"unknown target '{name}' (known: {', '.join(TARGETS)})") from None
