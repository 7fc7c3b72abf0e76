"""Writing output whole or not at all, rewriting a file in place, and reactc's own stdout
and stderr, which a closed pipe does not stop.

A regular file is written to a temp file beside it, synced, and renamed over it. `-` is
stdout; a path that names no regular file (a terminal, a pipe, /dev/stdout, /dev/null) is
written straight to, as nothing can be renamed over it."""

from __future__ import annotations

import io
import os
import stat
import sys
from pathlib import Path

from .errors import UsageError

STDIO = "-"  # as a file name: stdout (or stdin, where a file is read)


def _write_all(fd: int, data: bytes) -> None:
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def _sync_dir(directory: Path) -> None:
    """Make a rename in directory durable (a file system that cannot sync a directory is let be)."""
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _kind(mode: int) -> str:
    """What a file that is not a regular one is, in words."""
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a FIFO (named pipe)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _streamed(path: Path) -> bool:
    """path exists and is neither a regular file nor a directory (after its symlinks)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return False
    return not (stat.S_ISREG(mode) or stat.S_ISDIR(mode))


def write_stdout(data: bytes | str) -> None:
    """data on stdout, after whatever text is waiting there."""
    if isinstance(data, str):
        data = data.encode()
    sys.stdout.flush()
    sys.stdout.buffer.write(data)
    sys.stdout.buffer.flush()


def write_whole(path: str | Path, data: bytes | str, mode: int | None = None, sync: bool = True) -> None:
    """Write data to path atomically, synced before the rename, with the permissions open()
    would give it (the umask's, not mkstemp's 0600) or else `mode`; UsageError with the OS's
    reason when it cannot. `-` is stdout; a device or a pipe is written straight to.
    sync=False renames without syncing: still whole or absent to any reader while the
    system runs (a killed reactc included), but after a crash of the system it may be short;
    for scratch files that are checked when read again (a sweep's finished batches)."""
    if isinstance(data, str):
        data = data.encode()
    if str(path) == STDIO:
        write_stdout(data)
        return
    target = Path(path)
    if _streamed(target):
        try:
            with open(target, "wb") as f:
                f.write(data)
        except OSError as e:
            raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
        return
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        import tempfile  # here, not at the top: with shutil and random, a cost only writers pay (start-up)

        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    try:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask if mode is None else mode)
        try:
            _write_all(fd, data)
            if sync:
                os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
        if sync:
            _sync_dir(target.parent)
    except OSError as e:
        raise UsageError(f"cannot write {path}: {e.strerror or e}") from None
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def rewritable(path: str) -> str:
    """The regular file that rewriting path in place would change (through its symlinks),
    or UsageError saying why path is none: a FIFO, a device, a directory. Asked before the
    file is read, which a FIFO's writer would feel."""
    target = os.path.realpath(path)
    try:
        mode = os.stat(target).st_mode
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None
    if not stat.S_ISREG(mode):
        raise UsageError(f"{path} is {_kind(mode)}, not a file that can be rewritten in place; "
                         f"`reactc fmt - < {path}` writes the formatted text to stdout")
    return target


def rewrite(path: str, old: bytes | str, new: bytes | str) -> None:
    """Replace the text `old` of the regular file path with `new`, keeping its permissions,
    through its symlinks. A file with one link gets a temp file renamed over it, atomically.
    One with other hard links is written in place (a rename would leave the other names with
    the old text): first a backup of the old text beside it, synced, then the new text,
    synced, then the backup is removed; if that write fails, the old text is put back (or,
    if even that fails, the error names the backup)."""
    old = old.encode() if isinstance(old, str) else old
    new = new.encode() if isinstance(new, str) else new
    target = rewritable(path)
    st = os.stat(target)
    if st.st_nlink <= 1:
        write_whole(target, new, mode=st.st_mode & 0o7777)
        return
    where = Path(target)
    try:
        import tempfile  # (start-up: as in write_whole)

        fd, backup = tempfile.mkstemp(prefix=f".{where.name}.", suffix=".backup", dir=where.parent)
        try:
            _write_all(fd, old)
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as e:
        raise UsageError(f"cannot write {path}: a backup beside it first: {e.strerror or e}") from None
    try:
        _overwrite(target, new)
    except OSError as e:
        try:
            _overwrite(target, old)
        except OSError:
            raise UsageError(f"cannot write {path}: {e.strerror or e}; its old text is in {backup}") from None
        os.unlink(backup)
        raise UsageError(f"cannot write {path}: {e.strerror or e}; it is left as it was") from None
    os.unlink(backup)


def _overwrite(path: str, data: bytes) -> None:
    fd = os.open(path, os.O_WRONLY | os.O_TRUNC)
    try:
        _write_all(fd, data)
        os.fsync(fd)
    finally:
        os.close(fd)


# ---- reactc's own stdout and stderr ---------------------------------------------------------

class StdioError(OSError):
    """stdout or stderr could not be written, for another reason than a closed pipe."""


class _Quiet(io.RawIOBase):
    """A standard stream's file descriptor, on which a closed pipe (`reactc check ... | head`)
    swallows what follows, so that the command runs to its end and exits with its own code."""

    def __init__(self, fd: int, name: str):
        super().__init__()
        self.fd, self.name, self.gone = fd, name, False

    def writable(self) -> bool:
        return True

    def fileno(self) -> int:
        return self.fd

    def write(self, b) -> int:  # type: ignore[override]
        n = len(memoryview(b))
        if self.gone:
            return n
        try:
            _write_all(self.fd, bytes(b))
        except BrokenPipeError:
            self.gone = True
        except OSError as e:
            self.gone = True  # said once, by whoever catches it
            raise StdioError(e.errno, f"cannot write to {self.name}: {e.strerror or e}") from None
        return n


class quiet_stdio:
    """`with quiet_stdio():` runs with stdout and stderr that survive a closed pipe; another
    write error raises StdioError. Only the process's own streams are replaced (not those a
    test captures), and they are put back, flushed, at the end."""

    def __enter__(self) -> "quiet_stdio":
        self.saved = []
        for name in ("stdout", "stderr"):
            stream = getattr(sys, name)
            if stream is not getattr(sys, f"__{name}__") or stream is None:
                continue
            try:
                stream.flush()
            except OSError:
                pass
            raw = _Quiet(stream.fileno(), name)
            unbuffered = name == "stderr"  # as Python's own stderr: each line out at once
            wrapped = io.TextIOWrapper(io.BufferedWriter(raw), encoding=stream.encoding, errors=stream.errors,
                                       line_buffering=stream.line_buffering or unbuffered, write_through=unbuffered)
            self.saved.append((name, stream, wrapped))
            setattr(sys, name, wrapped)
        return self

    def __exit__(self, *exc: object) -> None:
        for name, stream, wrapped in reversed(self.saved):
            setattr(sys, name, stream)
            if wrapped.closed:  # closed by the command (the language server closes its output)
                continue
            try:
                wrapped.flush()
            except OSError:
                pass
            wrapped.detach()  # the descriptor stays open: it is the process's own
