"""The sweep engine: same bytes whatever the workers or interruptions, maps made once, refusals."""

from __future__ import annotations

import csv
import json
import os
import signal
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq
import pytest

from attentional.cli import main
from attentional.engine import backends, tasks
from attentional.engine.backends import LocalBackend
from attentional.engine.grid import load_sweep
from attentional.engine.sweep import run_sweep
from attentional.errors import InputError
from attentional.summaries.files import read_summary
from attentional.summaries.sweep import SweepSummary
from tests.engine.conftest import table_bytes, write_sweep


def test_the_table_has_a_row_per_simulation_with_grid_and_measures(straight: Path) -> None:
    with (straight / "sweep.csv").open(encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 8  # 2 decays x 2 levels x 2 seeds
    assert [(r["point"], r["agent.decay"], r["level"], r["seed"]) for r in rows[:4]] == [
        ("0", "0.1", "400", "0"),
        ("0", "0.1", "400", "1"),
        ("1", "0.1", "exact", "0"),
        ("1", "0.1", "exact", "1"),
    ]
    assert {"deliveries", "collisions_mobj", "outcome", "mean_recharge_cycle_length"} <= set(
        rows[0]
    )
    table = pq.read_table(straight / "sweep.parquet")
    assert table.num_rows == 8
    assert table.column("agent.decay").to_pylist() == [0.1] * 4 + [0.9] * 4
    assert table.column("deliveries").to_pylist() == [int(r["deliveries"]) for r in rows]
    assert table.schema.field("homeostatic_deviation").type == "double"
    assert table.schema.field("depleted_need").type == "string"
    # fig2's world has energy alone: no need but energy can end a session.
    assert {r["depleted_need"] for r in rows} <= {"", "energy"}
    assert all(0.0 < float(r["homeostatic_deviation"]) < 1.0 for r in rows)
    # The same world at every point: seed 0 has the same moving objects everywhere.
    assert len({r["moving_objects"] for r in rows if r["seed"] == "0"}) == 1


def test_points_summarise_their_simulations(straight: Path) -> None:
    with (straight / "sweep.csv").open(encoding="utf-8", newline="") as handle:
        rows = list(csv.DictReader(handle))
    summary = json.loads((straight / "summary.json").read_text("utf-8"))
    assert summary["simulations"] == 8 and summary["points"] == 4
    for entry in summary["point_summaries"]:
        mine = [r for r in rows if int(r["point"]) == entry["point"]]
        assert entry["simulations"] == 2
        assert entry["deliveries"] == pytest.approx(sum(int(r["deliveries"]) for r in mine) / 2)
        steps = sum(int(r["steps"]) for r in mine)
        hits = sum(int(r["collisions_mobj"]) for r in mine)
        assert entry["collisions_per_1000_steps"] == pytest.approx(1000 * hits / steps)
        low, high = entry["deliveries_ci_low"], entry["deliveries_ci_high"]
        assert low <= entry["deliveries"] <= high
        deviations = [float(r["homeostatic_deviation"]) for r in mine]
        assert entry["homeostatic_deviation"] == pytest.approx(sum(deviations) / 2)


def test_a_point_s_homeostatic_deviation_is_the_mean_of_its_sessions_by_hand(
    tmp_path: Path,
) -> None:
    from attentional.engine.table import summarise_point

    sweep = load_sweep(write_sweep(tmp_path))
    session = {
        "outcome": "truncated", "deliveries": 0, "depleted": False, "collisions_mobj": 0,
        "steps": 300, "switch_success": False, "mean_recharge_cycle_length": None,
        "prediction_error_sum": 0.0, "predictions": 0,
    }  # fmt: skip
    rows = [{**session, "homeostatic_deviation": d} for d in (0.1, 0.2, 0.6)]
    entry = summarise_point(sweep, sweep.points[0], rows)
    assert entry["homeostatic_deviation"] == pytest.approx(0.3)  # (0.1 + 0.2 + 0.6) / 3
    # Resampled means of three of them lie between the least and the greatest.
    assert 0.1 <= entry["homeostatic_deviation_ci_low"] <= 0.3
    assert 0.3 <= entry["homeostatic_deviation_ci_high"] <= 0.6


def test_two_workers_give_the_same_bytes(straight: Path, tmp_path: Path) -> None:
    path = write_sweep(tmp_path)
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "2"]) == 0
    assert table_bytes(tmp_path / "out") == table_bytes(straight)
    assert not (tmp_path / "out" / "value_maps").exists()  # every set let go after its last use


def test_a_resumed_sweep_gives_the_same_bytes(straight: Path, tmp_path: Path) -> None:
    sweep = load_sweep(write_sweep(tmp_path))
    out = tmp_path / "out"
    first = run_sweep(sweep, out, lambda: LocalBackend(2), show_progress=False, limit=3)
    assert first.summary is None and first.ran == 3
    assert not (out / "summary.json").exists()
    assert len(list((out / "simulations").glob("sim-*.json"))) == 3
    half = out / "simulations" / ".sim-00003-00001.json.x7k2m9q4.tmp"  # a writer killed mid-file
    half.write_text('{"fingerprint": "', "utf-8")
    second = run_sweep(sweep, out, lambda: LocalBackend(1), show_progress=False)
    assert (second.ran, second.reused) == (5, 3)
    assert not half.exists()
    assert table_bytes(out) == table_bytes(straight)
    third = run_sweep(sweep, out, lambda: LocalBackend(1), show_progress=False)
    assert (third.ran, third.reused, third.value_map_sets) == (0, 8, 0)
    assert table_bytes(out) == table_bytes(straight)


def test_another_sweep_in_the_folder_is_refused_naming_the_difference(
    straight: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    other = write_sweep(tmp_path, '\n[sweep]\n"agent.decay" = [0.1, 0.5]\nlevel = [400, "exact"]\n')
    before = table_bytes(straight)
    capsys.readouterr()
    assert main(["sweep", str(other), "--out", str(straight)]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"{straight}: holds the records of another configuration"
        ' ([sweep] "agent.decay": [0.1, 0.9] there, [0.1, 0.5] here); use another --out\n'
    )
    changed = write_sweep(tmp_path, name="moved.toml")
    status = main(["sweep", str(changed), "--out", str(straight), "--set", "world.max_steps=301"])
    assert status == 2
    assert "(world.max_steps: 300 there, 301 here)" in capsys.readouterr().err
    assert table_bytes(straight) == before


def test_more_simulations_per_point_reuse_the_records(straight: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "out"
    shutil.copytree(straight, out)
    path = write_sweep(tmp_path)
    sweep = load_sweep(path, ["experiment.simulations=3"])
    result = run_sweep(sweep, out, lambda: LocalBackend(1), show_progress=False)
    assert (result.ran, result.reused) == (4, 8)
    # The typed summary it returns is the one summary.json holds, read back strictly.
    assert result.summary == read_summary(out / "summary.json", SweepSummary)
    assert (result.summary.simulations, result.summary.points) == (12, 4)
    assert len(result.summary.point_summaries) == 4 and result.finished


def test_value_maps_are_made_once_per_training_and_seed(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    learned: list[int] = []
    exact: list[str] = []
    real_learned, real_exact = tasks.trained_value_maps, tasks.exact_value_maps

    def count_learned(layout: Any, training: Any, world: Any, seed: int) -> Any:
        learned.append(seed)
        return real_learned(layout, training, world, seed)

    def count_exact(layout: Any, training: Any, world: Any) -> Any:
        exact.append(layout.name)
        return real_exact(layout, training, world)

    monkeypatch.setattr(tasks, "trained_value_maps", count_learned)
    monkeypatch.setattr(tasks, "exact_value_maps", count_exact)
    # 3 decays x 2 move counts x 2 levels = 12 points of 2 seeds: 24 simulations, whose
    # learned maps depend only on the seed and whose exact ones on nothing swept.
    grid = (
        '\n[sweep]\n"agent.decay" = [0.1, 0.5, 0.9]\n"experiment.moving" = [0, 3]\n'
        'level = [400, "exact"]\n'
    )
    sweep = load_sweep(write_sweep(tmp_path, grid))
    result = run_sweep(sweep, tmp_path / "out", lambda: LocalBackend(1), show_progress=False)
    assert result.ran == 24
    assert sorted(learned) == [0, 1]
    assert exact == ["fig2"]
    assert result.value_map_sets == 3
    # A swept training setting is another training: maps made again for each value.
    learned.clear()
    grid = '\n[sweep]\n"training.alpha" = [0.1, 0.2]\n"agent.decay" = [0.1, 0.9]\n'
    sweep = load_sweep(write_sweep(tmp_path, grid, name="alpha.toml"))
    run_sweep(sweep, tmp_path / "alpha", lambda: LocalBackend(1), show_progress=False)
    assert sorted(learned) == [0, 0, 1, 1]


def _dies_once(out: Path, job: backends.Job) -> dict[str, Any]:
    marker = out / "died"
    if job.task.point == 2 and not marker.exists():
        marker.touch()
        os.kill(os.getpid(), signal.SIGKILL)
    return backends.simulate_from_file(
        job.config, job.level, job.task, job.value_maps.key, tasks.set_path(out, job.value_maps.key)
    )


def test_a_killed_worker_costs_only_its_simulations(
    straight: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(backends, "_simulate", _dies_once)
    sweep = load_sweep(write_sweep(tmp_path))
    out = tmp_path / "out"
    result = run_sweep(sweep, out, lambda: LocalBackend(2), show_progress=False)
    assert (out / "died").exists()  # a worker was killed, and the sweep went on
    assert result.ran == 8
    (out / "died").unlink()
    assert table_bytes(out) == table_bytes(straight)


def _always_dies(out: Path, job: backends.Job) -> dict[str, Any]:
    os.kill(os.getpid(), signal.SIGKILL)
    raise AssertionError("unreachable")


def test_workers_that_keep_dying_stop_the_run_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(backends, "_simulate", _always_dies)
    path = write_sweep(tmp_path)
    out = tmp_path / "out"
    capsys.readouterr()
    assert main(["sweep", str(path), "--out", str(out), "--workers", "2"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err
    assert err.startswith(f"{out}: a worker process died 4 times"), err


def test_a_record_edited_by_hand_is_refused(straight: Path, tmp_path: Path) -> None:
    import shutil

    out = tmp_path / "out"
    shutil.copytree(straight, out)
    record = out / "simulations" / "sim-00001-00000.json"
    data = json.loads(record.read_text("utf-8"))
    data["session"]["deliveries"] = -1
    record.write_text(json.dumps(data), "utf-8")
    sweep = load_sweep(write_sweep(tmp_path))
    with pytest.raises(InputError, match=r"can use \(session.deliveries: Input should be greater"):
        run_sweep(sweep, out, lambda: LocalBackend(1), show_progress=False)


def test_a_node_acts_on_the_files_the_driver_read_not_on_its_own(tmp_path: Path) -> None:
    from attentional.engine.grid import SimulationTask
    from attentional.engine.ray_backend import simulate_given
    from attentional.engine.tasks import value_map_set
    from attentional.sessions import simulation
    from attentional.sessions.config import load_config

    bay = "#######\n#A...B#\n#.....#\n#..C..#\n#######\n"
    driver = tmp_path / "driver" / "bay.txt"
    driver.parent.mkdir()
    driver.write_text(bay, encoding="utf-8")
    settings = ["training.iterations=200", "training.snapshots=[]", "world.max_steps=60"]
    config = load_config(None, [f"experiment.layout={driver}", "experiment.moving=0", *settings])
    files = simulation.input_files(config)
    assert files == {str(driver): bay}
    spec = value_map_set(config, 200, 0, (200,))
    maps = spec.make()
    task = SimulationTask(0, 0, 0, 0)
    here = simulate_given({}, config, 200, task, spec.key, maps)
    driver.write_text(bay.replace("C", "."), encoding="utf-8")  # the node's copy differs ...
    simulation._cached_layout.cache_clear()
    try:
        there = simulate_given(files, config, 200, task, spec.key, maps)  # ... it is not read
    finally:
        simulation._PROVIDED.clear()
    assert there == here


def test_a_node_acts_on_the_policy_the_driver_read_with_no_copy_of_its_own(
    tmp_path: Path,
) -> None:
    from attentional.baselines.policy import PolicyFiles
    from attentional.engine.grid import SimulationTask
    from attentional.engine.ray_backend import simulate_given
    from attentional.engine.tasks import value_map_set
    from attentional.sessions import simulation
    from attentional.sessions.config import load_config
    from attentional.world.layout import load_layout
    from tests.agent.conftest import LANE
    from tests.baselines.conftest import east_then_west

    lane = tmp_path / "lane.txt"
    lane.write_text(LANE, encoding="utf-8")
    policy = east_then_west(tmp_path / "policy", load_layout(str(lane)))
    settings = ["training.iterations=200", "training.snapshots=[]", "world.max_steps=60"]
    named = [f"experiment.layout={lane}", f"experiment.ppo_policy={json.dumps(str(policy))}"]
    config = load_config(None, [*named, "experiment.moving=0", *settings])
    files = simulation.input_files(config)
    given = files[str(policy)]
    assert isinstance(given, PolicyFiles)
    assert (given.path, given.npz) == (policy, policy.read_bytes())
    assert given.sidecar == (policy.parent / "ppo.json").read_bytes()
    spec = value_map_set(config, 200, 0, (200,))
    maps = spec.make()
    task = SimulationTask(0, 0, 0, 0)
    here = simulate_given({}, config, 200, task, spec.key, maps)
    assert here["session"]["steps"] == 60  # the hand-made policy walks E then W, never done
    policy.unlink()  # the node has neither file ...
    (policy.parent / "ppo.json").unlink()
    with pytest.raises(InputError, match="no such file"):
        simulate_given({}, config, 200, task, spec.key, maps)
    try:
        there = simulate_given(files, config, 200, task, spec.key, maps)  # ... nor needs them
    finally:
        simulation._PROVIDED.clear()
    assert there == here
