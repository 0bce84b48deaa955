"""Hostile input through the command line, in-process: one line on stderr and exit status 2.

Every test that feeds the CLI bad input asserts through :func:`refused`, which
also keeps a tally: with ``HOSTILE_TALLY=DIR`` in the environment, each test
process writes ``DIR/PID.json`` at its end, ``{"tried": n, "one_line_exit_2": m,
"valid": v}`` (``m`` differs from ``n`` only if a test failed; ``v`` of them were
valid input that reached a property test's stand-in run, :data:`ACCEPTED`).
"""

from __future__ import annotations

import atexit
import json
import os
from pathlib import Path

import pytest

from attentional.cli import main

TALLY = {"tried": 0, "one_line_exit_2": 0, "valid": 0}

ACCEPTED = "accepted: valid input reached the run"
"""The line of a run that property tests put in place of the real one: the input was valid."""


def refused(argv: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """Run ``main(argv)``; assert one line on stderr (no traceback) and status 2; the line."""
    capsys.readouterr()
    TALLY["tried"] += 1
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.endswith("\n") and err.count("\n") == 1, err
    assert "Traceback" not in err
    TALLY["one_line_exit_2"] += 1
    TALLY["valid"] += ACCEPTED in err
    return err.rstrip("\n")


def _write_tally() -> None:
    folder = os.environ.get("HOSTILE_TALLY")
    if folder and TALLY["tried"]:
        path = Path(folder)
        path.mkdir(parents=True, exist_ok=True)
        (path / f"{os.getpid()}.json").write_text(json.dumps(TALLY), encoding="utf-8")


atexit.register(_write_tally)
