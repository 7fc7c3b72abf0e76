"""Writing an output file whole or not at all: a temp file beside it, renamed over it."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .driver import UsageError


def write_whole(path: str | Path, data: bytes | str, mode: int | None = None) -> None:
    """Write data to path atomically, with the permissions open() would give it (the umask's,
    not mkstemp's 0600) or else `mode`; UsageError with the OS's reason when it cannot."""
    target = Path(path)
    if isinstance(data, str):
        data = data.encode()
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask if mode is None else mode)
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, target)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
