"""Project exceptions: bad input is reported as one line naming where it is wrong."""

from __future__ import annotations

import difflib
import re
from collections.abc import Iterable
from pathlib import Path

QUOTE_LIMIT = 80
"""Messages quote at most this many characters of a bad value."""


def quoted(value: object) -> str:
    """``repr(value)``, cut to :data:`QUOTE_LIMIT` characters (``...`` at the end) if longer."""
    text = repr(value)
    return text if len(text) <= QUOTE_LIMIT else text[: QUOTE_LIMIT - 3] + "..."


def shortened(text: str) -> str:
    """``text`` itself, cut to :data:`QUOTE_LIMIT` characters (``...`` at the end) if longer."""
    return text if len(text) <= QUOTE_LIMIT else text[: QUOTE_LIMIT - 3] + "..."


def close_match(word: str, choices: Iterable[str]) -> str | None:
    """The one of ``choices`` closest to a mistyped ``word`` (difflib); None if none is close.

    Letters' case counts for nothing: ``goto_b`` is ``goto_B``'s, not ``goto_C``'s.
    """
    by_lower: dict[str, str] = {}
    for choice in choices:
        by_lower.setdefault(choice.lower(), choice)
    close = difflib.get_close_matches(word.lower(), list(by_lower), n=1)
    return by_lower[close[0]] if close else None


def known_names(word: str, choices: Iterable[str], label: str = "known") -> str:
    """`` (did you mean top_q? known: attention, priority, top_q)``, for a name not among them.

    The closest of ``choices`` (:func:`close_match`) is named first when one is
    close; the list follows, after ``label``.
    """
    listed = list(choices)
    match = close_match(word, listed)
    guess = f"did you mean {match}? " if match is not None else ""
    return f" ({guess}{label}: {', '.join(listed)})"


class AttentionalError(Exception):
    """Base class of every error this package raises on purpose."""

    exit_status = 2
    """The command line's exit status for it: 2, bad input, unless a subclass says otherwise."""


class RunFailed(AttentionalError):
    """A run stopped for a reason other than its input (a worker process killed)."""

    exit_status = 1


class InputError(AttentionalError):
    """A layout, scenario, config, value-map file or argument is invalid.

    The message reads ``FILE:LINE:COL: what is wrong`` when the fault has a
    position, ``FILE: what is wrong`` otherwise. ``line`` and ``col`` are
    1-based.
    """

    def __init__(
        self,
        source: str | Path,
        message: str,
        line: int | None = None,
        col: int | None = None,
    ) -> None:
        self.source = str(source)
        self.message = message
        self.line = line
        self.col = col
        super().__init__(self.one_line())

    def __reduce__(self) -> tuple[type[InputError], tuple[str, str, int | None, int | None]]:
        # Lets the error cross from a worker process to the parent intact.
        return (type(self), (self.source, self.message, self.line, self.col))

    def one_line(self) -> str:
        """The error as a single line, ``FILE[:LINE[:COL]]: message``.

        Control characters (a newline or a NUL in a file name, say) are written as
        escapes, so that the error stays one line.
        """
        where = self.source
        if self.line is not None:
            where += f":{self.line}"
            if self.col is not None:
                where += f":{self.col}"
        return _CONTROL.sub(_escape, f"{where}: {self.message}")


_CONTROL = re.compile(r"[\x00-\x08\x0a-\x1f\x7f]")


def _escape(match: re.Match[str]) -> str:
    return match.group().encode("unicode_escape").decode("ascii")
