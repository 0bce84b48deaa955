"""The forward-model experiment of SPEC 4.3 (v2): experience against prediction and collisions.

The paper: "with further training of the predictive models for the motion of
moving objects, the collisions are decreased". Here the models learn from the
robot's own senses (SPEC 3.5). The experiment is a sweep with a fixed grid, run on
the sweep engine (:mod:`~attentional.engine`): world x learning mode
(``agent.fm_learning`` in ``experiment.fm_modes``) x experience
(``experiment.experience_steps`` in ``experiment.experience_levels``), every point
with the value maps of the last learned level, trained once per seed and shared.
The worlds (:func:`world_fields`) are the stationary one and, when
``experiment.fm_route_changes`` is above 0, two where every object changes its route
that many times: ``route changes``, in every session (the experience meets the
changes the counted session will meet), and ``unseen route changes``, in the counted
session only (the experience acts in the stationary world), so that the changes fall
in the middle of the counted session and are new to the models. A world sets two
fields, so the grid's points are listed
(:func:`~attentional.engine.grid.sweep_of_cases`), one case per world, mode and
experience, named by :func:`cell_key`. Each counted session is a job of
its own (:func:`~attentional.sessions.simulation.run_level`): a new robot acts
that many steps in the world of its seed, a session after another, keeping what
its forward models learn, then the counted session runs from the start state. The
robot after ``k`` steps is the one a single chain of experience would have after
``k`` steps, so the levels are those of one chain, carried on from 50 steps to 100
and so on (SPEC 3.5).

The primary measure is the one-step prediction error of the objects in range
during the counted session (in cells, ``|p_o(t) - p̂_o(t)|_inf``); collisions per
1000 steps are shown beside it; both pooled over the simulations with 95%
bootstrap intervals that resample simulations. Each mode's budget is shown too: the
transitions its models learned per counted session, beside attention's count on the
same robot's path (the transitions of objects in range it saw).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from rich.console import Console
from rich.table import Table

from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import CASE, MAX_TASKS, Sweep, sweep_of_cases
from attentional.engine.paired import PAIRED_CSV, paired_csv, paired_rows
from attentional.engine.provenance import (
    PROVENANCE,
    provenance_of,
    write_provenance,
)
from attentional.engine.records import in_blocks, read_records
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.errors import InputError
from attentional.experiments.registry import Experiment, register
from attentional.io import write_text_atomic
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import PAIRED_MEASURES, PairedMeasure, bootstrap_pooled_ratio
from attentional.sessions.simulation import check_inputs
from attentional.summaries.files import read_summary
from attentional.summaries.forward_models import ForwardModelEntry, ForwardModelsSummary
from attentional.summaries.paired import PairedRow
from attentional.viz.paired import markdown as paired_markdown
from attentional.viz.paired import print_paired
from attentional.viz.tables import Column, number, plural, print_rows, print_table

BOOTSTRAP_STREAM = 44
"""Spawn key of this experiment's bootstrap streams of the experiment seed."""

STATIONARY = "stationary"
"""The world whose moving objects keep their routes (the paper's)."""
ROUTE_CHANGES = "route changes"
"""The world whose moving objects change their routes in every session (SPEC 1.4 v2)."""
UNSEEN_ROUTE_CHANGES = "unseen route changes"
"""The world whose moving objects change their routes in the counted session only."""

WORLD = "experiment.route_changes"
"""The field of a world: its route changes per moving object."""
WHEN = "experiment.route_changes_in"
"""The field of a world: which sessions have its route changes."""
MODE = "agent.fm_learning"
"""The field of the learning mode."""
EXPERIENCE = "experiment.experience_steps"
"""The field of the experience before the counted session (steps)."""


def world_fields(config: ExperimentConfig) -> dict[str, dict[str, Any]]:
    """The experiment's worlds, each the config fields that make it, by name."""
    found: dict[str, dict[str, Any]] = {STATIONARY: {WORLD: 0, WHEN: "every_session"}}
    changes = config.experiment.fm_route_changes
    if changes:
        found[ROUTE_CHANGES] = {WORLD: changes, WHEN: "every_session"}
        found[UNSEEN_ROUTE_CHANGES] = {WORLD: changes, WHEN: "counted_session"}
    return found


REFERENCE_MODE = "attention"
"""The mode every other is paired with, in its world and at its experience."""

PAIRED_STREAM = 144
"""Spawn key of the paired differences' bootstrap streams."""

FM_MEASURES = (
    PairedMeasure("one_step_error", "one-step error", "prediction_error_sum", "predictions"),
    PAIRED_MEASURES[0],
)
"""What the modes are paired on: the pooled one-step error, then collisions."""


def worlds(config: ExperimentConfig) -> dict[str, int]:
    """The experiment's worlds and their route changes per moving object."""
    return {world: fields[WORLD] for world, fields in world_fields(config).items()}


def cell_key(world: str, mode: str, experience: int) -> str:
    """The key of one counted session in a simulation's table: ``world/mode/experience``."""
    return f"{world}/{mode}/{experience}"


def fm_grid(config: ExperimentConfig) -> dict[str, list[Any]]:
    """The grid as ``provenance.json`` shows it: world names, modes, experience levels."""
    return {
        "world": list(world_fields(config)),
        MODE: list(config.experiment.fm_modes),
        EXPERIENCE: sorted(set(config.experiment.experience_levels)),
    }


def fm_sweep(config: ExperimentConfig) -> Sweep:
    """The experiment as a sweep: world x learning mode x experience, in that order.

    One case per point, named by :func:`cell_key`, setting its world's fields, the
    mode and the experience. The level is the default, the last learned one
    (``training.iterations``). Simulation ``i`` at every point has seed
    ``experiment.seed + i``: its value maps are trained once and shared by every point.

    Raises:
        InputError: If the sessions are more than a sweep runs (:data:`~.grid.MAX_TASKS`).
    """
    grid = fm_grid(config)
    points = math.prod(len(values) for values in grid.values())
    simulations = len(config.experiment.seeds())  # both blocks
    if points * simulations > MAX_TASKS:
        raise InputError(
            "experiment.simulations",
            f"{plural(simulations, 'simulation')} x {plural(points, 'session')} each"
            " (worlds x fm_modes x"
            f" experience_levels) is above {MAX_TASKS} sessions",
        )
    cases = [
        (cell_key(world, mode, experience), {**fields, MODE: mode, EXPERIENCE: experience})
        for world, fields in world_fields(config).items()
        for mode in grid[MODE]
        for experience in grid[EXPERIENCE]
    ]
    document = config.model_dump(mode="json", exclude_none=True)
    return sweep_of_cases(document, cases, "forward-models")


def fm_records(
    out: Path, config: ExperimentConfig, sweep: Sweep
) -> tuple[list[list[dict[str, Any]]], dict[str, str]]:
    """Per block, per simulation ``{"simulation", "seed", "sessions": {cell_key: row}}``.

    Read from the one-session records of every grid point; with the maps' checksums.
    """
    records: dict[int, dict[str, Any]] = {
        task.simulation: {"simulation": task.simulation, "seed": task.seed, "sessions": {}}
        for task in sweep.tasks()
        if task.point == 0
    }
    sums: dict[str, str] = {}
    for point in sweep.points:
        key = dict(point.values)[CASE]
        for record in read_records(out, sweep, point):
            records[record["simulation"]]["sessions"][key] = record["session"]
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    return in_blocks(list(records.values()), sweep.simulations), sums


def paired(config: ExperimentConfig, blocks: list[list[dict[str, Any]]]) -> tuple[PairedRow, ...]:
    """Each mode's paired differences from attention's in the same world and experience."""
    table = {
        (f"{world} / {mode}", str(experience)): [
            [r["sessions"][cell_key(world, mode, experience)] for r in block] for block in blocks
        ]
        for world in worlds(config)
        for mode in config.experiment.fm_modes
        for experience in sorted(config.experiment.experience_levels)
    }
    run = config.experiment

    def reference(row: str) -> str:
        return f"{row.rsplit(' / ', 1)[0]} / {REFERENCE_MODE}"

    return paired_rows(
        table, reference, run.seed, PAIRED_STREAM, run.bootstrap_resamples, FM_MEASURES
    )


def summarise(
    config: ExperimentConfig, records: list[dict[str, Any]], block: int = 0
) -> ForwardModelsSummary:
    """Per world, mode and experience: pooled one-step error and collisions, with intervals.

    Args:
        config: The experiment.
        records: One block's simulations (:func:`fm_records`).
        block: Which block (0: the first; its intervals' streams are those of one block).
    """
    resamples = config.experiment.bootstrap_resamples
    table: dict[str, dict[str, tuple[ForwardModelEntry, ...]]] = {}
    for position, (world, mode) in enumerate(
        (w, m) for w in worlds(config) for m in config.experiment.fm_modes
    ):
        key = (BOOTSTRAP_STREAM, position) if block == 0 else (BOOTSTRAP_STREAM, position, block)
        rng = np.random.default_rng(np.random.SeedSequence(config.experiment.seed, spawn_key=key))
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
                    **_budget(rows),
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


def _budget(rows: list[dict[str, Any]]) -> dict[str, float]:
    """The mean forward-model counts per counted session (SPEC 3.5): the mode's budget."""
    return {
        "learned": float(np.mean([r["fm_learned"] for r in rows])),
        "in_range": float(np.mean([r["fm_in_range"] for r in rows])),
        "learned_in_range": float(np.mean([r["fm_learned_in_range"] for r in rows])),
    }


def _share(part: float, whole: float) -> str:
    """``part`` as a percentage of ``whole``; ``-`` when ``whole`` is 0."""
    return f"{100.0 * part / whole:.0f}%" if whole else "-"


def _ratio(part: float, whole: float) -> float:
    return float(part / whole) if whole else float("nan")


def _finite(value: float) -> float | None:
    return None if np.isnan(value) else float(value)


def fm_markdown(summary: ForwardModelsSummary, config: ExperimentConfig) -> str:
    """``forward_models.md``: the table of each block of seeds, then the paired differences."""
    text = markdown_table(summary)
    if summary.replicate is not None:
        seeds = config.experiment.blocks()[1]
        text += f"\nThe same on the second block of seeds ({seeds[0]} to {seeds[-1]}):\n\n"
        text += markdown_table(summary, summary.replicate)
    title = (
        f"\nPaired differences from {REFERENCE_MODE} in the same world, at the same"
        " experience (same seeds):"
    )
    return text + paired_markdown(
        summary.paired, title, "world / learning", FM_MEASURES, "experience"
    )


def markdown_table(
    summary: ForwardModelsSummary,
    table: dict[str, dict[str, tuple[ForwardModelEntry, ...]]] | None = None,
) -> str:
    """A block's table as Markdown (the first's by default): a row per world, mode, experience."""
    lines = [
        "| world | learning | experience | one-step error | 95% CI | collisions / 1000 steps"
        " | 95% CI | P(collision) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for world, modes in (summary.forward_models if table is None else table).items():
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
    return "\n".join(lines) + "\n\n" + budget_table(summary, table)


def budget_table(
    summary: ForwardModelsSummary,
    table: dict[str, dict[str, tuple[ForwardModelEntry, ...]]] | None = None,
) -> str:
    """Each mode's budget as a Markdown table: transitions per counted session, means.

    ``learned``: what its models learned; ``in range seen``: what attention would have
    learned on the same path (the budget of ``random``, ``uniform`` and ``far``);
    ``learned in range``: what it learned that attention would have learned too.
    """
    lines = [
        "| world | learning | experience | learned | in range seen | learned in range |",
        "|---|---|---|---|---|---|",
    ]
    for world, modes in (summary.forward_models if table is None else table).items():
        for mode, entries in modes.items():
            lines += [
                f"| {world} | {mode} | {e.experience} | {e.learned:.1f} | {e.in_range:.1f}"
                f" | {e.learned_in_range:.1f} |"
                for e in entries
            ]
    return "\n".join(lines) + "\n"


OUTPUTS = (
    "config.toml",
    "summary.json",
    "forward_models.md",
    "forward_models.png",
    PAIRED_CSV,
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
    grid = {"sweep": fm_grid(config)}  # for show
    with ResultsFolder(out, "forward-models", OUTPUTS) as folder:
        result = run.records("forward-models", config, sweep, folder, grid)
        if not result.finished:
            return None
        blocks, sums = fm_records(folder.path, config, sweep)
        summary = summarise(config, blocks[0])
        replicate = summarise(config, blocks[1], 1).forward_models if len(blocks) > 1 else None
        summary = summary.model_copy(
            update={"replicate": replicate, "paired": paired(config, blocks)}
        )
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            provenance = provenance_of("forward-models", config, run.invocation, sums, extra=grid)
            write_provenance(folder.path, provenance)
            write_text_atomic(folder.path / "forward_models.md", fm_markdown(summary, config))
            write_text_atomic(folder.path / PAIRED_CSV, paired_csv(summary.paired))
            from attentional.viz import plots

            plots.forward_models(summary, folder.path / "forward_models.png")
    return summary


def print_forward_models(
    summary: ForwardModelsSummary, config: ExperimentConfig, console: Console
) -> None:
    """The console's tables of a forward-models summary: one per world and block of seeds."""
    blocks = [summary.forward_models]
    if summary.replicate is not None:
        blocks.append(summary.replicate)
    for block, worlds_of_block in enumerate(blocks):
        _print_block(summary, config, console, worlds_of_block, block if len(blocks) > 1 else None)
    console.print(
        "columns: steps of experience before the counted session; cells: mean one-step"
        " prediction error of the objects in range (cells) / MObj collisions per 1000 steps."
    )
    print_budgets(summary, console)
    title = f"Paired differences from {REFERENCE_MODE} (same world, experience and seeds)"
    print_paired(console, summary.paired, title, "world / learning", FM_MEASURES, "experience")


def _print_block(
    summary: ForwardModelsSummary,
    config: ExperimentConfig,
    console: Console,
    table_of_block: dict[str, dict[str, tuple[ForwardModelEntry, ...]]],
    block: int | None,
) -> None:
    if block is None:
        seeds = ""
    else:
        first = config.experiment.blocks()[block]
        seeds = f", seeds {first[0]} to {first[-1]}"
    for world, modes in table_of_block.items():
        table = Table(
            title=f"Forward models, {world}: {plural(summary.simulations, 'simulation')},"
            f" value maps at {summary.value_maps_level:,} iterations{seeds}"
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


def print_budgets(summary: ForwardModelsSummary, console: Console) -> None:
    """The console's tables of each mode's budget: one per world, in parts of 100 columns."""
    for world, modes in summary.forward_models.items():
        columns = [
            Column("learning", "left"),
            *(Column(str(e.experience)) for e in next(iter(modes.values()))),
        ]
        rows = [
            [
                mode,
                *(f"{e.learned:.0f} ({_share(e.learned_in_range, e.learned)})" for e in entries),
            ]
            for mode, entries in modes.items()
        ]
        title = f"Forward-model budget, {world}: transitions per counted session"
        print_rows(console, title, columns, rows)
    console.print(
        "cells: transitions learned per counted session (the share of them of objects in"
        " range); forward_models.md has beside them the transitions of objects in range each"
        " mode saw, attention's count on its own path."
    )


FORWARD_MODELS = register(
    Experiment(
        name="forward-models",
        short_help="Forward-model error and collisions against experience.",
        help="Forward-model error and collisions against the robot's own experience (SPEC 4.3).",
        run=run_forward_models,
        report=print_forward_models,
        read=lambda out: read_summary(out / "summary.json", ForwardModelsSummary),
        settings=(
            "experiment.experience_levels",
            "experiment.fm_modes",
            "experiment.fm_route_changes",
        ),
    )
)
