"""``attentional show DIR``: what a results folder is, how to run it again, and its results."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer


def show(
    folder: Annotated[Path, typer.Argument(help="A results folder (simulate, experiment, sweep).")],
) -> None:
    """Print a results folder's kind, settings, records, status and rerun command, then its results.

    The results of a finished experiment are its own tables, read back from its
    ``summary.json`` (checked); a simulate folder's are its session's measures.
    """
    from attentional.engine.provenance import describe

    for line in describe(folder):
        print(line)
    _print_results(folder)


def _print_results(folder: Path) -> None:
    from rich.console import Console

    from attentional.experiments.registry import registered
    from attentional.manifest import read_manifest
    from attentional.sessions.config import load_config

    manifest = read_manifest(folder, "it is not a results folder")  # describe checked it
    if manifest is None or "summary.json" not in manifest.files or manifest.pending:
        return
    kind = manifest.kind
    console = Console(width=max(100, Console().width))
    if kind == "simulate":
        from attentional.cli.simulate import print_session_summary

        summary = _flat_summary(folder / "summary.json")
        print_session_summary(f"{folder}: the session's measures", summary)
        return
    definition = registered().get(str(kind))
    if definition is None or definition.read is None:
        return
    results = definition.read(folder)
    definition.report(results, load_config(folder / "config.toml"), console)


def _flat_summary(path: Path) -> dict[str, Any]:
    """A session's ``summary.json``: an object of numbers, strings, booleans and nulls."""
    from attentional.errors import InputError

    try:
        summary = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as error:
        raise InputError(path, f"not a session summary ({error})") from None
    if not isinstance(summary, dict):
        raise InputError(path, "not a session summary (not a JSON object)")
    for key, value in summary.items():
        if not isinstance(value, str | int | float | bool | None):
            raise InputError(path, f"{key}: not a number, string, boolean or null")
    return summary
