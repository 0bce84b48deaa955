"""Checks shared by the commands' options (every number has a finite, documented range)."""

from __future__ import annotations

import math

import typer

MAX_DELAY = 10.0
"""The longest pause between live frames, seconds."""


def finite_seconds(value: float) -> float:
    """A pause in seconds: finite (typer's ranges let NaN through: it compares false)."""
    if not math.isfinite(value):
        raise typer.BadParameter(f"{value} is not a finite number of seconds")
    return value
