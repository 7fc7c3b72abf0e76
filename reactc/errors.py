"""reactc's own exit codes and the error of how it was called, which every command and stage
raises or returns: 0 ok, 1 the spec has errors, 2 usage or environment error
(docs/exit-codes.md). A module of its own, importing nothing, so that the command line can
parse its flags (and answer --version) without loading the front end."""

from __future__ import annotations

EXIT_OK, EXIT_SPEC, EXIT_USAGE = 0, 1, 2


class UsageError(Exception):
    """A problem with how reactc was called or with its environment (exit 2)."""
