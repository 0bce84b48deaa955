"""A new world family is one function and its registration (SPEC 1.6.1), usable everywhere.

The family here, ``lane``, exists in these tests only: a 7 x 15 lane with C in a bay
whose column is drawn from the seed.
"""

from __future__ import annotations

import json
import tomllib
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import attentional.world.families as families
from attentional.cli import main
from attentional.errors import InputError
from attentional.sessions.config import load_config
from attentional.sessions.simulation import check_inputs, check_one_layout, layout_at_seed
from attentional.world.families import Family, drawn_layout, family_overrides, register_family
from attentional.world.layout import Layout, load_layout
from attentional.world.objects import CellKind

OVERRIDES = {
    "world.moving_count_min": 2,
    "world.moving_count_max": 3,
    "world.max_steps": 200,
    "experiment.route_changes": 1,
}


def lane_layout(seed: int) -> Layout:
    """A and B at the ends of row 1, a wall below with a gap at each end, C in row 5."""

    def draw(rng: np.random.Generator) -> np.ndarray:
        cells = np.zeros((7, 15), dtype=np.int8)
        cells[1, 0], cells[1, 14] = CellKind.TERMINAL_A, CellKind.TERMINAL_B
        cells[3, 1:14] = CellKind.SOBJ
        cells[5, int(rng.integers(2, 13))] = CellKind.TERMINAL_C
        return cells

    return drawn_layout("lane", seed, draw)


@pytest.fixture
def lane(monkeypatch: pytest.MonkeyPatch) -> Iterator[Family]:
    """The lane family, registered for one test (the registry as it was after it)."""
    monkeypatch.setattr(families, "FAMILIES", dict(families.FAMILIES))
    yield register_family(Family("lane", "A lane to try families on.", lane_layout, OVERRIDES))


def test_its_name_loads_its_layout(lane: Family) -> None:
    layout = load_layout("generated:lane:4")
    assert layout == lane_layout(4) and layout.name == "generated:lane:4"
    assert layout.terminal_c[0] == 5
    columns = {load_layout(f"generated:lane:{seed}").terminal_c[1] for seed in range(20)}
    assert len(columns) > 3  # drawn from the seed
    assert family_overrides("lane")[-1] == "experiment.route_changes=1"


def test_it_is_gone_with_its_test() -> None:
    assert "lane" not in families.FAMILIES


def test_a_layout_per_seed_runs_simulation_i_on_seed_plus_i(lane: Family) -> None:
    ref = "generated:lane:seed"
    assert [layout_at_seed(ref, 5 + i) for i in range(3)] == [
        "generated:lane:5",
        "generated:lane:6",
        "generated:lane:7",
    ]
    assert layout_at_seed("generated:lane:seed:20x30", 5) == "generated:lane:seed:20x30"
    assert layout_at_seed("generated:lane:3", 5) == "generated:lane:3"
    config = load_config(None, [f'experiment.layout="{ref}"', *family_overrides("lane")])
    check_inputs(config)  # simulation 0's layout, loaded
    with pytest.raises(InputError, match="generated:lane:seed is refused here: one layout"):
        check_one_layout(config, "one layout")
    unknown = load_config(None, ['experiment.layout="generated:lame:seed"'])
    with pytest.raises(InputError, match="unknown family 'lame' \\(did you mean lane\\?"):
        check_inputs(unknown)


def run(capsys: pytest.CaptureFixture[str], *argv: str | Path) -> tuple[int, str, str]:
    status = main([str(arg) for arg in argv])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_world_generate_writes_its_layout_and_its_config(
    lane: Family, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "lane.txt"
    status, stdout, err = run(
        capsys, "world", "generate", "--family", "lane", "--seed", "4", "--out", out
    )
    assert (status, err) == (0, "")
    toml = tmp_path / "lane.toml"
    # By C: 2 moves down to the gap at (3, 0), 14 columns there and back along rows 4-5
    # (the 2 rows to C taken diagonally), 2 up to B.
    assert stdout.splitlines() == [
        f"wrote {out}: generated:lane:4, 15x7, 0 Obj+, 0 Obj-; shortest A->B 14, A->C->B 18",
        f"wrote {toml}: the settings of family lane, experiment.layout = {out}",
    ]
    assert out.read_text().splitlines()[:2] == [
        "; generated:lane:4: attentional world generate --family lane --seed 4",
        "; world family lane: its settings in lane.toml",
    ]
    assert load_layout(out).cells.tobytes() == lane_layout(4).cells.tobytes()
    assert tomllib.loads(toml.read_text()) == {
        "experiment": {"layout": str(out), "route_changes": 1},
        "world": {"moving_count_min": 2, "moving_count_max": 3, "max_steps": 200},
    }
    config = load_config(toml)
    assert config.experiment.layout == str(out) and config.world.max_steps == 200
    first = toml.read_bytes()
    assert run(capsys, "world", "generate", "--family", "lane", "--seed", "4", "--out", out)[0] == 0
    assert toml.read_bytes() == first  # same seed, same bytes


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["--family", "lame"], "--family: unknown family 'lame' (did you mean lane? families:"),
        (["--family", "lane", "--rows", "20"], "--rows: a family's layouts are 50x30"),
        (["--family", "lane", "--cols", "20"], "--cols: a family's layouts are 50x30"),
    ],
)
def test_world_generate_refuses_a_bad_family_in_one_line(
    lane: Family,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    argv: list[str],
    expected: str,
) -> None:
    out = tmp_path / "g.txt"
    status, _, err = run(capsys, "world", "generate", "--seed", "1", *argv, "--out", out)
    assert status == 2 and err.count("\n") == 1
    assert err.startswith(expected)
    assert not out.exists() and not out.with_suffix(".toml").exists()


def test_world_generate_keeps_the_config_apart_from_the_layout(
    lane: Family, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "lane.toml"
    status, _, err = run(
        capsys, "world", "generate", "--family", "lane", "--seed", "1", "--out", out
    )
    assert status == 2
    assert err == "--out: is the layout's file; its config goes beside it as .toml\n"
    assert not out.exists()


def test_simulate_runs_with_its_config_and_layout(
    lane: Family, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "lane.txt"
    assert run(capsys, "world", "generate", "--family", "lane", "--seed", "2", "--out", out)[0] == 0
    toml, maps = tmp_path / "lane.toml", tmp_path / "maps"
    train = ["train", "--exact", "--layout", out, "--config", toml, "--out", maps]
    assert run(capsys, *train)[0] == 0
    session = tmp_path / "session"
    simulate = ["simulate", "--value-maps", maps, "--layout", out, "--config", toml]
    status, _, err = run(capsys, *simulate, "--no-html", "--no-plots", "--out", session)
    assert (status, err) == (0, "")
    summary = json.loads((session / "summary.json").read_text(encoding="utf-8"))
    assert 2 <= summary["moving_objects"] <= 3  # the family's world settings
    assert summary["steps"] <= 200


def test_a_sweep_over_its_layout_per_seed(
    lane: Family, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    path = tmp_path / "sweep.toml"
    path.write_text(
        '[experiment]\nsimulations = 2\nseed = 4\nlayout = "generated:lane:seed"\n'
        "[world]\nmax_steps = 100\n"
        '[sweep]\n"agent.rule" = ["attention"]\nlevel = ["exact"]\n',
        encoding="utf-8",
    )
    out = tmp_path / "out"
    assert run(capsys, "sweep", path, "--out", out, "--workers", "1")[0] == 0
    provenance = json.loads((out / "provenance.json").read_text("utf-8"))
    assert sorted(provenance["layouts"]) == ["generated:lane:4", "generated:lane:5"]
    assert len(set(provenance["layouts"].values())) == 2  # two layouts, not one named twice
