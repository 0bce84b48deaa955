"""A test-only experiment, defined in this one file and registered by importing it.

``attentional experiment toy`` runs each level of the config's training (its
snapshots, the final maps, the exact maps) on every simulation, like Fig. 3 but with
a summary of two numbers per level: the mean deliveries and the mean steps. It
shows that an experiment needs nothing but its definition: the command line, the
folder, resuming and provenance come from the registry and the engine.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rich.console import Console
from rich.table import Table

from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import LEVEL, Sweep, sweep_of
from attentional.engine.provenance import PROVENANCE, provenance_of, write_provenance
from attentional.engine.records import read_records
from attentional.engine.run import EngineRun
from attentional.experiments.registry import Experiment, Flag, register
from attentional.sessions.config import ExperimentConfig
from attentional.viz.tables import level_text, number, print_table

NAME = "toy"
OUTPUTS = ("config.toml", "summary.json", PROVENANCE, RECORDS)


def toy_sweep(config: ExperimentConfig) -> Sweep:
    """One grid key, the level."""
    return sweep_of(config.model_dump(mode="json", exclude_none=True), {LEVEL: config.levels()})


def run_toy(config: ExperimentConfig, out: Path, run: EngineRun) -> dict[str, Any] | None:
    """Run (or resume) the toy experiment; its summary, or None when stopped by ``limit``."""
    sweep = toy_sweep(config)
    grid = {"sweep": sweep.grid()}
    with ResultsFolder(out, NAME, OUTPUTS) as folder:
        if not run.records(NAME, config, sweep, folder, grid).finished:
            return None
        summary: dict[str, Any] = {"simulations": sweep.simulations, "levels": {}}
        for point in sweep.points:
            sessions = [record["session"] for record in read_records(out, sweep, point)]
            summary["levels"][str(point.level)] = {
                "deliveries": sum(s["deliveries"] for s in sessions) / len(sessions),
                "steps": sum(s["steps"] for s in sessions) / len(sessions),
            }
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            write_provenance(out, provenance_of(NAME, config, run.invocation, {}, extra=grid))
        return summary


def print_toy(summary: dict[str, Any], config: ExperimentConfig, console: Console) -> None:
    """One row per level."""
    table = Table(title=f"Toy: {summary['simulations']} simulations")
    for column in ("level", "deliveries", "steps"):
        table.add_column(column, justify="right")
    for level, row in summary["levels"].items():
        table.add_row(level_text(level), number(row["deliveries"], 2), number(row["steps"], 1))
    print_table(console, table)


def _max_steps(value: str) -> list[str]:
    return [f"world.max_steps={int(value)}"]


TOY = register(
    Experiment(
        name=NAME,
        short_help="A test-only experiment: deliveries and steps per level.",
        help="Deliveries and steps at each level of training (a test's own experiment).",
        run=run_toy,
        report=print_toy,
        flags=(Flag("max-steps", "Steps a session may take.", _max_steps),),
    )
)
