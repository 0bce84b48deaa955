"""The comparison in a world with needs beside energy: the joint rule sits out, with why."""

from __future__ import annotations

from pathlib import Path

from attentional.experiments.compare_plan import skipped_rules, study_rules
from attentional.sessions.config import load_config

ROWS = ["." * 30, "." * 30, "A" + "." * 28 + "B", *(["." * 30] * 8), "....." + "C" + "." * 18 + "W"]
WIDE = "\n".join(row.ljust(30, ".") for row in ROWS)
"""Open 12 x 30 with C and W on its last row: with energy and water, 289,600 joint states."""


def test_a_joint_table_too_large_sits_the_rule_out_of_every_study(tmp_path: Path) -> None:
    layout = tmp_path / "wide.txt"
    layout.write_text(WIDE + "\n")
    needs = "world.needs=[{name='water', station='W', capacity=300}]"
    common = [f"experiment.layout={str(layout)!r}", "compare.rules=['attention', 'joint']"]
    config = load_config(overrides=[*common, needs])
    why = (
        "the joint table of wide with 2 needs (289,600 states x 27 actions x 6 outcomes) would"
        " take 4.6 GiB to make, above its 2 GiB limit"
    )
    for study in ("default", "scaled", "route_changes", "generated"):
        assert skipped_rules(config, study) == {"joint": why}
        assert study_rules(config, study) == ("attention",)
    alone = load_config(overrides=common)  # energy alone: 14,440 states, 0.11 GiB to make
    assert study_rules(alone, "default") == ("attention", "joint")
    assert "joint" in skipped_rules(alone, "scaled")
