"""``attentional show DIR``: what a results folder is and the command that runs it again."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer


def show(
    folder: Annotated[Path, typer.Argument(help="A results folder (simulate, experiment, sweep).")],
) -> None:
    """Print a results folder's kind, settings, records, status and rerun command."""
    from attentional.engine.provenance import describe

    for line in describe(folder):
        print(line)
