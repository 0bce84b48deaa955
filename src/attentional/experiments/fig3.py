"""The paper's Fig. 3 with switching and collisions (SPEC 4.1, 4.2), as one results folder.

The forward-model experiment (SPEC 4.3) is :mod:`attentional.experiments.forward_models`,
the ablations (SPEC 4.5) :mod:`attentional.experiments.ablations`.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from rich.console import Console
from rich.table import Table

from attentional import ENV_ID
from attentional.engine.folder import RECORDS, ResultsFolder, final_writes
from attentional.engine.grid import LEVEL, Sweep, sweep_of
from attentional.engine.provenance import (
    PROVENANCE,
    Invocation,
    provenance_of,
    write_provenance,
)
from attentional.engine.records import read_records
from attentional.engine.run import DEFAULT_RUN, EngineRun
from attentional.engine.sweep import kept_set
from attentional.engine.tasks import VALUE_MAPS, at_level, load_set
from attentional.errors import InputError
from attentional.experiments.registry import Experiment, register
from attentional.inputs import NPZ_ERRORS
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.training import ExactValueMapCache, ValueMaps
from attentional.sessions.config import ExperimentConfig
from attentional.sessions.metrics import bootstrap_pooled_ratio, pooled_ratio
from attentional.sessions.session import SUMMARY_KEYS
from attentional.sessions.simulation import (
    ROW_MEASURES,
    Level,
    _layout,
    check_inputs,
    check_one_layout,
    level_value_maps,
    run_level,
)
from attentional.sessions.trace import save_trace
from attentional.summaries.fig3 import Fig3Row, Fig3Summary, SessionOutcomes, Switching
from attentional.summaries.files import read_summary
from attentional.viz.tables import level_text, number, plural, print_table

CSV_COLUMNS = (
    "simulation",
    "seed",
    "level",
    "moving_objects",
    "outcome",
    *SUMMARY_KEYS,
    *ROW_MEASURES,
)
"""The columns of ``simulations.csv``: a session's summary, then the cycle measures."""


FIG3_OUTPUTS = (
    "config.toml",
    "simulations.csv",
    "summary.json",
    "trace.npz",
    "fig3.png",
    "collisions.png",
    "trajectory.png",
    "attention.png",
    "value_maps.png",
    PROVENANCE,
    RECORDS,
)
"""What the Fig. 3 experiment writes into its results folder."""

BOOTSTRAP_STREAM = 43
"""Spawn key of the bootstrap intervals' streams of the experiment seed."""


def fig3_sweep(config: ExperimentConfig) -> Sweep:
    """Fig. 3 as a sweep: one grid key, the level (every checkpoint, then the exact maps).

    Simulation ``i`` at every level has seed ``experiment.seed + i``: its learned maps
    are trained once, and each level's session takes its snapshot of them.
    """
    return sweep_of(config.model_dump(mode="json", exclude_none=True), {LEVEL: config.levels()})


def run_fig3(
    config: ExperimentConfig,
    out: Path,
    run: EngineRun = DEFAULT_RUN,
) -> Fig3Summary | None:
    """Run (or resume) the Fig. 3 experiment and write its results folder.

    The sessions run on the sweep engine (:mod:`~attentional.engine`),
    each recorded as it lands. The folder is held for the whole run: a second run
    into it is refused.

    Args:
        config: The experiment.
        out: The results folder.
        run: Where and how the sessions run (workers, backend, progress, ``limit``).

    Returns:
        The summary written to ``summary.json`` (None if stopped by ``limit``).
    """
    check_inputs(config)
    check_one_layout(config, "Fig. 3's pictures are of one layout")
    if config.experiment.replicate_seed is not None:
        raise InputError(
            "experiment.replicate_seed",
            "Fig. 3 runs one block of seeds (its table compares levels, not paired rows);"
            " the ablations' default rows give its last level on two blocks",
        )
    sweep = fig3_sweep(config)
    with ResultsFolder(out, "fig3", FIG3_OUTPUTS) as folder:
        traced = config.experiment.seed + _traced(config)
        # The traced simulation's pictures need its value maps: kept for them.
        keep = lambda task: task.seed == traced  # noqa: E731
        result = run.records("fig3", config, sweep, folder, _grid(sweep), keep=keep)
        if not result.finished:
            return None
        return _fig3_folder(config, sweep, folder, run.invocation)


def _grid(sweep: Sweep) -> dict[str, Any]:
    return {"sweep": sweep.grid()}


def fig3_records(out: Path, sweep: Sweep) -> tuple[list[dict[str, Any]], dict[str, str]]:
    """Per simulation ``{"simulation", "seed", "levels": {level: row}}``; the maps' checksums."""
    records = [
        {"simulation": task.simulation, "seed": task.seed, "levels": {}}
        for task in sweep.tasks()
        if task.point == 0
    ]
    sums: dict[str, str] = {}
    for point in sweep.points:
        for record in read_records(out, sweep, point):
            records[record["simulation"]]["levels"][str(point.level)] = record["session"]
            sums[record["value_maps"]["set"]] = record["value_maps"]["sha256"]
    return records, sums


def _fig3_folder(
    config: ExperimentConfig,
    sweep: Sweep,
    folder: ResultsFolder,
    invocation: Invocation | None,
) -> Fig3Summary:
    out = folder.path
    records, sums = fig3_records(out, sweep)
    levels = [str(level) for level in config.levels()]
    rows = [
        {"simulation": r["simulation"], "seed": r["seed"], "level": level, **r["levels"][level]}
        for r in records
        for level in levels
    ]
    summary = summarise_fig3(config, records)
    kept = _kept_sets(out, sweep, config.experiment.seed + _traced(config))
    with final_writes(folder, FIG3_OUTPUTS, config.to_toml(), summary):
        _write_fig3(config, out, rows, summary, _traced_value_maps(config, kept))
        provenance = provenance_of("fig3", config, invocation, sums, extra=_grid(sweep))
        write_provenance(folder.path, provenance)
    for path in kept:
        path.unlink(missing_ok=True)
    with contextlib.suppress(OSError):
        (out / VALUE_MAPS).rmdir()
    return summary


def _traced(config: ExperimentConfig) -> int:
    """The simulation whose trace and pictures the folder holds."""
    return min(config.experiment.trace_simulation, config.experiment.simulations - 1)


def _kept_sets(out: Path, sweep: Sweep, seed: int) -> list[Path]:
    """The files of the traced simulation's value maps that the run left, learned first."""
    paths = []
    for point in sweep.points:
        for task in sweep.tasks():
            if task.point == point.index and task.seed == seed:
                path = kept_set(out, point, task, sweep)
                if path not in paths:
                    paths.append(path)
    return sorted(paths, key=lambda path: path.name.startswith(EXACT))


def _traced_value_maps(config: ExperimentConfig, kept: list[Path]) -> dict[Level, ValueMaps]:
    """Every level's value maps of the traced simulation (what ``level_value_maps`` gives).

    Read from the sets the run left when they are all there; else made again, as a
    run that found every record already there does.
    """
    if kept and all(path.is_file() for path in kept):
        with contextlib.suppress(*NPZ_ERRORS):  # a damaged file: made again
            flat: dict[str, Any] = {}
            for path in kept:
                flat.update(load_set(path)[0])
            levels: list[Level] = [*config.training.checkpoints(), EXACT]
            by_level = {level: at_level(flat, level) for level in levels}
            if all(by_level.values()):
                return by_level
    seed = config.experiment.seed + _traced(config)
    return level_value_maps(config, seed, ExactValueMapCache())


def _write_fig3(
    config: ExperimentConfig,
    out: Path,
    rows: list[dict[str, Any]],
    summary: Fig3Summary,
    value_maps: dict[Level, ValueMaps],
) -> None:
    write_text_atomic(out / "simulations.csv", _csv(rows))

    # One simulation's trace and pictures, run here (deterministic) so that a resumed
    # run draws the same as an uninterrupted one: its path at every level, the trace
    # and the attention plot of the last learned level.
    index = _traced(config)
    seed = config.experiment.seed + index
    level = config.training.iterations
    traces = {}
    for each in config.levels():
        _, traces[each] = run_level(config, seed, value_maps[each], keep_trace=True)
    trace = traces[level]
    assert trace is not None
    save_trace(trace, out / "trace.npz")
    from attentional.viz import plots, session_plots
    from attentional.viz.trajectory import trajectory

    layout = _layout(config.experiment.layout)
    plots.fig3(summary, out / "fig3.png")
    plots.collisions(summary, out / "collisions.png")
    env = gym.make(ENV_ID, layout=layout, moving=config.experiment.moving, config=config.world)
    env.reset(seed=seed)
    moving = [obj.path for obj in env.unwrapped.moving_objects]  # type: ignore[attr-defined]
    trajectory(
        layout,
        {_level_heading(each): drawn for each, drawn in traces.items() if drawn is not None},
        out / "trajectory.png",
        title=f"simulation {index} (seed {seed}) at every level of training",
        moving_paths=moving,
    )
    session_plots.attention(trace, out / "attention.png")
    session_plots.value_maps(layout, value_maps, out / "value_maps.png")


def _level_heading(level: Level) -> str:
    """A panel's heading: ``value maps after 250,000 iterations``, ``exact value maps``."""
    if level == EXACT:
        return "exact value maps"
    return f"value maps after {level_text(level)} iterations"


def summarise_fig3(config: ExperimentConfig, records: list[dict[str, Any]]) -> Fig3Summary:
    """The numbers of SPEC 4.1 and 4.2 from the simulation records."""
    levels = config.levels()
    resamples = config.experiment.bootstrap_resamples
    fig3_rows = []
    switching: dict[str, Switching] = {}
    probability: dict[str, float | None] = {}
    per_1000: dict[str, float | None] = {}
    health: dict[str, SessionOutcomes] = {}
    for position, level in enumerate(levels):
        # Each level's interval has its own stream: adding a level changes no other interval.
        rng = np.random.default_rng(
            np.random.SeedSequence(config.experiment.seed, spawn_key=(BOOTSTRAP_STREAM, position))
        )
        steps_rng = np.random.default_rng(
            np.random.SeedSequence(
                config.experiment.seed, spawn_key=(BOOTSTRAP_STREAM, position, 1)
            )
        )
        key = str(level)
        best_lengths, lengths, ratios, shortest = [], [], [], []
        best_steps, steps_of = [], []
        for record in records:
            row, best = record["levels"][key], record["levels"][EXACT]
            mine, theirs = row["mean_recharge_cycle_length"], best["mean_recharge_cycle_length"]
            if mine is not None and theirs is not None:
                best_lengths.append(theirs)
                lengths.append(mine)
                ratios.append(theirs / mine)
                best_steps.append(best["mean_recharge_cycle_steps"])
                steps_of.append(row["mean_recharge_cycle_steps"])
            if row["recharge_cycle_length_sum"] > 0:
                shortest.append(row["shortest_length_sum"] / row["recharge_cycle_length_sum"])
        best_array, array = np.array(best_lengths), np.array(lengths)
        low, high = bootstrap_pooled_ratio(best_array, array, rng, resamples)
        best_steps_array, steps_array = np.array(best_steps), np.array(steps_of)
        steps_low, steps_high = bootstrap_pooled_ratio(
            best_steps_array, steps_array, steps_rng, resamples
        )
        level_rows = [record["levels"][key] for record in records]
        fig3_rows.append(
            Fig3Row(
                iterations=level,
                ratio=pooled_ratio(best_array, array) if lengths else None,
                ci_low=_finite(low),
                ci_high=_finite(high),
                mean_of_ratios=_mean(ratios),
                mean_ratio_shortest=_mean(shortest),
                simulations_with_recharge=len(ratios),
                mean_deliveries=_mean([r["deliveries"] for r in level_rows]),
                ratio_steps=pooled_ratio(best_steps_array, steps_array) if steps_of else None,
                ratio_steps_ci_low=_finite(steps_low),
                ratio_steps_ci_high=_finite(steps_high),
            )
        )
        switching[key] = _switching(level_rows)
        probability[key] = _mean([float(r["collisions_mobj"] > 0) for r in level_rows])
        steps = sum(r["steps"] for r in level_rows)
        collisions = sum(r["collisions_mobj"] for r in level_rows)
        deliveries = sum(r["deliveries"] for r in level_rows)
        per_1000[key] = 1000.0 * collisions / steps if steps else None
        health[key] = SessionOutcomes(
            success=sum(r["outcome"] == "success" for r in level_rows),
            truncated=sum(r["outcome"] == "truncated" for r in level_rows),
            depleted=sum(r["outcome"] == "depleted" for r in level_rows),
            mean_steps=_mean([r["steps"] for r in level_rows]),
            mean_recharges=_mean([r["recharges"] for r in level_rows]),
            mean_switches_to_power=_mean([r["switches_to_power"] for r in level_rows]),
            mean_bumps_sobj=_mean([r["bumps_sobj"] for r in level_rows]),
            mean_touches_minus=_mean([r["touches_minus"] for r in level_rows]),
            steps_per_delivery=_share(steps, deliveries),
            mean_dodging_steps=_mean([r["dodging_steps"] for r in level_rows]),
            mean_stays_with_move=_mean([r["stays_with_move"] for r in level_rows]),
        )
    return Fig3Summary(
        simulations=len(records),
        layout=config.experiment.layout,
        fig3=tuple(fig3_rows),
        switching=switching,
        collision_probability=probability,
        collisions_per_1000_steps=per_1000,
        sessions=health,
    )


def _csv(rows: list[dict[str, Any]]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(
        buffer, fieldnames=CSV_COLUMNS, extrasaction="ignore", lineterminator="\n"
    )
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _cell(row.get(k)) for k in CSV_COLUMNS})
    return buffer.getvalue()


def _cell(value: Any) -> Any:
    if value is None:
        return ""
    if isinstance(value, float):
        return repr(round(value, 10))
    return value


def _switching(rows: list[dict[str, Any]]) -> Switching:
    """The switching summary of SPEC 4.2 (v2) over one level's sessions."""
    episodes = sum(r["power_episodes"] for r in rows)
    recharges = sum(r["recharges"] for r in rows)
    return Switching(
        switching_success=_mean([float(r["switch_success"]) for r in rows]),
        simulations_without_switch=sum(r["power_episodes"] == 0 for r in rows),
        episodes=episodes,
        episodes_succeeded=_share(sum(r["episodes_succeeded"] for r in rows), episodes),
        episodes_full=_share(sum(r["episodes_full"] for r in rows), episodes),
        episodes_uncounted=sum(r["episodes_uncounted"] for r in rows),
        handovers_per_recharge=_share(sum(r["handovers"] for r in rows), recharges),
    )


def _share(part: float, whole: float) -> float | None:
    return part / whole if whole else None


def _mean(values: list[float]) -> float | None:
    return float(np.mean(values)) if values else None


def _finite(value: float) -> float | None:
    return None if math.isnan(value) else value


def print_fig3(summary: Fig3Summary, config: ExperimentConfig, console: Console) -> None:
    """The console's table of a Fig. 3 summary."""
    table = Table(title=f"Fig. 3: {plural(summary.simulations, 'simulation')} on {summary.layout}")
    for column in (
        "level",
        "ratio",
        "95% CI",
        "in steps",
        "mean of ratios",
        "vs shortest",
        "n",
        "deliveries",
        "switching",
        "P(coll)",
        "coll/1k",
    ):
        table.add_column(column, justify="right")
    for row in summary.fig3:
        key = str(row.iterations)
        interval = f"{number(row.ci_low)}-{number(row.ci_high)}" if row.ci_low is not None else "-"
        table.add_row(
            level_text(row.iterations),
            number(row.ratio),
            interval,
            number(row.ratio_steps),
            number(row.mean_of_ratios),
            number(row.mean_ratio_shortest),
            str(row.simulations_with_recharge),
            number(row.mean_deliveries, 2),
            number(summary.switching[key].switching_success, 2),
            number(summary.collision_probability[key], 2),
            number(summary.collisions_per_1000_steps[key], 2),
        )
    print_table(console, table)
    console.print(
        "ratio: mean over the n simulations of the exact maps' mean recharge-cycle length, over"
        " the same at this level (the paper's Fig. 3, pooled); in steps: the same ratio with"
        " every step of a cycle counted (waiting and docking too); mean of ratios: of the"
        " per-simulation ratios;\nvs shortest: BFS shortest / actual; n: simulations with a"
        " recharge cycle in both runs; switching: share of simulations with at least one"
        " Power Monitor episode, every one closed by Transport after energy was gained, never"
        " depleted."
    )


FIG3 = register(
    Experiment(
        name="fig3",
        short_help="The paper's Fig. 3, switching and collisions.",
        help="Fig. 3 (ratio against training), switching and collisions (SPEC 4.1, 4.2).",
        run=run_fig3,
        report=print_fig3,
        read=lambda out: read_summary(out / "summary.json", Fig3Summary),
        settings=("experiment.trace_simulation",),
    )
)
