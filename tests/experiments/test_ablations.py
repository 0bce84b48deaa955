"""The ablations of SPEC 4.5: one change per row, against the default's exact run.

The end-to-end runs: 2 simulations with maps of 20K iterations (the exact level
always has recharge cycles, so the ratios are numbers), on the sweep engine.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from attentional.agent.tree import load_tree
from attentional.cli import main
from attentional.engine.folder import ResultsFolder
from attentional.engine.provenance import describe
from attentional.engine.run import EngineRun
from attentional.experiments.ablations import (
    COLUMNS,
    OUTPUTS,
    VARIANTS,
    ablations_sweep,
    not_run,
    print_ablations,
    run_ablations,
)
from attentional.learning.training import exact_value_maps
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.metrics import pooled_ratio
from attentional.sessions.simulation import (
    _layout,
    run_level,
    session_tree,
    trained_value_maps,
)
from attentional.summaries.ablations import NOT_RUN, AblationsSummary
from attentional.summaries.files import read_summary
from tests.experiments.conftest import SharedRuns, experiment_cli
from tests.hostile import refused

SIMULATIONS = 2
ITERATIONS = 20_000
ARGS = ["--simulations", str(SIMULATIONS), "--iterations", str(ITERATIONS)]
LEVELS = (str(ITERATIONS), "exact")
CASES = len(VARIANTS) * len(LEVELS)

TINY = ["--simulations", "1", "--iterations", "400", "--set", "world.max_steps=300"]
"""A second or so per session: for the runs that check what is run, not the numbers."""

FILES = ("summary.json", "ablations.csv", "ablations.md", "config.toml")
"""The files of a finished run that must not depend on how it ran."""


def _config(*overrides: str) -> ExperimentConfig:
    """The configuration that ``ablations ARGS`` resolves to."""
    return load_config(
        None,
        [
            f"experiment.simulations={SIMULATIONS}",
            f"training.iterations={ITERATIONS}",
            "training.snapshots=[5000, 10000, 15000]",
            *overrides,
        ],
    )


def _cli(workers: int) -> Any:
    return experiment_cli("ablations", ARGS, workers)


@pytest.fixture(scope="module")
def two_workers(shared_runs: SharedRuns) -> Path:
    return shared_runs.get("ablations-2", _cli(2))


@pytest.fixture(scope="module")
def one_worker(shared_runs: SharedRuns) -> Path:
    return shared_runs.get("ablations-1", _cli(1))


@pytest.fixture(scope="module")
def resumed(shared_runs: SharedRuns) -> Path:
    """Stopped after 5 sessions (in 2 processes), then resumed by the command with 1 worker."""

    def build(folder: Path) -> None:
        run = EngineRun(2, show_progress=False, limit=5)
        assert run_ablations(_config(), folder, run) is None
        records = sorted(p.name for p in (folder / "simulations").glob("sim-*.json"))
        assert records == [
            "sim-00000-00000.json",
            "sim-00000-00001.json",
            "sim-00001-00000.json",
            "sim-00001-00001.json",
            "sim-00002-00000.json",
        ]
        assert not (folder / "summary.json").exists()
        _cli(1)(folder)

    return shared_runs.get("ablations-resumed", build)


def _bytes(folder: Path) -> dict[str, bytes]:
    files = {name: (folder / name).read_bytes() for name in FILES}
    for record in sorted((folder / "simulations").glob("sim-*.json")):
        files[f"simulations/{record.name}"] = record.read_bytes()
    return files


def _rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "ablations.csv").open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


def _summary(folder: Path) -> dict[str, Any]:
    summary: dict[str, Any] = json.loads((folder / "summary.json").read_text("utf-8"))
    return summary


# --- the cases -----------------------------------------------------------------------------


def test_the_rows_are_the_default_and_one_change_each() -> None:
    names = [v.name for v in VARIANTS]
    assert names[0] == "default" and len(set(names)) == len(names) == 14
    # The horizon is one setting of the agent and its maps: given to both.
    assert [len(v.fields) for v in VARIANTS] == [0] + [1] * 10 + [2, 2, 3]
    assert [v.fields for v in VARIANTS[-4:]] == [
        {"experiment.without_goals": ["avoid_mobj"]},
        {"agent.move_filter": "goto", "experiment.without_goals": ["avoid_mobj"]},
        {"training.avoid_mobj_horizon": 3, "agent.avoid_mobj_horizon": 3},
        {
            "training.avoid_mobj_horizon": 3,
            "agent.avoid_mobj_horizon": 3,
            "agent.move_filter": "none",
        },
    ]


def test_the_cases_are_the_table_in_order_each_one_change_from_the_config() -> None:
    config = _config("agent.decay=0.3")
    sweep, skipped = ablations_sweep(config)
    assert skipped == {}
    assert [name for name, _ in sweep.cases] == [
        f"{v.name} / {tag}" for v in VARIANTS for tag in ("learned", "exact")
    ]
    assert [p.level for p in sweep.points] == [ITERATIONS, "exact"] * len(VARIANTS)
    base = config.model_dump()
    for point, variant in zip(sweep.points, [v for v in VARIANTS for _ in LEVELS], strict=True):
        changed = {
            f"{section}.{key}"
            for section, values in point.config.model_dump().items()
            for key, value in values.items()
            if base[section].get(key) != value  # a one-step horizon is left out of a dump
        }
        assert changed == set(variant.fields), variant.name
        assert point.config.agent.decay == 0.3  # the config's own settings in every row


def test_leaving_out_collision_avoidance_keeps_the_other_weights() -> None:
    sweep, _ = ablations_sweep(_config())
    point = next(
        p for (name, _), p in zip(sweep.cases, sweep.points, strict=True) if "without" in name
    )
    without = session_tree(point.config)
    assert "collision_avoidance" not in {g.id for g in without.goal}
    assert "avoid_mobj" not in {g.id for g in without.goal}
    weights, kept = load_tree().intrinsic_weights(), without.intrinsic_weights()
    assert kept["transport"] == weights["transport"] == 20 / 52
    assert kept["power_monitor"] == weights["power_monitor"] == 10 / 52


def _tree_without_collision_avoidance(folder: Path) -> Path:
    shipped = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")
    text = shipped.split('[[goal]]\nid = "collision_avoidance"')[0]
    text = text.replace(
        'tie_order = ["collision_avoidance", "power_monitor", "transport"]',
        'tie_order = ["power_monitor", "transport"]',
    )
    path = folder / "goals.toml"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_variant_the_tree_cannot_carry_out_is_not_run_and_says_why(tmp_path: Path) -> None:
    goals = _tree_without_collision_avoidance(tmp_path)
    config = _config(f"experiment.goals={str(goals)!r}")
    sweep, skipped = ablations_sweep(config)
    top = "(top-level goals: transport, power_monitor)"
    assert skipped == {
        "without Collision-Avoidance": f"not possible with the goals tree {goals}:"
        f" 'collision_avoidance' is not a goal of the tree {top}",
        "without Avoid MObj": f"not possible with the goals tree {goals}:"
        f" 'avoid_mobj' is not a goal of the tree {top}",
        "move_filter = goto, without Avoid MObj": f"not possible with the goals tree {goals}:"
        f" 'avoid_mobj' is not a goal of the tree {top}",
    }
    assert len(sweep.points) == CASES - 6
    assert all("without" not in name for name, _ in sweep.cases)
    already = _config('experiment.without_goals=["collision_avoidance"]')
    gone = (
        "not possible with the shipped goals tree less experiment.without_goals:"
        f" 'avoid_mobj' is not a goal of the tree {top}"
    )
    assert not_run(already) == {
        "without Collision-Avoidance": "experiment.without_goals leaves 'collision_avoidance'"
        " out of every row",
        "without Avoid MObj": gone,
        "move_filter = goto, without Avoid MObj": gone,
    }


def test_the_goals_the_config_leaves_out_stay_out_in_every_row(tmp_path: Path) -> None:
    shipped = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")
    extra = '\n[[goal]]\nid = "spare"\nlabel = "Spare"\nkind = "selector"\nvalue = 2\n'
    extra += '\n[[goal]]\nid = "spare_leaf"\nparent = "spare"\nbehaviour = "avoid_sobj"\n'
    extra += 'value_map = "avoid_sobj"\n'
    goals = tmp_path / "goals.toml"
    goals.write_text(shipped + extra, encoding="utf-8")
    config = _config(f"experiment.goals={str(goals)!r}", 'experiment.without_goals=["spare"]')
    sweep, skipped = ablations_sweep(config)
    assert skipped == {}
    for (name, _), point in zip(sweep.cases, sweep.points, strict=True):
        ids = {g.id for g in session_tree(point.config).goal}
        assert "spare" not in ids, name
        assert ("collision_avoidance" in ids) == ("without Collision" not in name), name
        assert ("avoid_mobj" in ids) == ("without" not in name), name


# --- end to end ----------------------------------------------------------------------------


def test_the_experiment_writes_its_table(two_workers: Path) -> None:
    out = two_workers
    rows = _rows(out)
    assert tuple(rows[0]) == COLUMNS
    assert [(r["variant"], r["level"]) for r in rows] == [
        (v.name, level) for v in VARIANTS for level in LEVELS
    ]
    reference = next(r for r in rows if r["variant"] == "default" and r["level"] == "exact")
    assert float(reference["ratio"]) == 1.0 and reference["n"] == "2"
    for row in rows:
        assert 0 <= int(row["n"]) <= 2
        assert 0.0 <= float(row["depleted"]) <= 1.0
    summary = _summary(out)
    assert summary["simulations"] == SIMULATIONS
    assert len(summary["ablations"]) == len(rows)
    assert all(NOT_RUN not in row for row in summary["ablations"])
    table, title, paired = (out / "ablations.md").read_text("utf-8").split("\n\n")
    assert table.count("\n") == len(rows) + 1
    assert title.startswith("Paired differences from the default at the same level")
    # a line per variant but the default, and per level; row, level, against, 3 measures
    assert paired.count("\n") == 2 + len(rows) - 2 and paired.splitlines()[2].count("|") == 7
    records = sorted(p.name for p in (out / "simulations").glob("sim-*.json"))
    assert records == [f"sim-{p:05d}-{i:05d}.json" for p in range(CASES) for i in (0, 1)]
    assert not (out / "value_maps").exists()  # the shared sets are gone once used
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "ablations"
    # The k-step rows' maps are a training of their own.
    assert sorted(name.split("-")[0] for name in provenance["value_maps"]) == [
        "exact",
        "exact",
        "seed0",
        "seed0",
        "seed1",
        "seed1",
    ]
    for name in records:
        used = json.loads((out / "simulations" / name).read_text("utf-8"))["value_maps"]
        assert provenance["value_maps"][used["set"]] == used["sha256"]
    assert provenance["sweep"]["case"][:2] == ["default / learned", "default / exact"]
    lines = describe(out)
    assert lines[1] == f"status: finished; simulation records: {2 * CASES} of {2 * CASES}"


def test_rows_are_those_of_sessions_run_on_their_own(two_workers: Path) -> None:
    """The default's rows, and two variants' exact rows, from run_level called here."""
    config = _config()
    layout = _layout(config.experiment.layout)
    exact = exact_value_maps(layout, config.training, config.world)
    seeds = [config.experiment.seed + simulation for simulation in range(SIMULATIONS)]
    learned = {
        seed: trained_value_maps(layout, config.training, config.world, seed)[ITERATIONS]
        for seed in seeds
    }

    def sessions(config: ExperimentConfig, level: str) -> list[dict[str, Any]]:
        maps = {seed: exact if level == "exact" else learned[seed] for seed in seeds}
        return [run_level(config, seed, maps[seed])[0] for seed in seeds]

    reference = sessions(config, "exact")
    table = {(r["variant"], r["level"]): r for r in _summary(two_workers)["ablations"]}
    without = _config('experiment.without_goals=["collision_avoidance"]')
    checked = [
        ("default", LEVELS[0], config),
        ("default", "exact", config),
        ("avoid_ties = random", "exact", _config('agent.avoid_ties="random"')),
        ("without Collision-Avoidance", "exact", without),
    ]
    for variant, level, changed in checked:
        rows = sessions(changed, level)
        row = table[variant, level]
        assert row["deliveries"] == np.mean([r["deliveries"] for r in rows]), variant
        assert row["steps"] == np.mean([r["steps"] for r in rows]), variant
        collisions, steps = (sum(r[key] for r in rows) for key in ("collisions_mobj", "steps"))
        assert row["collisions_per_1000_steps"] == 1000.0 * collisions / steps, variant
        assert row["bumps_sobj"] == np.mean([r["bumps_sobj"] for r in rows]), variant
        pairs = [
            (best["mean_recharge_cycle_length"], mine["mean_recharge_cycle_length"])
            for best, mine in zip(reference, rows, strict=True)
            if best["mean_recharge_cycle_length"] and mine["mean_recharge_cycle_length"]
        ]
        assert row["n"] == len(pairs), variant
        if pairs:
            best, mine = np.array(pairs).T
            assert row["ratio"] == pooled_ratio(best, mine), variant
            in_steps = [
                (best["mean_recharge_cycle_steps"], mine["mean_recharge_cycle_steps"])
                for best, mine in zip(reference, rows, strict=True)
                if best["mean_recharge_cycle_length"] and mine["mean_recharge_cycle_length"]
            ]
            assert row["ratio_steps"] == pooled_ratio(*np.array(in_steps).T), variant
        deliveries = sum(r["deliveries"] for r in rows)
        assert row["steps_per_delivery"] == (steps / deliveries if deliveries else None), variant
        for name in ("dodging_steps", "stays_with_move"):
            assert row[name] == np.mean([r[name] for r in rows]), (variant, name)
    # Ratios other than the reference's were compared: a pairing or level mixed up shows.
    assert table["avoid_ties = random", "exact"]["ratio"] < 0.9
    assert table["without Collision-Avoidance", "exact"]["ratio"] != 1.0
    # Dodging is the avoid goals' holding of the motor: none without them.
    assert table["without Collision-Avoidance", "exact"]["dodging_steps"] == 0.0
    assert table["default", "exact"]["dodging_steps"] > 0.0


def test_one_and_two_workers_give_the_same_bytes(one_worker: Path, two_workers: Path) -> None:
    one, two = _bytes(one_worker), _bytes(two_workers)
    assert one["ablations.csv"] == two["ablations.csv"]
    assert one["summary.json"] == two["summary.json"]
    assert len(one) == len(FILES) + 2 * CASES
    assert [name for name in one if one[name] != two.get(name)] == []


def test_a_stopped_then_resumed_run_equals_one_straight_through(
    one_worker: Path, resumed: Path
) -> None:
    straight, again = _bytes(one_worker), _bytes(resumed)
    assert straight["ablations.csv"] == again["ablations.csv"]
    assert straight["summary.json"] == again["summary.json"]
    assert [name for name in straight if straight[name] != again.get(name)] == []


def test_resuming_with_another_training_is_refused_naming_it(
    one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "other"
    shutil.copytree(one_worker, folder)
    before = _bytes(folder)
    argv = ["experiment", "ablations", "--out", str(folder), "--simulations", "2"]
    err = refused([*argv, "--iterations", "40000"], capsys)
    assert err == (
        f"{folder}: holds the records of another configuration (training.iterations: 20000"
        " there, 40000 here); use another --out"
    )
    assert _bytes(folder) == before


# --- small runs ----------------------------------------------------------------------------


def test_a_folder_of_the_older_records_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder of the loop before the sweep engine: one record per simulation."""
    out = tmp_path / "old"
    config = load_config(None, ["experiment.simulations=1", "training.iterations=400"])
    with ResultsFolder(out, "ablations", OUTPUTS) as folder:
        folder.claim_records(config.model_dump(mode="json", exclude_none=True))
    (out / "simulations").mkdir()
    old = {"fingerprint": "f", "simulation": 0, "seed": 0, "sessions": {}}
    (out / "simulations" / "sim-00000.json").write_text(json.dumps(old), "utf-8")
    err = refused(["experiment", "ablations", "--out", str(out), *TINY], capsys)
    assert err == f"{out}: holds records of an older version of this run; use another --out"
    assert sorted(p.name for p in (out / "simulations").iterdir()) == ["sim-00000.json"]


def test_a_tree_without_collision_avoidance_runs_the_other_variants(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    goals = _tree_without_collision_avoidance(tmp_path)
    out = tmp_path / "out"
    argv = ["experiment", "ablations", "--out", str(out), *TINY, "--workers", "1"]
    capsys.readouterr()
    assert main([*argv, "--set", f"experiment.goals={str(goals)!r}"]) == 0
    top = "(top-level goals: transport, power_monitor)"
    why = (
        f"not possible with the goals tree {goals}: 'collision_avoidance' is not a goal of the"
        f" tree {top}"
    )
    printed = " ".join(capsys.readouterr().out.split())  # the console wraps long lines
    assert f"variant without Collision-Avoidance not run: {why}" in printed
    assert len(list((out / "simulations").glob("sim-*.json"))) == CASES - 6
    rows = _rows(out)
    assert [(r["variant"], r["level"]) for r in rows] == [
        (v.name, level) for v in VARIANTS for level in ("400", "exact")
    ]
    for row in rows:
        if "without" in row["variant"]:
            assert row["n"] == "0" and {row[k] for k in COLUMNS[2:] if k != "n"} == {""}
        else:
            assert row["steps"] != ""
    summary = [r for r in _summary(out)["ablations"] if NOT_RUN in r]
    assert [(r["level"], r[NOT_RUN]) for r in summary][:2] == [("400", why), ("exact", why)]
    assert [r["variant"] for r in summary[2:]] == [
        name
        for name in ("without Avoid MObj", "move_filter = goto, without Avoid MObj")
        for _ in LEVELS
    ]
    md = (out / "ablations.md").read_text("utf-8").split("\n\n")[0].splitlines()
    assert md[2 + 10] == f"| without Collision-Avoidance | 400 | not run: {why} |" + " |" * 14
    assert all(line.count("|") == 18 for line in md)


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--backend", "spark"], "--backend: unknown backend 'spark' (known: local, ray)"),
        (["--address", "auto"], "--address: is for --backend ray"),
    ],
)
def test_a_bad_backend_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    out = tmp_path / "out"
    assert refused(["experiment", "ablations", "--out", str(out), *flags], capsys) == message
    assert not out.exists()


@pytest.mark.parametrize("width", [80, 200])
def test_the_console_table_fits_100_columns(two_workers: Path, width: int) -> None:
    summary = read_summary(two_workers / "summary.json", AblationsSummary)
    out = io.StringIO()
    print_ablations(summary, _config(), Console(file=out, width=width))
    text = out.getvalue()
    tables = [line for line in text.splitlines() if line[:1] in "┏┃┡│└"]
    assert tables and max(len(line) for line in tables) <= 100  # notes wrap at the console's width
    assert "handovers/rech." in text and "steps" in text and "switching" in text
