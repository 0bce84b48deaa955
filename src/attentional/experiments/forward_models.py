"""The forward-model experiment of SPEC 4.3 (v2): experience against prediction and collisions.

The paper: "with further training of the predictive models for the motion of
moving objects, the collisions are decreased". Here the models learn from the
robot's own senses (SPEC 3.5). The experiment is a sweep with a fixed grid, run on
the sweep engine (:mod:`~attentional.engine`): world
(``experiment.route_changes``: 0, the stationary world, then
``experiment.fm_route_changes`` if above 0) x learning mode (``agent.fm_learning``
in ``experiment.fm_modes``) x experience (``experiment.experience_steps`` in
``experiment.experience_levels``), every point with the value maps of the last
learned level, trained once per seed and shared. Each counted session is a job of
its own (:func:`~attentional.sessions.simulation.run_level`): a new robot acts
that many steps in the world of its seed, a session after another, keeping what
its forward models learn, then the counted session runs from the start state. The
robot after ``k`` steps is the one a single chain of experience would have after
``k`` steps, so the levels are those of one chain, carried on from 50 steps to 100
and so on (SPEC 3.5).

The primary measure is the one-step prediction error of the objects in range
during the counted session (in cells, ``|p_o(t) - p̂_o(t)|_inf``); collisions per
1000 steps are shown beside it; both pooled over the simulations with 95%
bootstrap intervals that resample simulations.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import MAX_TASKS, Sweep, sweep_of
from attentional.engine.provenance import (
    PROVENANCE,
    provenance_of,
    write_provenance,
)
from attentional.engine.records import read_records
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.errors import InputError
from attentional.experiments.registry import Experiment, register
from attentional.io import write_text_atomic
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import bootstrap_pooled_ratio
from attentional.sessions.simulation import check_inputs
from attentional.summaries.files import read_summary
from attentional.summaries.forward_models import ForwardModelEntry, ForwardModelsSummary
from attentional.viz.tables import number, plural, print_table

BOOTSTRAP_STREAM = 44
"""Spawn key of this experiment's bootstrap streams of the experiment seed."""

STATIONARY = "stationary"
"""The world whose moving objects keep their routes (the paper's)."""
ROUTE_CHANGES = "route changes"
"""The world whose moving objects change their routes (SPEC 1.4 v2)."""

WORLD = "experiment.route_changes"
"""The grid key of the world: its route changes per moving object."""
MODE = "agent.fm_learning"
"""The grid key of the learning mode."""
EXPERIENCE = "experiment.experience_steps"
"""The grid key of the experience before the counted session (steps)."""


def worlds(config: ExperimentConfig) -> dict[str, int]:
    """The experiment's worlds and their route changes per moving object."""
    found = {STATIONARY: 0}
    if config.experiment.fm_route_changes:
        found[ROUTE_CHANGES] = config.experiment.fm_route_changes
    return found


def cell_key(world: str, mode: str, experience: int) -> str:
    """The key of one counted session in a simulation's table: ``world/mode/experience``."""
    return f"{world}/{mode}/{experience}"


def fm_sweep(config: ExperimentConfig) -> Sweep:
    """The experiment as a sweep: world x learning mode x experience, in that order.

    The level is the default, the last learned one (``training.iterations``).
    Simulation ``i`` at every point has seed ``experiment.seed + i``: its value maps
    are trained once and shared by every point.

    Raises:
        InputError: If the sessions are more than a sweep runs (:data:`~.grid.MAX_TASKS`).
    """
    grid: dict[str, list[Any]] = {
        WORLD: list(worlds(config).values()),
        MODE: list(dict.fromkeys(config.experiment.fm_modes)),
        EXPERIENCE: sorted(set(config.experiment.experience_levels)),
    }
    points = math.prod(len(values) for values in grid.values())
    simulations = config.experiment.simulations
    if points * simulations > MAX_TASKS:
        raise InputError(
            "experiment.simulations",
            f"{plural(simulations, 'simulation')} x {plural(points, 'session')} each"
            " (worlds x fm_modes x"
            f" experience_levels) is above {MAX_TASKS} sessions",
        )
    return sweep_of(config.model_dump(mode="json", exclude_none=True), grid)


def fm_records(
    out: Path, config: ExperimentConfig, sweep: Sweep
) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """Per simulation ``{"simulation", "seed", "sessions": {cell_key: row}}``; the maps' checksums.

    Read from the one-session records of every grid point.
    """
    names = {changes: world for world, changes in worlds(config).items()}
    records: list[dict[str, Any]] = [
        {"simulation": task.simulation, "seed": task.seed, "sessions": {}}
        for task in sweep.tasks()
        if task.point == 0
    ]
    sums: dict[str, str] = {}
    for point in sweep.points:
        values = dict(point.values)
        key = cell_key(names[values[WORLD]], values[MODE], values[EXPERIENCE])
        for record in read_records(out, sweep, point):
            records[record["simulation"]]["sessions"][key] = record["session"]
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    return records, sums


def summarise(config: ExperimentConfig, records: list[dict[str, Any]]) -> ForwardModelsSummary:
    """Per world, mode and experience: pooled one-step error and collisions, with intervals."""
    resamples = config.experiment.bootstrap_resamples
    table: dict[str, dict[str, tuple[ForwardModelEntry, ...]]] = {}
    for position, (world, mode) in enumerate(
        (w, m) for w in worlds(config) for m in config.experiment.fm_modes
    ):
        rng = np.random.default_rng(
            np.random.SeedSequence(config.experiment.seed, spawn_key=(BOOTSTRAP_STREAM, position))
        )
        entries = []
        for experience in sorted(config.experiment.experience_levels):
            rows = [r["sessions"][cell_key(world, mode, experience)] for r in records]
            errors = np.array([r["prediction_error_sum"] for r in rows], dtype=np.float64)
            counts = np.array([r["predictions"] for r in rows], dtype=np.float64)
            collisions = np.array([r["collisions_mobj"] for r in rows], dtype=np.float64)
            steps = np.array([r["steps"] for r in rows], dtype=np.float64)
            error_low, error_high = (
                bootstrap_pooled_ratio(errors, counts, rng, resamples)
                if counts.sum()
                else (float("nan"), float("nan"))
            )
            coll_low, coll_high = bootstrap_pooled_ratio(collisions, steps, rng, resamples)
            entries.append(
                ForwardModelEntry(
                    experience=experience,
                    one_step_error=_ratio(errors.sum(), counts.sum()),
                    error_ci=(_finite(error_low), _finite(error_high)),
                    predictions=int(counts.sum()),
                    collisions_per_1000_steps=1000.0 * _ratio(collisions.sum(), steps.sum()),
                    collisions_ci=(1000.0 * coll_low, 1000.0 * coll_high),
                    collision_probability=float(np.mean(collisions > 0)),
                    mean_deliveries=float(np.mean([r["deliveries"] for r in rows])),
                )
            )
        table.setdefault(world, {})[mode] = tuple(entries)
    return ForwardModelsSummary(
        simulations=len(records),
        layout=config.experiment.layout,
        value_maps_level=config.training.iterations,
        worlds=worlds(config),
        forward_models=table,
    )


def _ratio(part: float, whole: float) -> float:
    return float(part / whole) if whole else float("nan")


def _finite(value: float) -> float | None:
    return None if np.isnan(value) else float(value)


def markdown_table(summary: ForwardModelsSummary) -> str:
    """The summary as a Markdown table: a row per world, mode and experience."""
    lines = [
        "| world | learning | experience | one-step error | 95% CI | collisions / 1000 steps"
        " | 95% CI | P(collision) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for world, modes in summary.forward_models.items():
        for mode, entries in modes.items():
            for e in entries:
                low, high = e.error_ci
                interval = f"{low:.3f}-{high:.3f}" if low is not None else "-"
                c_low, c_high = e.collisions_ci
                lines.append(
                    f"| {world} | {mode} | {e.experience} | {e.one_step_error:.3f}"
                    f" | {interval} | {e.collisions_per_1000_steps:.2f}"
                    f" | {c_low:.2f}-{c_high:.2f} | {e.collision_probability:.2f} |"
                )
    return "\n".join(lines) + "\n"


OUTPUTS = (
    "config.toml",
    "summary.json",
    "forward_models.md",
    "forward_models.png",
    PROVENANCE,
    RECORDS,
)
"""What the forward-model experiment writes into its results folder."""


def run_forward_models(
    config: ExperimentConfig,
    out: Path,
    run: EngineRun = DEFAULT_RUN,
) -> ForwardModelsSummary | None:
    """Run (or resume) the forward-model experiment of SPEC 4.3 and write its folder.

    The sessions run on the sweep engine, each recorded as it lands
    (``simulations/sim-POINT-SIM.json``). The folder is held for the whole run: a
    second run into it is refused.

    Args:
        config: The experiment.
        out: The results folder.
        run: Where and how the sessions run (workers, backend, progress, ``limit``).

    Returns:
        The summary written to ``summary.json`` (None if stopped by ``limit``).
    """
    check_inputs(config)
    sweep = fm_sweep(config)
    grid = {"sweep": sweep.grid()}  # for show
    with ResultsFolder(out, "forward-models", OUTPUTS) as folder:
        result = run.records("forward-models", config, sweep, folder, grid)
        if not result.finished:
            return None
        records, sums = fm_records(folder.path, config, sweep)
        summary = summarise(config, records)
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            provenance = provenance_of("forward-models", config, run.invocation, sums, extra=grid)
            write_provenance(folder.path, provenance)
            write_text_atomic(folder.path / "forward_models.md", markdown_table(summary))
            from attentional.viz import plots

            plots.forward_models(summary, folder.path / "forward_models.png")
    return summary


def print_forward_models(
    summary: ForwardModelsSummary, config: ExperimentConfig, console: Console
) -> None:
    """The console's tables of a forward-models summary: one per world."""
    for world, modes in summary.forward_models.items():
        table = Table(
            title=f"Forward models, {world}: {plural(summary.simulations, 'simulation')},"
            f" value maps at {summary.value_maps_level:,} iterations"
        )
        table.add_column("learning")
        for entry in next(iter(modes.values())):
            table.add_column(f"{entry.experience}", justify="right")
        for mode, entries in modes.items():
            table.add_row(
                mode,
                *(
                    f"{number(e.one_step_error)} / {number(e.collisions_per_1000_steps, 2)}"
                    for e in entries
                ),
            )
        print_table(console, table)
    console.print(
        "columns: steps of experience before the counted session; cells: mean one-step"
        " prediction error of the objects in range (cells) / MObj collisions per 1000 steps."
    )


FORWARD_MODELS = register(
    Experiment(
        name="forward-models",
        short_help="Forward-model error and collisions against experience.",
        help="Forward-model error and collisions against the robot's own experience (SPEC 4.3).",
        run=run_forward_models,
        report=print_forward_models,
        read=lambda out: read_summary(out / "summary.json", ForwardModelsSummary),
    )
)
