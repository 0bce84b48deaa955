"""``attentional experiment compare`` end to end, in-process, on a tiny layout (SPEC 5.1).

Two simulations of the 5x15 lane, maps trained for 4K iterations (poor: those
sessions wander until cut at 400 steps) and exact ones, three rules (joint
with its own tables: 7 maps x 4K = 28K updates, and exact). The comparison
runs on the sweep engine, one record per case (study, rule, level) and
simulation.
"""

from __future__ import annotations

import csv
import io
import json
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rich.console import Console

from attentional.arbitration import RULES
from attentional.baselines.policy import save_policy
from attentional.cli import main
from attentional.engine.folder import ResultsFolder
from attentional.engine.run import EngineRun
from attentional.errors import InputError
from attentional.experiments.compare import (
    compare_cases,
    compare_sweep,
    print_compare,
    read_compare,
    resolved_rules,
    run_compare,
    skipped_studies,
    study_fields,
    with_rule,
)
from attentional.experiments.compare_plan import (
    JOINT_NOT_GENERATED,
    JOINT_NOT_SCALED,
    PPO_NOT_SCALED,
)
from attentional.experiments.compare_report import markdown
from attentional.learning import joint_training
from attentional.learning.joint import JOINT
from attentional.learning.joint_training import exact_joint_map, learned_joint_maps
from attentional.learning.subproblems import goal_names
from attentional.learning.training import exact_value_maps
from attentional.sessions import simulation
from attentional.sessions.config import ExperimentConfig, load_config
from attentional.sessions.simulation import layout_at_seed
from attentional.summaries.compare import CompareSummary
from attentional.summaries.files import read_summary
from attentional.world.layout import Layout, load_layout, parse_layout
from tests.agent.conftest import LANE
from tests.baselines.conftest import east_then_west
from tests.experiments.conftest import SharedRuns

RESULT_FILES = (
    "config.toml",
    "simulations.csv",
    "compare.csv",
    "compare.md",
    "summary.json",
    "compare.png",
)
"""Every file whose bytes the seed decides (``timing.*`` are wall-clock), records apart."""

CASES = 3 * 2 + 2 + 3
"""default: 3 rules x 2 levels; scaled: 2 rules (not joint); route changes: 3 rules."""


def _settings(layout: Path) -> list[str]:
    return [
        "--simulations",
        "2",
        "--iterations",
        "4000",
        "--rules",
        "attention,top_q,joint",
        "--set",
        f"experiment.layout={json.dumps(str(layout))}",
        "--set",
        "experiment.bootstrap_resamples=200",
        "--set",
        "world.max_steps=400",
        "--set",
        "compare.timing_simulations=1",
        "--set",
        "compare.generated_layouts=0",
    ]


def _layout_file(root: Path) -> Path:
    path = root / "lane.txt"
    if not path.exists():
        path.write_text(LANE, encoding="utf-8")
    return path


def _run(folder: Path, workers: int) -> None:
    args = _settings(_layout_file(folder.parent))
    argv = ["experiment", "compare", "--out", str(folder), *args, "--workers", str(workers)]
    assert main(argv) == 0


def _config(layout: Path) -> ExperimentConfig:
    """What :func:`_settings` resolves to, rules written out as the run writes them."""
    config = load_config(None, _flags(layout))
    rules = resolved_rules(config)
    return config.model_copy(update={"compare": config.compare.model_copy(update={"rules": rules})})


def _session(folder: Path, case: str, simulation: int) -> dict[str, Any]:
    """A case's record of one simulation (its place among the cases names its file)."""
    config = load_config(folder / "config.toml")
    point = [name for name, _ in compare_cases(config)].index(case)
    path = folder / "simulations" / f"sim-{point:05d}-{simulation:05d}.json"
    record: dict[str, Any] = json.loads(path.read_text("utf-8"))
    return record


@pytest.fixture(scope="session")
def compare_one(shared_runs: SharedRuns) -> Path:
    return shared_runs.get("compare-1", lambda folder: _run(folder, 1))


@pytest.fixture(scope="session")
def compare_two(shared_runs: SharedRuns) -> Path:
    return shared_runs.get("compare-2", lambda folder: _run(folder, 2))


@pytest.fixture(scope="session")
def compare_resumed(shared_runs: SharedRuns) -> Path:
    def build(folder: Path) -> None:
        # Stopped by the engine after 5 sessions (in 2 processes), then the same command.
        config = _config(_layout_file(folder.parent))
        run = EngineRun(2, show_progress=False, limit=5)
        assert run_compare(config, folder, run) is None
        assert len(list((folder / "simulations").glob("sim-*.json"))) == 5
        assert not (folder / "summary.json").exists()
        _run(folder, 1)

    return shared_runs.get("compare-resumed", build)


def _flags(layout: Path) -> list[str]:
    """The ``--set`` form of :func:`_settings`, for :func:`load_config`."""
    return [
        "experiment.simulations=2",
        "training.iterations=4000",
        "training.snapshots=[1000, 2000, 3000]",
        'compare.rules=["attention", "top_q", "joint"]',
        f"experiment.layout={json.dumps(str(layout))}",
        "experiment.bootstrap_resamples=200",
        "world.max_steps=400",
        "compare.timing_simulations=1",
        "compare.generated_layouts=0",
    ]


def _bytes(folder: Path) -> dict[str, bytes]:
    records = sorted(f"simulations/{path.name}" for path in (folder / "simulations").iterdir())
    names = [*RESULT_FILES, *records]
    return {name: (folder / name).read_bytes() for name in names}


def _summary(folder: Path) -> dict[str, Any]:
    summary: dict[str, Any] = json.loads((folder / "summary.json").read_text("utf-8"))
    return summary


def test_every_file_is_written_with_every_rule_and_study(compare_one: Path) -> None:
    for name in (*RESULT_FILES, "timing.csv", "timing.md"):
        assert (compare_one / name).stat().st_size > 0, name
    summary = _summary(compare_one)
    assert summary["rules"] == ["attention", "top_q", "joint"]
    assert sorted(summary["studies"]) == ["default", "route_changes", "scaled"]
    assert summary["studies"]["scaled"]["skipped_rules"] == {"joint": JOINT_NOT_SCALED}
    assert sorted(summary["studies"]["scaled"]["rules"]) == ["attention", "top_q"]
    assert summary["studies"]["route_changes"]["skipped_rules"] == {}
    assert summary["studies"]["default"]["levels"] == ["4000", "exact"]
    assert summary["studies"]["scaled"]["levels"] == ["exact"]
    assert summary["studies"]["route_changes"]["levels"] == ["exact"]
    assert summary["skipped"]["generated"] == "compare.generated_layouts is 0"
    config = load_config(compare_one / "config.toml")
    assert config.compare.rules == ("attention", "top_q", "joint")  # written explicitly
    assert config.experiment.route_changes == 0
    records = sorted(p.name for p in (compare_one / "simulations").iterdir())
    assert records == [f"sim-{c:05d}-{s:05d}.json" for c in range(CASES) for s in range(2)]
    cases = dict(compare_cases(config))
    assert cases["route_changes/joint/exact"] == {
        "experiment.route_changes": 2, "agent.rule": "joint", "level": "exact",
    }  # fmt: skip
    assert cases["scaled/top_q/exact"] == {
        "experiment.value_map_factors": {"goto_B": 10.0}, "agent.rule": "top_q", "level": "exact",
    }  # fmt: skip
    assert cases["default/attention/4000"] == {"agent.rule": "attention", "level": 4000}
    assert not (compare_one / "value_maps").exists()  # every set let go after its last use
    timing = list(csv.DictReader((compare_one / "timing.csv").open(encoding="utf-8")))
    assert [row["rule"] for row in timing] == ["attention", "top_q", "joint"]
    assert all(float(row["us_per_decision"]) > 0 for row in timing)
    text = (compare_one / "compare.md").read_text("utf-8")
    assert "| attention | exact |" in text and "| top_q | 4K |" in text
    assert f"| joint | - | not run: {JOINT_NOT_SCALED} |" in text
    table = list(csv.DictReader((compare_one / "compare.csv").open(encoding="utf-8")))
    skipped = [(r["study"], r["rule"], r["not_run"]) for r in table if r["not_run"]]
    assert skipped == [("scaled", "joint", JOINT_NOT_SCALED)]
    # the summary read back (sorted keys) gives the same table
    assert markdown(read_summary(compare_one / "summary.json", CompareSummary)) == text


def test_the_summary_agrees_with_the_rows(compare_one: Path) -> None:
    summary = _summary(compare_one)
    rows = list(csv.DictReader((compare_one / "simulations.csv").open(encoding="utf-8")))
    # default: 2 simulations x 3 rules x 2 levels; scaled (joint not run): 2 x 2 rules;
    # route changes: 2 x 3 rules.
    assert len(rows) == 2 * 3 * 2 + 2 * 2 + 2 * 3
    for study, entry in summary["studies"].items():
        for rule, levels in entry["rules"].items():
            for level, measures in levels.items():
                mine = [
                    r for r in rows if (r["study"], r["rule"], r["level"]) == (study, rule, level)
                ]
                assert len(mine) == measures["simulations"] == 2
                deliveries = [int(r["deliveries"]) for r in mine]
                assert measures["deliveries"]["value"] == pytest.approx(np.mean(deliveries))
                full = [int(r["deliveries"]) == 10 and r["depleted"] == "False" for r in mine]
                assert measures["full_sessions"]["value"] == pytest.approx(np.mean(full))
                steps = sum(int(r["steps"]) for r in mine)
                collisions = sum(int(r["collisions_mobj"]) for r in mine)
                rate = measures["collisions_per_1000_steps"]
                assert rate["value"] == pytest.approx(1000 * collisions / steps)
                if rate["low"] is not None:
                    assert rate["low"] <= rate["value"] <= rate["high"]
                _check_the_measures_that_see_time(measures, mine)
    exact = summary["studies"]["default"]["rules"]["attention"]["exact"]
    assert exact["full_sessions"]["value"] == 1.0  # exact maps on an open lane


def _check_the_measures_that_see_time(measures: dict[str, Any], rows: list[dict[str, str]]) -> None:
    """Steps per delivery pooled; dodging and stays: means; cycle steps: of sessions with one."""
    steps = sum(int(r["steps"]) for r in rows)
    deliveries = sum(int(r["deliveries"]) for r in rows)
    per_delivery = pytest.approx(steps / deliveries) if deliveries else None
    assert measures["steps_per_delivery"]["value"] == per_delivery
    for name in ("dodging_steps", "stays_with_move"):
        counts = [int(r[name]) for r in rows]
        assert measures[name]["value"] == pytest.approx(np.mean(counts)), name
        assert all(0 <= count <= int(r["steps"]) for count, r in zip(counts, rows, strict=True))
    cycles = [
        (float(r["mean_recharge_cycle_length"]), float(r["mean_recharge_cycle_steps"]))
        for r in rows
        if r["mean_recharge_cycle_steps"]
    ]
    assert all(moves <= steps for moves, steps in cycles)  # a move is a step
    in_steps = pytest.approx(np.mean([steps for _, steps in cycles])) if cycles else None
    assert measures["mean_recharge_cycle_steps"]["value"] == in_steps


def test_the_scaled_study_multiplies_goto_b_only(compare_one: Path) -> None:
    # Attention's choices do not depend on the scale of a map (its priorities are bounded,
    # its argmax is scale-free): the scaled session is the same session.
    scaled = _session(compare_one, "scaled/attention/exact", 0)
    default = _session(compare_one, "default/attention/exact", 0)
    assert scaled["session"] == default["session"]
    assert scaled["value_maps"] == default["value_maps"]  # one set: scaled in the session
    assert _session(compare_one, "scaled/top_q/exact", 0)["session"]["steps"] > 0


def test_one_and_two_workers_give_the_same_bytes(compare_one: Path, compare_two: Path) -> None:
    one, two = _bytes(compare_one), _bytes(compare_two)
    assert [name for name in one if one[name] != two[name]] == []


def test_a_stopped_then_resumed_run_equals_one_straight_through(
    compare_one: Path, compare_resumed: Path
) -> None:
    straight, resumed = _bytes(compare_one), _bytes(compare_resumed)
    assert [name for name in straight if straight[name] != resumed[name]] == []


def test_resuming_with_other_rules_is_refused(
    compare_one: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "other"
    shutil.copytree(compare_one, folder)
    args = _settings(_layout_file(tmp_path))
    args[args.index("attention,top_q,joint")] = "attention"
    capsys.readouterr()
    assert main(["experiment", "compare", "--out", str(folder), *args]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another configuration" in err and "compare.rules" in err


def test_no_rules_listed_means_every_registered_rule() -> None:
    assert resolved_rules(load_config(None, [])) == tuple(RULES)
    with pytest.raises(InputError, match=r"compare\.rules: unknown rule 'nope'"):
        resolved_rules(load_config(None, ['compare.rules=["nope"]']))


def test_the_route_changes_study_sets_experiment_route_changes() -> None:
    assert study_fields(load_config(None, []), "route_changes") == {"experiment.route_changes": 2}
    config = load_config(None, ["compare.route_changes=0"])
    assert skipped_studies(config) == {"route_changes": "compare.route_changes is 0"}
    assert not any(name.startswith("route_changes/") for name, _ in compare_cases(config))


def test_the_generated_study_names_one_layout_per_simulation() -> None:
    config = load_config(None, ["experiment.simulations=3", "compare.generated_layouts=2"])
    assert study_fields(config, "generated") == {
        "experiment.layout": "generated:seed",
        "experiment.simulations": 2,
    }
    assert study_fields(load_config(None, ["experiment.simulations=3"]), "generated")[
        "experiment.simulations"
    ] == 3  # fmt: skip
    assert [layout_at_seed("generated:seed", 5 + i) for i in range(3)] == [
        "generated:5",
        "generated:6",
        "generated:7",
    ]
    assert layout_at_seed("generated:seed:20x30", 4) == "generated:4:20x30"
    assert layout_at_seed("fig2", 4) == "fig2"
    assert load_layout("generated:1").name == "generated:1"


@pytest.mark.parametrize("joint_on_generated", [False, True])
def test_the_generated_study_runs_on_its_layouts(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, joint_on_generated: bool
) -> None:
    # Stand-in generated layouts (the lane, named per seed) show the study running.
    def fake_load(name: str) -> Layout:
        if str(name).startswith("generated:"):
            return parse_layout(LANE, f"<{name}>", name=str(name))
        return load_layout(name)

    monkeypatch.setattr(simulation, "load_layout", fake_load)
    simulation._cached_layout.cache_clear()
    try:
        out = tmp_path / "generated"
        args = _settings(_layout_file(tmp_path))
        args[args.index("compare.generated_layouts=0")] = "compare.generated_layouts=1"
        args += ["--set", "compare.route_changes=0"]
        args += ["--set", f"compare.joint_on_generated={str(joint_on_generated).lower()}"]
        args[args.index("attention,top_q,joint")] = "priority,joint"
        assert main(["experiment", "compare", "--out", str(out), *args, "--workers", "1"]) == 0
    finally:
        simulation._cached_layout.cache_clear()
    summary = _summary(out)
    assert summary["skipped"] == {"route_changes": "compare.route_changes is 0"}
    generated = summary["studies"]["generated"]
    assert generated["simulations"] == 1
    report = (out / "compare.md").read_text("utf-8")
    assert "(1 simulation)" in report and "(1 simulations)" not in report
    assert generated["rules"]["priority"]["exact"]["deliveries"]["value"] == 10.0
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert "generated:0" in provenance["layouts"] and "generated:1" not in provenance["layouts"]
    assert _session(out, "generated/priority/exact", 0)["session"]["deliveries"] == 10
    names = [name for name, _ in compare_cases(load_config(out / "config.toml"))]
    if joint_on_generated:
        assert generated["skipped_rules"] == {}
        assert _session(out, "generated/joint/exact", 0)["session"]["deliveries"] == 10
    else:
        assert generated["skipped_rules"] == {"joint": JOINT_NOT_GENERATED}
        assert "generated/joint/exact" not in names


def test_joint_acts_from_its_tables_at_the_separate_maps_total(compare_one: Path) -> None:
    # Simulation 0's joint sessions again, by hand: the separate maps of its seed, the
    # joint table trained for their total (7 maps x 4K), and the exact joint table.
    config = load_config(compare_one / "config.toml")
    layout = load_layout(config.experiment.layout)
    seed = _session(compare_one, "default/joint/exact", 0)["seed"]
    learned = simulation.trained_value_maps(layout, config.training, config.world, seed)[4000]
    exact = exact_value_maps(layout, config.training, config.world)
    budget = len(goal_names(layout)) * 4000
    assert budget == 28_000
    (table,) = learned_joint_maps(
        layout, config.training, config.world, seed, checkpoints=(budget,)
    )
    exact_table = exact_joint_map(layout, config.training, config.world)
    ruled = with_rule(config, "joint")
    for level, maps in (
        ("4000", {**learned, JOINT: table.q}),
        ("exact", {**exact, JOINT: exact_table.q}),
    ):
        row = simulation.run_level(ruled, seed, maps)[0]
        recorded = _session(compare_one, f"default/joint/{level}", 0)["session"]
        assert json.loads(json.dumps(row)) == recorded, level
    assert _session(compare_one, "default/joint/exact", 0)["session"]["deliveries"] == 10


def test_the_exact_joint_table_is_solved_once_per_run(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    solved: list[int] = []
    solve = joint_training._solve

    def counted(*args: Any) -> Any:
        solved.append(1)
        return solve(*args)

    monkeypatch.setattr(joint_training, "_solve", counted)
    args = _settings(_layout_file(tmp_path))
    args[args.index("attention,top_q,joint")] = "joint"
    # Two simulations of default and route changes, and the timed session, in this process.
    assert (
        main(["experiment", "compare", "--out", str(tmp_path / "c"), *args, "--workers", "1"]) == 0
    )
    assert len(solved) == 1


@pytest.mark.parametrize(
    ("flags", "expected"),
    [
        (["--rules", "nope"], "--rules: unknown rule 'nope' (known: attention, "),
        (["--rules", "top-q"], "--rules: unknown rule 'top-q' (did you mean top_q? known: "),
        (["--set", 'compare.scaled_value_map="goto_b"'], "(did you mean goto_B? known: goto_A"),
        (["--rules", "attention,,top_q"], "--rules: expected rule names separated by commas"),
        (["--set", 'compare.rules=["top_q", "top_q"]'], "top_q listed more than once"),
        (["--set", "compare.value_map_scale=0"], "compare.value_map_scale: "),
        (["--set", 'compare.scaled_value_map="goto_Z"'], "compare.scaled_value_map: no value"),
        (["--set", "experiment.value_map_factors={goto_Z = 2.0}"], "value_map_factors: no value"),
        (["--set", "experiment.value_map_factors={goto_B = -1.0}"], "value_map_factors.goto_B: "),
        (["--set", 'experiment.layout="generated:seed"'], "experiment.layout: generated:seed is"),
        (["--backend", "nope"], "--backend: unknown backend 'nope'"),
        (["--address", "auto"], "--address: is for --backend ray"),
    ],
)
def test_bad_compare_input_is_one_line(
    flags: list[str], expected: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    capsys.readouterr()
    argv = ["experiment", "compare", "--out", str(tmp_path / "x"), "--iterations", "4", *flags]
    status = main(argv)
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert expected in err


def test_a_ppo_policy_gets_a_row_of_its_own(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    layout_path = _layout_file(tmp_path)
    policy = east_then_west(tmp_path / "policy", load_layout(str(layout_path)))
    args = _settings(layout_path)
    args[args.index("attention,top_q,joint")] = "attention"
    args += ["--set", f"compare.ppo_model={json.dumps(str(policy))}"]
    out = tmp_path / "c"
    assert main(["experiment", "compare", "--out", str(out), *args, "--workers", "1"]) == 0
    summary = _summary(out)
    assert summary["rules"] == ["attention", "ppo"]
    default = summary["studies"]["default"]
    assert default["levels"] == ["4000", "exact", "trained"]
    assert sorted(default["rules"]["ppo"]) == ["trained"]
    assert sorted(default["rules"]["attention"]) == ["4000", "exact"]
    # The hand-made policy never delivers: it turns back at the first step with the item.
    assert default["rules"]["ppo"]["trained"]["deliveries"]["value"] == 0.0
    assert summary["studies"]["scaled"]["skipped_rules"] == {"ppo": PPO_NOT_SCALED}
    assert sorted(summary["studies"]["route_changes"]["rules"]["ppo"]) == ["trained"]
    text = (out / "compare.md").read_text("utf-8")
    assert "| ppo | trained | 0.00 (0.00-0.00) | 0.00 (0.00-0.00) |" in text
    assert f"| ppo | - | not run: {PPO_NOT_SCALED} |" in text
    timing = list(csv.DictReader((out / "timing.csv").open(encoding="utf-8")))
    assert [row["rule"] for row in timing] == ["attention", "ppo"]
    # Another policy under the same path is another run: its records are not reused.
    with np.load(policy, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    arrays["action_net.bias"] = arrays["action_net.bias"] + 1
    save_policy(policy.parent, arrays, json.loads((policy.parent / "ppo.json").read_text()))
    capsys.readouterr()
    assert main(["experiment", "compare", "--out", str(out), *args, "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "another" in err, err


def test_ppo_in_the_rules_says_where_its_policy_goes() -> None:
    with pytest.raises(InputError, match=r"compare\.rules: ppo is not a rule: name its policy"):
        resolved_rules(load_config(None, ['compare.rules=["ppo"]']))


def test_the_folder_says_what_made_it(compare_one: Path) -> None:
    from attentional.engine.provenance import describe

    provenance = json.loads((compare_one / "provenance.json").read_text("utf-8"))
    assert provenance["kind"] == "compare"
    # The lane's exact maps (with the joint's exact table) and each seed's learned ones.
    assert sorted(name.split("-")[0] for name in provenance["value_maps"]) == [
        "exact", "seed0", "seed1",
    ]  # fmt: skip
    record = _session(compare_one, "route_changes/top_q/exact", 1)
    assert provenance["value_maps"][record["value_maps"]["set"]] == record["value_maps"]["sha256"]
    names = [name for name, _ in compare_cases(_config_of(compare_one))]
    assert provenance["sweep"]["case"] == names
    lines = describe(compare_one)
    assert lines[0].startswith(f"{compare_one}: compare (attentional ")
    assert lines[1] == f"status: finished; simulation records: {2 * CASES} of {2 * CASES}"
    assert lines[-1].startswith("rerun: attentional experiment compare --out")


def _config_of(folder: Path) -> ExperimentConfig:
    return load_config(folder / "config.toml")


def test_a_folder_of_the_older_records_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "old"
    with ResultsFolder(folder, "compare", ()) as old:  # records of one simulation each
        old.claim_records(load_config(None, []).model_dump(mode="json", exclude_none=True))
    args = _settings(_layout_file(tmp_path))
    capsys.readouterr()
    assert main(["experiment", "compare", "--out", str(folder), *args, "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert err == f"{folder}: holds records of an older version of this run; use another --out\n"


def test_a_case_sweep_runs_fewer_simulations_where_a_case_says_so() -> None:
    config = load_config(None, ["experiment.simulations=3", "compare.generated_layouts=2"])
    config = config.model_copy(
        update={"compare": config.compare.model_copy(update={"rules": ("attention",)})}
    )
    sweep = compare_sweep(config)
    counts = {dict(p.values)["case"]: p.simulations for p in sweep.points}
    assert counts == {
        "default/attention/1000000": 3,
        "default/attention/exact": 3,
        "scaled/attention/exact": 3,
        "route_changes/attention/exact": 3,
        "generated/attention/exact": 2,
    }
    assert sweep.size == 14
    assert [(t.point, t.simulation) for t in sweep.tasks()][-2:] == [(4, 0), (4, 1)]


@pytest.mark.parametrize("width", [80, 200])
def test_the_console_tables_fit_100_columns_and_compare_md_has_them_whole(
    compare_one: Path, width: int
) -> None:
    config = load_config(compare_one / "config.toml")
    out = io.StringIO()
    print_compare(read_compare(compare_one), config, Console(file=out, width=width))
    text = out.getvalue()
    tables = [line for line in text.splitlines() if line[:1] in "┏┃┡│└"]
    assert tables and max(len(line) for line in tables) <= 100  # notes wrap at the console's width
    assert "part 3 of 3" in text and "us/step" in text and "steps" in text
    assert "dodging steps" in text
    markdown = (compare_one / "compare.md").read_text("utf-8")
    assert "MObj coll./1000 steps" in markdown and "| stays, move open |" in markdown


def test_the_joint_row_says_the_updates_its_own_table_is_trained_for(compare_one: Path) -> None:
    # 7 maps of 4K each: the joint table's 28K updates, not the separate maps' 4K.
    summary = read_summary(compare_one / "summary.json", CompareSummary)
    assert summary.joint_updates == {"4000": 28_000}
    rows = [line.split(" | ")[:2] for line in markdown(summary).splitlines()]
    assert ["| joint", "28K"] in rows and ["| attention", "4K"] in rows
    assert ["| joint", "exact"] in rows
    out = io.StringIO()
    config = load_config(compare_one / "config.toml")
    print_compare(read_compare(compare_one), config, Console(file=out, width=100))
    assert "│     joint │   28K │" in out.getvalue()
