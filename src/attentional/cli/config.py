"""``attentional config``: the experiment config's keys, from the models themselves."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from attentional.errors import InputError, known_names, quoted

config_app = typer.Typer(help="The config file: every key, its type, default and range.")


@config_app.command("keys", short_help="Every config key: its type, default, range and meaning.")
def keys(
    format_: Annotated[
        str,
        typer.Option(
            "--format", help="'text' for the terminal or 'markdown' (docs/config-keys.md)."
        ),
    ] = "text",
) -> None:
    """Every key of [experiment], [world], [training], [agent] and [compare], with its default."""
    from attentional.sessions.config_keys import FORMATS, render

    if format_ not in FORMATS:
        known = known_names(format_, FORMATS)
        raise InputError("--format", f"unknown format {quoted(format_)}{known}")
    sys.stdout.write(render(format_))
