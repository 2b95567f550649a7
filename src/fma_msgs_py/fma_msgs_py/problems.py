"""Why a core refused an input: :class:`Problem`, the one-line text a node logs, with a kind a
node throttles and counts by (instead of parsing the text)."""
from __future__ import annotations


class Problem(str):
    """The reason text (a ``str``: printed, compared and stored as before) plus ``kind``, a
    short identifier of the rule that refused the input (``'stale'``, ``'range_gated'``)."""

    kind: str

    def __new__(cls, kind: str, text: str) -> Problem:
        self = super().__new__(cls, text)
        self.kind = kind
        return self

    def __getnewargs__(self) -> tuple[str, str]:
        return self.kind, str(self)

    def __repr__(self) -> str:
        return f'Problem({self.kind!r}, {str(self)!r})'


def problem_kind(problem: str, default: str = 'other') -> str:
    """The kind of ``problem`` (``default`` for a plain string)."""
    return problem.kind if isinstance(problem, Problem) else default
