"""A second block of seeds in one run: each experiment reports both blocks and pairs rows.

Tiny runs (one simulation per block, short sessions): what is checked is which
seeds ran, where their records are and how the tables are laid out; the numbers
of the paired differences are pinned by ``tests/summaries/test_paired.py``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attentional.cli import main

TINY = [
    *("--simulations", "1", "--iterations", "400"),
    *("--set", "world.max_steps=300", "--set", "experiment.replicate_seed=7"),
]


def _records(out: Path) -> list[dict[str, int]]:
    return [
        {key: json.loads(path.read_text("utf-8"))[key] for key in ("simulation", "seed")}
        for path in sorted((out / "simulations").glob("sim-00000-*.json"))
    ]


def test_the_ablations_run_both_blocks_and_pair_every_variant(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "ablations"
    assert main(["experiment", "ablations", *TINY, "--workers", "1", "--out", str(out)]) == 0
    assert _records(out) == [{"simulation": 0, "seed": 0}, {"simulation": 10_000, "seed": 7}]
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert len(summary["replicate"]) == len(summary["ablations"])
    assert {row["level"] for row in summary["paired"]} == {"400", "exact"}
    assert all(row["reference"] == "default" for row in summary["paired"])
    assert all(
        len(blocks) == 2 and all(block["pairs"] == 1 for block in blocks)
        for row in summary["paired"]
        for blocks in row["differences"].values()
    )
    md = (out / "ablations.md").read_text("utf-8")
    assert "The same on the second block of seeds (seeds 7 to 7):" in md
    assert "coll / 1000 steps: shown" in md
    paired = (out / "paired.csv").read_text("utf-8").splitlines()
    assert paired[0] == "row,level,reference,measure,block,difference,low,high,pairs"
    # every variant but the default, at two levels, three measures, two blocks
    from attentional.experiments.ablations import VARIANTS

    assert len(summary["paired"]) == (len(VARIANTS) - 1) * 2
    assert len(paired) == 1 + (len(VARIANTS) - 1) * 2 * 3 * 2
    printed = capsys.readouterr().out
    assert "Ablations: 1 simulation, seeds 7 to 7" in printed
    assert "Paired differences from the default" in printed


def test_the_blocks_of_a_comparison_are_paired_rule_by_rule(tmp_path: Path) -> None:
    out = tmp_path / "compare"
    argv = ["experiment", "compare", *TINY, "--rules", "attention,priority", "--out", str(out)]
    argv += ["--set", "compare.generated_layouts=0", "--set", "compare.route_changes=0"]
    argv += ["--set", "compare.timing_simulations=0", "--workers", "1"]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert set(summary["replicate"]) == set(summary["studies"])
    rows = summary["paired"]["default"]
    assert [(row["row"], row["reference"]) for row in rows] == [("priority", "attention")] * 2
    md = (out / "compare.md").read_text("utf-8")
    assert "(1 simulation, the second block of seeds)" in md
    assert "paired differences (same seeds)" in md


def test_a_resumed_run_with_a_second_block_keeps_the_first_blocks_records(tmp_path: Path) -> None:
    out = tmp_path / "fm"
    base = ["experiment", "forward-models", "--simulations", "1", "--iterations", "400"]
    base += ["--set", "world.max_steps=300", "--set", "experiment.experience_levels=[0]"]
    base += ["--set", 'experiment.fm_modes=["attention", "none"]', "--workers", "1"]
    base += ["--set", "experiment.fm_route_changes=0", "--out", str(out)]
    assert main(base) == 0
    first = (out / "simulations" / "sim-00000-00000.json").read_bytes()
    assert main([*base, "--set", "experiment.replicate_seed=100"]) == 0
    assert (out / "simulations" / "sim-00000-00000.json").read_bytes() == first
    assert _records(out) == [{"simulation": 0, "seed": 0}, {"simulation": 10_000, "seed": 100}]
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert summary["replicate"] is not None
    (row,) = summary["paired"]
    assert (row["row"], row["reference"]) == ("stationary / none", "stationary / attention")


def test_a_sweep_with_a_baseline_pairs_every_point_with_it(tmp_path: Path) -> None:
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(
        "[experiment]\nsimulations = 1\nreplicate_seed = 50\nmoving = 3\n"
        "[training]\niterations = 400\nsnapshots = [200]\n[world]\nmax_steps = 300\n"
        '[compare]\nbaseline = {"agent.rule" = "attention"}\n'
        '[sweep]\n"agent.rule" = ["attention", "priority", "top_q"]\n',
        encoding="utf-8",
    )
    out = tmp_path / "out"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--workers", "1"]) == 0
    paired = (out / "paired.csv").read_text("utf-8").splitlines()
    points = {line.split(",")[0] for line in paired[1:]}
    assert points == {"agent.rule=priority", "agent.rule=top_q"}
    assert len(paired) == 1 + 2 * 3 * 2  # two points, three measures, two blocks
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    assert [row["reference"] for row in summary["paired"]] == ["agent.rule=attention"] * 2
    assert "| agent.rule=top_q | agent.rule=attention |" in (out / "paired.md").read_text("utf-8")


def test_priority_is_tuned_on_the_first_block_and_paired_with_attention_as_tuned(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "compare"
    argv = ["experiment", "compare", *TINY, "--rules", "attention,priority", "--out", str(out)]
    argv += ["--set", "compare.generated_layouts=0", "--set", "compare.route_changes=0"]
    argv += ["--set", "compare.timing_simulations=0", "--workers", "1"]
    argv += ["--set", "compare.tune_priority=[0.3, 0.8]"]
    assert main(argv) == 0
    summary = json.loads((out / "summary.json").read_text("utf-8"))
    default = summary["studies"]["default"]["rules"]
    assert {"priority@0.3", "priority@0.8"} <= set(default)
    for level, chosen in summary["tuned"].items():
        best = max(
            ("priority@0.3", "priority@0.8"),
            key=lambda row: (
                default[row][level]["full_sessions"]["value"],
                -default[row][level]["steps"]["value"],
            ),
        )
        assert chosen == best
    rows = [(row["row"], row["level"]) for row in summary["paired"]["default"]]
    assert rows == [
        ("priority", "400"),
        ("priority", "exact"),
        ("priority (tuned)", "400"),
        ("priority (tuned)", "exact"),
    ]
    md = (out / "compare.md").read_text("utf-8")
    assert "## Tuning the baseline on the first block of seeds" in md
    assert "Tuning priority on the first block" in capsys.readouterr().out


def test_tuning_needs_a_second_block_and_the_rule_it_tunes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.hostile import refused

    base = ["experiment", "compare", "--simulations", "1", "--out", str(tmp_path / "c")]
    line = refused([*base, "--set", "compare.tune_priority=[0.3]"], capsys)
    assert "compare.tune_priority: needs experiment.replicate_seed" in line
    argv = [*base, "--rules", "attention", "--set", "experiment.replicate_seed=9"]
    line = refused([*argv, "--set", "compare.tune_priority=[0.3]"], capsys)
    assert "compare.tune_priority: tunes priority, which compare.rules leaves out" in line
    line = refused([*base, "--set", "compare.tune_priority=[0.3, 0.3]"], capsys)
    assert "0.3 listed more than once" in line
    assert not (tmp_path / "c").exists()


def test_fig3_runs_one_block_and_says_so(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from tests.hostile import refused

    out = tmp_path / "fig3"
    argv = ["experiment", "fig3", "--out", str(out), "--set", "experiment.replicate_seed=500"]
    line = refused(argv, capsys)
    assert "experiment.replicate_seed: Fig. 3 runs one block of seeds" in line
    assert not out.exists()


def test_a_finished_sweep_given_a_baseline_pairs_the_records_it_has(tmp_path: Path) -> None:
    text = (
        "[experiment]\nsimulations = 1\nmoving = 3\n"
        "[training]\niterations = 400\nsnapshots = [200]\n[world]\nmax_steps = 300\n"
        '[sweep]\n"agent.rule" = ["attention", "priority"]\n'
    )
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    assert main(["sweep", str(sweep_file), "--out", str(out), "--workers", "1"]) == 0
    records = {p.name: p.read_bytes() for p in (out / "simulations").iterdir()}
    sweep_file.write_text(
        text.replace("[sweep]", '[compare]\nbaseline = {"agent.rule" = "attention"}\n[sweep]'),
        encoding="utf-8",
    )
    assert main(["sweep", str(sweep_file), "--out", str(out), "--workers", "1"]) == 0
    assert {p.name: p.read_bytes() for p in (out / "simulations").iterdir()} == records
    assert (out / "paired.md").exists()
