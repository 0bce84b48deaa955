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


RESULT_NEUTRAL = ("workers", "backend", "address")
"""Options that change how a run is carried out, never what it writes."""


def rerun_command(ctx: typer.Context, skip: tuple[str, ...] = RESULT_NEUTRAL) -> tuple[str, ...]:
    """The command being run, as words, without the options in ``skip`` (for provenance.json).

    Built from the parsed options (those left at their default are left out), so that
    it reads the same however the options were spelled.
    """
    words = ctx.command_path.split()
    for param in ctx.command.params:
        name = param.name or ""
        value = ctx.params.get(name)
        if name in skip or value is None or value == param.default:
            continue
        if param.param_type_name == "argument":
            words.append(str(value))
            continue
        flag = param.opts[0]
        if getattr(param, "is_flag", False):
            if value:
                words.append(flag)
            continue
        for item in value if isinstance(value, list | tuple) else [value]:
            words += [flag, str(item)]
    return tuple(words)
