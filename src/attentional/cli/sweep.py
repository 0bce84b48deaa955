"""``attentional sweep``: a grid over config fields crossed with seeds, locally or on Ray."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.table import Table

from attentional.cli.experiment import (
    AddressOption,
    BackendOption,
    OutOption,
    SetOption,
    WorkersOption,
)
from attentional.viz.tables import number, plural, print_table

MAX_SHOWN = 40
"""The most grid points printed (all of them are in points.csv)."""


def sweep(
    ctx: typer.Context,
    config: Annotated[
        Path, typer.Argument(help="An experiment TOML with a [sweep] table of fields to vary.")
    ],
    out: OutOption = Path("runs/sweep"),
    set_: SetOption = None,
    workers: WorkersOption = None,
    backend: BackendOption = "local",
    address: AddressOption = None,
) -> None:
    """Run every point of the grid with experiment.simulations seeds; one tidy table."""
    from attentional.cli.experiment import _check_out, _workers, check_backend
    from attentional.cli.options import rerun_command
    from attentional.engine.grid import load_sweep
    from attentional.engine.jobs import open_backend
    from attentional.engine.provenance import Invocation
    from attentional.engine.sweep import run_sweep

    chosen = check_backend(backend, address)
    checked = load_sweep(config, set_)
    _refuse_owned_keys(config, checked.grid_keys())
    _check_out(out)
    count = _workers(workers)
    invocation = Invocation(rerun_command(ctx), tuple(set_ or ()))
    started = time.perf_counter()
    result = run_sweep(
        checked,
        out,
        lambda: open_backend(chosen, count, address),
        invocation,
    )
    elapsed = time.perf_counter() - started
    assert result.summary is not None
    _print(checked, result.summary, out, elapsed, result)


def _print(checked: Any, summary: Any, out: Path, elapsed: float, result: Any) -> None:
    from attentional.engine.grid import LEVEL

    console = Console(width=max(120, Console().width))
    keys = [key for key in checked.grid_keys() if key != LEVEL]
    table = Table(
        title=f"Sweep: {plural(summary.points, 'grid point')}"
        f" x {plural(checked.simulations, 'simulation')}"
        + (" x 2 blocks of seeds (pooled here; paired.md has each)" if checked.blocks > 1 else "")
    )
    headings = ("full", "deliveries", "depleted", "coll/1k", "steps", "homeostatic dev.")
    for heading in (*keys, "level", *headings):
        table.add_column(heading, justify="right")
    for entry in summary.point_summaries[:MAX_SHOWN]:
        table.add_row(
            *(str(entry[key]) for key in keys),
            entry["level"],
            _with_interval(entry, "full_sessions"),
            number(entry["deliveries"], 2),
            number(entry["depleted"], 2),
            _with_interval(entry, "collisions_per_1000_steps"),
            number(entry["steps"], 0),
            number(entry["homeostatic_deviation"], 3),
        )
    print_table(console, table)
    if summary.points > MAX_SHOWN:
        console.print(f"(the first {MAX_SHOWN} points; all of them in points.csv)")
    if summary.paired:
        from attentional.viz.paired import print_paired

        rows = summary.paired[:MAX_SHOWN]
        print_paired(console, rows, "Paired differences from the baseline (same seeds)", "point")
    console.print(
        f"{plural(result.ran, 'simulation')} run, {result.reused} already there,"
        f" {plural(result.value_map_sets, 'set')} of value maps made;"
        " intervals: 95% bootstrap over simulations"
    )
    console.print(f"results in {out}/ ({elapsed:.1f} s)")


def _with_interval(entry: dict[str, Any], name: str) -> str:
    low, high = entry[f"{name}_ci_low"], entry[f"{name}_ci_high"]
    if low is None:
        return number(entry[name], 2)
    return f"{number(entry[name], 2)} ({number(low, 2)}-{number(high, 2)})"


def _refuse_owned_keys(config: Path, keys: tuple[str, ...]) -> None:
    """Refuse a grid key that only one experiment reads: every point would run the same."""
    from attentional.errors import InputError
    from attentional.experiments.registry import owner_of

    for key in keys:
        owner = owner_of(key)
        if owner is not None:
            raise InputError(
                config,
                f"[sweep] {json.dumps(key)}: changes nothing in a sweep: only"
                f" `attentional experiment {owner.name}` reads it",
            )
