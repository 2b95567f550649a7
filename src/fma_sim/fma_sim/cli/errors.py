"""Errors of the fma command line: a one-line message and an exit status."""
from __future__ import annotations

EXIT_USAGE = 2


class CliError(Exception):
    """A problem the user can fix; ``fma`` prints ``error: <message>`` and exits ``code``."""

    def __init__(self, message: str, code: int = EXIT_USAGE) -> None:
        super().__init__(message)
        self.code = code
