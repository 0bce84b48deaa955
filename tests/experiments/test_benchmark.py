"""The benchmark (SPEC 5.2): its cases, its leaderboard worked by hand, a tiny run, refusals."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from attentional.cli import main
from attentional.engine.run import EngineRun
from attentional.experiments import benchmark
from attentional.experiments.benchmark import (
    JOINT_TOO_COSTLY,
    benchmark_cases,
    candidates,
    family_config,
    resolved,
    run_benchmark,
    skipped_rows,
    summarise,
)
from attentional.sessions.config import load_config
from attentional.viz.leaderboard import ranked
from tests.hostile import refused


def _config(*overrides: str) -> Any:
    defaults = benchmark.BENCHMARK.defaults
    return resolved(load_config(None, list(overrides), defaults=defaults))


def test_its_defaults_are_two_blocks_of_20_and_maps_of_200k_under_the_flags() -> None:
    config = _config("benchmark.families=['needs-1']")
    assert config.experiment.simulations == 20 and config.experiment.replicate_seed == 1000
    assert config.training.iterations == 1_000_000
    assert config.benchmark.rules[0] == "attention" and "joint" in config.benchmark.rules
    assert _config("experiment.simulations=3").experiment.simulations == 3


def test_the_cases_are_every_family_row_and_level_with_the_tuned_candidates() -> None:
    config = _config(
        "benchmark.families=['needs-1', 'needs-2']",
        "benchmark.rules=['attention', 'priority', 'joint']",
        "benchmark.tune_shares=[0.5]",
        "training.iterations=1000",
    )
    names = [name for name, _ in benchmark_cases(config)]
    levels = ("1000", "exact")
    one = [
        f"needs-1/{row}/{level}" for row in ("attention", "priority", "joint") for level in levels
    ]
    one.remove("needs-1/joint/exact")  # the exact joint table: benchmark.joint_exact
    one += [f"needs-1/priority@0.5/{level}" for level in levels]
    two = [f"needs-2/{row}/{level}" for row in ("attention", "priority") for level in levels]
    two += [  # no joint: its table would not fit
        f"needs-2/priority@0.5/{order}/{level}"
        for order in ("energy>water", "water>energy")
        for level in levels
    ]
    assert names == one + two
    fields = dict(benchmark_cases(config))["needs-2/priority@0.5/water>energy/exact"]
    assert fields["agent.priority_order"] == ("water", "energy")
    assert fields["agent.priority_low_needs"] == (0.5,)
    assert fields["experiment.layout"] == "generated:needs-2:seed"
    assert fields["level"] == "exact"
    assert skipped_rows(family_config(config, "needs-1")) == {"joint/exact": JOINT_TOO_COSTLY}
    assert set(candidates(family_config(config, "needs-1"))) == {"priority@0.5"}


def test_joint_sits_out_a_family_whose_table_would_not_fit() -> None:
    config = _config("benchmark.families=['needs-2']", "benchmark.joint_exact=true")
    why = skipped_rows(family_config(config, "needs-2"))["joint"]
    assert "with 2 needs (1,201,600 states x 27 actions x 6 outcomes)" in why
    assert "above its 2 GiB limit" in why
    assert not any("/joint/" in name for name, _ in benchmark_cases(config))


def _session(depleted: bool, deliveries: int, steps: int, deviation: float, hits: int) -> dict:
    return {
        "depleted": depleted,
        "deliveries": deliveries,
        "steps": steps,
        "homeostatic_deviation": deviation,
        "collisions_mobj": hits,
        "survived": float(not depleted),
    }


def test_the_leaderboard_of_records_worked_by_hand() -> None:
    config = _config(
        "benchmark.families=['needs-1']",
        "benchmark.rules=['attention', 'priority']",
        "benchmark.tune_shares=[0.3, 0.6]",
        "benchmark.learned=false",
        "experiment.simulations=2",
        "experiment.replicate_seed=10",
        "experiment.bootstrap_resamples=200",
    )
    # Two worlds a block. attention survives both; priority@0.3 loses the first world,
    # priority@0.6 none (it is the tuned row); the default priority delivers one less.
    by_row = {
        "attention": [_session(False, 10, 900, 0.1, 2), _session(False, 10, 1100, 0.3, 0)],
        "priority": [_session(False, 9, 5000, 0.2, 5), _session(False, 9, 5000, 0.2, 5)],
        "priority@0.3": [_session(True, 2, 300, 0.5, 0), _session(False, 10, 1000, 0.1, 1)],
        "priority@0.6": [_session(False, 10, 1000, 0.2, 1), _session(False, 10, 1000, 0.2, 1)],
    }
    worlds = [
        {"simulation": i, "seed": i, "sessions": {f"{r}/exact": s[i] for r, s in by_row.items()}}
        for i in range(2)
    ]
    summary = summarise(config, [{"needs-1": worlds}, {"needs-1": worlds}])
    table = summary.tables["needs-1"]
    attention = table.rows["attention"]["exact"]
    assert attention.survived.value == 1.0 and attention.deliveries.value == 10.0
    assert attention.steps.value == 1000.0 and attention.homeostatic_deviation.value == 0.2
    assert attention.collisions_per_1000_steps.value == pytest.approx(1000 * 2 / 2000)
    assert summary.tuned == {"needs-1": {"exact": "priority@0.6"}}
    tuned = table.rows["priority (tuned)"]["exact"]
    assert tuned == summary.candidates["needs-1"]["priority@0.6"]["exact"]
    assert list(table.rows) == ["attention", "priority", "priority (tuned)"]
    pairs = {row.row: row for row in summary.paired["needs-1"]}
    deliveries = pairs["priority"].differences["deliveries"]
    assert [d.value for d in deliveries] == [-1.0, -1.0]  # 9 - 10 on both worlds, both blocks
    assert [(d.low, d.high) for d in deliveries] == [(-1.0, -1.0), (-1.0, -1.0)]
    assert pairs["priority"].shown("deliveries") == -1
    steps = pairs["priority (tuned)"].differences["steps"][0]
    assert steps.value == 0.0  # 1000 and 1000 against 900 and 1100
    assert pairs["priority (tuned)"].shown("steps") == 0
    # Ranked by survived, then deliveries, then fewest steps: tuned and attention tie on
    # the first two; attention's 1000 steps equal tuned's, so the first listed stays first.
    assert [row for _, row, _ in ranked(summary, "needs-1")] == [
        "attention",
        "priority (tuned)",
        "priority",
    ]


TINY = [
    "benchmark.families=['needs-2']",
    "benchmark.rules=['attention', 'priority']",
    "benchmark.tune_shares=[0.5]",
    "experiment.simulations=1",
    "experiment.replicate_seed=1",
    "experiment.bootstrap_resamples=200",
    "training.iterations=400",
    "world.max_steps=120",
]


def _files(out: Path) -> dict[str, bytes]:
    skip = {"provenance.json", ".attentional.json", ".attentional.lock"}
    return {
        str(path.relative_to(out)): path.read_bytes()
        for path in sorted(out.rglob("*"))
        if path.is_file() and path.name not in skip
    }


def test_a_tiny_run_resumes_to_the_same_bytes_whatever_the_workers(tmp_path: Path) -> None:
    config = load_config(None, TINY, defaults=benchmark.BENCHMARK.defaults)
    one = tmp_path / "one"
    assert run_benchmark(config, one, EngineRun(1, show_progress=False)) is not None
    two = tmp_path / "two"
    stopped = run_benchmark(config, two, EngineRun(2, show_progress=False, limit=3))
    assert stopped is None and not (two / "summary.json").exists()
    assert run_benchmark(config, two, EngineRun(2, show_progress=False)) is not None
    assert _files(one) == _files(two)
    text = (one / "leaderboard.md").read_text("utf-8")
    assert "## needs-2" in text and "priority (tuned)" in text
    summary = json.loads((one / "summary.json").read_text("utf-8"))
    tried = {"priority@0.5/energy>water", "priority@0.5/water>energy"}
    assert set(summary["tuned"]["needs-2"]) == {"400", "exact"}
    assert set(summary["tuned"]["needs-2"].values()) <= tried
    assert set(summary["candidates"]["needs-2"]) == tried
    assert (one / "leaderboard.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["show", str(one)]) == 0


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--families", "needs-9"], "--families: unknown family 'needs-9'"),
        (["--rules", "attention,nope"], "--rules: unknown rule 'nope'"),
        (["--set", 'experiment.layout="fig1"'], "each family names its own worlds"),
        (["--set", "benchmark.tune_shares=[0.5, 0.5]"], "0.5 listed more than once"),
        (["--set", "compare.rules=['attention']"], "read only by `attentional experiment compare`"),
    ],
)
def test_bad_input_is_one_line(
    argv: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    err = refused(["experiment", "benchmark", "--out", str(out), *argv], capsys)
    assert message in err, err
    assert not out.exists()
