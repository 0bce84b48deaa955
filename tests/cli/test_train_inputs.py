"""Hostile training settings and hostile files in the folder: one line, exit 2, nothing written."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attentional.cli import main
from tests.cli.conftest import contents, train

NON_FINITE = ["nan", "inf", "-inf"]
FLOAT_FIELDS = [
    "alpha",
    "gamma",
    "epsilon",
    "tie_tolerance",
    "energy_p_minus",
    "energy_p_plus",
    "energy_depletion_reward",
    "sobj_clutter_density",
    "minus_clutter_density",
    "vi_tolerance",
]
TOO_BIG = [
    ("iterations", "1_000_000_001"),
    ("iterations", "9223372036854775808"),
    ("snapshots", "[1_000_000_001]"),
    ("snapshots", f"[{', '.join(str(i) for i in range(1, 102))}]"),
    ("episode_cap", "1_000_001"),
    ("avoid_episode_cap", "1_000_001"),
    ("energy_episode_cap", "1_000_001"),
    ("attention_range", "11"),
    ("energy_depletion_reward", "-1e6"),
    ("tie_tolerance", "2.0"),
    ("quality_max_steps", "100_001"),
    ("vi_tolerance", "1.5"),
    ("vi_max_sweeps", "1_000_001"),
]
WRONG_TYPES = [
    ("iterations", "true"),
    ("iterations", '"2"'),
    ("iterations", "2.0"),
    ("alpha", '"0.1"'),
    ("alpha", "true"),
    ("snapshots", "[true]"),
    ("snapshots", '["1000"]'),
    ("attention_range", "3.0"),
    ("quality_max_steps", "false"),
]
WORLD_TOO_BIG = [
    ("max_energy", "1000000000"),
    ("move_cost", "100001"),
    ("idle_cost", "100001"),
    ("charge_rate", "100001"),
    ("plus_regen_steps", "1000001"),
    ("transport_commands", "10001"),
    ("max_steps", "1000001"),
    ("max_observed_mobjs", "1001"),
    ("moving_count_min", "201"),
    ("moving_count_max", "201"),
    ("p_pause", "nan"),
]


def _refused(tmp_path: Path, capsys, config_text: str, *flags: str) -> str:
    config = tmp_path / "settings.toml"
    config.write_text(config_text, encoding="utf-8")
    out = tmp_path / "maps"
    args = ["train", "--exact", "--value-maps", "goto_B", "--out", str(out)]
    if flags:
        args = ["train", "--value-maps", "goto_B", "--out", str(out), *flags]
    assert main([*args, "--config", str(config)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err, err
    assert not out.exists()
    return err


@pytest.mark.parametrize("value", NON_FINITE)
@pytest.mark.parametrize("field", FLOAT_FIELDS)
def test_non_finite_training_numbers_are_refused(tmp_path, capsys, field, value):
    err = _refused(tmp_path, capsys, f"{field} = {value}\n")
    assert f"settings.toml:1:{len(field) + 4}: {field}: " in err


@pytest.mark.parametrize(("field", "value"), TOO_BIG, ids=[f for f, _ in TOO_BIG])
def test_training_numbers_outside_their_range_are_refused(tmp_path, capsys, field, value):
    err = _refused(tmp_path, capsys, f"{field} = {value}\n")
    assert f"settings.toml:1:{len(field) + 4}: {field}" in err


@pytest.mark.parametrize(("field", "value"), WRONG_TYPES)
def test_training_types_are_strict(tmp_path, capsys, field, value):
    err = _refused(tmp_path, capsys, f"{field} = {value}\n")
    assert f": {field}" in err and "Input should be a valid" in err


@pytest.mark.parametrize(("field", "value"), WORLD_TOO_BIG, ids=[f for f, _ in WORLD_TOO_BIG])
def test_world_numbers_outside_their_range_are_refused(tmp_path, capsys, field, value):
    err = _refused(tmp_path, capsys, f"[world]\n{field} = {value}\n")
    assert f"settings.toml:2:{len(field) + 4}: world.{field}: " in err


@pytest.mark.parametrize(
    "flags",
    [["--iterations", "9223372036854775808"], ["--iterations", "1000000001"]],
    ids=["2^63", "above 10^9"],
)
def test_an_iteration_count_numba_cannot_hold_is_refused(tmp_path, capsys, flags):
    out = tmp_path / "maps"
    assert main(["train", "--value-maps", "goto_B", "--out", str(out), *flags]) == 2
    err = capsys.readouterr().err
    assert err.startswith("--iterations: iterations: Input should be less than or equal to")
    assert err.count("\n") == 1 and not out.exists()


QUALITY_FILES = {
    "deep": "[" * 100_000 + "]" * 100_000,
    "binary": b"\xff\xfe\x00\x81garbage",
    "nan": json.dumps({"goto_B": {"1000": {"greedy_success": float("nan")}}}),
    "wrong figure": json.dumps({"goto_B": {"1000": {"greedy_success": "high"}}}),
    "a list": "[]",
    "huge": " " * (17 << 20) + "{}",
}


@pytest.mark.parametrize("name", list(QUALITY_FILES))
def test_a_hostile_quality_file_is_one_line_and_left_alone(name, layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert train(layout_file, out, "--value-maps", "goto_B") == 0
    text = QUALITY_FILES[name]
    path = out / "quality.json"
    path.write_bytes(text if isinstance(text, bytes) else text.encode("utf-8"))
    before = contents(out)
    capsys.readouterr()
    assert train(layout_file, out, "--value-maps", "goto_B") == 2
    err = capsys.readouterr().err
    assert err.startswith(str(path)) and err.count("\n") == 1, err[:300]
    assert contents(out) == before


@pytest.mark.parametrize("name", ["deep", "binary"])
def test_a_hostile_sidecar_in_the_folder_is_left_to_the_loader(name, layout_file, tmp_path, capsys):
    out = tmp_path / "maps"
    assert train(layout_file, out, "--value-maps", "goto_B") == 0
    text = QUALITY_FILES[name]
    (out / "goto_B-1000.json").write_bytes(text if isinstance(text, bytes) else text.encode())
    assert train(layout_file, out, "--value-maps", "goto_B") == 0  # rewritten by the new run


@pytest.mark.parametrize(
    ("config_text", "said"),
    [
        (
            "iteratons = 100\n",
            "settings.toml:1:13: iteratons: unknown field (did you mean iterations?)",
        ),
        (
            "[training]\nepsilom = 0.2\n",
            "settings.toml:2:11: training.epsilom: unknown field (did you mean training.epsilon?)",
        ),
        (
            "[world]\nmax_step = 100\n",
            "settings.toml:2:12: world.max_step: unknown field (did you mean world.max_steps?)",
        ),
    ],
)
def test_an_unknown_training_field_says_the_closest(tmp_path, capsys, config_text, said):
    assert _refused(tmp_path, capsys, config_text) == f"{tmp_path / said}\n"
