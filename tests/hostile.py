"""Hostile input through the command line, in-process: one line on stderr and exit status 2.

Every test that feeds the CLI bad input asserts through :func:`refused`, which
also keeps a tally: with ``HOSTILE_TALLY=DIR`` in the environment, each test
process writes ``DIR/PID.json`` at its end, ``{"tried": n, "one_line_exit_2": m,
"valid": v, "kinds": ...}`` (``m`` differs from ``n`` only if a test failed; ``v`` of
them were valid input that reached a property test's stand-in run, :data:`ACCEPTED`;
``kinds`` is :data:`KINDS`, the tries by file kind, folders, contradictions, signals).
"""

from __future__ import annotations

import atexit
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

import pytest

from attentional.cli import main
from attentional.errors import AttentionalError

T = TypeVar("T")

TALLY = {"tried": 0, "one_line_exit_2": 0, "valid": 0}

KINDS: dict[str, dict[str, int]] = {}
"""The tally by what was tried (a file kind, ``folders``, ``contradictions``, ``signals``):
``{"tried": n, "one_line_exit_2": m, "accepted": a}``, ``a`` of them valid input taken."""

ACCEPTED = "accepted: valid input reached the run"
"""The line of a run that property tests put in place of the real one: the input was valid."""


def tally(kind: str, outcome: str) -> None:
    """Count one hostile try of ``kind``: ``"tried"``, then ``"one_line_exit_2"``/``"accepted"``."""
    counts = KINDS.setdefault(kind, {"tried": 0, "one_line_exit_2": 0, "accepted": 0})
    counts[outcome] += 1


def verdict(kind: str, call: Callable[[], T]) -> T | None:
    """Run a reader on a hostile file: its result, or None when it refused it in one line.

    Anything but a result or the project's one-line error (an :class:`AttentionalError` of
    exit status 2, its message one line) fails the test: a traceback is never an answer.
    """
    tally(kind, "tried")
    try:
        result = call()
    except AttentionalError as error:
        message = str(error)
        assert error.exit_status == 2, message
        assert "\n" not in message and message, message
        tally(kind, "one_line_exit_2")
        return None
    tally(kind, "accepted")
    return result


def cli_verdict(kind: str, argv: list[str], capsys: pytest.CaptureFixture[str]) -> int:
    """Run ``main(argv)`` on hostile input: status 0 (taken), or 2 with one line; the status."""
    capsys.readouterr()
    tally(kind, "tried")
    status = main(argv)
    err = capsys.readouterr().err
    if status == 0:
        tally(kind, "accepted")
        return 0
    assert status == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    tally(kind, "one_line_exit_2")
    return status


def refused(
    argv: list[str], capsys: pytest.CaptureFixture[str], kind: str | None = None
) -> str:
    """Run ``main(argv)``; assert one line on stderr (no traceback) and status 2; the line.

    ``kind`` also counts the try in :data:`KINDS`.
    """
    capsys.readouterr()
    TALLY["tried"] += 1
    if kind is not None:
        tally(kind, "tried")
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    TALLY["one_line_exit_2"] += 1
    TALLY["valid"] += ACCEPTED in err
    if kind is not None:
        tally(kind, "one_line_exit_2")
    return err.rstrip("\n")


def _write_tally() -> None:
    folder = os.environ.get("HOSTILE_TALLY")
    if folder and (TALLY["tried"] or KINDS):
        path = Path(folder)
        path.mkdir(parents=True, exist_ok=True)
        document = {**TALLY, "kinds": KINDS}
        (path / f"{os.getpid()}.json").write_text(json.dumps(document), encoding="utf-8")


atexit.register(_write_tally)
