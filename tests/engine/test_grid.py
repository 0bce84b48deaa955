"""The [sweep] table: its expansion, worked out by hand, and every bad key refused in one line."""

from __future__ import annotations

from pathlib import Path

import pytest

from attentional.cli import main
from attentional.engine.grid import load_sweep
from attentional.errors import InputError
from tests.engine.conftest import BASE, write_sweep


def test_the_grid_is_the_product_of_the_lists_first_key_slowest(tmp_path: Path) -> None:
    grid = """
[sweep]
"agent.decay" = [0.1, 0.5, 0.9]
"experiment.moving" = [5, 15]
"experiment.layout" = ["fig2", "generated:3"]
"""
    sweep = load_sweep(write_sweep(tmp_path, grid))
    assert len(sweep.points) == 12
    assert sweep.size == 24  # 2 simulations per point
    first, second, third, last = sweep.points[0], sweep.points[1], sweep.points[2], sweep.points[-1]
    assert first.values == (
        ("agent.decay", 0.1),
        ("experiment.moving", 5),
        ("experiment.layout", "fig2"),
    )
    assert dict(second.values)["experiment.layout"] == "generated:3"
    assert dict(third.values)["experiment.moving"] == 15
    assert dict(last.values) == {
        "agent.decay": 0.9,
        "experiment.moving": 15,
        "experiment.layout": "generated:3",
    }
    assert last.config.agent.decay == 0.9
    assert last.config.experiment.moving == 15
    assert last.config.experiment.layout == "generated:3"
    # The fields not swept are the file's; the level is the last learned one.
    assert all(p.config.training.iterations == 400 and p.level == 400 for p in sweep.points)
    # Simulation i of every point has seed experiment.seed + i; rows are point-major.
    tasks = list(sweep.tasks())
    assert [(t.index, t.point, t.simulation, t.seed) for t in tasks[:3]] == [
        (0, 0, 0, 0),
        (1, 0, 1, 1),
        (2, 1, 0, 0),
    ]


def test_level_is_a_grid_key_checked_against_the_checkpoints(tmp_path: Path) -> None:
    sweep = load_sweep(write_sweep(tmp_path, '\n[sweep]\nlevel = [200, 400, "exact"]\n'))
    assert [p.level for p in sweep.points] == [200, 400, "exact"]
    with pytest.raises(InputError, match=r'\[sweep\] "level" = 300: not a level of the training'):
        load_sweep(write_sweep(tmp_path, "\n[sweep]\nlevel = [300]\n"))


def test_attention_range_swept_moves_both_sections(tmp_path: Path) -> None:
    sweep = load_sweep(write_sweep(tmp_path, '\n[sweep]\n"agent.attention_range" = [2, 4]\n'))
    assert [p.config.training.attention_range for p in sweep.points] == [2, 4]


@pytest.mark.parametrize(
    ("grid", "message"),
    [
        (
            '"agent.decy" = [0.1]',
            "[sweep] \"agent.decy\": unknown field 'decy' of [agent] (did you mean agent.decay?)",
        ),
        ('"agnt.decay" = [0.1]', "[sweep] \"agnt.decay\": unknown section 'agnt'"),
        ('"decay" = [0.1]', '[sweep] "decay": expected section.field (one dot) or level'),
        ('"agent.decay" = 0.1', '[sweep] "agent.decay": expected a non-empty array of values'),
        ('"agent.decay" = []', '[sweep] "agent.decay": expected a non-empty array of values'),
        ('"agent.decay" = [0.1, 0.1]', '[sweep] "agent.decay": 0.1 is listed more than once'),
        ('"agent.decay" = [0.1, 1.5]', '[sweep] "agent.decay" = 1.5: Input should be less than 1'),
        ('"experiment.moving" = ["5"]', "[sweep] \"experiment.moving\" = '5': Input should be"),
        ('"agent.rule" = ["atention"]', "[sweep] \"agent.rule\" = 'atention': "),
        ('"experiment.layout" = ["nowhere.txt"]', "[sweep] \"experiment.layout\" = 'nowhere.txt'"),
        ('"experiment.seed" = [1, 2]', '[sweep] "experiment.seed": cannot be swept'),
        ('"experiment.simulations" = [1]', '[sweep] "experiment.simulations": cannot be swept'),
    ],
)
def test_a_bad_key_or_value_is_one_line_naming_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], grid: str, message: str
) -> None:
    path = write_sweep(tmp_path, f"\n[sweep]\n{grid}\n")
    capsys.readouterr()
    status = main(["sweep", str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1, err
    line = BASE.count("\n") + 3  # the blank line, [sweep], then the key
    assert err.startswith(f"{path}:{line}:1: {message}"), err
    assert not (tmp_path / "out").exists()  # refused before anything ran


def test_a_set_of_a_swept_field_is_refused(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write_sweep(tmp_path, '\n[sweep]\n"agent.decay" = [0.1]\n')
    status = main(["sweep", str(path), "--out", str(tmp_path / "o"), "--set", "agent.decay=0.2"])
    assert status == 2
    assert "is also given by --set agent.decay" in capsys.readouterr().err


def test_a_sweep_file_without_a_grid_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"no \[sweep\] table"):
        load_sweep(write_sweep(tmp_path, ""))
    with pytest.raises(InputError, match=r"\[sweep\] is empty"):
        load_sweep(write_sweep(tmp_path, "\n[sweep]\n"))


def test_a_bad_combination_names_the_point(tmp_path: Path) -> None:
    grid = '\n[sweep]\n"agent.attention_range" = [2]\n"training.attention_range" = [3]\n'
    with pytest.raises(
        InputError, match=r'"agent.attention_range" = 2, "training.attention_range" = 3'
    ):
        load_sweep(write_sweep(tmp_path, grid))


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--backend", "spark"], "--backend: unknown backend 'spark' (known: local, ray)\n"),
        (
            ["--backend", "rey"],
            "--backend: unknown backend 'rey' (did you mean ray? known: local, ray)\n",
        ),
        (["--address", "auto"], "--address: is for --backend ray\n"),
    ],
)
def test_a_bad_backend_is_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], flags: list[str], message: str
) -> None:
    path = write_sweep(tmp_path)
    capsys.readouterr()
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), *flags]) == 2
    assert capsys.readouterr().err == message
    assert not (tmp_path / "out").exists()


def test_listed_cases_are_points_in_their_order_not_a_product() -> None:
    from attentional.engine.grid import CASE, sweep_of_cases

    cases = [
        ("default", {}),
        ("random ties", {"agent.avoid_ties": "random", "level": "exact"}),
        ("less", {"experiment.without_goals": ["collision_avoidance"]}),
    ]
    sweep = sweep_of_cases({"experiment": {"simulations": 2}}, cases)
    assert [p.index for p in sweep.points] == [0, 1, 2]
    assert sweep.axes == ((CASE, ("default", "random ties", "less")),)
    assert [p.config.agent.avoid_ties for p in sweep.points] == ["guided", "random", "guided"]
    assert [p.level for p in sweep.points] == [1_000_000, "exact", 1_000_000]
    assert sweep.points[2].config.experiment.without_goals == ("collision_avoidance",)
    assert sweep.size == 6
    assert sweep.settings()["cases"]["random ties"] == cases[1][1]


def test_a_bad_case_names_the_case() -> None:
    from attentional.engine.grid import sweep_of_cases

    with pytest.raises(InputError, match=r'case = "odd".*avoid_ties'):
        sweep_of_cases({}, [("odd", {"agent.avoid_ties": "sometimes"})])
    with pytest.raises(InputError, match=r"case = .odd.: cannot leave out: 'nobody' is not a"):
        sweep_of_cases({}, [("odd", {"experiment.without_goals": ["nobody"]})])
    with pytest.raises(InputError, match="a name of its own"):
        sweep_of_cases({}, [("same", {}), ("same", {})])


def test_a_second_block_of_seeds_follows_the_first_with_numbers_of_its_own() -> None:
    from attentional.engine.grid import sweep_of

    document = {"experiment": {"simulations": 2, "seed": 5, "replicate_seed": 1000}}
    sweep = sweep_of(document, {"agent.decay": [0.1, 0.5]})
    assert sweep.blocks == 2 and sweep.size == 8
    assert sweep.points[0].seeds == {0: 5, 1: 6, 10_000: 1000, 10_001: 1001}
    tasks = list(sweep.tasks())
    assert [(t.index, t.point, t.simulation, t.seed) for t in tasks[:4]] == [
        (0, 0, 0, 5),
        (1, 0, 1, 6),
        (2, 0, 10_000, 1000),
        (3, 0, 10_001, 1001),
    ]
    assert tasks[4].index == 4 and tasks[4].point == 1


def test_the_blocks_may_not_overlap_and_the_replicate_seed_is_not_swept() -> None:
    from attentional.engine.grid import sweep_of
    from attentional.errors import InputError
    from attentional.sessions.config import load_config

    with pytest.raises(InputError, match="replicate_seed: 3 to 12 overlaps the first block"):
        load_config(overrides=["experiment.simulations=10", "experiment.replicate_seed=3"])
    load_config(overrides=["experiment.simulations=10", "experiment.replicate_seed=10"])
    with pytest.raises(InputError, match="every point runs the same blocks of seeds"):
        sweep_of({}, {"experiment.replicate_seed": [100, 200]})


def test_a_baseline_names_grid_values_and_pairs_each_point_with_its_own() -> None:
    from attentional.engine.grid import baseline_of, sweep_of
    from attentional.errors import InputError

    document = {"compare": {"baseline": {"agent.rule": "attention"}}}
    grid = {"agent.rule": ["attention", "priority"], "agent.decay": [0.1, 0.5]}
    sweep = sweep_of(document, grid)
    pairs = {
        dict(p.values)["agent.rule"] + f"/{dict(p.values)['agent.decay']}": baseline_of(sweep, p)
        for p in sweep.points
    }
    assert {name: dict(b.values)["agent.decay"] for name, b in pairs.items()} == {
        "attention/0.1": 0.1,
        "attention/0.5": 0.5,
        "priority/0.1": 0.1,
        "priority/0.5": 0.5,
    }
    assert {dict(b.values)["agent.rule"] for b in pairs.values()} == {"attention"}
    unknown = r"'agent\.rul' is not a grid key \(did you mean agent\.rule"
    with pytest.raises(InputError, match=unknown):
        sweep_of({"compare": {"baseline": {"agent.rul": "attention"}}}, grid)
    with pytest.raises(InputError, match=r"agent\.rule = 'top_q' is not one of its values"):
        sweep_of({"compare": {"baseline": {"agent.rule": "top_q"}}}, grid)
