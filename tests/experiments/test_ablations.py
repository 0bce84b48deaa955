"""The ablations of SPEC 4.5: one change per row, against the default's exact run."""

from __future__ import annotations

import csv
import json
from pathlib import Path

from attentional.agent.tree import load_tree
from attentional.cli import main
from attentional.experiments.ablations import COLUMNS, VARIANTS
from attentional.experiments.provenance import describe


def test_the_rows_are_the_default_and_one_change_each() -> None:
    names = [v.name for v in VARIANTS]
    assert names[0] == "default" and len(set(names)) == len(names) == 10
    changes = [len(v.agent) + (v.without is not None) for v in VARIANTS]
    assert changes == [0] + [1] * 9


def test_leaving_out_collision_avoidance_keeps_the_other_weights() -> None:
    tree = load_tree()
    without = next(v for v in VARIANTS if v.without).tree(tree)
    assert "collision_avoidance" not in {g.id for g in without.goal}
    assert "avoid_mobj" not in {g.id for g in without.goal}
    weights, kept = tree.intrinsic_weights(), without.intrinsic_weights()
    assert kept["transport"] == weights["transport"] == 20 / 52
    assert kept["power_monitor"] == weights["power_monitor"] == 10 / 52


def test_the_experiment_writes_its_table(tmp_path: Path) -> None:
    out = tmp_path / "ablations"
    args = ["experiment", "ablations", "--out", str(out), "--simulations", "2"]
    assert main([*args, "--iterations", "20000", "--workers", "2"]) == 0
    with (out / "ablations.csv").open(encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert tuple(rows[0]) == COLUMNS
    assert [(r["variant"], r["level"]) for r in rows] == [
        (v.name, level) for v in VARIANTS for level in ("20000", "exact")
    ]
    reference = next(r for r in rows if r["variant"] == "default" and r["level"] == "exact")
    assert float(reference["ratio"]) == 1.0 and reference["n"] == "2"
    for row in rows:
        assert 0 <= int(row["n"]) <= 2
        assert 0.0 <= float(row["depleted"]) <= 1.0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert len(summary["ablations"]) == len(rows)
    assert (out / "ablations.md").read_text("utf-8").count("\n") == len(rows) + 2
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "ablations"
    assert sorted(provenance["value_maps"]) == ["exact", "seed0", "seed1"]
    assert describe(out)[1] == "status: finished; simulation records: 2 of 2"
