"""``attentional experiment fig3`` end to end, in-process, on 3 simulations with 20K iterations.

At 20K iterations the learned maps are poor (sessions deplete without a
delivery), so the learned levels mostly have no recharge cycle; the exact
level always has some.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from attentional.cli import main
from attentional.experiments.fig3 import CSV_COLUMNS
from attentional.sessions.config import load_config
from attentional.sessions.trace import load_trace
from tests.experiments.conftest import LEVELS, RESULT_FILES, SIMULATIONS, SMALL, small_config

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
FIG3_KEYS = {
    "iterations",
    "ratio",
    "ci_low",
    "mean_of_ratios",
    "ci_high",
    "mean_ratio_shortest",
    "simulations_with_recharge",
    "mean_deliveries",
}


def _summary(folder: Path) -> dict[str, Any]:
    summary: dict[str, Any] = json.loads((folder / "summary.json").read_text("utf-8"))
    return summary


def _rows(folder: Path) -> list[dict[str, str]]:
    with (folder / "simulations.csv").open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


RECORDS = [f"sim-{p:05d}-{i:05d}.json" for p in range(len(LEVELS)) for i in range(SIMULATIONS)]
"""A record per level (the grid point) and simulation."""


def _bytes(folder: Path) -> dict[str, bytes]:
    files = [*RESULT_FILES, *(f"simulations/{name}" for name in RECORDS)]
    return {name: (folder / name).read_bytes() for name in files}


def test_every_result_file_is_written(fig3_one_worker: Path) -> None:
    for name in RESULT_FILES:
        assert (fig3_one_worker / name).stat().st_size > 0, name
    for name in RESULT_FILES:
        if name.endswith(".png"):
            assert (fig3_one_worker / name).read_bytes()[:8] == PNG_MAGIC, name
    records = sorted((fig3_one_worker / "simulations").glob("sim-*.json"))
    assert [p.name for p in records] == RECORDS


def test_config_toml_is_the_resolved_config(fig3_one_worker: Path) -> None:
    written = load_config(fig3_one_worker / "config.toml")
    assert written == small_config()
    assert written.levels() == LEVELS


def test_summary_fig3_rows_hold_numbers_in_range(fig3_one_worker: Path) -> None:
    summary = _summary(fig3_one_worker)
    assert summary["simulations"] == SIMULATIONS
    assert summary["layout"] == "fig2"
    rows = summary["fig3"]
    assert [row["iterations"] for row in rows] == LEVELS
    for row in rows:
        assert set(row) >= FIG3_KEYS
        assert 0 <= row["simulations_with_recharge"] <= SIMULATIONS
        assert 0.0 <= row["mean_deliveries"] <= 10.0
        if row["simulations_with_recharge"] == 0:
            assert row["ratio"] is None and row["mean_of_ratios"] is None
            assert row["ci_low"] is None and row["ci_high"] is None
        else:
            assert row["ratio"] > 0.0
            assert row["ci_low"] <= row["ratio"] <= row["ci_high"]
        if row["mean_ratio_shortest"] is not None:
            assert 0.0 < row["mean_ratio_shortest"] <= 1.0
    exact = rows[-1]
    assert exact["simulations_with_recharge"] == SIMULATIONS
    assert exact["ratio"] == exact["mean_of_ratios"] == 1.0
    assert exact["ci_low"] == exact["ci_high"] == 1.0
    assert exact["mean_deliveries"] == 10.0


def test_summary_switching_and_collisions_per_level(fig3_one_worker: Path) -> None:
    summary = _summary(fig3_one_worker)
    keys = [str(level) for level in LEVELS]
    assert sorted(summary["collision_probability"]) == sorted(keys)
    assert all(0.0 <= summary["collision_probability"][k] <= 1.0 for k in keys)
    assert sorted(summary["switching"]) == sorted(keys)
    for key in keys:
        switching = summary["switching"][key]
        assert 0.0 <= switching["switching_success"] <= 1.0
        assert 0 <= switching["simulations_without_switch"] <= SIMULATIONS
    assert sorted(summary["collisions_per_1000_steps"]) == sorted(keys)
    assert all(summary["collisions_per_1000_steps"][k] >= 0.0 for k in keys)


def test_summary_agrees_with_the_csv(fig3_one_worker: Path) -> None:
    summary, rows = _summary(fig3_one_worker), _rows(fig3_one_worker)
    by_level: dict[str, list[dict[str, str]]] = {}
    for row in rows:
        by_level.setdefault(row["level"], []).append(row)
    exact_length = {r["simulation"]: r["mean_recharge_cycle_length"] for r in by_level["exact"]}
    exact_steps = {r["simulation"]: r["mean_recharge_cycle_steps"] for r in by_level["exact"]}
    for entry in summary["fig3"]:
        key = str(entry["iterations"])
        level_rows = by_level[key]
        deliveries = [int(r["deliveries"]) for r in level_rows]
        assert entry["mean_deliveries"] == pytest.approx(np.mean(deliveries))
        # The paper's ratio: best (exact maps) over this level's mean recharge-cycle length.
        pairs = [
            (float(exact_length[r["simulation"]]), float(r["mean_recharge_cycle_length"]))
            for r in level_rows
            if r["mean_recharge_cycle_length"] and exact_length[r["simulation"]]
        ]
        assert entry["simulations_with_recharge"] == len(pairs)
        if pairs:
            best, mine = np.array(pairs).T
            assert entry["ratio"] == pytest.approx(best.mean() / mine.mean())
            assert entry["mean_of_ratios"] == pytest.approx(np.mean(best / mine))
            # The same in steps, over the same simulations: waiting and docking count.
            best_steps, steps_of = np.array(
                [
                    (float(exact_steps[r["simulation"]]), float(r["mean_recharge_cycle_steps"]))
                    for r in level_rows
                    if r["mean_recharge_cycle_length"] and exact_length[r["simulation"]]
                ]
            ).T
            assert entry["ratio_steps"] == pytest.approx(best_steps.mean() / steps_of.mean())
            low, high = entry["ratio_steps_ci_low"], entry["ratio_steps_ci_high"]
            assert low <= entry["ratio_steps"] <= high
        shortest = [
            int(r["shortest_length_sum"]) / int(r["recharge_cycle_length_sum"])
            for r in level_rows
            if int(r["recharge_cycle_length_sum"]) > 0
        ]
        if shortest:
            assert entry["mean_ratio_shortest"] == pytest.approx(np.mean(shortest))
        steps = sum(int(r["steps"]) for r in level_rows)
        collisions = sum(int(r["collisions_mobj"]) for r in level_rows)
        assert summary["collisions_per_1000_steps"][key] == pytest.approx(
            1000.0 * collisions / steps
        )
        sessions = summary["sessions"][key]
        per_delivery = pytest.approx(steps / sum(deliveries)) if sum(deliveries) else None
        assert sessions["steps_per_delivery"] == per_delivery
        for name in ("dodging_steps", "stays_with_move"):
            mean = np.mean([int(r[name]) for r in level_rows])
            assert sessions[f"mean_{name}"] == pytest.approx(mean), name


def test_simulations_csv_has_a_row_per_simulation_and_level(fig3_one_worker: Path) -> None:
    text = (fig3_one_worker / "simulations.csv").read_text("utf-8")
    assert text.splitlines()[0].split(",") == list(CSV_COLUMNS)
    rows = _rows(fig3_one_worker)
    pairs = [(int(r["simulation"]), r["level"]) for r in rows]
    assert pairs == [(i, str(level)) for i in range(SIMULATIONS) for level in LEVELS]
    for row in rows:
        assert int(row["seed"]) == int(row["simulation"])
        assert 5 <= int(row["moving_objects"]) <= 15
        assert row["outcome"] in {"success", "truncated", "depleted"}
        assert 0 <= int(row["deliveries"]) <= 10
        assert (row["outcome"] == "success") == (int(row["deliveries"]) == 10)
        assert (row["depleted"] == "True") == (row["outcome"] == "depleted")
        assert 0 <= int(row["recharge_cycles"]) <= int(row["cycles"]) <= int(row["deliveries"])
        assert 0 <= int(row["min_energy"]) <= 1000
        if int(row["recharge_cycles"]):
            assert float(row["mean_recharge_cycle_length"]) > 0
            assert 0 < int(row["shortest_length_sum"]) <= int(row["recharge_cycle_length_sum"])
            # Every move is a step; the docked steps at C are steps, not moves.
            in_moves = float(row["mean_recharge_cycle_length"])
            assert float(row["mean_recharge_cycle_steps"]) > in_moves
        else:
            assert row["mean_recharge_cycle_length"] == row["mean_recharge_cycle_steps"] == ""
        steps, deliveries = int(row["steps"]), int(row["deliveries"])
        if deliveries:
            assert float(row["steps_per_delivery"]) == pytest.approx(steps / deliveries)
        else:
            assert row["steps_per_delivery"] == ""
        for name in ("dodging_steps", "stays_with_move", "stays_boxed_in"):
            assert 0 <= int(row[name]) <= steps, name


def test_trace_is_the_traced_simulation(fig3_one_worker: Path) -> None:
    trace = load_trace(fig3_one_worker / "trace.npz")
    traced = next(
        r for r in _rows(fig3_one_worker) if r["simulation"] == "0" and r["level"] == "20000"
    )
    assert len(trace["energy"]) == int(traced["steps"])
    assert int(trace["collisions_mobj"].sum()) == int(traced["collisions_mobj"])
    assert math.isclose(trace["energy"][0], 1000)


def test_one_and_two_workers_give_the_same_bytes(
    fig3_one_worker: Path, fig3_two_workers: Path
) -> None:
    one, two = _bytes(fig3_one_worker), _bytes(fig3_two_workers)
    assert one["simulations.csv"] == two["simulations.csv"]
    assert one["summary.json"] == two["summary.json"]
    assert [name for name in one if one[name] != two[name]] == []


def test_a_stopped_then_resumed_run_equals_one_straight_through(
    fig3_one_worker: Path, fig3_resumed: Path
) -> None:
    straight, resumed = _bytes(fig3_one_worker), _bytes(fig3_resumed)
    assert straight["simulations.csv"] == resumed["simulations.csv"]
    assert straight["summary.json"] == resumed["summary.json"]
    assert [name for name in straight if straight[name] != resumed[name]] == []


def test_the_traced_value_maps_are_read_back_then_removed(
    fig3_one_worker: Path, fig3_two_workers: Path
) -> None:
    # The run leaves the traced simulation's sets for its pictures, then removes them; a
    # rerun of a finished folder makes them again and draws the same bytes (below).
    assert not (fig3_one_worker / "value_maps").exists()
    assert not (fig3_two_workers / "value_maps").exists()


def test_rerunning_a_finished_run_changes_nothing(fig3_one_worker: Path, tmp_path: Path) -> None:
    folder = tmp_path / "again"
    shutil.copytree(fig3_one_worker, folder)
    before = _bytes(folder)
    assert main(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "2"]) == 0
    assert _bytes(folder) == before


def test_resuming_with_another_config_is_refused(
    fig3_one_worker: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "other"
    shutil.copytree(fig3_one_worker, folder)
    before = _bytes(folder)
    capsys.readouterr()
    status = main(["experiment", "fig3", "--out", str(folder), *SMALL, "--seed", "7"])
    err = capsys.readouterr().err
    assert status == 2
    assert err.count("\n") == 1
    assert err == (
        f"{folder}: holds the records of another configuration (experiment.seed: 0 there,"
        " 7 here); use another --out\n"
    )
    assert _bytes(folder) == before  # config.toml included: the folder is left as it was


def test_more_simulations_reuse_the_records_of_fewer(fig3_one_worker: Path, tmp_path: Path) -> None:
    folder = tmp_path / "grown"
    fewer = ["--simulations", str(SIMULATIONS - 1), "--iterations", SMALL[3]]
    assert main(["experiment", "fig3", "--out", str(folder), *fewer, "--workers", "1"]) == 0
    first = (folder / "simulations" / "sim-00000-00000.json").read_bytes()
    assert main(["experiment", "fig3", "--out", str(folder), *SMALL, "--workers", "1"]) == 0
    assert (folder / "simulations" / "sim-00000-00000.json").read_bytes() == first
    assert _bytes(folder) == _bytes(fig3_one_worker)


def test_editing_the_goals_file_is_not_mistaken_for_the_same_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from importlib import resources

    goals = tmp_path / "goals.toml"
    shipped = resources.files("attentional.data").joinpath("goals.toml").read_text("utf-8")
    goals.write_text(shipped, encoding="utf-8")
    folder = tmp_path / "run"
    args = [
        "experiment",
        "fig3",
        "--out",
        str(folder),
        "--simulations",
        "1",
        "--iterations",
        "400",
        "--set",
        f"experiment.goals={str(goals)!r}",
        "--workers",
        "1",
    ]
    assert main(args) == 0
    goals.write_text(shipped.replace("value = 10  ", "value = 40  ", 1), encoding="utf-8")
    capsys.readouterr()
    assert main(args) == 2
    assert "another configuration" in capsys.readouterr().err


def test_the_path_is_drawn_at_every_level(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    import attentional.viz.trajectory as pictures

    drawn: dict[str, Any] = {}
    real = pictures.trajectory

    def recorded(layout: Any, sessions: Any, path: Path, **kwargs: Any) -> None:
        drawn.update(sessions)
        real(layout, sessions, path, **kwargs)

    monkeypatch.setattr(pictures, "trajectory", recorded)
    out = tmp_path / "out"
    tiny = ["--simulations", "1", "--set", "training.iterations=400"]
    tiny += ["--set", "training.snapshots=[200]", "--set", "world.max_steps=150"]
    assert main(["experiment", "fig3", "--out", str(out), *tiny]) == 0
    assert list(drawn) == [
        "value maps after 200 iterations",
        "value maps after 400 iterations",
        "exact value maps",
    ]
    trace = load_trace(out / "trace.npz")  # the last learned level's session
    assert np.array_equal(trace["position"], drawn["value maps after 400 iterations"]["position"])
    assert (out / "trajectory.png").read_bytes().startswith(PNG_MAGIC)
