"""Map files: round trip, and one clear one-line error for every way a pair can be wrong."""

from __future__ import annotations

import io
import json
import zipfile
from pathlib import Path

import numpy as np
import pytest

from attentional.errors import InputError
from attentional.learning.config import TrainingConfig
from attentional.learning.files import (
    ValueMap,
    load_value_map,
    parse_value_map_file,
    save_value_map,
    value_map_paths,
)
from attentional.learning.levels import load_level
from attentional.learning.subproblems import build_subproblem, goal_names
from attentional.learning.training import exact_value_map, make_value_map
from attentional.world.layout import Layout
from tests.learning.conftest import ROOMS_15X10, layout_of


@pytest.fixture
def saved(tmp_path: Path, tiny: Layout, config: TrainingConfig) -> tuple[ValueMap, Path]:
    problem = build_subproblem("goto_B", tiny, config)
    q = np.arange(problem.num_states * problem.num_actions, dtype=np.float64).reshape(25, 9) / 7
    value_map = make_value_map(problem, q, tiny, config, 250_000, 3, "q_learning")
    return value_map, save_value_map(value_map, tmp_path)


def _error(path: Path, **kwargs) -> str:
    with pytest.raises(InputError) as caught:
        load_value_map(path, **kwargs)
    message = str(caught.value)
    assert "\n" not in message
    return message


def test_round_trip(saved, tiny, tmp_path):
    value_map, path = saved
    assert path == tmp_path / "goto_B-250000.npz"
    assert (tmp_path / "goto_B-250000.json").exists()
    back = load_value_map(path, layout=tiny, goal="goto_B")
    assert np.array_equal(back.q, value_map.q)
    assert (back.goal, back.iterations, back.seed, back.level) == ("goto_B", 250_000, 3, "250000")
    assert (back.alpha, back.gamma, back.epsilon) == (0.1, 0.9, 0.1)
    assert back.layout_hash == tiny.content_hash() and back.layout_name == "tiny"
    assert back.encoding == "cell" and back.method == "q_learning"
    assert back.training["episode_cap"] == 500
    assert not back.q.flags.writeable
    sidecar = json.loads((tmp_path / "goto_B-250000.json").read_text())
    keys = ("layout", "layout_hash", "iterations", "seed", "alpha", "gamma", "epsilon", "version")
    for key in keys:
        assert key in sidecar
    # The stem and the sidecar name the same pair.
    assert np.array_equal(load_value_map(tmp_path / "goto_B-250000.json").q, value_map.q)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["goto_B-250000.json", "goto_B-250000.npz"]


def test_exact_map_files(tmp_path, tiny, config):
    problem = build_subproblem("energy", tiny, config)
    path = save_value_map(exact_value_map(problem, tiny, config), tmp_path)
    assert path.name == "energy-exact.npz"
    back = load_value_map(path)
    assert back.iterations is None and back.seed is None and back.level == "exact"
    assert back.method == "value_iteration"


def test_another_layout_is_refused(saved):
    _, path = saved
    other = layout_of(ROOMS_15X10, "rooms")
    message = _error(path, layout=other)
    assert message.startswith(str(path))
    assert "made for layout 'tiny'" in message and "not for 'rooms'" in message


def test_another_goal_is_refused(saved):
    assert "not of 'goto_A'" in _error(saved[1], goal="goto_A")


def test_missing_files(tmp_path, saved):
    assert "no such value-map file" in _error(tmp_path / "goto_C-5.npz")
    saved[1].with_suffix(".json").unlink()
    assert "missing sidecar" in _error(saved[1])


def test_truncated_npz(saved):
    path = saved[1]
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    assert "truncated or corrupt" in _error(path)


def test_corrupted_bytes(saved):
    path = saved[1]
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 16] = bytes(16)
    path.write_bytes(bytes(data))
    message = _error(path)
    assert "corrupt" in message


def test_not_an_archive(saved):
    path = saved[1]
    path.write_text("hello, I am not a value map\n")
    assert "not an .npz archive (nor an array file" in _error(path)
    with path.open("wb") as handle:
        np.save(handle, np.zeros((25, 9)))
    assert "not an .npz archive" in _error(path)


def _rewrite(path: Path, **arrays: np.ndarray) -> None:
    with path.open("wb") as handle:
        np.savez(handle, **arrays)


def test_object_arrays_are_refused(saved):
    path = saved[1]
    _rewrite(path, q=np.array([{"a": 1}, None], dtype=object))
    assert "object (pickled) data" in _error(path)


def test_wrong_arrays(saved):
    path = saved[1]
    q = saved[0].q
    _rewrite(path, q=q, extra=q)
    assert "holds arrays ['extra', 'q']" in _error(path)
    _rewrite(path, values=q)
    assert "holds arrays ['values']" in _error(path)
    _rewrite(path, q=q.astype(np.float32))
    assert "float32" in _error(path)
    _rewrite(path, q=q[:10])
    assert "its sidecar says (25, 9)" in _error(path)


def test_a_mixed_up_pair_is_refused(saved):
    path = saved[1]
    _rewrite(path, q=saved[0].q + 1.0)
    assert "checksum" in _error(path)


def test_non_finite_values(tmp_path, tiny, config):
    problem = build_subproblem("goto_B", tiny, config)
    q = np.zeros((25, 9))
    q[3, 3] = np.nan
    path = save_value_map(make_value_map(problem, q, tiny, config, 10, 0, "q_learning"), tmp_path)
    assert "NaN" in _error(path)


def test_bad_sidecars(saved):
    json_path = saved[1].with_suffix(".json")
    good = json.loads(json_path.read_text())
    json_path.write_text('{"goal": "goto_B",\n  "map": }\n')
    message = _error(saved[1])
    assert message.startswith(f"{json_path}:2:")
    assert "not valid JSON" in message
    json_path.write_text(json.dumps({k: v for k, v in good.items() if k != "layout_hash"}))
    assert _error(saved[1]) == f"{json_path}: layout_hash: Field required"
    json_path.write_text(json.dumps({**good, "iterations": "many"}))
    assert f"{json_path}: iterations: " in _error(saved[1])
    json_path.write_text(json.dumps({**good, "surprise": 1}))
    assert f"{json_path}: surprise: unknown field" in _error(saved[1])
    json_path.write_text(json.dumps([1, 2]))
    assert _error(saved[1]) == f"{json_path}: not a value-map sidecar (a JSON object of fields)"


def test_a_folder_is_not_a_value_map(tmp_path):
    (tmp_path / "goto_B-1.npz").mkdir()
    assert "not a file" in _error(tmp_path / "goto_B-1.npz")


def test_saving_replaces_a_pair_atomically(saved, tmp_path, tiny, config):
    value_map, path = saved
    problem = build_subproblem("goto_B", tiny, config)
    newer = make_value_map(problem, value_map.q * 2, tiny, config, 250_000, 3, "q_learning")
    save_value_map(newer, tmp_path)
    assert np.array_equal(load_value_map(path).q, value_map.q * 2)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["goto_B-250000.json", "goto_B-250000.npz"]


def test_load_level(tmp_path, tiny, config):
    for goal in goal_names(tiny):
        problem = build_subproblem(goal, tiny, config)
        save_value_map(exact_value_map(problem, tiny, config), tmp_path)
    value_maps = load_level(tmp_path, tiny, "exact")
    assert list(value_maps) == goal_names(tiny)
    assert value_maps["energy"].q.shape == (1001, 1)
    npz, _ = value_map_paths(tmp_path, "avoid_mobj", "exact")
    npz.unlink()
    with pytest.raises(InputError, match=r"avoid_mobj-exact\.npz: no such value-map file"):
        load_level(tmp_path, tiny, "exact")


def test_a_sidecar_with_the_old_map_key_is_refused_with_a_hint(saved):
    json_path = saved[1].with_suffix(".json")
    good = json.loads(json_path.read_text())
    old = {("map" if key == "layout" else key): value for key, value in good.items()}
    json_path.write_text(json.dumps(old))
    message = _error(saved[1])
    assert message == (
        f"{json_path}: sidecar key 'map' is now 'layout' (a file of an older version:"
        " run `attentional train` again)"
    )


def test_old_optimal_files_are_refused_with_a_hint_when_exact_is_asked(tmp_path, tiny, config):
    for goal in goal_names(tiny):
        problem = build_subproblem(goal, tiny, config)
        save_value_map(exact_value_map(problem, tiny, config), tmp_path)
    for path in sorted(tmp_path.iterdir()):
        path.rename(path.with_name(path.name.replace("-exact.", "-optimal.")))
    with pytest.raises(InputError) as caught:
        load_level(tmp_path, tiny, "exact")
    assert str(caught.value) == (
        f"{tmp_path / 'goto_A-exact.npz'}: holds exact value maps named *-optimal.npz by an"
        " older version (they are now *-exact.npz): run `attentional train --exact` again"
    )


@pytest.mark.parametrize(
    ("name", "parsed"),
    [
        ("goto_B-250000.npz", ("goto_B", 250_000)),
        ("collect_plus_3_4-exact.npz", ("collect_plus_3_4", "exact")),
        ("avoid_mobj-1.npz", ("avoid_mobj", 1)),
        ("goto_B-250000.json", None),
        ("goto_B-0.npz", None),
        ("goto_B-0250000.npz", None),
        ("goto_B-optimal.npz", None),
        ("quality.json", None),
    ],
)
def test_value_map_file_names(name, parsed):
    assert parse_value_map_file(name) == parsed
    if parsed is not None:
        assert value_map_paths("d", *parsed)[0].name == name


# --- the attention range R of the window maps ------------------------------------------------


@pytest.fixture
def r4_mobj(tmp_path, tiny) -> Path:
    """The exact avoid_mobj map of R = 4, saved."""
    config = TrainingConfig(attention_range=4)
    problem = build_subproblem("avoid_mobj", tiny, config)
    return save_value_map(exact_value_map(problem, tiny, config), tmp_path)


def test_the_sidecar_records_r_of_a_window_map(r4_mobj, saved):
    assert json.loads(r4_mobj.with_suffix(".json").read_text())["attention_range"] == 4
    assert load_value_map(r4_mobj).attention_range == 4
    assert load_value_map(r4_mobj, attention_range=4).q.shape == (442, 9)
    # Maps whose states do not depend on R record none, and load for any R.
    assert json.loads(saved[1].with_suffix(".json").read_text())["attention_range"] is None
    assert load_value_map(saved[1], attention_range=7).attention_range is None


def test_a_map_of_another_r_is_refused_naming_both(r4_mobj):
    assert _error(r4_mobj, attention_range=3) == (
        f"{r4_mobj}: built for attention range R = 4, but the agent's R is 3"
        " (agent.attention_range): train it with training.attention_range = 3"
    )


def test_an_older_sidecar_without_r_is_a_map_of_r_3(tmp_path, tiny):
    problem = build_subproblem("avoid_minus", tiny)
    path = save_value_map(exact_value_map(problem, tiny, TrainingConfig()), tmp_path)
    sidecar = json.loads(path.with_suffix(".json").read_text())
    del sidecar["attention_range"]
    path.with_suffix(".json").write_text(json.dumps(sidecar))
    assert load_value_map(path).attention_range == 3
    assert "built for attention range R = 3, but the agent's R is 4" in _error(
        path, attention_range=4
    )


@pytest.mark.parametrize(
    ("attention_range", "message"),
    [
        (3, "has 442 states, but a mobj_offset_displacement map of R = 3 has 226"),
        (0, "attention_range: attention range R must be 1 .. 10, not 0"),
        (True, "attention_range: Input should be a valid integer"),
    ],
)
def test_a_sidecar_whose_r_does_not_fit_its_states_is_refused(r4_mobj, attention_range, message):
    json_path = r4_mobj.with_suffix(".json")
    sidecar = json.loads(json_path.read_text())
    json_path.write_text(json.dumps({**sidecar, "attention_range": attention_range}))
    assert message in _error(r4_mobj)


def test_load_level_checks_r(tmp_path, tiny):
    config = TrainingConfig(attention_range=4)
    for goal in goal_names(tiny):
        problem = build_subproblem(goal, tiny, config)
        save_value_map(exact_value_map(problem, tiny, config), tmp_path)
    loaded = load_level(tmp_path, tiny, "exact", attention_range=4)
    assert loaded["avoid_minus"].q.shape == (50, 9)
    with pytest.raises(InputError, match=r"avoid_mobj-exact\.npz: built for attention range R = 4"):
        load_level(tmp_path, tiny, "exact", attention_range=2)


# --- the horizon of the avoid_mobj maps ----------------------------------------------------


@pytest.fixture
def three_step_mobj(tmp_path, tiny) -> Path:
    """The exact 3-step avoid_mobj map, saved."""
    config = TrainingConfig(avoid_mobj_horizon=3)
    problem = build_subproblem("avoid_mobj", tiny, config)
    return save_value_map(exact_value_map(problem, tiny, config), tmp_path)


def test_the_sidecar_records_the_horizon_of_an_avoid_mobj_map(three_step_mobj, saved, tiny):
    sidecar = json.loads(three_step_mobj.with_suffix(".json").read_text())
    assert sidecar["avoid_mobj_horizon"] == sidecar["training"]["avoid_mobj_horizon"] == 3
    assert load_value_map(three_step_mobj, avoid_mobj_horizon=3).avoid_mobj_horizon == 3
    one_step = build_subproblem("avoid_mobj", tiny)
    path = save_value_map(exact_value_map(one_step, tiny, TrainingConfig()), three_step_mobj.parent)
    assert load_value_map(path, avoid_mobj_horizon=1).avoid_mobj_horizon == 1
    # Maps of another encoding record none, and load for any horizon.
    assert json.loads(saved[1].with_suffix(".json").read_text())["avoid_mobj_horizon"] is None
    assert load_value_map(saved[1], avoid_mobj_horizon=3).avoid_mobj_horizon is None


def test_a_map_of_another_horizon_is_refused_naming_both(three_step_mobj):
    assert _error(three_step_mobj, avoid_mobj_horizon=1) == (
        f"{three_step_mobj}: is a 3-step avoid_mobj map, but the agent acts with one-step maps"
        " (agent.avoid_mobj_horizon = 1): train it with training.avoid_mobj_horizon = 1"
    )
    assert "is a 3-step avoid_mobj map, but the agent acts with 2-step maps" in _error(
        three_step_mobj, avoid_mobj_horizon=2
    )


def test_an_older_sidecar_without_a_horizon_is_a_one_step_map(tmp_path, tiny):
    problem = build_subproblem("avoid_mobj", tiny)
    path = save_value_map(exact_value_map(problem, tiny, TrainingConfig()), tmp_path)
    sidecar = json.loads(path.with_suffix(".json").read_text())
    del sidecar["avoid_mobj_horizon"]
    path.with_suffix(".json").write_text(json.dumps(sidecar))
    assert load_value_map(path).avoid_mobj_horizon == 1
    assert "is a one-step avoid_mobj map, but the agent acts with 4-step maps" in _error(
        path, avoid_mobj_horizon=4
    )
    path.with_suffix(".json").write_text(json.dumps({**sidecar, "avoid_mobj_horizon": 9}))
    assert "avoid_mobj_horizon: Input should be less than or equal to 8" in _error(path)


def test_load_level_checks_the_horizon(tmp_path, tiny):
    for goal in goal_names(tiny):
        problem = build_subproblem(goal, tiny, TrainingConfig())
        save_value_map(exact_value_map(problem, tiny, TrainingConfig()), tmp_path)
    loaded = load_level(tmp_path, tiny, "exact", avoid_mobj_horizon=1)
    assert loaded["avoid_mobj"].avoid_mobj_horizon == 1
    with pytest.raises(InputError, match=r"avoid_mobj-exact\.npz: is a one-step avoid_mobj map"):
        load_level(tmp_path, tiny, "exact", avoid_mobj_horizon=3)


# --- hostile files: checked before anything is allocated from them ---------------------------


def _npz_with_header(
    path: Path, shape: tuple[int, ...], payload: bytes, descr: str = "<f8"
) -> None:
    """A value-map archive whose q.npy header claims ``shape`` and holds ``payload`` bytes."""
    header = {"descr": descr, "fortran_order": False, "shape": shape}
    stream = io.BytesIO()
    np.lib.format.write_array_header_1_0(stream, header)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:
        archive.writestr("q.npy", stream.getvalue() + payload)


def _claim(saved, shape: tuple[int, int]) -> None:
    json_path = saved[1].with_suffix(".json")
    sidecar = json.loads(json_path.read_text())
    sidecar["num_states"], sidecar["num_actions"] = shape
    json_path.write_text(json.dumps(sidecar))


def test_a_header_claiming_a_huge_array_is_refused_before_reading(saved):
    _npz_with_header(saved[1], (10**12, 9), bytes(25 * 9 * 8))
    assert _error(saved[1]).endswith("'q' has shape (1000000000000, 9), its sidecar says (25, 9)")


def test_a_sidecar_and_header_that_agree_on_a_huge_array_are_refused_too(saved):
    _npz_with_header(saved[1], (10**12, 9), bytes(25 * 9 * 8))
    _claim(saved, (10**12, 9))
    assert _error(saved[1]).endswith("truncated or corrupt .npz file (the array is cut short)")


@pytest.mark.parametrize(
    ("descr", "shape", "message"),
    [
        ("<f4", (25, 9), "'q' is a 2-d float32 array; expected 2-d float64"),
        ("<f8", (225,), "'q' is a 1-d float64 array; expected 2-d float64"),
        ("|O", (25, 9), "holds object (pickled) data"),
    ],
)
def test_a_header_of_another_kind_of_array_is_refused(saved, descr, shape, message):
    _npz_with_header(saved[1], shape, bytes(25 * 9 * 8), descr)
    assert message in _error(saved[1])


def test_a_compressed_archive_is_refused(saved):
    path = saved[1]
    with path.open("wb") as handle:
        np.savez_compressed(handle, q=saved[0].q)
    assert "holds a compressed array" in _error(path)


def test_a_malformed_header_is_one_line(saved):
    path = saved[1]
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED) as archive:
        archive.writestr("q.npy", b"\x93NUMPY\x01\x00\x10\x00{'descr': [[[[[\n" + bytes(64))
    assert "truncated or corrupt .npz file" in _error(path)


HOSTILE_SIDECARS = {
    "nested": ("[" * 100_000 + "]" * 100_000).encode(),
    "binary": b'{"goal": "\xff\xfe"}',
    "nan": b"NaN",
    "nan alpha": None,
    "huge": b" " * (2 << 20),
    "negative states": None,
}


@pytest.mark.parametrize("name", list(HOSTILE_SIDECARS))
def test_a_hostile_sidecar_is_one_line(saved, name):
    json_path = saved[1].with_suffix(".json")
    sidecar = json.loads(json_path.read_text())
    text = HOSTILE_SIDECARS[name]
    if name == "nan alpha":
        text = json.dumps({**sidecar, "alpha": float("nan")}).encode()
    elif name == "negative states":
        text = json.dumps({**sidecar, "num_states": -1}).encode()
    json_path.write_bytes(text)
    assert _error(saved[1]).startswith(str(json_path))


def test_a_sidecar_that_is_not_a_regular_file_is_refused(saved):
    json_path = saved[1].with_suffix(".json")
    json_path.unlink()
    json_path.symlink_to("/dev/zero")
    assert _error(saved[1]) == f"{json_path}: the sidecar is not a regular file"
