"""What a sweep point can say beyond a grid: fewer simulations, a layout per seed, scaled maps,
the joint rule's tables and a PPO policy in its value-map sets and sessions."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from attentional.engine.grid import sweep_of_cases
from attentional.engine.sweep import ValueMapSets, layouts_of
from attentional.errors import InputError
from attentional.learning.joint import JOINT
from attentional.learning.training import exact_value_maps
from attentional.sessions.config import load_config
from attentional.sessions.simulation import (
    at_seed,
    check_inputs,
    input_digest,
    run_level,
    scaled_value_maps,
)
from attentional.world.layout import load_layout
from tests.agent.conftest import LANE


def _lane(tmp_path: Path) -> str:
    path = tmp_path / "lane.txt"
    path.write_text(LANE, encoding="utf-8")
    return str(path)


def test_a_case_may_run_fewer_simulations_but_not_more() -> None:
    document = {"experiment": {"simulations": 3}}
    sweep = sweep_of_cases(document, [("all", {}), ("two", {"experiment.simulations": 2})])
    assert [p.simulations for p in sweep.points] == [3, 2]
    assert sweep.size == 5
    assert [(t.index, t.point, t.simulation) for t in sweep.tasks()][3:] == [(3, 1, 0), (4, 1, 1)]
    with pytest.raises(
        InputError, match=r'case = "more": experiment\.simulations: expected 1 to 3'
    ):
        sweep_of_cases(document, [("more", {"experiment.simulations": 4})])


def test_a_layout_per_seed_has_exact_maps_per_layout(tmp_path: Path) -> None:
    lane = _lane(tmp_path)
    document = {"experiment": {"simulations": 2, "seed": 7, "layout": lane}}
    cases = [
        ("lane", {"level": "exact"}),
        ("lane joint", {"level": "exact", "agent.rule": "joint"}),
        ("generated", {"level": "exact", "experiment.layout": "generated:seed:15x20"}),
    ]
    sweep = sweep_of_cases(document, cases)
    assert layouts_of(sweep) == sorted([lane, "generated:7:15x20", "generated:8:15x20"])
    sets = ValueMapSets(sweep)
    by_task = {(t.point, t.simulation): sets.of(t) for t in sweep.tasks()}
    # The lane's exact maps: one set for both seeds, with the joint's table (a case runs it).
    assert by_task[0, 0] is by_task[0, 1] is by_task[1, 1]
    assert by_task[0, 0].joint and by_task[0, 0].seed is None
    # A layout per seed: a set per layout, named by the seed, without the joint's table.
    assert [by_task[2, i].layout for i in (0, 1)] == ["generated:7:15x20", "generated:8:15x20"]
    assert by_task[2, 0].key != by_task[2, 1].key and not by_task[2, 0].joint
    config = sweep.points[2].config
    assert at_seed(config, 8).experiment.layout == "generated:8:15x20"
    assert input_digest(config)["layout"] == "generated:seed:15x20"
    made = by_task[0, 0].make()
    assert sorted(made) == sorted(
        [f"exact/{name}" for name in exact_value_maps(load_layout(lane))] + [f"exact/{JOINT}"]
    )


def test_scaled_value_maps_are_checked_against_the_layout_and_scaled_in_the_session(
    tmp_path: Path,
) -> None:
    lane = _lane(tmp_path)
    config = load_config(
        None,
        [
            f'experiment.layout="{lane}"',
            "experiment.value_map_factors={goto_B = 10.0}",
            'agent.rule="top_q"',
            "world.max_steps=200",
        ],
    )
    check_inputs(config)
    exact = exact_value_maps(load_layout(lane))
    scaled = scaled_value_maps(config, exact)
    assert np.array_equal(scaled["goto_B"], exact["goto_B"] * 10.0)
    assert scaled["goto_A"] is exact["goto_A"]
    plain = config.model_copy(
        update={"experiment": config.experiment.model_copy(update={"value_map_factors": {}})}
    )
    assert run_level(config, 3, exact)[0] == run_level(plain, 3, scaled)[0]
    overrides = [f'experiment.layout="{lane}"', "experiment.value_map_factors={goto_Z = 2.0}"]
    bad = load_config(None, overrides)
    with pytest.raises(InputError, match=r"experiment\.value_map_factors: no value map 'goto_Z'"):
        check_inputs(bad)
    with pytest.raises(InputError, match=r"experiment\.value_map_factors\.goto_B: "):
        load_config(None, ["experiment.value_map_factors={goto_B = 0.0}"])


def test_a_sweep_over_a_layout_per_seed_runs_each_simulation_on_its_own(tmp_path: Path) -> None:
    import json

    from attentional.cli import main

    path = tmp_path / "sweep.toml"
    path.write_text(
        '[experiment]\nsimulations = 2\nseed = 4\nmoving = 2\nlayout = "generated:seed:15x20"\n'
        "[world]\nmax_steps = 150\n"
        '[sweep]\n"agent.rule" = ["attention", "top_q"]\nlevel = ["exact"]\n',
        encoding="utf-8",
    )
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1"]) == 0
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert sorted(provenance["layouts"]) == ["generated:4:15x20", "generated:5:15x20"]
    assert len(provenance["value_maps"]) == 2  # the exact maps of each layout, shared by the rules
    records = [
        json.loads((out / "simulations" / f"sim-{p:05d}-{s:05d}.json").read_text("utf-8"))
        for p in (0, 1)
        for s in (0, 1)
    ]
    assert records[0]["value_maps"] == records[2]["value_maps"]  # seed 4, both rules
    assert records[0]["value_maps"] != records[1]["value_maps"]  # seeds 4 and 5


@pytest.mark.parametrize("command", ["ablations", "forward-models"])
def test_an_experiment_on_a_layout_per_seed_names_each_layout_in_its_provenance(
    command: str, tmp_path: Path
) -> None:
    import json

    from attentional.cli import main

    out = tmp_path / "out"
    small = ["--simulations", "2", "--set", "training.iterations=400"]
    small += ["--set", "training.snapshots=[]", "--set", "world.max_steps=60"]
    small += ["--set", 'experiment.layout="generated:seed"', "--workers", "1"]
    if command == "forward-models":
        small += ["--set", "experiment.experience_levels=[0]"]
        small += ["--set", 'experiment.fm_modes=["none"]']
    assert main(["experiment", command, "--out", str(out), *small]) == 0
    provenance = json.loads((out / "provenance.json").read_text(encoding="utf-8"))
    assert sorted(provenance["layouts"]) == ["generated:0", "generated:1"]
    assert len(set(provenance["layouts"].values())) == 2  # two layouts, not one named twice
