"""The front end (read, parse, check) run once per spec, and how its diagnostics reach the
terminal. What comes after the front end is compilation.py's Compilation; the exit codes
and UsageError that every command shares are errors.py's."""

from __future__ import annotations

import sys
from dataclasses import dataclass

from .checks import run_passes
from .checks.model import Model
from .checks.proof import Proof
from .diagnostics import Diagnostics, render_all
from .errors import UsageError
from .parser import parse
from .source import Source, TooLarge


@dataclass(frozen=True)
class FrontEnd:
    """One spec read, parsed and checked: its model is None when it has errors; `checked`
    is what the checker's passes learnt all the same (None when it does not parse)."""

    path: str
    source: Source
    diags: Diagnostics
    model: Model | None
    checked: Model | None = None

    @property
    def proof(self) -> Proof | None:
        """The partitions' proof, broken or not; None when an earlier phase had errors."""
        proof = self.checked.proof if self.checked is not None else None
        return proof if isinstance(proof, Proof) else None

    def report(self) -> None:
        """Print the diagnostics, if any, to stderr."""
        if self.diags.items:
            print(render_all(self.source, self.diags), file=sys.stderr)


def read_source(path: str) -> Source:
    try:
        return Source.read(path)
    except TooLarge as e:
        raise UsageError(f"cannot read {e}; is it a .react spec?") from None
    except OSError as e:
        raise UsageError(f"cannot read {path}: {e.strerror or e}") from None


def checked(path: str, real: str = "double") -> FrontEnd:
    """The front end of one spec (proven in `real`), its diagnostics printed to stderr."""
    fe = front_end(path, real)
    fe.report()
    return fe


def front_end(path: str, real: str = "double") -> FrontEnd:
    """Read, parse and check one spec, its partitions proven in the arithmetic of the C's
    real type `real` (double, or float). Raises UsageError if the file cannot be read."""
    source = read_source(path)
    diags = Diagnostics()
    spec = parse(source, diags)
    model = run_passes(spec, diags, real) if spec is not None else None
    return FrontEnd(path, source, diags, None if diags.has_errors else model, model)
