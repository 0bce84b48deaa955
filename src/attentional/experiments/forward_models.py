"""The forward-model experiment of SPEC 4.3 (v2): experience against prediction and collisions.

The paper: "with further training of the predictive models for the motion of
moving objects, the collisions are decreased". Here the models learn from the
robot's own senses (SPEC 3.5): for every simulation, learning mode and world, one
robot gains experience in its world step after step (one chain); at each
experience level a snapshot of it runs the counted session. The primary measure
is the one-step prediction error of the objects in range during the counted
session (in cells, ``|p_o(t) - p̂_o(t)|_inf``); collisions per 1000 steps are
shown beside it; both pooled over the simulations with 95% bootstrap intervals
that resample simulations.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from attentional.agent.agent import AttentionalAgent
from attentional.experiments.config import ExperimentConfig
from attentional.experiments.executor import run_all
from attentional.experiments.folder import RECORDS, ResultsFolder, final_writes
from attentional.experiments.metrics import bootstrap_pooled_ratio
from attentional.experiments.provenance import (
    PROVENANCE,
    Invocation,
    checksum,
    learned_checksums,
    provenance_of,
    record_provenance,
    write_provenance,
)
from attentional.experiments.records import check_record
from attentional.experiments.session import ExperienceChain, snapshot_of
from attentional.experiments.simulation import (
    _layout,
    _tree,
    check_inputs,
    run_level,
    session_env,
    trained_value_maps,
)
from attentional.io import write_text_atomic
from attentional.learning.training import ValueMaps

BOOTSTRAP_STREAM = 44
"""Spawn key of this experiment's bootstrap streams of the experiment seed."""

STATIONARY = "stationary"
"""The world whose moving objects keep their routes (the paper's)."""
ROUTE_CHANGES = "route changes"
"""The world whose moving objects change their routes (SPEC 1.4 v2)."""


def worlds(config: ExperimentConfig) -> dict[str, int]:
    """The experiment's worlds and their route changes per moving object."""
    found = {STATIONARY: 0}
    if config.experiment.fm_route_changes:
        found[ROUTE_CHANGES] = config.experiment.fm_route_changes
    return found


def cell_key(world: str, mode: str, experience: int) -> str:
    """The key of one counted session in a record: ``world/mode/experience``."""
    return f"{world}/{mode}/{experience}"


def run_simulation(config: ExperimentConfig, index: int) -> dict[str, Any]:
    """Simulation ``index``: its learned value maps, then one chain per mode and world."""
    seed = config.experiment.seed + index
    layout = _layout(config.experiment.layout)
    value_maps = trained_value_maps(layout, config.training, config.world, seed)[
        config.training.iterations
    ]
    rows: dict[str, dict[str, Any]] = {}
    for world, changes in worlds(config).items():
        for mode in config.experiment.fm_modes:
            variant = config.model_copy(
                update={
                    "agent": config.agent.model_copy(update={"fm_learning": mode}),
                    "experiment": config.experiment.model_copy(
                        update={"experience_steps": 0, "route_changes": changes}
                    ),
                }
            )
            robot = AttentionalAgent(
                layout,
                value_maps,
                tree=_tree(config.experiment.goals),
                config=variant.agent,
                world=variant.world,
                seed=seed,
            )
            chain = ExperienceChain(session_env(variant), robot, seed)
            for experience, row in _chain_sessions(variant, seed, value_maps, chain):
                rows[cell_key(world, mode, experience)] = row
    return {"simulation": index, "seed": seed, "sessions": rows, "value_maps": checksum(value_maps)}


def _chain_sessions(
    config: ExperimentConfig, seed: int, value_maps: ValueMaps, chain: ExperienceChain
) -> Iterator[tuple[int, dict[str, Any]]]:
    """The counted session of every experience level of one chain, in increasing order.

    The session after no experience starts from the start state of the chain's own world
    and seed with the chain's fresh agent: it is the chain's first steps. So it is run
    with the chain's agent itself (unless a watch before the session sets the two apart),
    the snapshots of the levels it reaches are taken on the way, and the chain goes on
    from its end: the same sessions as a chain run on its own, without acting its first
    steps twice.
    """
    levels = sorted(set(config.experiment.experience_levels))
    snapshots: dict[int, AttentionalAgent] = {}
    if levels[0] == 0 and not config.agent.forward_model_pretrain_steps:
        wanted, steps = set(levels[1:]), 0

        def take(*_: Any) -> None:
            nonlocal steps
            steps += 1
            if steps in wanted:
                snapshots[steps] = snapshot_of(chain.agent)

        row, _ = run_level(config, seed, value_maps, agent=chain.agent, on_step=take)
        yield 0, row
        chain.went_on_in(steps)
        levels = levels[1:]
    for experience in levels:
        agent = snapshots.pop(experience, None)
        if agent is None:
            chain.advance(experience)
            agent = chain.snapshot()
        row, _ = run_level(config, seed, value_maps, agent=agent)
        yield experience, row


def _task(config: ExperimentConfig, index: int) -> dict[str, Any]:
    return run_simulation(config, index)


def summarise(config: ExperimentConfig, records: list[dict[str, Any]]) -> dict[str, Any]:
    """Per world, mode and experience: pooled one-step error and collisions, with intervals."""
    resamples = config.experiment.bootstrap_resamples
    table: dict[str, dict[str, list[dict[str, Any]]]] = {}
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
                {
                    "experience": experience,
                    "one_step_error": _ratio(errors.sum(), counts.sum()),
                    "error_ci": [_finite(error_low), _finite(error_high)],
                    "predictions": int(counts.sum()),
                    "collisions_per_1000_steps": 1000.0 * _ratio(collisions.sum(), steps.sum()),
                    "collisions_ci": [1000.0 * coll_low, 1000.0 * coll_high],
                    "collision_probability": float(np.mean(collisions > 0)),
                    "mean_deliveries": float(np.mean([r["deliveries"] for r in rows])),
                }
            )
        table.setdefault(world, {})[mode] = entries
    return {
        "simulations": len(records),
        "layout": config.experiment.layout,
        "value_maps_level": config.training.iterations,
        "worlds": worlds(config),
        "forward_models": table,
    }


def _ratio(part: float, whole: float) -> float:
    return float(part / whole) if whole else float("nan")


def _finite(value: float) -> float | None:
    return None if np.isnan(value) else float(value)


def markdown_table(summary: dict[str, Any]) -> str:
    """The summary as a Markdown table: a row per world, mode and experience."""
    lines = [
        "| world | learning | experience | one-step error | 95% CI | collisions / 1000 steps"
        " | 95% CI | P(collision) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for world, modes in summary["forward_models"].items():
        for mode, entries in modes.items():
            for e in entries:
                low, high = e["error_ci"]
                interval = f"{low:.3f}-{high:.3f}" if low is not None else "-"
                c_low, c_high = e["collisions_ci"]
                lines.append(
                    f"| {world} | {mode} | {e['experience']} | {e['one_step_error']:.3f}"
                    f" | {interval} | {e['collisions_per_1000_steps']:.2f}"
                    f" | {c_low:.2f}-{c_high:.2f} | {e['collision_probability']:.2f} |"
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


def session_keys(config: ExperimentConfig) -> list[str]:
    """The counted sessions of every record."""
    return [
        cell_key(world, mode, experience)
        for world in worlds(config)
        for mode in config.experiment.fm_modes
        for experience in sorted(config.experiment.experience_levels)
    ]


def run_forward_models(
    config: ExperimentConfig,
    out: Path,
    workers: int,
    show_progress: bool = True,
    invocation: Invocation | None = None,
) -> dict[str, Any]:
    """Run (or resume) the forward-model experiment of SPEC 4.3 and write its folder.

    The folder is held for the whole run: a second run into it is refused.
    ``invocation``: the command line, for ``provenance.json``.
    """
    check_inputs(config)
    keys = session_keys(config)
    with ResultsFolder(out, "forward-models", OUTPUTS) as folder:
        if folder.settings is None:  # a new folder: say what it is before any record lands
            record_provenance(folder, "forward-models", config, invocation)
        records = run_all(
            config,
            folder,
            "forward-models",
            _task,
            workers,
            show_progress,
            check=lambda record, index: check_record(record, config, index, "sessions", keys),
        )
        summary = summarise(config, records)
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            sums = learned_checksums(records)
            write_provenance(folder.path, provenance_of("forward-models", config, invocation, sums))
            write_text_atomic(folder.path / "forward_models.md", markdown_table(summary))
            from attentional.viz import plots

            plots.forward_models(summary, folder.path / "forward_models.png")
    return summary
