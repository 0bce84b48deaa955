"""Ablations (SPEC 4.5): what each mechanism contributes, one change from the default at a time.

Every variant runs the default simulations at the last learned level and with
the exact value maps; each changes one thing: the two paper-literal switches
(random ties in avoid maps, the prediction filter on the Goto leaves only or on
none), commitment, the goals tree without Collision-Avoidance (the other goals'
weights unchanged), forward models that never learn or learn at random, a fixed
forward-model rate, and no pause before a Collect Obj+ retries. The paper's
ratio of each row is against the default's exact run.
"""

from __future__ import annotations

import csv
import functools
import io
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from attentional.agent.agent import AttentionalAgent
from attentional.agent.tree import TreeSpec
from attentional.experiments.config import ExperimentConfig
from attentional.experiments.executor import run_all
from attentional.experiments.folder import RECORDS, ResultsFolder, final_writes
from attentional.experiments.metrics import bootstrap_pooled_ratio, pooled_ratio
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
from attentional.experiments.simulation import (
    _layout,
    _tree,
    check_inputs,
    level_value_maps,
    run_level,
)
from attentional.io import write_text_atomic
from attentional.learning.files import EXACT
from attentional.learning.training import ExactValueMapCache, exact_value_maps

BOOTSTRAP_STREAM = 45
"""Spawn key of this experiment's bootstrap streams of the experiment seed."""


@dataclass(frozen=True)
class Variant:
    """One row of the ablation table.

    Attributes:
        name: How the table names it.
        agent: Agent fields it changes.
        without: A top-level goal it leaves out of the goals tree.
    """

    name: str
    agent: dict[str, Any] = field(default_factory=dict)
    without: str | None = None

    def tree(self, tree: TreeSpec) -> TreeSpec:
        """The goals tree this variant acts with."""
        return tree.without(self.without) if self.without else tree


DEFAULT = "default"
VARIANTS = (
    Variant(DEFAULT),
    Variant("avoid_ties = random", {"avoid_ties": "random"}),
    Variant("move_filter = goto", {"move_filter": "goto"}),
    Variant("move_filter = none", {"move_filter": "none"}),
    Variant("commitment = false", {"commitment": False}),
    Variant("without Collision-Avoidance", without="collision_avoidance"),
    Variant("fm_learning = none", {"fm_learning": "none"}),
    Variant("fm_learning = random", {"fm_learning": "random"}),
    Variant("fm_rate = fixed", {"fm_rate": "fixed"}),
    Variant("collect_retry_steps = 0", {"collect_retry_steps": 0}),
)
"""The rows of SPEC 4.5, the default first."""


def levels(config: ExperimentConfig) -> list[int | str]:
    """The last learned level and the exact one."""
    return [config.training.iterations, EXACT]


def run_simulation(
    config: ExperimentConfig, index: int, exact: ExactValueMapCache | None = None
) -> dict[str, Any]:
    """Simulation ``index``: every variant at both levels (``exact``: where exact maps are kept)."""
    seed = config.experiment.seed + index
    layout = _layout(config.experiment.layout)
    tree = _tree(config.experiment.goals)
    by_level = level_value_maps(config, seed, exact)
    rows: dict[str, dict[str, Any]] = {}
    for variant in VARIANTS:
        agent_config = config.agent.model_copy(update=variant.agent)
        for level in levels(config):
            value_maps = by_level[level]
            agent = AttentionalAgent(
                layout,
                value_maps,
                tree=variant.tree(tree),
                config=agent_config,
                world=config.world,
                seed=seed,
            )
            row, _ = run_level(config, seed, value_maps, agent=agent)
            rows[f"{variant.name}/{level}"] = row
    learned = by_level[config.training.iterations]
    return {"simulation": index, "seed": seed, "sessions": rows, "value_maps": checksum(learned)}


COLUMNS = (
    "variant",
    "level",
    "ratio",
    "ratio_ci_low",
    "ratio_ci_high",
    "n",
    "deliveries",
    "depleted",
    "switching_success",
    "handovers_per_recharge",
    "collisions_per_1000_steps",
    "bumps_sobj",
    "touches_minus",
    "steps",
)
"""The columns of the ablation table (means per simulation where not said otherwise)."""


def summarise(config: ExperimentConfig, records: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per variant and level (SPEC 4.5)."""
    resamples = config.experiment.bootstrap_resamples
    reference = f"{DEFAULT}/{EXACT}"
    table = []
    for position, (variant, level) in enumerate((v, lv) for v in VARIANTS for lv in levels(config)):
        rng = np.random.default_rng(
            np.random.SeedSequence(config.experiment.seed, spawn_key=(BOOTSTRAP_STREAM, position))
        )
        rows = [r["sessions"][f"{variant.name}/{level}"] for r in records]
        references = [r["sessions"][reference]["mean_recharge_cycle_length"] for r in records]
        lengths = np.array(
            [
                (best, row["mean_recharge_cycle_length"])
                for best, row in zip(references, rows, strict=True)
                if best is not None and row["mean_recharge_cycle_length"] is not None
            ],
            dtype=np.float64,
        ).reshape(-1, 2)
        best, mine = lengths[:, 0], lengths[:, 1]
        low, high = bootstrap_pooled_ratio(best, mine, rng, resamples)
        steps = sum(r["steps"] for r in rows)
        recharges = sum(r["recharges"] for r in rows)
        table.append(
            {
                "variant": variant.name,
                "level": str(level),
                "ratio": pooled_ratio(best, mine) if len(mine) else None,
                "ratio_ci_low": None if np.isnan(low) else low,
                "ratio_ci_high": None if np.isnan(high) else high,
                "n": len(mine),
                "deliveries": float(np.mean([r["deliveries"] for r in rows])),
                "depleted": float(np.mean([r["depleted"] for r in rows])),
                "switching_success": float(np.mean([r["switch_success"] for r in rows])),
                "handovers_per_recharge": sum(r["handovers"] for r in rows) / recharges
                if recharges
                else None,
                "collisions_per_1000_steps": 1000.0
                * sum(r["collisions_mobj"] for r in rows)
                / steps,
                "bumps_sobj": float(np.mean([r["bumps_sobj"] for r in rows])),
                "touches_minus": float(np.mean([r["touches_minus"] for r in rows])),
                "steps": float(np.mean([r["steps"] for r in rows])),
            }
        )
    return table


def csv_table(table: list[dict[str, Any]]) -> str:
    """The ablation table as CSV."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    for row in table:
        writer.writerow({k: "" if row[k] is None else _cell(row[k]) for k in COLUMNS})
    return buffer.getvalue()


def _cell(value: Any) -> Any:
    return repr(round(value, 10)) if isinstance(value, float) else value


def markdown_table(table: list[dict[str, Any]]) -> str:
    """The ablation table as Markdown."""
    lines = [
        "| variant | level | ratio | 95% CI | n | deliveries | depleted | switching"
        " | handovers / recharge | coll / 1000 steps | SObj bumps | Obj- touches | steps |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in table:
        interval = (
            f"{r['ratio_ci_low']:.3f}-{r['ratio_ci_high']:.3f}"
            if r["ratio_ci_low"] is not None
            else "-"
        )
        lines.append(
            f"| {r['variant']} | {r['level']} | {_fmt(r['ratio'])} | {interval} | {r['n']}"
            f" | {r['deliveries']:.2f} | {r['depleted']:.2f} | {r['switching_success']:.2f}"
            f" | {_fmt(r['handovers_per_recharge'], 2)} | {r['collisions_per_1000_steps']:.2f}"
            f" | {r['bumps_sobj']:.2f} | {r['touches_minus']:.2f} | {r['steps']:.0f} |"
        )
    return "\n".join(lines) + "\n"


def _fmt(value: float | None, digits: int = 3) -> str:
    return "-" if value is None else f"{value:.{digits}f}"


OUTPUTS = ("config.toml", "summary.json", "ablations.csv", "ablations.md", PROVENANCE, RECORDS)
"""What the ablations write into their results folder."""


def run_ablations(
    config: ExperimentConfig,
    out: Path,
    workers: int,
    show_progress: bool = True,
    invocation: Invocation | None = None,
) -> list[dict[str, Any]]:
    """Run (or resume) the ablations of SPEC 4.5 and write their folder.

    The folder is held for the whole run: a second run into it is refused.
    ``invocation``: the command line, for ``provenance.json``.
    """
    check_inputs(config)
    keys = [f"{v.name}/{level}" for v in VARIANTS for level in levels(config)]
    with ResultsFolder(out, "ablations", OUTPUTS) as folder:
        # The exact value maps are the same for every simulation: made once, here, handed over.
        exact = ExactValueMapCache()
        exact_maps = exact_value_maps(
            _layout(config.experiment.layout), config.training, config.world, exact
        )
        sums = {EXACT: checksum(exact_maps)}
        if folder.settings is None:  # a new folder: say what it is before any record lands
            record_provenance(folder, "ablations", config, invocation, sums)
        records = run_all(
            config,
            folder,
            "ablations",
            functools.partial(run_simulation, exact=exact),
            workers,
            show_progress,
            check=lambda record, index: check_record(record, config, index, "sessions", keys),
        )
        table = summarise(config, records)
        summary = {"simulations": len(records), "ablations": table}
        sums.update(learned_checksums(records))
        with final_writes(folder, OUTPUTS, config.to_toml(), summary):
            write_provenance(folder.path, provenance_of("ablations", config, invocation, sums))
            write_text_atomic(folder.path / "ablations.csv", csv_table(table))
            write_text_atomic(folder.path / "ablations.md", markdown_table(table))
    return table
